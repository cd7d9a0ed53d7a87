#include "gnssray/core/error.hpp"
#include "gnssray/features/skymap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace gnssray {
namespace {

TEST(SkyMap, OneSatelliteInAnEmptySkyGivesOne) {
  const std::vector<SkyDirection> sats{{123.0, 47.0}};
  const SkyMapResult r = skyMapVisibility(sats, {}, {});
  EXPECT_EQ(r.bands, 12);
  EXPECT_EQ(r.sectors, 40);
  EXPECT_NEAR(r.vHat, 1.0, 1e-12); // the weights of one satellite are normalised to 1
  EXPECT_NEAR(std::accumulate(r.weight.begin(), r.weight.end(), 0.0), 1.0, 1e-12);
  // Three satellites: S sums to 3.
  const std::vector<SkyDirection> three{{0.0, 10.0}, {200.0, 80.0}, {90.0, 30.0}};
  EXPECT_NEAR(skyMapVisibility(three, {}, {}).vHat, 3.0, 1e-12);
}

TEST(SkyMap, ACellFullOfPlanarPointsRemovesItsWeight) {
  const std::vector<SkyDirection> sats{{45.0, 40.0}};
  // 200 planar points (delta -1) in the cell of az 40-49, el 37.5-45: the satellite's own cell.
  const std::vector<SkyDirection> pts(200, SkyDirection{44.0, 41.0});
  const std::vector<float> deltas(200, -1.0F);
  const SkyMapParams p;
  const SkyMapResult empty = skyMapVisibility(sats, {}, {}, p);
  const SkyMapResult r = skyMapVisibility(sats, pts, deltas, p);
  const int cell = skyCellOf(pts.front(), p);
  EXPECT_EQ(cell, 5 * 40 + 4);
  EXPECT_EQ(r.points[static_cast<std::size_t>(cell)], 200);
  // Independent closed form: p = sigmoid(4 (-1 - 0.25)) exp(-1e-10 * 200), b = 0 (200 >= 5).
  const double pc = 1.0 / (1.0 + std::exp(5.0)) * std::exp(-2e-8);
  const double w = empty.weight[static_cast<std::size_t>(cell)];
  EXPECT_GT(w, 0.03); // sigma 12.5 deg spreads a satellite over dozens of 7.5 x 9 deg cells
  EXPECT_NEAR(r.vHat, 1.0 - w * (1.0 - pc), 1e-12);
  // The binary baseline removes the whole weight; four points (< m_occ) remove nothing.
  SkyMapParams binary = p;
  binary.binary = true;
  EXPECT_NEAR(skyMapVisibility(sats, pts, deltas, binary).vHat, 1.0 - w, 1e-12);
  const std::vector<SkyDirection> few(4, SkyDirection{44.0, 41.0});
  EXPECT_NEAR(skyMapVisibility(sats, few, std::vector<float>(4, -1.0F), p).vHat, 1.0, 1e-12);
  // Foliage (delta +1) lets most through: p = sigmoid(3) ~ 0.95.
  const double pf = 1.0 / (1.0 + std::exp(-3.0)) * std::exp(-2e-8);
  EXPECT_NEAR(skyMapVisibility(sats, pts, std::vector<float>(200, 1.0F), p).vHat, 1.0 - w * (1.0 - pf), 1e-12);
}

TEST(SkyMap, FastCellsEqualTheExactOnes) {
  // Random directions over the upper hemisphere, plus directions 1e-4 deg either side of every
  // cell edge: cellOfFast must give cellOf's cell for each (exact equality, no tolerance).
  const SkyGrid grid;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), up(0.0, 1.0);
  for (int n = 0; n < 200000; ++n) {
    const Eigen::Vector3d v(u(rng), u(rng), up(rng));
    ASSERT_EQ(grid.cellOfFast(v), grid.cellOf(v)) << v.transpose();
  }
  const double kDeg = std::acos(-1.0) / 180.0;
  for (double az = 0; az < 360; az += 9) {
    for (double el = 0; el <= 90; el += 7.5) {
      for (double da : {-1e-4, 1e-4}) {
        for (double de : {-1e-4, 1e-4}) {
          const double a = (az + da + 0.3) * kDeg, e = std::clamp(el + de, 1e-6, 90.0) * kDeg;
          const Eigen::Vector3d v(std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e));
          ASSERT_EQ(grid.cellOfFast(v), grid.cellOf(v)) << az << " " << el;
          const double a2 = (az + da) * kDeg, e2 = std::clamp(el + de + 0.3, 1e-6, 90.0) * kDeg;
          const Eigen::Vector3d w(std::cos(e2) * std::sin(a2), std::cos(e2) * std::cos(a2), std::sin(e2));
          ASSERT_EQ(grid.cellOfFast(w), grid.cellOf(w)) << az << " " << el;
        }
      }
    }
  }
}

TEST(SkyMap, BadParametersAreRefused) {
  SkyMapParams p;
  p.sigmaDeg = 0.0;
  EXPECT_THROW(skyMapVisibility({}, {}, {}, p), ConfigurationError);
  const std::vector<SkyDirection> pts(2);
  EXPECT_THROW(skyMapVisibility({}, pts, std::vector<float>(1), {}), ConfigurationError);
}

} // namespace
} // namespace gnssray
