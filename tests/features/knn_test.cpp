// The grid k-NN against brute force (every point's distance, sorted by (distance, id)): the
// result must be the same list, bit for bit, on random and degenerate clouds.
#include "gnssray/features/features.hpp"
#include "gnssray/features/knn.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace gnssray {
namespace {

struct Cloud {
  std::vector<std::array<float, 3>> xyz;
  std::vector<std::uint32_t> ids;
  void add(double x, double y, double z) {
    xyz.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    // Ids not in point order, so the tie rule is tested on the ids, not the positions.
    ids.push_back(static_cast<std::uint32_t>((ids.size() * 7919U) % 1000003U));
  }
};

// Every `stride`-th point of the cloud and a few points off it as queries.
void expectExactWith(bool simd, const Cloud& c, std::size_t k, std::size_t stride, unsigned seed) {
  setNeighbourSimd(simd);
  const NeighbourGrid grid(c.xyz, c.ids, k);
  NeighbourScratch scratch;
  std::vector<Neighbour> got;
  std::vector<std::array<float, 3>> queries;
  for (std::size_t n = 0; n < c.xyz.size(); n += stride) {
    queries.push_back(c.xyz[n]);
  }
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, c.xyz.size() - 1);
  std::normal_distribution<float> off(0.0F, 0.5F);
  for (int n = 0; n < 20; ++n) {
    const auto& p = c.xyz[pick(rng)];
    queries.push_back({p[0] + off(rng), p[1] + off(rng), p[2] + off(rng)});
  }
  queries.push_back({1e4F, -1e4F, 50.0F}); // far outside the cloud
  for (const auto& q : queries) {
    ASSERT_TRUE(grid.nearest(q, k, got, scratch));
    const auto truth = bruteForceNearest(c.xyz, c.ids, q, k);
    ASSERT_EQ(got.size(), truth.size());
    for (std::size_t m = 0; m < k; ++m) {
      ASSERT_EQ(got[m].index, truth[m].index) << (simd ? "simd" : "portable") << ": neighbour " << m << " of (" << q[0]
                                              << ", " << q[1] << ", " << q[2] << ")";
      ASSERT_EQ(std::memcmp(&got[m].distSq, &truth[m].distSq, sizeof(float)), 0)
          << (simd ? "simd" : "portable") << ": " << got[m].distSq << " vs " << truth[m].distSq;
    }
  }
}

// Both code paths: the AVX-512 one (where the processor has it) and the portable one.
void expectExact(const Cloud& c, std::size_t k, std::size_t stride, unsigned seed) {
  expectExactWith(false, c, k, stride, seed);
  expectExactWith(true, c, k, stride, seed);
}

TEST(NeighbourGrid, RandomCloudsEqualBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Cloud ball, surface;
  for (int n = 0; n < 6000; ++n) {
    ball.add(4 * uni(rng), 4 * uni(rng), 4 * uni(rng));
    // A surface with a roof above it, like an airborne survey.
    const double x = 60 * uni(rng), y = 60 * uni(rng);
    surface.add(x, y, (x > 20 && x < 35 && y > 20 && y < 40) ? 6.0 + 0.05 * uni(rng) : 0.1 * uni(rng));
  }
  expectExact(ball, 50, 7, 1);
  expectExact(surface, 50, 7, 2);
  expectExact(surface, 3, 11, 3);
  // A cloud of clusters far apart: most cells empty, the searches must cross them.
  Cloud clusters;
  for (int b = 0; b < 5; ++b) {
    for (int n = 0; n < 60; ++n) {
      clusters.add(b * 100.0 + uni(rng), uni(rng), b * 10.0 + uni(rng));
    }
  }
  expectExact(clusters, 50, 3, 4);
  expectExact(clusters, 200, 5, 5); // more than one cluster holds
}

TEST(NeighbourGrid, DegenerateCloudsEqualBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Cloud duplicates; // 30 spots, 40 copies each: every distance ties 40 ways
  for (int n = 0; n < 1200; ++n) {
    duplicates.add(n % 30 * 0.1, 0.0, 0.0);
  }
  expectExact(duplicates, 50, 5, 6);
  Cloud same; // every point at one spot
  for (int n = 0; n < 200; ++n) {
    same.add(1.0, 2.0, 3.0);
  }
  expectExact(same, 50, 9, 7);
  Cloud plane, line, lattice;
  for (int n = 0; n < 5000; ++n) {
    plane.add(20 * uni(rng), 20 * uni(rng), 1.5);
    line.add(30 * uni(rng), 0.0, 0.0);
  }
  // A regular lattice: the 50 nearest end inside a shell of many equal distances.
  for (int x = 0; x < 20; ++x) {
    for (int y = 0; y < 20; ++y) {
      for (int z = 0; z < 12; ++z) {
        lattice.add(0.1 * x, 0.1 * y, 0.1 * z);
      }
    }
  }
  expectExact(plane, 50, 13, 8);
  expectExact(line, 50, 13, 9);
  expectExact(lattice, 50, 3, 10);
  Cloud flatLattice; // one layer of a lattice: in-plane ties at every ring
  for (int x = 0; x < 80; ++x) {
    for (int y = 0; y < 80; ++y) {
      flatLattice.add(0.1 * x, 0.1 * y, 0.0);
    }
  }
  expectExact(flatLattice, 50, 17, 11);
}

