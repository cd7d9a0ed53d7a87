// computeDopShared (the DOP of grid sweeps' shared views) against computeDop, the exact path, on
// the angles whose unit vectors it is given moved by up to the direction bound: whenever it gives
// an answer, every DOP within kSharedDopRelative relative of computeDop's (and the same
// availability and counts); on degenerate and near-singular skies it either declines (nullopt,
// and the caller runs computeDop) or is within the bound too; with fewer satellites than
// unknowns it gives computeDop's unavailable Dop.
#include "gnssray/core/angles.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/nav/dop.hpp"
#include "gnssray/nav/sky.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace gnssray;

namespace {

// The unit vector of each satellite's angles, turned by an angle of at most `eps` (rad) about a
// random axis: what a shared view within the bound may hand over.
std::vector<UnitLineOfSight> perturbed(const std::vector<LineOfSight>& sats, double eps, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<UnitLineOfSight> out;
  for (const auto& s : sats) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d d = enuUnitVector(s.azimuthDeg, s.elevationDeg);
    out.push_back({s.system, (Eigen::AngleAxisd(eps * u(rng), axis) * d).normalized()});
  }
  return out;
}

double worstRelative = 0.0;

// True when computeDopShared answered (then checked against computeDop).
bool checkAgainstExact(const std::vector<LineOfSight>& sats, const DopOptions& o, double eps, std::mt19937& rng,
                       const std::string& what) {
  const Dop exact = computeDop(sats, o);
  const auto shared = computeDopShared(perturbed(sats, eps, rng), eps, o);
  if (!shared) {
    return false;
  }
  EXPECT_EQ(shared->available, exact.available) << what;
  EXPECT_EQ(shared->satellites, exact.satellites) << what;
  EXPECT_EQ(shared->clocks, exact.clocks) << what;
  if (!exact.available) {
    EXPECT_TRUE(std::isnan(shared->gdop)) << what;
    return true;
  }
  for (auto [x, y, name] : {std::tuple{shared->gdop, exact.gdop, "gdop"},
                            {shared->pdop, exact.pdop, "pdop"},
                            {shared->hdop, exact.hdop, "hdop"},
                            {shared->vdop, exact.vdop, "vdop"},
                            {shared->tdop, exact.tdop, "tdop"},
                            {shared->edop, exact.edop, "edop"},
                            {shared->ndop, exact.ndop, "ndop"}}) {
    const double rel = std::abs(x - y) / y;
    EXPECT_LE(rel, kSharedDopRelative) << what << ": " << name << " " << x << " vs " << y;
    worstRelative = std::max(worstRelative, rel);
  }
  return true;
}

} // namespace

TEST(DopShared, WithinTheBoundOfComputeDopOnRandomSkies) {
  // Skies of 1-40 satellites of 1-5 systems over the whole sky (elevations -5 to 90 deg); and
  // skies like a GNSS receiver's above a 5 deg mask (8-30 satellites of 1-2 systems), which the
  // shared path must answer almost always to be of use.
  std::mt19937 rng(26);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(-5.0, 90.0);
  const std::string letters = "GRECJIS";
  int answered[2] = {0, 0}, total[2] = {0, 0}; // [any sky, GNSS-like sky]
  for (int trial = 0; trial < 20000; ++trial) {
    const bool gnss = trial % 2 == 0;
    const int count = gnss ? 8 + static_cast<int>(rng() % 23) : 1 + static_cast<int>(rng() % 40);
    const int systems = 1 + static_cast<int>(rng() % (gnss ? 2 : 5));
    std::vector<LineOfSight> sats;
    for (int k = 0; k < count; ++k) {
      sats.push_back(
          {letters[rng() % static_cast<unsigned>(systems)], az(rng), gnss ? 5.0 + el(rng) * 85.0 / 90.0 : el(rng)});
    }
    DopOptions o;
    o.elevationWeighting = trial % 3 == 0;
    // The direction bound of the shared views, and (any sky) a hundred times it: the DOP bound is
    // proven for whatever error the caller states.
    const double eps = gnss || trial % 4 == 1 ? kSharedDirectionBoundRad : 1e2 * kSharedDirectionBoundRad;
    answered[gnss] += checkAgainstExact(sats, o, eps, rng, "trial " + std::to_string(trial));
    ++total[gnss];
  }
  std::printf("random skies: %d of %d answered, GNSS-like skies %d of %d; largest relative difference %.2e\n",
              answered[0], total[0], answered[1], total[1], worstRelative);
  EXPECT_GT(answered[0], total[0] / 2);
  EXPECT_GT(answered[1], total[1] * 97 / 100);
}

