#pragma once
// Exports of one map layer to other tools: OctoMap octrees and a CSV of occupied voxels.

#include "gnssray/voxel/voxel_layer.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <filesystem>

namespace gnssray {

/// Writes the occupied voxels of a layer as CSV with the header line "i,j,k,count", one row per
/// voxel in brick order; voxel (i, j, k) spans ECEF anchor + [i, i+1) * voxel size on x, likewise
/// j on y and k on z. Written atomically. Throws Error on write failure.
void exportCsv(const VoxelLayer& layer, const std::filesystem::path& path);

/// Where an OctoMap export put the voxels.
struct OctomapExport {
  /// The octree's frame: axes parallel to ECEF, origin at this ECEF point (m), which is the
  /// corner of voxel `centre` (= anchor + centre * voxel size). Voxel v has octree key
  /// v - centre + 32768 on each axis and centre coordinates (v - centre + 0.5) * voxel size.
  Eigen::Vector3d originEcef = Eigen::Vector3d::Zero();
  VoxelIndex centre;
  double resolutionM = 0.0;
  std::size_t voxels = 0;
};

/// Writes a layer as an OctoMap OcTree of the map's voxel size: ".bt" (binary, occupied or
/// free) or ".ot" (full, log-odds at the clamping maximum for every occupied voxel), chosen by
/// the extension. Written atomically. Throws ConfigurationError for another extension and
/// ProcessingError when the layer spans more than the 65536 voxels OctoMap keys hold per axis.
OctomapExport exportOctomap(const VoxelLayer& layer, const GridFrame& frame, const std::filesystem::path& path);

} // namespace gnssray