TEST(NeighbourGrid, TooFewPointsAndBadInput) {
  Cloud c;
  for (int n = 0; n < 10; ++n) {
    c.add(n, 0, 0);
  }
  const NeighbourGrid grid(c.xyz, c.ids, 50);
  NeighbourScratch scratch;
  std::vector<Neighbour> got;
  EXPECT_FALSE(grid.nearest({0, 0, 0}, 11, got, scratch));
  EXPECT_TRUE(got.empty());
  EXPECT_TRUE(grid.nearest({0, 0, 0}, 10, got, scratch));
  const NeighbourGrid empty({}, {}, 50);
  EXPECT_FALSE(empty.nearest({0, 0, 0}, 1, got, scratch));
  std::vector<std::uint32_t> fewIds(3);
  EXPECT_ANY_THROW(NeighbourGrid(c.xyz, fewIds, 50));
}

// Both searches of computeFeatures give bit-identical features (the earlier kd-tree search
// against the grid) on a cloud with ties (a lattice) and a clustered one with tiles.
TEST(NeighbourGrid, FeaturesEqualTheKdTreeSearch) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int x = 0; x < 60; ++x) {
    for (int y = 0; y < 60; ++y) {
      pts.emplace_back(0.1 * x + 0.05, 0.1 * y + 0.05, 0.05); // exact lattice: many ties
    }
  }
  for (int n = 0; n < 12000; ++n) {
    pts.emplace_back(30 * uni(rng), 30 * uni(rng), 8 * uni(rng) * uni(rng));
  }
  FeatureOptions a, b;
  a.tileSizeM = b.tileSizeM = 7.0;
  a.tileOverlapM = b.tileOverlapM = 0.5;
  a.search = NeighbourSearch::Grid;
  b.search = NeighbourSearch::KdTree;
  const FeatureCloud fa = computeFeatures(pts, a);
  const FeatureCloud fb = computeFeatures(pts, b);
  ASSERT_EQ(fa.features.size(), fb.features.size());
  for (std::size_t n = 0; n < fa.features.size(); ++n) {
    const auto& x = fa.features[n];
    const auto& y = fb.features[n];
    ASSERT_EQ(std::memcmp(&x.l1, &y.l1, sizeof(float) * 10), 0) << "point " << n;
    ASSERT_EQ(x.normal, y.normal) << "point " << n;
    ASSERT_EQ(x.offsetM, y.offsetM) << "point " << n;
    ASSERT_EQ(x.valid, y.valid) << "point " << n;
  }
  EXPECT_EQ(fa.researched, fb.researched);
}

} // namespace
} // namespace gnssray

namespace gnssray {
namespace {

// The voxel filter packs cell keys when the cloud spans fewer than 2^21 cells per axis and
// hashes the triples otherwise: both keep the first point of each cell, in input order.
TEST(VoxelFilter, PackedAndHashedCellsAgree) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(0.0, 3.0);
  std::vector<Eigen::Vector3d> near;
  for (int n = 0; n < 3000; ++n) {
    near.emplace_back(uni(rng), uni(rng), uni(rng) * 0.2);
  }
  std::vector<Eigen::Vector3d> far = near;
  far.emplace_back(400000.0, 0.0, 0.0); // 4e6 cells of 0.1 m away: the hashed path
  FeatureOptions o;
  o.neighbours = 5;
  const FeatureCloud a = computeFeatures(near, o);
  const FeatureCloud b = computeFeatures(far, o);
  ASSERT_EQ(a.keptInput.size() + 1, b.keptInput.size());
  EXPECT_TRUE(std::equal(a.keptInput.begin(), a.keptInput.end(), b.keptInput.begin()));
  EXPECT_TRUE(std::equal(a.representative.begin(), a.representative.end(), b.representative.begin()));
  // Brute force: a point is kept when no earlier point shares its cell.
  std::size_t kept = 0;
  for (std::size_t n = 0; n < near.size(); ++n) {
    const Eigen::Vector3d c = (near[n] / 0.1).array().floor();
    bool first = true;
    for (std::size_t m = 0; m < n && first; ++m) {
      first = (near[m] / 0.1).array().floor().matrix() != c;
    }
    if (first) {
      ASSERT_LT(kept, a.keptInput.size());
      EXPECT_EQ(a.keptInput[kept], n);
      ++kept;
    }
  }
  EXPECT_EQ(kept, a.keptInput.size());
}

} // namespace
} // namespace gnssray
