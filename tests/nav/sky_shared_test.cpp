// The shared views of grid sweeps (SkySnapshot::sharedViewsFrom) against the exact ones
// (viewsFrom), the independent truth being the exact path itself: the same satellites above the
// mask, every direction within kSharedDirectionBoundRad of the unit vector of the exact azimuth
// and elevation (what DOP uses), elevations within it and azimuths within it over cos(el). At the
// extremes the bound must hold for: receivers at tile corners and at the corners of a square
// kilometre, at 0 m and at 3 km, satellites within hundredths of a degree of the mask, real
// orbits; and where it is not claimed (too far) every satellite is solved exactly.
#include "gnssray/core/angles.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/time/time.hpp"

#include "support/analytic_ephemeris.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

using namespace gnssray;

namespace {

// The largest errors seen, for the printout (the bound is 2e-14 rad; they sit far below it).
struct Worst {
  double directionRad = 0.0, elevationDeg = 0.0, azimuthDeg = 0.0;
  std::size_t views = 0;
};

// Compares one receiver's shared views with its exact ones; the exact list is the truth.
void expectWithinBound(const SkySnapshot& snap, const Eigen::Vector3d& rx, const EnuFrame& frame, Worst& worst) {
  std::vector<SatelliteView> exact;
  std::vector<SharedView> shared;
  snap.viewsFrom(rx, frame, exact);
  snap.sharedViewsFrom(rx, frame, shared);
  ASSERT_EQ(exact.size(), shared.size()) << "receiver " << rx.transpose();
  for (std::size_t n = 0; n < exact.size(); ++n) {
    ASSERT_EQ(exact[n].sat, shared[n].sat);
    const Eigen::Vector3d truth = enuUnitVector(exact[n].look.azimuthDeg, exact[n].look.elevationDeg);
    const double dir = (shared[n].unitEnu - truth).norm();
    EXPECT_LE(dir, kSharedDirectionBoundRad) << exact[n].sat.str();
    const double el = std::asin(shared[n].unitEnu.z()) * kDegPerRad;
    const double elErr = std::abs(el - exact[n].look.elevationDeg);
    EXPECT_LE(elErr * kRadPerDeg, kSharedDirectionBoundRad + 1e-15);
    double az = std::atan2(shared[n].unitEnu.x(), shared[n].unitEnu.y()) * kDegPerRad;
    az += az < 0.0 ? 360.0 : 0.0;
    double azErr = std::abs(az - exact[n].look.azimuthDeg);
    azErr = std::min(azErr, 360.0 - azErr);
    const double cosEl = std::cos(exact[n].look.elevationDeg * kRadPerDeg);
    EXPECT_LE(azErr * kRadPerDeg * cosEl, kSharedDirectionBoundRad + 1e-15);
    // The 1e-6 deg of the tolerance as stated, wherever the elevation is under 89.99 deg.
    if (cosEl > 1.7e-4) {
      EXPECT_LT(azErr, 1e-6);
    }
    EXPECT_LT(elErr, 1e-6);
    EXPECT_LT(std::abs(shared[n].rangeM - exact[n].look.rangeM), 1e-6);
    worst.directionRad = std::max(worst.directionRad, dir);
    worst.elevationDeg = std::max(worst.elevationDeg, elErr);
    worst.azimuthDeg = std::max(worst.azimuthDeg, azErr * cosEl);
    ++worst.views;
  }
}

// 60 satellites moving with the inertial frame, a third within 0.05 deg of the 5 deg mask at
// the reference (as in sky_test.cpp's culling scene), the rest from -60 to 80 deg.
struct Scene {
  test::AnalyticEphemeris eph;
  EnuFrame ref{Geodetic{48.2, 11.6, 520.0}};
  GpsTime t = GpsTime::fromSeconds(5000.0);
  std::mt19937 rng{7};
  Scene() {
    std::uniform_real_distribution<double> az(0.0, 360.0), wide(-60.0, 80.0), near(-0.05, 0.05), r(20000e3, 26000e3);
    for (int n = 1; n <= 60; ++n) {
      const double el = n % 3 == 0 ? 5.0 + near(rng) : wide(rng);
      const Eigen::Vector3d atT = ref.toEcef(r(rng) * enuUnitVector(az(rng), el));
      eph.inertial[{n <= 30 ? 'G' : 'R', n <= 30 ? n : n - 30}] =
          rotateEarthFrame(atT, -kEarthRotationRate * t.seconds());
    }
  }
};

// Receivers at the corners and edge midpoints of squares of half-side `half` (m) about the
// reference, at the given heights, plus the centre.
std::vector<Eigen::Vector3d> corners(const EnuFrame& ref, double half, std::initializer_list<double> heights) {
  std::vector<Eigen::Vector3d> out;
  for (const double h : heights) {
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        const Geodetic g = ecefToGeodetic(ref.toEcef({i * half, j * half, 0.0}));
        out.push_back(geodeticToEcef({g.latDeg, g.lonDeg, ref.originGeodetic().heightM + h}));
      }
    }
  }
  return out;
}

} // namespace

