#pragma once
// The option group of the commands that read a city model (mesh-info, and --mesh in rays and
// skyplot): --mesh-crs, --mesh-heights, --lod.
#include "command.hpp"

#include "gnssray/mesh/mesh.hpp"
#include "gnssray/reception/wall_planes.hpp"

#include <string>
#include <vector>

namespace gnssray::app {

/// --crs/--mesh-crs CRS, --heights/--mesh-heights MODE and --lod LOD. `prefix` is "" for
/// mesh-info (plain --crs) and "mesh-" where the command also reads a lidar map.
std::vector<OptionSpec> meshOptionSpecs(const std::string& prefix);
MeshOptions meshOptions(const Args& args, const std::string& prefix);

/// --wall-planes (reflections off planes fitted to the map's building voxels, instead of the
/// mesh's facets), --plane-tolerance VOXELS, --plane-min-area M2 and --wall-fill.
std::vector<OptionSpec> wallPlaneOptionSpecs();
/// Whether --wall-planes is given; throws UsageError when it is without --map, or when the plane
/// options are given without it.
bool wallPlanesRequested(const Args& args);
WallPlaneOptions wallPlaneOptions(const Args& args);

} // namespace gnssray::app
