// gnssray calibrate: the open-sky C/N0 curve per system and signal and, with a map, the ITU-R
// P.833 foliage constants, fitted to a receiver's observations, into a parameter file.
#include "command.hpp"
#include "obs_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <iostream>

namespace gnssray::app {

namespace {

std::string withError(const Estimate& e, int decimals) {
  return formatFixed(e.value, decimals) + " +/- " + formatFixed(e.stdError, decimals);
}

class CalibrateCommand : public Command {
public:
  std::string name() const override { return "calibrate"; }
  std::string summary() const override { return "fit the open-sky C/N0 curve and ITU-R P.833 constants"; }
  std::string usage() const override {
    return "--orbits F... (--rinex F [--lla LAT,LON,H] | --nmea F) [--map MAP.gvx --fit-signal SYS:CODE] "
           "[--min-elevation DEG] -o PARAMS.json";
  }
  std::string details() const override {
    return "Open sky: per system and signal, cn0(el) = zenith - drop * (1 - sin el)^power (dB-Hz) by least\n"
           "squares over every tracked satellite above --min-elevation (default 5 deg), with standard errors.\n"
           "With --map: A_m and gamma of loss = A_m (1 - exp(-D gamma / A_m)) over rays through foliage (depth\n"
           "D, m) and no building, on the signal of --fit-signal (e.g. G:1C), with its fitted open-sky curve.\n"
           "With --map also the voxel-sum foliage weight: a logistic fit of observed strong against the foliage\n"
           "voxels of rays without building voxels; alpha_f = usable threshold / the 50 % voxel count.\n"
           "The JSON parameter file also holds model_spec, an itu-p833 spec with the fitted values.\n";
  }
  std::vector<OptionSpec> options() const override {
    auto o = observationOptions();
    o.push_back({"min-elevation", "DEG", "lowest elevation used in the open-sky fit (deg), 0 to 60"});
    o.push_back({"fit-signal", "SYS:CODE", "system and signal of the foliage fit, e.g. G:1C (default G:1C)"});
    o.push_back({"output", "FILE", "parameter file to write (JSON)", false, 'o'});
    return o;
  }
  int run(const Args& args) override {
    const std::string out = outputFileOption(args);
    const ValidationOptions opts = validationOptions(args);
    const double minEl = args.number("min-elevation", Range{0.0, 60.0, "degrees"}, 5.0);
    const std::string fitSignal = args.get("fit-signal", "G:1C");
    if (fitSignal.size() < 3 || fitSignal[1] != ':') {
      throw UsageError("--fit-signal: expected SYS:CODE such as G:1C, got '" + fitSignal + "'");
    }
    const ObservationSet obs = observationsOption(args);
    const auto eph = orbitsOption(args, firstEpoch(obs));
    const auto map = mapOption(args);
    const auto fits = fitOpenSkyCurves(obs, *eph, opts, minEl);
    if (fits.empty()) {
      throw ProcessingError(obs.source + ": no system and signal with enough samples for an open-sky fit");
    }
    for (const auto& f : fits) {
      std::cout << f.system << " S" << f.signal << ": zenith " << withError(f.zenith, 2) << " dB-Hz, drop "
                << withError(f.drop, 2) << " dB, power " << withError(f.power, 3) << ", " << f.samples
                << " samples, rms " << formatFixed(f.rmsDb, 2) << " dB" << (f.note.empty() ? "" : "; " + f.note)
                << "\n";
    }
    std::optional<FoliageFit> foliage;
    if (map) {
      const char system = fitSignal[0];
      const std::string code = fitSignal.substr(2);
      const auto it = std::find_if(fits.begin(), fits.end(),
                                   [&](const OpenSkyFit& f) { return f.system == system && f.signal == code; });
      if (it == fits.end()) {
        throw ProcessingError("no open-sky fit for " + fitSignal + " to measure the foliage loss against");
      }
      foliage = fitFoliage(foliageSamples(obs, *eph, *map->caster, opts, system, code), it->curve());
      std::cout << "ITU-R P.833: A_m " << withError(foliage->maxAttenuationDb, 3) << " dB, gamma "
                << withError(foliage->gammaDbPerM, 4) << " dB/m, " << foliage->samples << " samples"
                << (foliage->note.empty() ? "" : "; " + foliage->note) << "\n";
    }
    std::optional<VoxelSumFit> voxelSum;
    if (map) {
      try {
        voxelSum = fitVoxelSum(voxelSumSamples(obs, *eph, *map->caster, opts), VoxelSumParams{}.usableBelow);
        std::cout << "voxel-sum: half the signals strong at " << withError(voxelSum->n50, 2)
                  << " foliage voxels, alpha_f " << withError(voxelSum->alphaFoliage, 4) << " (usable below "
                  << formatFixed(voxelSum->usableBelow, 2) << "), " << voxelSum->samples << " samples\n";
      } catch (const ProcessingError& e) {
        std::cout << "voxel-sum: not fitted: " << e.what() << "\n";
      }
    }
    writeFileAtomic(out, formatCalibrationJson(fits, foliage, obs.source, opts.thresholdDbHz, voxelSum));
    if (!obs.epochs.empty()) {
      printOrbitsLine(*eph, obs.epochs.front().time, obs.epochs.back().time);
    }
    std::cout << "wrote " << out << "\n";
    return 0;
  }
};

const Registrar<CalibrateCommand> kRegister;

} // namespace
} // namespace gnssray::app