TEST(DopShared, DeclinesOrStaysWithinTheBoundNearSingularity) {
  // Satellites on one plane through the receiver, perturbed by 10^-p deg (p from -1 to 8): the
  // smallest relative eigenvalue runs from about 1e-1 down to rounding level. Well conditioned
  // skies are answered, the rest declined; never a DOP outside the bound.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(0.0, 90.0);
  int answered = 0, declined = 0;
  double smallestJitter = 1.0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double tilt = el(rng) * kRadPerDeg, turn = az(rng) * kRadPerDeg;
    const double jitter = std::pow(10.0, 1.0 - static_cast<double>(trial % 72) / 8.0);
    std::vector<LineOfSight> sats;
    const int count = 5 + static_cast<int>(rng() % 10);
    for (int k = 0; k < count; ++k) {
      const double a = az(rng) * kRadPerDeg;
      Eigen::Vector3d d(std::sin(a), std::cos(a) * std::cos(tilt), std::cos(a) * std::sin(tilt));
      d = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * d;
      if (d.z() < 0) {
        d = -d;
      }
      const double azDeg =
          std::atan2(d.x(), d.y()) / kRadPerDeg + jitter * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
      const double elDeg = std::asin(std::clamp(d.z(), -1.0, 1.0)) / kRadPerDeg +
                           jitter * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
      sats.push_back({k == 0 && trial % 5 == 0 ? 'R' : 'G', azDeg, elDeg});
    }
    DopOptions o;
    o.elevationWeighting = trial % 2 == 0;
    const bool a = checkAgainstExact(sats, o, kSharedDirectionBoundRad, rng, "near-singular " + std::to_string(trial));
    ++(a ? answered : declined);
    if (a) {
      smallestJitter = std::min(smallestJitter, jitter);
    }
  }
  std::printf("near-singular skies: %d answered (down to a jitter of %.1e deg), %d declined\n", answered,
              smallestJitter, declined);
  // Both outcomes occur: the tenth of the skies perturbed by 1 deg or more is mostly answered.
  EXPECT_GT(answered, 100);
  EXPECT_GT(declined, 2000);
}

TEST(DopShared, TooFewSatellitesAndOtherTolerances) {
  std::mt19937 rng(3);
  // Four GPS and one GLONASS satellite: 5 unknowns, available; drop one: unavailable, as computeDop.
  std::vector<LineOfSight> sats = {{'G', 10, 40}, {'G', 100, 30}, {'G', 200, 60}, {'G', 300, 20}, {'R', 45, 70}};
  EXPECT_TRUE(checkAgainstExact(sats, {}, kSharedDirectionBoundRad, rng, "five"));
  EXPECT_TRUE(computeDopShared(perturbed(sats, 0.0, rng), 0.0)->available);
  sats.pop_back();
  sats.push_back({'R', 45, 70});
  sats.erase(sats.begin());
  const auto four = computeDopShared(perturbed(sats, 0.0, rng), 0.0);
  ASSERT_TRUE(four.has_value());
  EXPECT_FALSE(four->available);
  EXPECT_EQ(four->clocks, 2);
  // A tolerance outside what the proof assumes is declined; a direction error as large as the
  // DOP itself cannot be bounded.
  DopOptions odd;
  odd.singularTolerance = 0.5;
  sats = {{'G', 10, 40}, {'G', 100, 30}, {'G', 200, 60}, {'G', 300, 20}, {'G', 45, 70}};
  EXPECT_FALSE(computeDopShared(perturbed(sats, 0.0, rng), 0.0, odd).has_value());
  EXPECT_FALSE(computeDopShared(perturbed(sats, 0.0, rng), 1e-3).has_value());
}
