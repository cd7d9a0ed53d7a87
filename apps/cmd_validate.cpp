// gnssray validate: predicted usable satellites against those a receiver tracked strongly.
#include "command.hpp"
#include "mesh_options.hpp"
#include "obs_options.hpp"

#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/mesh/mesh_scene.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

namespace gnssray::app {

namespace {

class ValidateCommand : public Command {
public:
  ValidateCommand() : Command("validate") {}
  std::vector<OptionSpec> options() const override {
    auto o = observationOptions();
    add(o, predictionOptions());
    o.push_back({"output", "OUTDIR", "output folder", false, 'o'});
    return o;
  }
  int run(const Args& args) override {
    const std::filesystem::path outDir = outputFolderOption(args);
    const bool quiet = args.has("quiet");
    requireDirections(args);
    validationBasics(args); // the numbers first: a wrong one fails before any file is read
    const auto model = makeSignalModel(args.get("model", "itu-p833"));
    const ObservationSet obs = observationsOption(args);
    const auto eph = validationOrbits(args, obs);
    const auto job = predictionOption(args);
    const ValidationOptions opts =
        validationOptions(args, job->map ? &job->map->map : nullptr, job->mesh ? &*job->mesh : nullptr);
    job->prepare(*model, name(), quiet);
    if (!quiet) {
      std::cerr << "gnssray validate: comparing " << obs.epochs.size() << " epochs...\n";
    }
    const ValidationResult r = validateObservations(obs, eph.get(), model.get(), job->scene(), opts);
    writeFileAtomic(outDir / "validate_epochs.csv", formatValidationEpochsCsv(r));
    writeFileAtomic(outDir / "validate_satellites.csv", formatValidationSatellitesCsv(r));
    writeFileAtomic(outDir / "validate_summary.csv", formatValidationSummaryCsv(r));
    writeFileAtomic(outDir / "validate.html", renderValidationHtml(r, model->openSkyCn0()));
    const auto pct = [](double v) { return formatFixed(100.0 * v, 1) + " %"; };
    std::cout << r.source << ": " << r.epochs.size() << " epochs, systems " << r.systems << ", model " << r.model
              << "\ncount agreement: exact " << pct(r.agreement[0]) << ", within 1 " << pct(r.agreement[1])
              << ", within 2 " << pct(r.agreement[2]) << ", within 4 " << pct(r.agreement[3])
              << " (NASA study: 60 % exact, 95 % within 4)\n"
              << "tracked below the horizon: " << r.trackedBelowHorizon << ", not in the orbits "
              << r.trackedNotInOrbits << "\n";
    if (std::isfinite(r.classifier.auc)) {
      std::cout << "as a classifier of observed strength (" << r.classifier.score << "): AUC "
                << formatFixed(r.classifier.auc, 3) << ", balanced accuracy "
                << formatFixed(r.classifier.balancedAccuracy, 3) << " (" << r.classifier.positives << " strong, "
                << r.classifier.negatives << " weak)\n";
    }
    long long skipped = 0;
    for (const auto& [why, n] : r.skipped) {
      skipped += n;
    }
    std::cout << r.satellitesReported << " satellite reports, " << r.satellitesScored << " scored, " << skipped
              << " skipped (reasons in validate_summary.csv)\n";
    if (eph && !obs.epochs.empty()) {
      printOrbitsLine(*eph, obs.epochs.front().time, obs.epochs.back().time);
    }
    std::cout << "open " << (outDir / "validate.html").string() << "\n";
    return 0;
  }
};

const Registrar<ValidateCommand> kRegister;

} // namespace
} // namespace gnssray::app
