#pragma once
// The option group of the commands that read a city model (mesh-info, extrude, and --mesh in the
// others): --mesh-crs, --mesh-heights, --lod, --mesh-role, and the footprint extrusion options
// (a footprint file given as the model is extruded on the fly with them, as `gnssray extrude`
// would).
#include "command.hpp"

#include "gnssray/mesh/mesh.hpp"
#include "gnssray/reception/wall_planes.hpp"

#include <string>
#include <vector>

namespace gnssray::app {

/// --crs/--mesh-crs CRS, --heights/--mesh-heights MODE, --lod LOD, --role/--mesh-role TYPE=ROLE
/// and the footprint options (footprintOptionSpecs). `prefix` is "" for mesh-info (plain --crs)
/// and "mesh-" where the command also reads a lidar map.
std::vector<OptionSpec> meshOptionSpecs(const std::string& prefix);
/// Reads them; the footprints' DEM is --dem when the command has it (demOptionSpecs).
MeshOptions meshOptions(const Args& args, const std::string& prefix);

/// The footprint extrusion options: --height-field, --levels-field, --level-height,
/// --default-height, --base-field, --ground-height, --heights-from, --bases-from, --id-field,
/// --footprint-layer, --lidar, --lidar-crs, --lidar-heights, --roof-percentile,
/// --floor-percentile, --ground-buffer, --roof-classes, --ground-classes.
std::vector<OptionSpec> footprintOptionSpecs();
/// Reads them. Without --heights-from/--bases-from the sources are ordered as their options
/// appear on the command line (the geometry's KML altitudes first).
FootprintOptions footprintOptions(const Args& args);

/// auto, ellipsoidal or orthometric from option `name` (default auto).
HeightMode heightModeOption(const Args& args, const std::string& name);

/// --wall-planes (reflections off planes fitted to the map's building voxels, instead of the
/// mesh's facets), --plane-tolerance VOXELS, --plane-min-area M2 and --wall-fill.
std::vector<OptionSpec> wallPlaneOptionSpecs();
/// Whether --wall-planes is given; throws UsageError when it is without --map, or when the plane
/// options are given without it.
bool wallPlanesRequested(const Args& args);
WallPlaneOptions wallPlaneOptions(const Args& args);

} // namespace gnssray::app
