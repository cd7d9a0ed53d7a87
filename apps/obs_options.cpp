// The option group of the observation commands (validate, calibrate).
#include "obs_options.hpp"

#include "gnssray/core/error.hpp"

namespace gnssray::app {

std::vector<OptionSpec> observationOptions() {
  std::vector<OptionSpec> o = orbitOptions();
  add(o,
      {
          {"rinex", "FILE", "RINEX observation file (2.11 or 3.0x; plain, .gz or .Z); receiver at its header position"},
          {"nmea", "FILE[,FILE...]",
           "NMEA log(s), several read as one in the order given; receiver at each epoch's GGA fix"},
          {"lla", "LAT,LON,H",
           "receiver position (deg, deg, m above the WGS84 ellipsoid) when the file gives none; "
           "overrides a RINEX header position"},
          {"preset", "NAME", "mask15-35dbhz: receiver mask 15 deg, observed strong at C/N0 >= 35 dB-Hz (the default)"},
          {"mask", "DEG", "receiver mask (degrees above the horizon, predicted from the orbits), 0 to 89"},
          {"threshold", "DBHZ", "observed strong at C/N0 >= this (dB-Hz), 0 to 70"},
          {"signal", "CODE", "signal whose C/N0 counts: a band digit (1) or a RINEX code (1C); default the strongest"},
          {"systems", "LETTERS", "systems compared (default GRECJ, limited to those the file observes)"},
          {"map", "MAP.gvx", "voxel map from gnssray voxelize; without it the sky is open"},
          modelOptionSpec("itu-p833"),
      });
  return o;
}

ObservationSet observationsOption(const Args& args) {
  if (args.has("rinex") == args.has("nmea")) {
    throw UsageError("give exactly one of --rinex FILE and --nmea FILE");
  }
  if (args.has("rinex")) {
    return readRinexObservations(args.get("rinex"));
  }
  const auto logs = args.all("nmea");
  return readNmea(std::vector<std::filesystem::path>(logs.begin(), logs.end()));
}

std::optional<GpsTime> firstEpoch(const ObservationSet& obs) {
  return obs.epochs.empty() ? std::nullopt : std::optional<GpsTime>(obs.epochs.front().time);
}

ValidationOptions validationOptions(const Args& args) {
  ValidationOptions o = validationPreset(args.get("preset", "mask15-35dbhz"));
  o.maskDeg = args.number("mask", Range{0.0, 89.0, "degrees"}, o.maskDeg);
  o.thresholdDbHz = args.number("threshold", Range{0.0, 70.0, "dB-Hz"}, o.thresholdDbHz);
  o.signal = args.get("signal", "");
  o.systems = args.get("systems", o.systems);
  validateSystems(o.systems);
  if (args.has("lla")) {
    o.receiverEcef = geodeticToEcef(receiverOption(args));
  }
  return o;
}

std::unique_ptr<MapJob> mapOption(const Args& args) {
  if (!args.has("map")) {
    return nullptr;
  }
  auto job = std::make_unique<MapJob>();
  job->map = loadMap(args.get("map"));
  job->caster = std::make_unique<VoxelRaycaster>(job->map);
  return job;
}

} // namespace gnssray::app
