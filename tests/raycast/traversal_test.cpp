// The plain voxel traversal against closed forms (axis-parallel rays, diagonals through edges
// and corners, boundary origins) and against a brute-force slab test of every voxel of a box.
#include "gnssray/core/error.hpp"
#include "gnssray/raycast/traversal.hpp"
#include "support/brute_force.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

using namespace gnssray;

namespace {

// An anchor made of exact halves, so grid coordinates given as ECEF round-trip exactly and an
// origin "on a boundary" really is on it.
GridFrame exactFrame() { return {Eigen::Vector3d(1113194.0, -4841692.5, 3985400.0), 0.5}; }

Ray gridRay(const GridFrame& f, const Eigen::Vector3d& originGrid, const Eigen::Vector3d& dir,
            double maxRangeM = kInfiniteRange) {
  return {f.toEcef(originGrid), dir, maxRangeM};
}

IndexBox box(VoxelIndex lo, VoxelIndex hi) { return {lo, hi}; }

// An independent slab test in long double with its own arithmetic (no planeM): the interval of
// the segment in voxel v's closed box.
std::pair<long double, long double> slabLong(const Eigen::Vector3d& oGrid, const Eigen::Vector3d& dUnit, double size,
                                             double maxRange, const VoxelIndex& v) {
  long double lo = 0.0L;
  long double hi = maxRange;
  const int idx[3] = {v.i, v.j, v.k};
  for (int a = 0; a < 3; ++a) {
    const long double o = oGrid[a];
    const long double d = static_cast<long double>(dUnit[a]) / size;
    if (d == 0.0L) {
      if (o < idx[a] || o > idx[a] + 1) {
        return {0.0L, -1.0L};
      }
      continue;
    }
    long double t0 = (idx[a] - o) / d;
    long double t1 = (idx[a] + 1 - o) / d;
    if (t0 > t1) {
      std::swap(t0, t1);
    }
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return {lo, hi};
}

void expectSame(const std::vector<VoxelCrossing>& a, const std::vector<VoxelCrossing>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a[n].voxel, b[n].voxel) << n;
    EXPECT_EQ(a[n].enterM, b[n].enterM) << n;
    EXPECT_EQ(a[n].exitM, b[n].exitM) << n;
  }
}

} // namespace

TEST(Traversal, AxisParallelFromVoxelCentre) {
  const GridFrame f = exactFrame();
  const IndexBox b = box({-4, -4, -4}, {4, 4, 4});
  const auto c = voxelsCrossed(f, b, gridRay(f, {0.5, 1.5, -2.5}, {1, 0, 0}));
  // From the middle of voxel (0,1,-3) to the box face x = 5: voxels 0..4, 0.25 m then 0.5 m each.
  ASSERT_EQ(c.size(), 5U);
  for (int n = 0; n < 5; ++n) {
    EXPECT_EQ(c[n].voxel, (VoxelIndex{n, 1, -3}));
    EXPECT_DOUBLE_EQ(c[n].enterM, n == 0 ? 0.0 : 0.25 + 0.5 * (n - 1));
    EXPECT_DOUBLE_EQ(c[n].exitM, 0.25 + 0.5 * n);
  }
  // Negative z, from inside: voxels k = -3 .. -4 only.
  const auto d = voxelsCrossed(f, b, gridRay(f, {0.5, 1.5, -2.5}, {0, 0, -7}));
  ASSERT_EQ(d.size(), 2U);
  EXPECT_EQ(d[0].voxel, (VoxelIndex{0, 1, -3}));
  EXPECT_EQ(d[1].voxel, (VoxelIndex{0, 1, -4}));
  EXPECT_DOUBLE_EQ(d[1].exitM, 0.75);
}

