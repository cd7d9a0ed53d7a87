// gnssray validate: predicted usable satellites against those a receiver tracked strongly.
#include "command.hpp"
#include "mesh_options.hpp"
#include "obs_options.hpp"

#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/mesh/mesh_scene.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

namespace gnssray::app {

namespace {

class ValidateCommand : public Command {
public:
  std::string name() const override { return "validate"; }
  std::string summary() const override { return "predictions against a receiver's RINEX or NMEA observations"; }
  std::string usage() const override {
    return "--orbits F... (--rinex F [--lla LAT,LON,H] | --nmea F) [--map MAP.gvx] [--model SPEC] "
           "[--mesh CITY.json|.obj] [--preset mask15-35dbhz] [--mask DEG] [--threshold DBHZ] [--signal CODE] -o OUTDIR";
  }
  std::string details() const override {
    return "Per epoch, satellites above the receiver mask that the model calls usable (without --map: all of\n"
           "them, open sky; with --mesh a satellite whose direct path meets the city model is blocked) against\n"
           "those the receiver tracked with C/N0 >= the threshold. Writes to OUTDIR:\n"
           "validate_epochs.csv (time_utc,predicted,observed,difference), validate_satellites.csv (per epoch\n"
           "and satellite), validate_summary.csv (key,value: count agreement, confusion, residuals) and\n"
           "validate.html (self-contained report). See docs/validation.md.\n";
  }
  std::vector<OptionSpec> options() const override {
    auto o = observationOptions();
    o.push_back({"mesh", "FILE", "city model (CityJSON or OBJ) blocking rays, alone or with --map (docs/mesh.md)"});
    add(o, meshOptionSpecs("mesh-"));
    o.push_back({"output", "OUTDIR", "output folder", false, 'o'});
    return o;
  }
  int run(const Args& args) override {
    const std::filesystem::path outDir = outputFolderOption(args);
    const ValidationOptions opts = validationOptions(args);
    const auto model = makeSignalModel(args.get("model", "itu-p833"));
    const ObservationSet obs = observationsOption(args);
    const auto eph = orbitsOption(args, firstEpoch(obs));
    const auto map = mapOption(args);
    prepareModel(*model, map ? &map->map : nullptr, name());
    std::optional<CityMesh> city;
    std::unique_ptr<MeshScene> scene;
    if (args.has("mesh")) {
      city = loadMesh(args.get("mesh"), meshOptions(args, "mesh-"));
      scene = std::make_unique<MeshScene>(*city);
    }
    const ValidationResult r =
        validateObservations(obs, *eph, model.get(), map ? map->caster.get() : nullptr, opts, scene.get());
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
    if (!obs.epochs.empty()) {
      printOrbitsLine(*eph, obs.epochs.front().time, obs.epochs.back().time);
    }
    std::cout << "open " << (outDir / "validate.html").string() << "\n";
    return 0;
  }
};

const Registrar<ValidateCommand> kRegister;

} // namespace
} // namespace gnssray::app
