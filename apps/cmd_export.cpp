// gnssray export: one layer of a map to OctoMap or CSV.
#include "command.hpp"

#include "gnssray/core/io.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/voxel/export.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class ExportCommand : public Command {
public:
  ExportCommand() : Command("export") {}
  std::vector<OptionSpec> options() const override {
    return {{"layer", "LAYER", "name of the layer to export: building or foliage (gnssray info lists a map's layers)"},
            {"octomap", "FILE", "write an OctoMap tree: .bt (binary) or .ot (full)"},
            {"csv", "FILE", "write the occupied voxels as CSV"}};
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().size() != 1) {
      throw UsageError("expected one map file, got " + std::to_string(args.positional().size()));
    }
    const std::string layerText = args.required("layer");
    if (args.has("octomap") == args.has("csv")) {
      throw UsageError("give exactly one of --octomap FILE and --csv FILE");
    }
    requireWritableFile(args.get(args.has("csv") ? "csv" : "octomap"));
    const VoxelMap map = loadMap(args.positional().front());
    const MapLayer* found = map.find(layerText);
    if (!found) {
      std::string names;
      for (const auto& m : map.layers) {
        names += (names.empty() ? "" : ", ") + m.name;
      }
      throw UsageError("--layer: the map has no layer '" + layerText + "' (its layers: " + names + ")");
    }
    const VoxelLayer& l = found->voxels;
    if (args.has("csv")) {
      const std::string out = args.get("csv");
      exportCsv(l, out);
      std::cout << "wrote " << l.voxelCount() << " " << layerText << " voxels to " << out << "\n";
      return 0;
    }
    const std::string out = args.get("octomap");
    const auto info = exportOctomap(l, map.frame, out);
    std::cout << "wrote " << info.voxels << " " << layerText << " voxels to " << out << " (resolution "
              << formatFixed(info.resolutionM, 3) << " m)\n"
              << "octree frame: axes parallel to ECEF, origin at ECEF (" << formatFixed(info.originEcef.x(), 4) << ", "
              << formatFixed(info.originEcef.y(), 4) << ", " << formatFixed(info.originEcef.z(), 4)
              << ") m = the corner of voxel (" << info.centre.i << ", " << info.centre.j << ", " << info.centre.k
              << ")\n";
    return 0;
  }
};

const Registrar<ExportCommand> registrar;

} // namespace

} // namespace gnssray::app
