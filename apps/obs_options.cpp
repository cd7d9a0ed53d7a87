// The option group of the observation commands (validate, calibrate).
#include "obs_options.hpp"

#include "mesh_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geoid.hpp"
#include "gnssray/voxel/terrain.hpp"

#include <iostream>

namespace gnssray::app {

std::vector<OptionSpec> observationOptions() {
  std::vector<OptionSpec> o = orbitOptions();
  add(o,
      {
          {"obs", "FILE",
           "observation files of any format, told by content: RINEX 2/3/4 (plain, .gz, .Z, Hatanaka), NMEA, "
           "Android GnssLogger (docs/observations.md)",
           true},
          {"rinex", "FILE",
           "RINEX observation file (2.11, 3.0x or 4.0x; plain, .gz or .Z); receiver at its header position"},
          {"nmea", "FILE[,FILE...]",
           "NMEA log(s), several read as one in the order given; receiver at each epoch's GGA fix"},
          {"directions", "SOURCE",
           "where the satellites are: orbits (default; from --orbits) or receiver (the elevation and azimuth the "
           "receiver reported, NMEA GSV or GnssLogger Status; no orbits needed)"},
          {"lla", "LAT,LON,H",
           "receiver position (deg, deg, m above the WGS84 ellipsoid) when the file gives none; "
           "overrides a RINEX header position"},
          {"trajectory", "FILE",
           "timed receiver positions (CSV time,lat,lon,h; GPX; KML gx:Track), interpolated at each epoch"},
          {"route", "FILE", "untimed route (KML points or line, GPX, CSV lat,lon): each epoch's own fix snapped to it"},
          {"snap-max", "M",
           "with --route: epochs whose fix is farther from it (m, horizontal) are left out (default 15)"},
          {"agl", "M",
           "the receiver this high above the ground (m): --ground-height M (m above the WGS84 ellipsoid; with a "
           "--mesh of footprints, in their vertical datum, so that the receiver stands on their ground), else the "
           "map's terrain"},
          {"preset", "NAME", "mask15-35dbhz: receiver mask 15 deg, observed strong at C/N0 >= 35 dB-Hz (the default)"},
          {"mask", "DEG", "receiver mask (degrees above the horizon, predicted from the orbits), 0 to 89"},
          {"threshold", "DBHZ", "observed strong at C/N0 >= this (dB-Hz), 0 to 70"},
          {"signal", "CODE",
           "signal whose C/N0 counts: a band digit (1), a RINEX code (1C) or a band across systems (L1: GPS L1, "
           "GLONASS G1, Galileo E1, BeiDou B1, QZSS L1; L2, L5, E5b, L6); default the strongest"},
          {"systems", "LETTERS", "systems compared (default GRECJ, limited to those the file observes)"},
          {"map", "MAP.gvx", "voxel map from gnssray voxelize; without it the sky is open"},
          modelOptionSpec("itu-p833"),
          quietSpec(),
      });
  return o;
}

ObservationSet observationsOption(const Args& args) {
  const int given = (args.has("obs") ? 1 : 0) + (args.has("rinex") ? 1 : 0) + (args.has("nmea") ? 1 : 0);
  if (given != 1) {
    throw UsageError("give exactly one of --obs FILE..., --rinex FILE and --nmea FILE");
  }
  if (args.has("rinex")) {
    return readRinexObservations(args.get("rinex"));
  }
  const auto files = args.all(args.has("obs") ? "obs" : "nmea");
  const std::vector<std::filesystem::path> paths(files.begin(), files.end());
  return args.has("obs") ? readObservations(paths) : readNmea(paths);
}

std::optional<GpsTime> firstEpoch(const ObservationSet& obs) {
  return obs.epochs.empty() ? std::nullopt : std::optional<GpsTime>(obs.epochs.front().time);
}

namespace {

ReceiverPlacement placementOption(const Args& args, const VoxelMap* map, const CityMesh* mesh) {
  ReceiverPlacement p;
  if (args.has("trajectory") && args.has("route")) {
    throw UsageError("give at most one of --trajectory FILE and --route FILE");
  }
  if (args.has("snap-max") && !args.has("route")) {
    throw UsageError("--snap-max needs --route FILE");
  }
  if (args.has("trajectory")) {
    p.mode = ReceiverPlacement::Mode::Trajectory;
    p.track = readTrack(args.get("trajectory"));
    if (!p.track.timed()) {
      throw UsageError("--trajectory " + args.get("trajectory") +
                       ": expected a time at every point, increasing (an untimed line is a --route)");
    }
    for (const auto& pt : p.track.points) {
      if (!pt.heightM && !args.has("agl")) {
        throw UsageError("--trajectory " + args.get("trajectory") +
                         ": its points have no height above the ellipsoid; give --agl M");
      }
    }
  } else if (args.has("route")) {
    p.mode = ReceiverPlacement::Mode::Route;
    p.track = readTrack(args.get("route"));
    p.snapMaxM = args.number("snap-max", Range{0.0, 10000.0, "m", true}, p.snapMaxM);
  }
  if (args.has("ground-height") && !args.has("agl") && !args.has("mesh")) {
    throw UsageError("--ground-height needs --agl M (or footprints given to --mesh)");
  }
  if (args.has("agl")) {
    p.aglM = args.number("agl", Range{-100.0, 10000.0, "m"}, 0.0);
    if (args.has("ground-height")) {
      const double h = args.number("ground-height", Range{-12000.0, 10000.0, "m"}, 0.0);
      // Footprints extruded on the fly take --ground-height in their vertical datum (EGM96 for KML):
      // the receiver stands on the same ground as their bases.
      const bool geoidHeights = mesh && mesh->crsDescription.find("EGM96") != std::string::npos;
      p.ground = [h, geoidHeights](const Geodetic& g) {
        return std::optional<double>(geoidHeights ? h + GeoidGrid::egm96().undulationM(g.latDeg, g.lonDeg) : h);
      };
    } else if (map && !map->terrain.empty()) {
      const TerrainModel* terrain = &map->terrain;
      p.ground = [terrain](const Geodetic& g) -> std::optional<double> {
        const auto s = terrain->heightAt(g.latDeg, g.lonDeg);
        return s ? std::optional<double>(s->heightM) : std::nullopt;
      };
    } else {
      throw UsageError("--agl needs the ground: --ground-height M, or --map MAP.gvx with a terrain model");
    }
  }
  return p;
}

} // namespace

ValidationOptions validationBasics(const Args& args) {
  ValidationOptions o = validationPreset(args.get("preset", "mask15-35dbhz"));
  o.maskDeg = args.number("mask", Range{0.0, 89.0, "degrees"}, o.maskDeg);
  o.thresholdDbHz = args.number("threshold", Range{0.0, 70.0, "dB-Hz"}, o.thresholdDbHz);
  o.signal = args.get("signal", "");
  try {
    validateSignalSelector(o.signal);
  } catch (const ConfigurationError& e) {
    throw UsageError(std::string("--signal: ") + e.what());
  }
  o.systems = args.get("systems", o.systems);
  validateSystems(o.systems);
  if (args.has("lla")) {
    o.receiverEcef = geodeticToEcef(receiverOption(args));
  }
  const std::string directions = args.get("directions", "orbits");
  if (directions != "orbits" && directions != "receiver") {
    throw UsageError("--directions: expected orbits or receiver, got '" + directions + "'");
  }
  o.directions = directions == "receiver" ? DirectionSource::Receiver : DirectionSource::Orbits;
  return o;
}

ValidationOptions validationOptions(const Args& args, const VoxelMap* map, const CityMesh* mesh) {
  ValidationOptions o = validationBasics(args);
  o.placement = placementOption(args, map, mesh);
  return o;
}

void requireDirections(const Args& args) {
  if (!args.has("orbits") && args.get("directions", "orbits") != "receiver") {
    throw UsageError("missing required option --orbits (orbit files, or nominal[:GREC]); or give --directions "
                     "receiver to use the directions the receiver reported");
  }
}

std::unique_ptr<Ephemeris> validationOrbits(const Args& args, const ObservationSet& obs) {
  requireDirections(args);
  if (!args.has("orbits")) {
    return nullptr;
  }
  return orbitsOption(args, firstEpoch(obs));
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

std::vector<OptionSpec> predictionOptions() {
  std::vector<OptionSpec> o = {
      {"mesh", "FILE",
       "city model blocking rays, alone or with --map: whatever gnssray mesh-info reads (docs/mesh.md)"},
      {"reflections", "",
       "with --mesh: single-bounce specular reflections off walls give each satellite its path class (LOS, "
       "LOS+multipath, NLOS-reflected, NLOS; Nagai et al.)"},
      {"integrity", "", "satellites with a reflected path are unusable (Nagai et al.); implies --reflections"},
  };
  add(o, meshOptionSpecs("mesh-"));
  add(o, wallPlaneOptionSpecs());
  return o;
}

void PredictionJob::prepare(SignalModel& model, const std::string& command, bool quiet) {
  prepareModel(model, map ? &map->map : nullptr, command, quiet);
  if (map && model.needsTrees()) {
    trees = std::make_unique<TreeCrossings>(map->map, *map->caster);
  }
}

ValidationScene PredictionJob::scene() const {
  ValidationScene s;
  s.caster = map ? map->caster.get() : nullptr;
  s.mesh = meshScene.get();
  s.reflections = reflections.get();
  s.wallPlanes = wallPlanes.get();
  s.trees = trees.get();
  s.integrity = integrity;
  return s;
}

std::unique_ptr<PredictionJob> predictionOption(const Args& args) {
  auto job = std::make_unique<PredictionJob>();
  const bool planes = wallPlanesRequested(args);
  job->integrity = args.has("integrity");
  const bool reflect = args.has("reflections") || job->integrity;
  if (!args.has("mesh") && !planes && reflect) {
    throw UsageError("--reflections and --integrity need --mesh FILE (a city model) or --map with --wall-planes");
  }
  job->map = mapOption(args);
  if (args.has("mesh")) {
    job->mesh = loadMesh(args.get("mesh"), meshOptions(args, "mesh-"));
    job->meshScene = std::make_unique<MeshScene>(*job->mesh);
    if (!planes && reflect) {
      job->reflections = std::make_unique<ReflectionFinder>(*job->meshScene);
    }
  }
  if (planes) {
    job->wallPlanes = std::make_unique<WallPlaneReflections>(job->map->map, *job->map->caster, job->meshScene.get(),
                                                             wallPlaneOptions(args));
  }
  return job;
}

} // namespace gnssray::app
