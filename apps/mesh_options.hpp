#pragma once
// The option group of the commands that read a city model (mesh-info, and --mesh in rays and
// skyplot): --mesh-crs, --mesh-heights, --lod.
#include "command.hpp"

#include "gnssray/mesh/mesh.hpp"

#include <string>
#include <vector>

namespace gnssray::app {

/// --crs/--mesh-crs CRS, --heights/--mesh-heights MODE and --lod LOD. `prefix` is "" for
/// mesh-info (plain --crs) and "mesh-" where the command also reads a lidar map.
std::vector<OptionSpec> meshOptionSpecs(const std::string& prefix);
MeshOptions meshOptions(const Args& args, const std::string& prefix);

} // namespace gnssray::app
