#pragma once
// The option group of terrain and canopy rasters: --dem RASTER as the map's terrain (AGL
// altitudes, footprint bases, runs without lidar) and --canopy RASTER as a foliage layer of
// canopy columns (forests without a point cloud).
#include "command.hpp"

#include "gnssray/elevation/elevation.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <optional>
#include <string>
#include <vector>

namespace gnssray::app {

/// --dem RASTER, --dem-crs CRS, --dem-heights MODE.
std::vector<OptionSpec> demOptionSpecs();
/// --canopy RASTER, --canopy-crs CRS, --crown-base F, --canopy-min M, --canopy-voxel M.
std::vector<OptionSpec> canopyOptionSpecs();

/// The DEM of --dem over `region` (degrees), or nullopt without --dem. Its warnings go to stderr
/// as "gnssray COMMAND: warning: ..." unless quiet.
std::optional<ElevationRaster> demOption(const Args& args, const LatLonBox& region, const std::string& command,
                                         bool quiet);

/// Applies --dem and --canopy to `map`: the DEM replaces the map's terrain over `region` (cells of
/// the DEM's pixel size), the canopy adds a foliage layer "canopy" on the map's grid, its ground
/// the (new) terrain. Without a map, one with no layers is made for them, its grid anchored at the
/// region (voxels of --canopy-voxel). One line per raster to stderr unless quiet. Does nothing
/// without either option.
void applyTerrainRasters(const Args& args, std::optional<VoxelMap>& map, const LatLonBox& region,
                         const std::string& command, bool quiet);

/// The terrain cell a DEM is resampled to: its pixel size (m, to the centimetre, 0.1 to 1000).
double demTerrainCellM(const ElevationRaster& dem);

/// The box of latitudes/longitudes of some positions, grown by `marginM` metres.
LatLonBox boxAround(const std::vector<Geodetic>& positions, double marginM);

} // namespace gnssray::app
