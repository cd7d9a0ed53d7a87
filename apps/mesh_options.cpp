#include "mesh_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

namespace gnssray::app {

std::vector<OptionSpec> meshOptionSpecs(const std::string& prefix) {
  std::vector<OptionSpec> o = {
      {prefix + "crs", "CRS",
       "CRS of the model's coordinates (EPSG:28992, EPSG:7415, WKT, or enu:LAT,LON,H), overriding "
       "metadata.referenceSystem; required for OBJ and for CityJSON without one; for footprints, their CRS"},
      {prefix + "heights", "MODE", "model z is ellipsoidal, orthometric (geoid) or auto from the CRS (default)"},
      {"lod", "LOD", "CityJSON level of detail: best (highest per object, default) or e.g. 1.2, 2.2"},
      {prefix + "role", "TYPE=ROLE",
       "what a CityJSON object type does: obstacle (blocks), foliage (attenuates) or terrain (the ground), e.g. "
       "PlantCover=obstacle; repeatable (defaults: docs/mesh.md)",
       true},
  };
  add(o, footprintOptionSpecs());
  return o;
}

std::vector<OptionSpec> footprintOptionSpecs() {
  return {
      {"height-field", "FIELD", "footprints: attribute holding the height above the base (m)"},
      {"levels-field", "FIELD", "footprints: attribute holding the number of levels (e.g. building:levels)"},
      {"level-height", "M", "footprints: height of one level (m, default 3)"},
      {"default-height", "M", "footprints: height of every block without another (m)"},
      {"base-field", "FIELD", "footprints: attribute holding the base height (m, output datum)"},
      {"ground-height", "M",
       "footprints: base of every block without another (m, in the output CRS's vertical datum: EGM96 for KML)"},
      {"heights-from", "LIST",
       "footprints: order of the height sources among attribute, levels, geometry, lidar, default (default: "
       "geometry for KML altitudes, then the options' order on the command line)"},
      {"bases-from", "LIST",
       "footprints: order of the base sources among attribute, dem, lidar, fixed (default: the options' order)"},
      {"id-field", "FIELD", "footprints: attribute giving the building ids (default gml_id, id, else layer.FID)"},
      {"footprint-layer", "NAME", "footprints: read only this layer of a multi-layer file"},
      {"lidar", "CLOUD", "footprints: lidar files (LAS/LAZ) for roof heights and bases", true},
      {"lidar-crs", "CRS", "CRS of the lidar files, overriding theirs (e.g. EPSG:7415)"},
      {"lidar-heights", "MODE", "lidar z is ellipsoidal, orthometric or auto from the CRS (default)"},
      {"roof-percentile", "P", "footprints: roof = this percentile of the roof points inside (default 90)"},
      {"floor-percentile", "P", "footprints: base = this percentile of the ground samples (default 10)"},
      {"ground-buffer", "M", "footprints: ground points within this of the outline, outside it (m, default 3)"},
      {"roof-classes", "LIST", "footprints: lidar classes of roofs (default 6)"},
      {"ground-classes", "LIST", "footprints: lidar classes of the ground (default 2,9)"},
  };
}

HeightMode heightModeOption(const Args& args, const std::string& name) {
  const std::string heights = args.get(name, "auto");
  if (heights == "ellipsoidal") return HeightMode::Ellipsoidal;
  if (heights == "orthometric") return HeightMode::Orthometric;
  if (heights != "auto") {
    throw UsageError("--" + name + ": expected auto, ellipsoidal or orthometric, got '" + heights + "'");
  }
  return HeightMode::Auto;
}

namespace {

std::vector<std::uint8_t> classesOption(const Args& args, const std::string& name, std::vector<std::uint8_t> fallback) {
  if (!args.has(name)) return fallback;
  std::vector<std::uint8_t> out;
  for (const auto& c : args.all(name)) {
    const auto v = parseInt(c);
    if (!v || *v < 0 || *v > 255)
      throw UsageError("--" + name + ": expected classes 0 to 255 such as 2,9, got '" + c + "'");
    out.push_back(static_cast<std::uint8_t>(*v));
  }
  return out;
}

/// The sources in the order of their options on the command line.
void orderSources(const Args& args, FootprintOptions& fo) {
  for (const auto& name : args.order()) {
    if (name == "height-field") fo.heightOrder.push_back(HeightSource::Attribute);
    if (name == "levels-field") fo.heightOrder.push_back(HeightSource::Levels);
    if (name == "default-height") fo.heightOrder.push_back(HeightSource::Default);
    if (name == "base-field") fo.baseOrder.push_back(BaseSource::Attribute);
    if (name == "dem") fo.baseOrder.push_back(BaseSource::Dem);
    if (name == "ground-height") fo.baseOrder.push_back(BaseSource::Fixed);
    if (name == "lidar") {
      fo.heightOrder.push_back(HeightSource::Lidar);
      fo.baseOrder.push_back(BaseSource::Lidar);
    }
  }
}

} // namespace

FootprintOptions footprintOptions(const Args& args) {
  FootprintOptions fo;
  fo.heightField = args.get("height-field");
  fo.levelsField = args.get("levels-field");
  fo.levelHeightM = args.number("level-height", {0.0, 100.0, "m", true}, fo.levelHeightM);
  if (args.has("default-height")) fo.defaultHeightM = args.number("default-height", {0.0, 10000.0, "m", true}, 0.0);
  fo.baseField = args.get("base-field");
  if (args.has("ground-height")) fo.groundHeightM = args.number("ground-height", {-12000.0, 10000.0, "m"}, 0.0);
  fo.idField = args.get("id-field");
  fo.layer = args.get("footprint-layer");
  for (const auto& f : args.all("lidar"))
    fo.lidar.emplace_back(f);
  fo.lidarCrs.crsOverride = args.get("lidar-crs");
  fo.lidarCrs.heights = heightModeOption(args, "lidar-heights");
  fo.roofPercentile = args.number("roof-percentile", {0.0, 100.0, ""}, fo.roofPercentile);
  fo.floorPercentile = args.number("floor-percentile", {0.0, 100.0, ""}, fo.floorPercentile);
  fo.groundBufferM = args.number("ground-buffer", {0.0, 1000.0, "m"}, fo.groundBufferM);
  fo.roofClasses = classesOption(args, "roof-classes", fo.roofClasses);
  fo.groundClasses = classesOption(args, "ground-classes", fo.groundClasses);
  fo.dem = args.get("dem");
  fo.demCrs.crsOverride = args.get("dem-crs");
  if (args.has("dem-heights")) fo.demCrs.heights = heightModeOption(args, "dem-heights");
  orderSources(args, fo);
  try {
    if (args.has("heights-from")) {
      fo.heightOrder = parseHeightSources(args.get("heights-from"));
      fo.kmlAltitudesFirst = false; // the user's order is the whole order
    }
    if (args.has("bases-from")) fo.baseOrder = parseBaseSources(args.get("bases-from"));
  } catch (const ConfigurationError& e) {
    throw UsageError(std::string(args.has("heights-from") ? "--heights-from/--bases-from: " : "--bases-from: ") +
                     e.what());
  }
  return fo;
}

MeshOptions meshOptions(const Args& args, const std::string& prefix) {
  MeshOptions opt;
  opt.crs.crsOverride = args.get(prefix + "crs");
  opt.crs.heights = heightModeOption(args, prefix + "heights");
  opt.lod = args.get("lod", "best");
  try {
    for (const auto& r : args.all(prefix + "role"))
      opt.roles.push_back(parseRoleOverride(r));
  } catch (const ConfigurationError& e) {
    throw UsageError("--" + prefix + "role: " + e.what());
  }
  opt.footprints = footprintOptions(args);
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
