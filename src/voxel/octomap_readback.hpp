#pragma once
// Reads an OctoMap file back into voxel offsets (key - 32768 per axis) of its occupied finest
// cells, expanding pruned leaves. Private: used by the tests to check exports.

#include <array>
#include <filesystem>
#include <vector>

namespace gnssray::detail {

struct OctomapContent {
  double resolutionM = 0.0;
  std::vector<std::array<int, 3>> occupied; ///< sorted
};

OctomapContent readOctomapOccupied(const std::filesystem::path& path);

} // namespace gnssray::detail
