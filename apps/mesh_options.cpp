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

std::vector<OptionSpec> wallPlaneOptionSpecs() {
  return {
      {"wall-planes", "",
       "reflect off wall planes fitted to the map's building voxels (lidar-only maps; with --mesh instead of its "
       "facets); implies --reflections. docs/mesh.md"},
      {"plane-tolerance", "VOXELS",
       "with --wall-planes: a voxel face joins a plane within this many voxel edges of it "
       "(default 0.6)"},
      {"plane-min-area", "M2", "with --wall-planes: smaller planes do not reflect (m^2, default 10)"},
      {"wall-fill", "",
       "with --wall-planes: fill the building voxels down to the ground first (airborne lidar "
       "samples roofs, not walls); the filled buildings also occlude the reflection search"},
  };
}

bool wallPlanesRequested(const Args& args) {
  if (!args.has("wall-planes")) {
    if (args.has("plane-tolerance") || args.has("plane-min-area") || args.has("wall-fill")) {
      throw UsageError("--plane-tolerance, --plane-min-area and --wall-fill need --wall-planes");
    }
    return false;
  }
  if (!args.has("map"))
    throw UsageError("--wall-planes needs --map MAP.gvx (planes are fitted to its building voxels)");
  return true;
}

WallPlaneOptions wallPlaneOptions(const Args& args) {
  WallPlaneOptions opt;
  opt.toleranceVoxels = args.number("plane-tolerance", {0.0, 5.0, "voxels", true}, opt.toleranceVoxels);
  opt.minAreaM2 = args.number("plane-min-area", {0.0, 1e6, "m^2"}, opt.minAreaM2);
  opt.fillToGround = args.has("wall-fill");
  return opt;
}

} // namespace gnssray::app
