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
  std::string name() const override { return "mesh-info"; }
  std::string summary() const override {
    return "describe a city model (CityJSON 1.0/1.1/2.0 or OBJ) or footprints as they extrude";
  }
  std::string usage() const override {
    return "FILE [--crs CRS] [--heights MODE] [--lod best|1.2|2.2] [--role TYPE=ROLE] [footprint options]";
  }
  std::string details() const override {
    return "Loads the model as the ray tracer would (CRS to ECEF, polygons triangulated) and prints the\n"
           "city objects, vertices, facets and triangles, the LoDs in the file and loaded, the triangles\n"
           "per semantic surface, the objects and triangles per role (obstacle, foliage, terrain) and per\n"
           "CityJSON type, the extent in the file's CRS and in WGS84, and what was repaired. Footprints (KML,\n"
           "GeoPackage, ...) are extruded with the footprint options first, and the extrusion is summarised.\n"
           "A file without a CRS (OBJ, or CityJSON without metadata.referenceSystem) needs --crs.\n";
  }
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
