// Trees crossed by a ray, through the raycaster's list mode and the tree_id channel, and the
// survival probability of the paper (prod P_L) over them.
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/voxel/trees.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {
// Two thin crowns (foliage from the surface to the ground, canopy ratio < 0.25) of radius 3 m and
// height 12 m, 10 m apart along east, voxelized at 0.5 m.
struct TwoTrees {
  EnuFrame enu{Geodetic{37.0861, -76.3799, 10.0}};
  VoxelMap map;
  TwoTrees() {
    map.frame.anchorEcef = enu.originEcef();
    map.frame.voxelSizeM = 0.5;
    VoxelLayerBuilder b;
    for (const double ce : {0.0, 10.0}) {
      for (double e = -3; e <= 3; e += 0.25) {
        for (double n = -3; n <= 3; n += 0.25) {
          const double d = std::hypot(e, n);
          if (d <= 3) {
            for (double u = 12.0 * (1 - 0.5 * d * d / 9); u >= 0.1; u -= 0.25) {
              b.add(map.frame.indexOf(enu.toEcef({ce + e, n, u})));
            }
          }
        }
      }
    }
    map.layers = VoxelMap::standardLayers({}, b.build());
    addTreeChannels(map, segmentTrees(map));
  }
  Ray ray(const Eigen::Vector3d& fromEnu, const Eigen::Vector3d& dirEnu, double range) const {
    return {enu.toEcef(fromEnu), enu.toEcef(dirEnu) - enu.originEcef(), range};
  }
};
} // namespace

TEST(TreeCrossings, RayThroughTwoTreesSurvivesBoth) {
  const TwoTrees f;
  const VoxelRaycaster caster(f.map);
  const TreeCrossings trees(f.map, caster);
  ASSERT_TRUE(trees.hasTrees());
  const auto model = makeSignalModel("probabilistic");
  const SignalModel& pm = *model;
  // West from 20 m east at 6 m height, 40 m long: through both crowns.
  const Ray both = f.ray({20, 0, 6}, {-1, 0, 0}, 40.0);
  std::vector<std::uint16_t> ids;
  std::vector<double> ratios;
  trees.trees(both, ids, ratios);
  ASSERT_EQ(ids.size(), 2U);
  EXPECT_NE(ids[0], ids[1]);
  for (const double r : ratios) {
    EXPECT_LE(r, 0.25); // thin crowns
  }
  const RayStats stats = caster.cast(both);
  const auto r = trees.evaluate(pm, both, stats, 10.0);
  EXPECT_EQ(r.probability, 0.8 * 0.8); // two thin trees
  // 15 m long: only the eastern crown.
  const Ray one = f.ray({20, 0, 6}, {-1, 0, 0}, 15.0);
  EXPECT_EQ(trees.evaluate(pm, one, caster.cast(one), 10.0).probability, 0.8);
  // Above the crowns: nothing crossed, kept.
  const Ray sky = f.ray({5, 0, 20}, {0, 0, 1}, 100.0);
  EXPECT_EQ(trees.evaluate(pm, sky, caster.cast(sky), 90.0).probability, 1.0);
}
