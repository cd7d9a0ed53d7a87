#include "mesh_options.hpp"

namespace gnssray::app {

std::vector<OptionSpec> meshOptionSpecs(const std::string& prefix) {
  return {
      {prefix + "crs", "CRS",
       "CRS of the model's coordinates (EPSG:28992, EPSG:7415, WKT, or enu:LAT,LON,H), overriding "
       "metadata.referenceSystem; required for OBJ and for CityJSON without one"},
      {prefix + "heights", "MODE", "model z is ellipsoidal, orthometric (geoid) or auto from the CRS (default)"},
      {"lod", "LOD", "CityJSON level of detail: best (highest per object, default) or e.g. 1.2, 2.2"},
  };
}

MeshOptions meshOptions(const Args& args, const std::string& prefix) {
  MeshOptions opt;
  opt.crs.crsOverride = args.get(prefix + "crs");
  const std::string heights = args.get(prefix + "heights", "auto");
  if (heights == "ellipsoidal") {
    opt.crs.heights = HeightMode::Ellipsoidal;
  } else if (heights == "orthometric") {
    opt.crs.heights = HeightMode::Orthometric;
  } else if (heights != "auto") {
    throw UsageError("--" + prefix + "heights: expected auto, ellipsoidal or orthometric, got '" + heights + "'");
  }
  opt.lod = args.get("lod", "best");
  return opt;
}

} // namespace gnssray::app
