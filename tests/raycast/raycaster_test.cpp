// The accelerated raycaster against the plain traversal and against a brute-force slab test of
// every occupied voxel, on random layers that span several bricks and super cells.
#include "gnssray/raycast/raycaster.hpp"

#include "gnssray/core/error.hpp"
#include "support/brute_force.hpp"
#include "support/sanitized.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>

using namespace gnssray;

namespace {

GridFrame exactFrame() { return {Eigen::Vector3d(1113194.0, -4841692.5, 3985400.0), 0.5}; }

struct RandomMap {
  GridFrame frame;
  VoxelLayer building;
  VoxelLayer foliage;
};

// Clustered random voxels: dense blobs (so bricks are partly full and rays cross many occupied
// voxels), a sparse scatter, and voxels far away so the map spans several super cells.
RandomMap randomMap(std::uint64_t seed, const GridFrame& frame) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> centre(-70, 70);
  std::uniform_int_distribution<int> off(-6, 6);
  std::uniform_int_distribution<int> any(-90, 90);
  VoxelLayerBuilder b, f;
  for (int blob = 0; blob < 40; ++blob) {
    const VoxelIndex c{centre(rng), centre(rng), centre(rng) / 3};
    auto& target = blob % 3 == 0 ? b : f;
    for (int n = 0; n < 300; ++n) {
      target.add({c.i + off(rng), c.j + off(rng), c.k + off(rng)}, 1 + static_cast<std::uint32_t>(n % 5));
    }
  }
  for (int n = 0; n < 3000; ++n) {
    (n % 2 ? b : f).add({any(rng), any(rng), any(rng) / 2});
  }
  return {frame, b.build(), f.build()};
}

// Random rays: origins inside and outside the map, some on grid corners and faces, directions
// random, axis-aligned or diagonal.
std::vector<Ray> randomRays(std::uint64_t seed, const GridFrame& frame, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 9);
  std::vector<Ray> rays;
  for (int r = 0; r < n; ++r) {
    Eigen::Vector3d o(u(rng) * 100, u(rng) * 100, u(rng) * 40);
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    switch (pick(rng)) {
    case 0: o = o.array().round(); break;
    case 1: o = (o * 2).array().round() / 2; break;
    case 2: d = d.array().round(); break;
    case 3:
      o = o.array().round();
      d = d.array().round();
      break;
    case 4: o *= 3; break; // far outside
    default: break;
    }
    if (d.isZero()) {
      d = Eigen::Vector3d::UnitX();
    }
    rays.push_back({frame.toEcef(o), d, pick(rng) == 0 ? 20.0 + 50.0 * std::abs(u(rng)) : kInfiniteRange});
  }
  return rays;
}

RayStats statsOf(const std::vector<OccupiedCrossing>& list) {
  RayStats s;
  for (const auto& c : list) {
    auto& l = s[c.layer];
    if (l.voxels == 0) {
      l.firstM = c.enterM;
    }
    ++l.voxels;
    l.lengthM += c.lengthM();
    l.points += c.points;
  }
  return s;
}

} // namespace

