// gnssray extrude: building footprints (KML, GeoPackage, GeoJSON, Shapefile, ... anything GDAL
// reads) into a LoD1 CityJSON 2.0 city model, heights from attributes, the geometry, lidar or a
// default, bases from an attribute, a DEM, the lidar ground or one height.
#include "command.hpp"
#include "mesh_options.hpp"
#include "progress.hpp"
#include "terrain_options.hpp"

#include "gnssray/core/io.hpp"
#include "gnssray/mesh/footprints.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class ExtrudeCommand : public Command {
public:
  ExtrudeCommand() : Command("extrude") {}
  std::vector<OptionSpec> options() const override {
    std::vector<OptionSpec> o = {
        {"crs", "CRS", "CRS of the footprints, overriding theirs (EPSG:28992, WKT, ...)"},
        {"heights", "MODE", "footprint z (and heights without a vertical datum) ellipsoidal, orthometric or auto"},
    };
    add(o, footprintOptionSpecs());
    add(o, demOptionSpecs());
    o.push_back({"output", "CITY.json", "the CityJSON file to write", false, 'o'});
    o.push_back(threadsSpec());
    o.push_back(quietSpec());
    return o;
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().empty()) {
      throw UsageError("expected one or more footprint files (usage: gnssray extrude " + usage() + ")");
    }
    const std::string out = outputFileOption(args);
    FootprintOptions fo = footprintOptions(args);
    fo.threads = threadsOption(args);
    CrsOptions crs;
    crs.crsOverride = args.get("crs");
    crs.heights = heightModeOption(args, "heights");
    std::vector<std::filesystem::path> files(args.positional().begin(), args.positional().end());
    ExtrudedCity city;
    {
      ProgressBar bar("extrude", "lidar points", !args.has("quiet"));
      fo.progress = bar.callback();
      city = extrudeFootprints(files, fo, crs);
      bar.finish();
    }
    writeFileAtomic(out, city.cityJson);
    std::cout << "wrote " << out << ": " << city.report.written << " buildings\n" << city.report.summary();
    return 0;
  }
};

const Registrar<ExtrudeCommand> registrar;

} // namespace

} // namespace gnssray::app