TEST(Traversal, RayInAFaceCrossesBothSides) {
  const GridFrame f = exactFrame();
  const IndexBox b = box({0, 0, 0}, {3, 3, 3});
  // In the face y = 2 (a grid plane): voxels with j = 1 and j = 2 both hold the segment.
  const auto c = voxelsCrossed(f, b, gridRay(f, {0.5, 2.0, 1.5}, {1, 0, 0}));
  ASSERT_EQ(c.size(), 8U);
  for (int n = 0; n < 4; ++n) {
    EXPECT_EQ(c[2 * n].voxel, (VoxelIndex{n, 1, 1}));
    EXPECT_EQ(c[2 * n + 1].voxel, (VoxelIndex{n, 2, 1}));
    EXPECT_EQ(c[2 * n].enterM, c[2 * n + 1].enterM);
  }
  // Along the edge y = 2, z = 1: four voxels per step.
  const auto e = voxelsCrossed(f, b, gridRay(f, {0.5, 2.0, 1.0}, {1, 0, 0}));
  ASSERT_EQ(e.size(), 16U);
  EXPECT_EQ(e[0].voxel, (VoxelIndex{0, 1, 0}));
  EXPECT_EQ(e[1].voxel, (VoxelIndex{0, 1, 1}));
  EXPECT_EQ(e[2].voxel, (VoxelIndex{0, 2, 0}));
  EXPECT_EQ(e[3].voxel, (VoxelIndex{0, 2, 1}));
  // On the box's own face y = 0 only the inside column remains.
  const auto g = voxelsCrossed(f, b, gridRay(f, {0.5, 0.0, 1.5}, {1, 0, 0}));
  ASSERT_EQ(g.size(), 4U);
  EXPECT_EQ(g[0].voxel, (VoxelIndex{0, 0, 1}));
}

TEST(Traversal, DiagonalThroughCornersSkipsTouchedVoxels) {
  const GridFrame f = exactFrame();
  const IndexBox b = box({-8, -8, -8}, {8, 8, 8});
  // Through the corners of the main diagonal: only (n, n, n); the voxels that share just an edge
  // or a corner with the ray have zero-length intersections.
  const auto c = voxelsCrossed(f, b, gridRay(f, {0.5, 0.5, 0.5}, {1, 1, 1}));
  ASSERT_EQ(c.size(), 9U);
  for (int n = 0; n < 9; ++n) {
    EXPECT_EQ(c[n].voxel, (VoxelIndex{n, n, n}));
  }
  EXPECT_NEAR(c[1].lengthM(), 0.5 * std::sqrt(3.0), 1e-12);
  // Through edges: (1, 1, 0) in a plane of constant z inside the voxels.
  const auto e = voxelsCrossed(f, b, gridRay(f, {0.5, 0.5, 0.3}, {-1, -1, 0}));
  ASSERT_EQ(e.size(), 9U);
  for (int n = 0; n < 9; ++n) {
    EXPECT_EQ(e[n].voxel, (VoxelIndex{-n, -n, 0}));
  }
  // Starting exactly at a corner of the grid.
  const auto k = voxelsCrossed(f, b, gridRay(f, {2, 3, 4}, {1, 1, 1}));
  ASSERT_EQ(k.size(), 5U);
  EXPECT_EQ(k[0].voxel, (VoxelIndex{2, 3, 4}));
  EXPECT_EQ(k[0].enterM, 0.0);
  expectSame(k, test::bruteForceBox(GridRay(f, gridRay(f, {2, 3, 4}, {1, 1, 1})), b));
}

TEST(Traversal, OriginOnABoundary) {
  const GridFrame f = exactFrame();
  const IndexBox b = box({-4, -4, -4}, {4, 4, 4});
  // On the face x = 2: forward the first voxel is i = 2, backward i = 1; the voxel behind the
  // origin is touched at one point only and is not crossed.
  const auto fwd = voxelsCrossed(f, b, gridRay(f, {2, 0.5, 0.5}, {1, 0.1, 0.2}));
  ASSERT_FALSE(fwd.empty());
  EXPECT_EQ(fwd[0].voxel.i, 2);
  EXPECT_EQ(fwd[0].enterM, 0.0);
  const auto back = voxelsCrossed(f, b, gridRay(f, {2, 0.5, 0.5}, {-1, 0.1, 0.2}));
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back[0].voxel.i, 1);
}