TEST(Raycaster, MatchesBruteForceAndPlainTraversal) {
  for (const GridFrame& frame : {exactFrame(), GridFrame{Eigen::Vector3d(-2694045.3, -4293642.7, 3857878.1), 0.5}}) {
    const RandomMap m = randomMap(11, frame);
    const VoxelRaycaster rc(frame, m.building, m.foliage);
    ASSERT_GT(m.building.voxelCount() + m.foliage.voxelCount(), 8000U);
    const auto rays = randomRays(3, frame, test::unlessSanitized(3000, 800)); // support/sanitized.hpp
    std::size_t hits = 0;
    for (std::size_t n = 0; n < rays.size(); ++n) {
      const Ray& ray = rays[n];
      const auto truth = test::bruteForceOccupied(m.frame, m.building, m.foliage, ray);
      std::vector<OccupiedCrossing> listed;
      rc.list(ray, listed);
      ASSERT_EQ(listed.size(), truth.size()) << "ray " << n;
      for (std::size_t c = 0; c < truth.size(); ++c) {
        // Exact: same voxel, layer and count, bit-identical entry and exit.
        ASSERT_EQ(listed[c], truth[c]) << "ray " << n << " crossing " << c;
      }
      const RayStats fast = rc.cast(ray);
      const RayStats plain = rc.castPlain(ray);
      EXPECT_TRUE(fast == plain) << "ray " << n;
      EXPECT_TRUE(fast == statsOf(listed)) << "ray " << n;
      // Without point counts (the branch-free path): the same numbers, points left at zero.
      RayStats noPoints = plain;
      for (auto& l : noPoints.layers) {
        l.points = 0;
      }
      EXPECT_TRUE(rc.cast(ray, {kAllLayers, false}) == noPoints) << "ray " << n;
      // One layer only.
      RayStats foliageOnly = plain;
      foliageOnly[Layer::Building] = {};
      EXPECT_TRUE(rc.cast(ray, {layerBit(Layer::Foliage), true}) == foliageOnly) << "ray " << n;
      const FirstHit hit = rc.firstHit(ray);
      ASSERT_EQ(hit.hit, !truth.empty()) << "ray " << n;
      if (hit.hit) {
        EXPECT_EQ(hit.voxel, truth.front().voxel);
        EXPECT_EQ(hit.layer, truth.front().layer);
        EXPECT_EQ(hit.distanceM, truth.front().enterM);
        ++hits;
      }
      // castUntil: the building first hit and, without one, cast's statistics in one pass; with
      // one, the brute force's crossings before that voxel.
      const VoxelRaycaster::Until until = rc.castUntil(ray, layerBit(Layer::Building));
      const auto firstBuilding = std::find_if(truth.begin(), truth.end(),
                                              [](const OccupiedCrossing& c) { return c.layer == Layer::Building; });
      ASSERT_EQ(until.stopped, rc.firstHit(ray, layerBit(Layer::Building)).hit) << "ray " << n;
      ASSERT_EQ(until.stopped, firstBuilding != truth.end()) << "ray " << n;
      if (!until.stopped) {
        EXPECT_TRUE(until.stats == noPoints) << "ray " << n;
      } else {
        RayStats before = statsOf({truth.begin(), firstBuilding});
        for (auto& l : before.layers) {
          l.points = 0;
        }
        EXPECT_TRUE(until.stats == before) << "ray " << n;
      }
      // First hit of one layer: the first crossing of that layer.
      const FirstHit fol = rc.firstHit(ray, layerBit(Layer::Foliage));
      const auto it =
          std::find_if(truth.begin(), truth.end(), [](const OccupiedCrossing& c) { return c.layer == Layer::Foliage; });
      ASSERT_EQ(fol.hit, it != truth.end());
      if (fol.hit) {
        EXPECT_EQ(fol.distanceM, it->enterM);
      }
    }
    EXPECT_GT(hits, test::unlessSanitized(400U, 100U)); // the random rays do hit the map
  }
}

TEST(Raycaster, SameResultsOnOneAndTwoThreads) {
  const GridFrame frame = exactFrame();
  const RandomMap m = randomMap(5, frame);
  const VoxelRaycaster rc(frame, m.building, m.foliage);
  const auto rays = randomRays(9, frame, 5000);
  std::vector<RayStats> one(rays.size()), two(rays.size());
  rc.cast(rays, one, 1);
  rc.cast(rays, two, 2);
  std::vector<RayStats> dense1(rays.size()), dense2(rays.size());
  rc.cast(rays, dense1, 1, {kAllLayers, false});
  rc.cast(rays, dense2, 2, {kAllLayers, false});
  std::vector<FirstHit> h1(rays.size()), h2(rays.size());
  rc.firstHit(rays, h1, kAllLayers, 1);
  rc.firstHit(rays, h2, kAllLayers, 2);
  for (std::size_t n = 0; n < rays.size(); ++n) {
    EXPECT_TRUE(one[n] == two[n]) << n;
    EXPECT_TRUE(one[n] == rc.cast(rays[n])) << n;
    EXPECT_TRUE(dense1[n] == dense2[n]) << n;
    EXPECT_EQ(dense1[n][Layer::Foliage].lengthM, one[n][Layer::Foliage].lengthM) << n;
    EXPECT_EQ(h1[n].distanceM, rc.firstHit(rays[n]).distanceM) << n;
    EXPECT_EQ(h1[n].distanceM, h2[n].distanceM) << n;
  }
  std::vector<RayStats> small(3);
  EXPECT_THROW(rc.cast(rays, small, 1), ProcessingError);
}

