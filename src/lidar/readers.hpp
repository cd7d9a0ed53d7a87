#pragma once
// Factories of the non-LAS readers. Private to the lidar module.

#include "gnssray/lidar/point_cloud.hpp"

namespace gnssray::lidar {

/// PCD or PLY through PCL (pcl_reader.cpp, the only file that includes PCL headers).
std::unique_ptr<PointReader> makePclReader(const std::filesystem::path& path, bool ply);

/// Text "x y z" / "x,y,z[,class]" (xyz_reader.cpp).
std::unique_ptr<PointReader> makeXyzReader(const std::filesystem::path& path);

} // namespace gnssray::lidar