TEST(Traversal, OriginOutsideEntersAndMisses) {
  const GridFrame f = exactFrame();
  const IndexBox b = box({0, 0, 0}, {3, 3, 3});
  // From x = -6 (grid), 3 m outside the box: the first crossing starts where the ray enters.
  const auto c = voxelsCrossed(f, b, gridRay(f, {-6, 1.5, 1.5}, {1, 0, 0}));
  ASSERT_EQ(c.size(), 4U);
  EXPECT_DOUBLE_EQ(c[0].enterM, 3.0);
  EXPECT_EQ(c[0].voxel, (VoxelIndex{0, 1, 1}));
  // Pointing away, parallel beside it, or only touching its edge: nothing.
  EXPECT_TRUE(voxelsCrossed(f, b, gridRay(f, {-6, 1.5, 1.5}, {-1, 0, 0})).empty());
  EXPECT_TRUE(voxelsCrossed(f, b, gridRay(f, {-6, 5.5, 1.5}, {1, 0, 0})).empty());
  EXPECT_TRUE(voxelsCrossed(f, b, gridRay(f, {-1, -1, 1.5}, {1, 1, 0})).size() == 4U);
  EXPECT_TRUE(voxelsCrossed(f, b, gridRay(f, {-1, 1, 1.5}, {1, -1, 0})).empty()); // touches corner (0,0)
  // A range that ends inside the box.
  const auto r = voxelsCrossed(f, b, gridRay(f, {-6, 1.5, 1.5}, {1, 0, 0}, 3.6));
  ASSERT_EQ(r.size(), 2U);
  EXPECT_DOUBLE_EQ(r[1].exitM, 3.6);
}

TEST(Traversal, RejectsBadRays) {
  const GridFrame f = exactFrame();
  EXPECT_THROW(GridRay(f, Ray{f.anchorEcef, Eigen::Vector3d::Zero()}), ProcessingError);
  EXPECT_THROW(GridRay(f, Ray{f.anchorEcef, Eigen::Vector3d(NAN, 0, 0)}), ProcessingError);
  EXPECT_THROW(GridRay(f, Ray{f.anchorEcef, Eigen::Vector3d::UnitX(), -1.0}), ProcessingError);
}

// Thousands of random rays, a quarter of them with boundary origins and axis-aligned or
// diagonal directions: the walker must equal the brute force exactly (same voxels, same order,
// bit-identical parameters), and agree with an independent long-double slab test to 1e-9 m.
TEST(Traversal, MatchesBruteForceOnRandomRays) {
  const GridFrame exact = exactFrame();
  const GridFrame generic{Eigen::Vector3d(1113194.123456, -4841692.654321, 3985400.987654), 0.37};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 7);
  const IndexBox b = box({-6, -5, -4}, {5, 6, 7});
  std::size_t crossings = 0;
  for (int n = 0; n < 4000; ++n) {
    const GridFrame& f = n % 2 ? exact : generic;
    Eigen::Vector3d o(u(rng) * 10, u(rng) * 10, u(rng) * 10);
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    switch (pick(rng)) {
    case 0: o = o.array().round(); break;           // grid corners
    case 1: o = (o * 2).array().round() / 2; break; // corners, edges, faces, centres
    case 2: d = d.array().round(); break;           // axis-aligned and 45-degree
    case 3:
      o = o.array().round();
      d = d.array().round();
      break; // both
    default: break;
    }
    if (d.isZero()) {
      d = Eigen::Vector3d::UnitZ();
    }
    const double range = pick(rng) == 0 ? 3.0 + 5.0 * std::abs(u(rng)) : kInfiniteRange;
    const Ray ray{f.toEcef(o), d, range};
    const GridRay r(f, ray);
    std::vector<VoxelCrossing> walked;
    VoxelWalker w(r, b);
    for (VoxelCrossing c; w.next(c);) {
      walked.push_back(c);
    }
    const auto truth = test::bruteForceBox(r, b);
    expectSame(walked, truth);
    crossings += walked.size();
    if (&f == &exact) {
      for (const auto& c : walked) {
        const auto [lo, hi] = slabLong(r.originGrid(), r.directionUnit(), f.voxelSizeM, range, c.voxel);
        EXPECT_NEAR(static_cast<double>(lo), c.enterM, 1e-9);
        EXPECT_NEAR(static_cast<double>(hi), c.exitM, 1e-9);
      }
    }
    if (HasFailure()) {
      FAIL() << "ray " << n << " origin " << o.transpose() << " dir " << d.transpose();
    }
  }
  EXPECT_GT(crossings, 10000U); // the rays really cross the box
}
