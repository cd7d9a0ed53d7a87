#include "gnssray/core/error.hpp"
#include "gnssray/features/features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace gnssray {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<double> validDeltas(const FeatureCloud& c) {
  std::vector<double> d;
  for (const auto& f : c.features) {
    if (f.valid) {
      d.push_back(f.delta);
    }
  }
  return d;
}

TEST(NeighbourhoodFeatures, BoxCornersGiveTheClosedForm) {
  // The 8 corners (+-a, +-b, +-c) have mean 0 and covariance diag(a^2, b^2, c^2) exactly.
  const double a = 0.3, b = 0.2, c = 0.1;
  std::vector<Eigen::Vector3d> pts;
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      for (int sz : {-1, 1}) {
        pts.emplace_back(sx * a, sy * b, sz * c);
      }
    }
  }
  const PointFeatures f = neighbourhoodFeatures(Eigen::Vector3d(0.05, 0.0, 0.0), pts);
  const double l1 = c * c, l2 = b * b, l3 = a * a;
  // float storage: relative 1e-6.
  EXPECT_NEAR(f.l1, l1, 1e-7);
  EXPECT_NEAR(f.l2, l2, 1e-7);
  EXPECT_NEAR(f.l3, l3, 1e-7);
  const double u = l1 / l3, s = (l2 / l3) * (l2 - l1) / std::sqrt(l2 * l2 + l1 * l1);
  EXPECT_NEAR(f.u, u, 1e-6);
  EXPECT_NEAR(f.s, s, 1e-6);
  EXPECT_NEAR(f.delta, u - s, 1e-6);
  EXPECT_NEAR(f.linearity, (l3 - l2) / l3, 1e-6);
  EXPECT_NEAR(f.planarity, (l2 - l1) / l3, 1e-6);
  EXPECT_NEAR(f.scattering, l1 / l3, 1e-6);
  EXPECT_NEAR(std::abs(f.normal.z()), 1.0, 1e-6); // the smallest spread is along z
  EXPECT_NEAR(f.verticality, 0.0, 1e-6);
  EXPECT_NEAR(f.offsetM, 0.05, 1e-7); // distance from the query to the mean
}

// What the 0.1 m voxel filter leaves of a dense surface or volume: about one point per cell. A
// lattice of 0.1 m with +-2 cm jitter stands for it (the jitter also breaks distance ties).
TEST(Features, PlaneLineAndBallGiveMinusOneZeroPlusOne) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const auto j = [&] { return Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)); };
  FeatureOptions o; // the paper's defaults: d_box 0.1 m, k 50, d_nn 0.25 m

  std::vector<Eigen::Vector3d> plane; // 10 m x 10 m, horizontal
  for (int x = 0; x < 100; ++x) {
    for (int y = 0; y < 100; ++y) {
      plane.push_back(Eigen::Vector3d(0.1 * x + 0.05, 0.1 * y + 0.05, 0.05) + j());
    }
  }
  std::vector<Eigen::Vector3d> line; // 20 m along x, 2 mm spread across
  std::normal_distribution<double> noise(0.0, 0.002);
  for (int n = 0; n < 4000; ++n) {
    line.emplace_back(20 * uni(rng), noise(rng), noise(rng));
  }
  std::vector<Eigen::Vector3d> ball; // radius 2 m
  for (int x = -20; x < 20; ++x) {
    for (int y = -20; y < 20; ++y) {
      for (int z = -20; z < 20; ++z) {
        const Eigen::Vector3d p = Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5) * 0.1 + j();
        if (p.norm() <= 2.0) {
          ball.push_back(p);
        }
      }
    }
  }
  const FeatureCloud fp = computeFeatures(plane, o);
  const FeatureCloud fl = computeFeatures(line, o);
  const FeatureCloud fb = computeFeatures(ball, o);
  // Plane: u ~ (jitter)^2 / l3 ~ 0.01; the 50 nearest of a square lattice fill a near-disc, so
  // l2/l3 ~ 0.9-1 and delta within 0.15 of -1.
  const double plane50 = median(validDeltas(fp));
  EXPECT_NEAR(plane50, -1.0, 0.15);
  // Line: l1, l2 ~ (2 mm)^2 against l3 ~ (about 0.07 m)^2 (50 points over ~0.25 m): u, s ~ 1e-3.
  EXPECT_NEAR(median(validDeltas(fl)), 0.0, 0.02);
  // Ball: the 50 nearest of a cubic lattice are 33 points of the full shells up to distance
  // sqrt(3) cells plus 17 of the 24 at sqrt(5): a sphere with a partly filled rim, l1/l3 ~ 0.7-0.8
  // and s ~ 0.1, so delta lies within 0.4 of +1 (measured 0.65).
  EXPECT_NEAR(median(validDeltas(fb)), 1.0, 0.4);
  // Normals of the plane are vertical, verticality ~ 0.
  std::vector<double> vert;
  for (const auto& f : fp.features) {
    vert.push_back(f.verticality);
  }
  EXPECT_LT(median(vert), 0.01);
}

