// Compiled as a file of module voxel: its own headers, a lower module's (lidar, core) and its
// own private header must all be found. The control for voxel_includes_forecast.cpp.
#include "gnssray/core/error.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/voxel/voxel_map.hpp"
#include "voxel/octomap_readback.hpp"

int gnssrayBoundaryCheckDownward() { return static_cast<int>(sizeof(gnssray::LidarPoint) > 0); }
