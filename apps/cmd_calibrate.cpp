// gnssray calibrate: the open-sky C/N0 curve per system and signal and, with a map, the ITU-R
// P.833 foliage constants, fitted to a receiver's observations, into a parameter file.
#include "command.hpp"
#include "obs_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <iostream>
#include <optional>

namespace gnssray::app {

namespace {

std::string withError(const Estimate& e, int decimals) {
  return formatFixed(e.value, decimals) + " +/- " + formatFixed(e.stdError, decimals);
}

/// The path-class fit when a city model or a map predicts the path of each satellite: a validation
/// run with the model at its defaults (and the threshold asked) gives every satellite its path
/// class and skyline edge, then fitPathClass fits the losses.
std::optional<PathClassFit> fitPathClassOption(const ObservationSet& obs, const Ephemeris* eph,
                                               const PredictionJob& job, const ValidationOptions& opts, bool quiet) {
  const ValidationScene scene = job.scene();
  if (!scene.mesh && !scene.caster) {
    return std::nullopt;
  }
  PathClassParams start;
  start.thresholdDbHz = opts.thresholdDbHz;
  const PathClassModel probe(start);
  if (!quiet) {
    std::cerr << "gnssray calibrate: path classes of " << obs.epochs.size() << " epochs...\n";
  }
  const ValidationResult run = validateObservations(obs, eph, &probe, scene, opts);
  PathClassFit fit = fitPathClass(run, start);
  std::cout << "path-class: " << fit.samples << " tracked satellites (";
  bool first = true;
  for (const auto& [path, n] : fit.samplesByPath) {
    std::cout << (first ? "" : ", ") << path << " " << n;
    first = false;
  }
  std::cout << "), rms " << formatFixed(fit.rmsDb, 2) << " dB\n";
  for (const auto& [key, e] : fit.estimates) {
    std::cout << "  " << key << " " << withError(e, 3) << "\n";
  }
  if (!fit.fixed.empty()) {
    std::cout << "  not determined by the data (kept): " << join(fit.fixed) << "\n";
  }
  return fit;
}

class CalibrateCommand : public Command {
public:
  CalibrateCommand() : Command("calibrate") {}
  std::vector<OptionSpec> options() const override {
    auto o = observationOptions();
    add(o, predictionOptions());
    o.push_back({"min-elevation", "DEG", "lowest elevation used in the open-sky fit (deg), 0 to 60"});
    o.push_back({"fit-signal", "SYS:CODE", "system and signal of the foliage fit, e.g. G:1C (default G:1C)"});
    o.push_back({"output", "FILE", "parameter file to write (JSON)", false, 'o'});
    return o;
  }
  int run(const Args& args) override {
    const std::string out = outputFileOption(args);
    requireDirections(args);
    validationBasics(args); // the numbers first: a wrong one fails before any file is read
    const double minEl = args.number("min-elevation", Range{0.0, 60.0, "degrees"}, 5.0);
    const std::string fitSignal = args.get("fit-signal", "G:1C");
    if (fitSignal.size() < 3 || fitSignal[1] != ':') {
      throw UsageError("--fit-signal: expected SYS:CODE such as G:1C, got '" + fitSignal + "'");
    }
    const ObservationSet obs = observationsOption(args);
    const auto eph = validationOrbits(args, obs);
    const auto job = predictionOption(args);
    const auto* map = job->map.get();
    const ValidationOptions opts =
        validationOptions(args, map ? &map->map : nullptr, job->mesh ? &*job->mesh : nullptr);
    const auto fits = fitOpenSkyCurves(obs, eph.get(), opts, minEl);
    if (fits.empty()) {
      throw ProcessingError(obs.source + ": no system and signal with enough samples for an open-sky fit");
    }
    for (const auto& f : fits) {
      std::cout << f.system << " S" << f.signal << ": zenith " << withError(f.zenith, 2) << " dB-Hz, drop "
                << withError(f.drop, 2) << " dB, power " << withError(f.power, 3) << ", " << f.samples
                << " samples, rms " << formatFixed(f.rmsDb, 2) << " dB" << (f.note.empty() ? "" : "; " + f.note)
                << "\n";
    }
    const std::optional<PathClassFit> pathClass = fitPathClassOption(obs, eph.get(), *job, opts, args.has("quiet"));
    std::optional<FoliageFit> foliage;
    if (map && !eph) {
      std::cout << "ITU-R P.833 and voxel-sum: not fitted (they need the orbits' directions: --orbits)\n";
    }
    if (map && eph) {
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
    if (map && eph) {
      try {
        voxelSum = fitVoxelSum(voxelSumSamples(obs, *eph, *map->caster, opts), VoxelSumParams{}.usableBelow);
        std::cout << "voxel-sum: half the signals strong at " << withError(voxelSum->n50, 2)
                  << " foliage voxels, alpha_f " << withError(voxelSum->alphaFoliage, 4) << " (usable below "
                  << formatFixed(voxelSum->usableBelow, 2) << "), " << voxelSum->samples << " samples\n";
      } catch (const ProcessingError& e) {
        std::cout << "voxel-sum: not fitted: " << e.what() << "\n";
      }
    }
    writeFileAtomic(out, formatCalibrationJson(fits, foliage, obs.source, opts.thresholdDbHz, voxelSum, pathClass));
    if (eph && !obs.epochs.empty()) {
      printOrbitsLine(*eph, obs.epochs.front().time, obs.epochs.back().time);
    }
    std::cout << "wrote " << out << "\n";
    return 0;
  }
};

const Registrar<CalibrateCommand> kRegister;

} // namespace
} // namespace gnssray::app