// Points drawn at random (no voxel filter) give weaker but ordered values: 50 random points on a
// disc have l2/l3 ~ 0.75, in a ball l1/l3 ~ 0.5; the classifier's thresholds (-0.3, 0) sit
// between them.
TEST(Features, RandomSamplesKeepTheOrder) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  FeatureOptions o;
  o.voxelFilterM = 0.0;
  o.outlierOffsetM = 1.0;
  std::vector<Eigen::Vector3d> plane, ball;
  for (int n = 0; n < 20000; ++n) {
    plane.emplace_back(10 * uni(rng), 10 * uni(rng), 0.0);
  }
  while (ball.size() < 20000) {
    const Eigen::Vector3d p(4 * uni(rng) - 2, 4 * uni(rng) - 2, 4 * uni(rng) - 2);
    if (p.norm() <= 2.0) {
      ball.push_back(p);
    }
  }
  const double p50 = median(validDeltas(computeFeatures(plane, o)));
  const double b50 = median(validDeltas(computeFeatures(ball, o)));
  EXPECT_LT(p50, -0.6);
  EXPECT_GT(b50, 0.3);
}

std::vector<Eigen::Vector3d> clusteredCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  // Ground 40 m x 40 m, a few dense blobs, and a few isolated points (one alone in its tile).
  for (int n = 0; n < 16000; ++n) {
    pts.emplace_back(40 * uni(rng), 40 * uni(rng), 0.05 * uni(rng));
  }
  for (int b = 0; b < 6; ++b) {
    const Eigen::Vector3d c(40 * uni(rng), 40 * uni(rng), 3 + 5 * uni(rng));
    for (int n = 0; n < 800; ++n) {
      pts.push_back(c + Eigen::Vector3d(uni(rng) - 0.5, uni(rng) - 0.5, uni(rng) - 0.5) * 3.0);
    }
  }
  pts.emplace_back(60.0, 60.0, 0.0); // alone in a far tile: its neighbours are 20+ m away
  pts.emplace_back(20.0, 20.0, 30.0);
  return pts;
}

TEST(Features, TiledEqualsUntiledExactly) {
  const auto pts = clusteredCloud(11);
  FeatureOptions whole;
  whole.tileSizeM = 0.0;
  FeatureOptions tiled;
  tiled.tileSizeM = 4.0;
  tiled.tileOverlapM = 0.3; // small on purpose: many points need a larger overlap
  tiled.threads = 2;
  const FeatureCloud a = computeFeatures(pts, whole);
  const FeatureCloud b = computeFeatures(pts, tiled);
  EXPECT_EQ(a.tiles, 1U);
  EXPECT_GT(b.tiles, 100U);
  EXPECT_GT(b.researched, 0U);
  ASSERT_EQ(a.features.size(), b.features.size());
  ASSERT_EQ(a.representative, b.representative);
  for (std::size_t n = 0; n < a.features.size(); ++n) {
    const auto& x = a.features[n];
    const auto& y = b.features[n];
    // Bit-identical: the same neighbour sets in the same order give the same arithmetic.
    ASSERT_EQ(std::memcmp(&x.l1, &y.l1, sizeof(float) * 10), 0) << "point " << n;
    ASSERT_EQ(x.normal, y.normal) << "point " << n;
    ASSERT_EQ(x.valid, y.valid) << "point " << n;
  }
  // The isolated points are outliers (their neighbours' mean is metres away).
  EXPECT_FALSE(a.features[a.representative[pts.size() - 1]].valid);
  EXPECT_FALSE(a.features[a.representative[pts.size() - 2]].valid);
}

TEST(Features, VoxelFilterKeepsTheFirstPointOfEachCell) {
  std::vector<Eigen::Vector3d> pts;
  for (int n = 0; n < 60; ++n) {
    pts.emplace_back(0.2 * n + 0.01, 0.0, 0.0);
    pts.emplace_back(0.2 * n + 0.05, 0.0, 0.0); // same 0.1 m cell as the one before
  }
  FeatureOptions o;
  o.neighbours = 5;
  const FeatureCloud c = computeFeatures(pts, o);
  ASSERT_EQ(c.points.size(), 60U);
  for (std::size_t n = 0; n < pts.size(); ++n) {
    EXPECT_EQ(c.representative[n], n / 2);
    EXPECT_EQ(c.keptInput[c.representative[n]], (n / 2) * 2);
  }
}

TEST(Features, BadInputIsRefusedClearly) {
  std::vector<Eigen::Vector3d> few(20, Eigen::Vector3d::Zero());
  for (std::size_t n = 0; n < few.size(); ++n) {
    few[n].x() = static_cast<double>(n);
  }
  try {
    computeFeatures(few);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than the 50 neighbours"), std::string::npos) << e.what();
  }
  auto withNan = clusteredCloud(3);
  withNan[5].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    computeFeatures(withNan);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point 5 "), std::string::npos) << e.what();
  }
  FeatureOptions bad;
  bad.neighbours = 2;
  EXPECT_THROW(computeFeatures(few, bad), ConfigurationError);
  bad = {};
  bad.outlierOffsetM = 0.0;
  EXPECT_THROW(computeFeatures(few, bad), ConfigurationError);
}

} // namespace
} // namespace gnssray
