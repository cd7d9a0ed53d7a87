// DOP against the closed-form five-satellite case and structural identities.
#include "gnssray/nav/dop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace gnssray;

namespace {
// Elevations 0, 0, 45, 45, 90 deg at azimuths 0, 90, 180, 270, 360 deg. G^T G is then
// diagonal-free enough to invert by hand; the published values below follow from it.
std::vector<LineOfSight> closedFormCase(char system = 'G') {
  return {{system, 0.0, 0.0}, {system, 90.0, 0.0}, {system, 180.0, 45.0}, {system, 270.0, 45.0}, {system, 360.0, 90.0}};
}
} // namespace

TEST(Dop, ClosedFormFiveSatellites) {
  const auto d = computeDop(closedFormCase());
  ASSERT_TRUE(d.available);
  // Tolerance 1e-12: the inverse of a 4x4 well-conditioned matrix in double precision.
  EXPECT_NEAR(d.gdop, std::sqrt(23.0 / 3.0), 1e-12);
  EXPECT_NEAR(d.pdop, std::sqrt(77.0 / 3.0) / 2.0, 1e-12);
  EXPECT_NEAR(d.hdop, std::sqrt(25.0 / 6.0 - std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(d.vdop, std::sqrt(9.0 / 4.0 + std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(d.tdop, std::sqrt(5.0) / 2.0, 1e-12);
  EXPECT_NEAR(d.hdop * d.hdop, d.edop * d.edop + d.ndop * d.ndop, 1e-12);
  EXPECT_EQ(d.satellites, 5);
  EXPECT_EQ(d.clocks, 1);
}

TEST(Dop, OrderingAndMultiClockIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(5.0, 90.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<LineOfSight> sats;
    for (int n = 0; n < 8; ++n) {
      sats.push_back({'G', az(rng), el(rng)});
    }
    const auto d = computeDop(sats);
    ASSERT_TRUE(d.available);
    EXPECT_GE(d.gdop, d.pdop);
    EXPECT_GE(d.pdop, d.hdop);
    EXPECT_NEAR(d.gdop * d.gdop, d.pdop * d.pdop + d.tdop * d.tdop, 1e-9);
    // One system with its letter changed gives the same single-clock DOP.
    for (auto& s : sats) {
      s.system = 'E';
    }
    const auto e = computeDop(sats);
    EXPECT_NEAR(e.gdop, d.gdop, 1e-12);
    EXPECT_NEAR(e.hdop, d.hdop, 1e-12);
    // A second system adds a clock: positions cannot get better than with a shared clock.
    for (int n = 0; n < 4; ++n) {
      sats[static_cast<std::size_t>(n)].system = 'R';
    }
    const auto two = computeDop(sats);
    ASSERT_TRUE(two.available);
    EXPECT_EQ(two.clocks, 2);
    EXPECT_GE(two.pdop + 1e-12, d.pdop);
  }
}

TEST(Dop, UnavailableWhenTooFewOrSingular) {
  auto sats = closedFormCase();
  sats.pop_back();
  const auto few = computeDop(sats);
  EXPECT_FALSE(few.available);
  EXPECT_TRUE(std::isnan(few.gdop));
  // Five satellites all on the horizon: the vertical is unobservable.
  std::vector<LineOfSight> flat;
  for (double a : {0.0, 72.0, 144.0, 216.0, 288.0}) {
    flat.push_back({'G', a, 0.0});
  }
  EXPECT_FALSE(computeDop(flat).available);
  EXPECT_FALSE(computeDop({}).available);
  // A system with a lone satellite: its clock absorbs that satellite entirely, so the position
  // DOPs equal those of the other four alone (5 satellites, 5 unknowns).
  auto mixed = closedFormCase();
  mixed[0].system = 'R';
  const auto m = computeDop(mixed);
  ASSERT_TRUE(m.available);
  EXPECT_EQ(m.clocks, 2);
  const std::vector<LineOfSight> rest(mixed.begin() + 1, mixed.end());
  const auto r = computeDop(rest);
  ASSERT_TRUE(r.available);
  EXPECT_NEAR(m.pdop, r.pdop, 1e-9);
  EXPECT_NEAR(m.hdop, r.hdop, 1e-9);
}

TEST(Dop, ElevationWeightingFavoursHighSatellites) {
  const auto plain = computeDop(closedFormCase());
  DopOptions o;
  o.elevationWeighting = true;
  std::vector<LineOfSight> sats = {{'G', 0, 10}, {'G', 90, 10}, {'G', 180, 45}, {'G', 270, 45}, {'G', 0, 90}};
  const auto w = computeDop(sats, o);
  ASSERT_TRUE(w.available);
  EXPECT_TRUE(plain.available);
  // With weights every DOP grows (weights are below 1) and stays ordered.
  EXPECT_GE(w.gdop, w.pdop);
  EXPECT_GT(w.gdop, computeDop(sats).gdop);
}