TEST(SkyShared, WithinTheBoundAtTileAndKilometreCornersUpToThreeKilometres) {
  Scene s;
  Worst worst;
  for (const bool lightTime : {true, false}) {
    SkyOptions opts;
    opts.systems = "GR";
    opts.lightTime = lightTime;
    const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
    for (const double half : {125.0, 500.0, 5000.0}) {
      for (const auto& rx : corners(s.ref, half, {0.0, 40.0, 3000.0})) {
        EXPECT_TRUE(snap.sharedApplies(rx));
        expectWithinBound(snap, rx, EnuFrame(ecefToGeodetic(rx)), worst);
      }
    }
  }
  std::printf("shared views: %zu compared, largest direction error %.2e rad, elevation %.2e deg, azimuth x cos(el) "
              "%.2e deg\n",
              worst.views, worst.directionRad, worst.elevationDeg, worst.azimuthDeg);
  EXPECT_GT(worst.views, 1000U);
}

TEST(SkyShared, MaskDecisionIsExactForSatellitesOnTheMask) {
  // The mask set to a satellite's exact elevation at a receiver, and a few ulps either side:
  // that satellite's shared elevation lies inside the margin, so the exact solve decides, and the
  // shared list is the exact one whichever side the exact elevation falls.
  Scene s;
  SkyOptions opts;
  opts.systems = "GR";
  const SkySnapshot probe(s.eph, s.t, s.ref.originEcef(), opts);
  const Eigen::Vector3d rx = corners(s.ref, 125.0, {40.0})[2];
  const EnuFrame frame(ecefToGeodetic(rx));
  std::vector<SatelliteView> exact;
  probe.viewsFrom(rx, frame, exact);
  ASSERT_FALSE(exact.empty());
  std::size_t solvedExactly = 0;
  Worst worst;
  for (const auto& v : exact) {
    for (const int ulps : {-2, 0, 2}) {
      double mask = v.look.elevationDeg;
      for (int k = 0; k < std::abs(ulps); ++k) {
        mask = std::nextafter(mask, ulps > 0 ? 90.0 : -90.0);
      }
      SkyOptions o = opts;
      o.elevationMaskDeg = mask;
      const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), o);
      std::vector<SharedView> shared;
      snap.sharedViewsFrom(rx, frame, shared, &solvedExactly);
      expectWithinBound(snap, rx, frame, worst);
    }
  }
  EXPECT_GE(solvedExactly, 3 * exact.size()); // each probed satellite went through the exact solve
}

TEST(SkyShared, TooFarForTheBoundEverySatelliteIsSolvedExactly) {
  Scene s;
  SkyOptions opts;
  opts.systems = "GR";
  const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
  const Eigen::Vector3d rx = s.ref.toEcef({300e3, 0.0, 0.0});
  const EnuFrame frame(ecefToGeodetic(rx));
  EXPECT_FALSE(snap.sharedApplies(rx));
  std::vector<SatelliteView> exact;
  std::vector<SharedView> shared;
  snap.viewsFrom(rx, frame, exact);
  std::size_t solvedExactly = 0;
  snap.sharedViewsFrom(rx, frame, shared, &solvedExactly);
  ASSERT_EQ(exact.size(), shared.size());
  EXPECT_EQ(solvedExactly, snap.viewsFrom(rx, frame, exact));
  for (std::size_t n = 0; n < exact.size(); ++n) {
    EXPECT_EQ(std::memcmp(exact[n].apparentEcef.data(), shared[n].apparentEcef.data(), 3 * sizeof(double)), 0);
    const SatelliteView one = snap.exactView(shared[n].entry, rx, frame);
    EXPECT_EQ(std::memcmp(&one.look, &exact[n].look, sizeof(LookAngles)), 0);
  }
}

TEST(SkyShared, WithinTheBoundOnRealOrbitsOverADay) {
  // The Wuhan MGEX finals (GPS, GLONASS, Galileo, BeiDou: MEO, IGSO and GEO), a snapshot every
  // 2 h, receivers at the corners of a square kilometre at 0 m and 3 km and at a mask of 0 deg,
  // so satellites rising through the horizon are compared too.
  GNSSRAY_REQUIRE_SHARED("orbits/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3");
  const auto eph = loadOrbits({(test::sharedData() / "orbits/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3").string()});
  const EnuFrame ref(Geodetic{44.05, -123.07, 120.0});
  SkyOptions opts;
  opts.systems = "GREC";
  opts.elevationMaskDeg = 0.0;
  Worst worst;
  const GpsTime start = parseIso8601("2019-04-11T01:00:00Z");
  for (int k = 0; k < 11; ++k) {
    const SkySnapshot snap(*eph, start + 7200.0 * k, ref.originEcef(), opts);
    for (const auto& rx : corners(ref, 500.0, {0.0, 3000.0})) {
      expectWithinBound(snap, rx, EnuFrame(ecefToGeodetic(rx)), worst);
    }
  }
  std::printf("real orbits: %zu views, largest direction error %.2e rad, elevation %.2e deg\n", worst.views,
              worst.directionRad, worst.elevationDeg);
  EXPECT_GT(worst.views, 3000U);
}
