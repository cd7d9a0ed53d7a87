// gnssray mesh-info: what a city model (CityJSON or OBJ) holds once loaded.
#include "command.hpp"
#include "mesh_options.hpp"
#include "terrain_options.hpp"

#include "gnssray/mesh/mesh.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class MeshInfoCommand : public Command {
public:
  MeshInfoCommand() : Command("mesh-info") {}
  std::vector<OptionSpec> options() const override {
    auto o = meshOptionSpecs("");
    add(o, demOptionSpecs());
    return o;
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().size() != 1) {
      throw UsageError("expected one model file, got " + std::to_string(args.positional().size()) +
                       " (usage: gnssray mesh-info " + usage() + ")");
    }
    const CityMesh mesh = loadMesh(args.positional().front(), meshOptions(args, ""));
    std::cout << meshInfoText(mesh);
    return 0;
  }
};

const Registrar<MeshInfoCommand> registrar;

} // namespace

} // namespace gnssray::app
