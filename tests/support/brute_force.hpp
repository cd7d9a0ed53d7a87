#pragma once
// The one brute-force traversal oracle of the tests: a segment clipped against the closed box of
// every candidate voxel (GridRay::clip), the crossed ones sorted by entry distance. It visits
// voxels in no particular order and keeps no state, so it shares nothing with the walkers it checks
// but the per-voxel clip.
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/raycast/traversal.hpp"

#include <algorithm>
#include <tuple>
#include <vector>

namespace gnssray::test {

/// Every voxel of the index box `b` the segment crosses, by entry distance then index.
inline std::vector<VoxelCrossing> bruteForceBox(const GridRay& r, const IndexBox& b) {
  std::vector<VoxelCrossing> out;
  for (int k = b.min.k; k <= b.max.k; ++k) {
    for (int j = b.min.j; j <= b.max.j; ++j) {
      for (int i = b.min.i; i <= b.max.i; ++i) {
        const RayInterval iv = r.clip(VoxelIndex{i, j, k});
        if (iv.crossed()) {
          out.push_back({{i, j, k}, iv.lo, iv.hi});
        }
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const VoxelCrossing& x, const VoxelCrossing& y) {
    return std::tie(x.enterM, x.voxel) < std::tie(y.enterM, y.voxel);
  });
  return out;
}

/// Every occupied voxel of the building and foliage layers the ray crosses, with its layer (a
/// raycaster built from (building, foliage): layer index 0 and 1) and point count, by entry distance, then voxel, then
/// layer (the order VoxelRaycaster::list gives).
inline std::vector<OccupiedCrossing> bruteForceOccupied(const GridFrame& frame, const VoxelLayer& building,
                                                        const VoxelLayer& foliage, const Ray& ray) {
  const GridRay r(frame, ray);
  std::vector<OccupiedCrossing> out;
  for (const Layer l : {Layer::Building, Layer::Foliage}) {
    (l == Layer::Building ? building : foliage).forEach([&](const VoxelIndex& v, std::uint16_t c) {
      const RayInterval iv = r.clip(v);
      if (iv.crossed()) {
        out.push_back({v, l, static_cast<std::uint8_t>(l), iv.lo, iv.hi, c});
      }
    });
  }
  std::sort(out.begin(), out.end(), [](const OccupiedCrossing& x, const OccupiedCrossing& y) {
    return std::tie(x.enterM, x.voxel, x.layer) < std::tie(y.enterM, y.voxel, y.layer);
  });
  return out;
}

} // namespace gnssray::test
