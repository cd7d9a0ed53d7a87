// Tree segmentation on synthetic crowns whose number, tops and canopy structure are known by
// construction.
#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/trees.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace gnssray;

namespace {

struct Crown {
  double east, north, height, radius;
  double depth; ///< foliage from the crown surface down by this much (m)
};

// Foliage sampled every 0.25 m in ENU about a fixed origin, voxelized at 0.5 m. A crown's
// surface is the paraboloid height (1 - 0.5 (d / radius)^2) for d <= radius; a voxel at ground
// level far away fixes the ground (the map has no terrain, so heights count from the lowest
// foliage).
VoxelMap forest(const std::vector<Crown>& crowns) {
  const Geodetic origin{37.0861, -76.3799, 10.0};
  const EnuFrame enu(origin);
  VoxelMap map;
  map.frame.anchorEcef = enu.originEcef();
  map.frame.voxelSizeM = 0.5;
  VoxelLayerBuilder b;
  auto add = [&](double e, double n, double u) { b.add(map.frame.indexOf(enu.toEcef({e, n, u}))); };
  add(-30.0, -30.0, 0.1);
  for (const auto& c : crowns) {
    for (double e = -c.radius; e <= c.radius; e += 0.25) {
      for (double n = -c.radius; n <= c.radius; n += 0.25) {
        const double d = std::hypot(e, n);
        if (d > c.radius) {
          continue;
        }
        const double top = c.height * (1.0 - 0.5 * (d / c.radius) * (d / c.radius));
        for (double u = top; u >= std::max(top - c.depth, 0.1); u -= 0.25) {
          add(c.east + e, c.north + n, u);
        }
      }
    }
  }
  map.layers = VoxelMap::standardLayers({}, b.build());
  return map;
}

} // namespace

TEST(Trees, SeparateAndTouchingCrownsAreCounted) {
  // Five separate crowns 12 m apart, and two crowns 5.5 m apart whose 3 m radii overlap (the lower top is more than
  // the 2 m peak radius from any higher cell of its neighbour): seven
  // trees; a 1 m bush stays below the 2 m minimum.
  std::vector<Crown> crowns;
  for (int i = 0; i < 5; ++i) {
    crowns.push_back({12.0 * i, 0.0, 10.0 + i, 3.0, 3.0});
  }
  crowns.push_back({0.0, 20.0, 12.0, 3.0, 3.0});
  crowns.push_back({5.5, 20.0, 9.0, 3.0, 3.0});
  crowns.push_back({30.0, 25.0, 1.0, 1.0, 1.0});
  VoxelMap map = forest(crowns);
  const auto s = segmentTrees(map);
  ASSERT_EQ(s.trees.size(), 7U);
  EXPECT_GT(s.unassignedVoxels, 0U);
  // Each crown's top is found within one CHM cell (1 m) of where it was built, at its height
  // within a voxel (0.5 m) plus the smoothing of the top (a 3 x 3 mean over a paraboloid).
  for (std::size_t k = 0; k < 7; ++k) {
    const auto& c = crowns[k];
    const auto it = std::find_if(s.trees.begin(), s.trees.end(), [&](const TreeComponent& t) {
      return std::hypot(t.eastM - c.east, t.northM - c.north) <= 1.5;
    });
    ASSERT_NE(it, s.trees.end()) << "crown " << k;
    EXPECT_NEAR(it->topHeightM, c.height, 1.0) << "crown " << k;
  }
  // Every foliage voxel of the two touching crowns belongs to one of them, and both have voxels.
  std::size_t assigned = 0;
  for (const auto id : s.voxelTree) {
    assigned += id != 0 ? 1 : 0;
  }
  EXPECT_EQ(assigned + s.unassignedVoxels, map.layer(Layer::Foliage).voxelCount());
  for (const auto& t : s.trees) {
    EXPECT_GT(t.voxels, 20U) << "tree " << t.id;
  }
  addTreeChannels(map, s);
  EXPECT_NO_THROW(map.validate());
  const auto* ch = map.find("foliage")->channel("tree_id");
  ASSERT_NE(ch, nullptr);
  EXPECT_EQ(ch->values<std::uint16_t>().size(), s.voxelTree.size());
}

TEST(Trees, CanopyRatioSeparatesDenseFromThinCrowns) {
  // A dense crown (foliage only in its top 1 m: pulses stop there) and a thin one (foliage all the
  // way from the surface down to the ground). Canopy depth 2 m: the dense crown's ratio is near 1;
  // the thin one's is about 2 m / 12 m of column.
  VoxelMap map = forest({{0.0, 0.0, 12.0, 3.0, 1.0}, {15.0, 0.0, 12.0, 3.0, 20.0}});
  const auto s = segmentTrees(map);
  ASSERT_EQ(s.trees.size(), 2U);
  const auto& dense = s.trees[0].eastM < 5.0 ? s.trees[0] : s.trees[1];
  const auto& thin = s.trees[0].eastM < 5.0 ? s.trees[1] : s.trees[0];
  // Not exactly 1: on the steep crown edge (4 m/m) a 0.5 m voxel column spans 2 m of surface, so
  // a few voxels of the dense crown lie more than 2 m below their column's top.
  EXPECT_GT(dense.canopyRatio, 0.85);
  EXPECT_GT(thin.canopyRatio, 0.1);
  EXPECT_LT(thin.canopyRatio, 0.25); // thin by the paper's threshold
}

TEST(Trees, BadParameters) {
  VoxelMap map = forest({{0.0, 0.0, 12.0, 3.0, 1.0}});
  TreeSegmentationParams p;
  p.cellM = 0.0;
  EXPECT_THROW(segmentTrees(map, p), ConfigurationError);
  p = {};
  p.layer = "trees";
  EXPECT_THROW(segmentTrees(map, p), ConfigurationError);
}