TEST(Raycaster, BigBatchesMatchSingleRays) {
  // Over 65536 rays the batch orders them by origin brick; results still land at their index.
  const GridFrame frame = exactFrame();
  const RandomMap m = randomMap(21, frame);
  const VoxelRaycaster rc(frame, m.building, m.foliage);
  const auto rays = randomRays(23, frame, 70000);
  std::vector<RayStats> out(rays.size());
  rc.cast(rays, out, 2, {kAllLayers, false});
  std::vector<FirstHit> hits(rays.size());
  rc.firstHit(rays, hits, layerBit(Layer::Building), 1);
  for (std::size_t n = 0; n < rays.size(); n += 7) {
    ASSERT_TRUE(out[n] == rc.cast(rays[n], {kAllLayers, false})) << n;
    ASSERT_EQ(hits[n].distanceM, rc.firstHit(rays[n], layerBit(Layer::Building)).distanceM) << n;
  }
}

TEST(Raycaster, ReceiverInsideAnOccupiedVoxel) {
  const GridFrame frame = exactFrame();
  VoxelLayerBuilder b;
  b.add({3, 3, 3}, 7);
  b.add({3, 3, 5}, 2);
  const VoxelLayer building = b.build();
  const VoxelLayer none;
  const VoxelRaycaster rc(frame, building, none);
  // From the middle of (3,3,3) straight up the k axis: its own voxel counts from t = 0.
  const RayStats s = rc.cast({frame.toEcef({3.5, 3.5, 3.5}), Eigen::Vector3d::UnitZ()});
  EXPECT_EQ(s[Layer::Building].voxels, 2U);
  EXPECT_EQ(s[Layer::Building].points, 9U);
  EXPECT_EQ(s[Layer::Building].firstM, 0.0);
  EXPECT_DOUBLE_EQ(s[Layer::Building].lengthM, 0.25 + 0.5);
  EXPECT_EQ(s[Layer::Foliage].voxels, 0U);
  EXPECT_EQ(s[Layer::Foliage].firstM, kInfiniteRange);
  const FirstHit h = rc.firstHit({frame.toEcef({3.5, 3.5, 3.5}), Eigen::Vector3d::UnitZ()});
  EXPECT_TRUE(h.hit);
  EXPECT_EQ(h.distanceM, 0.0);
  // From outside the map, entering it: the first voxel is entered at 2 voxels = 1 m.
  const RayStats e = rc.cast({frame.toEcef({3.5, 1.0, 5.5}), Eigen::Vector3d::UnitY()});
  EXPECT_EQ(e[Layer::Building].voxels, 1U);
  EXPECT_DOUBLE_EQ(e[Layer::Building].firstM, 1.0);
  EXPECT_DOUBLE_EQ(e[Layer::Building].lengthM, 0.5);
  // Missing it.
  EXPECT_FALSE(rc.firstHit({frame.toEcef({3.5, 1.0, 5.5}), -Eigen::Vector3d::UnitY()}).hit);
  EXPECT_FALSE(rc.firstHit({frame.toEcef({3.5, 1.0, 4.5}), Eigen::Vector3d::UnitY()}).hit);
}

TEST(Raycaster, EmptyMapCastsNothing) {
  const VoxelLayer none;
  const VoxelRaycaster rc(exactFrame(), none, none);
  EXPECT_TRUE(rc.bounds().empty());
  EXPECT_EQ(rc.cast({exactFrame().anchorEcef, Eigen::Vector3d::UnitX()}), RayStats{});
  EXPECT_FALSE(rc.firstHit({exactFrame().anchorEcef, Eigen::Vector3d::UnitX()}).hit);
}

TEST(Raycaster, MemoryIsSmallPerVoxel) {
  // A full 64^3 block of foliage (the dense case of a canopy): the structure over it must stay a
  // small fraction of the layer itself.
  VoxelLayerBuilder f;
  for (int k = 0; k < 64; ++k) {
    for (int j = 0; j < 64; ++j) {
      for (int i = 0; i < 64; ++i) {
        f.add({i, j, k});
      }
    }
  }
  const VoxelLayer foliage = f.build();
  const VoxelLayer none;
  const VoxelRaycaster rc(exactFrame(), none, foliage);
  const double perVoxel = static_cast<double>(rc.memoryBytes() + rc.layerBytes()) / rc.occupiedVoxels();
  EXPECT_LT(perVoxel, 3.0); // 2 bytes of count + 80/512 of brick + the structure's share
}
