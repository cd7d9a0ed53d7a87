// Light time and Earth rotation against closed forms with analytic orbits.
#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/nav/sky.hpp"

#include "support/analytic_ephemeris.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>

using namespace gnssray;

using test::AnalyticEphemeris;

TEST(Sky, InertiallyFixedSatelliteAppearsWhereItIsAtReception) {
  // For a satellite fixed in inertial space, the transmit position rotated by omega*tau into the
  // frame at reception is exactly its position at reception: R(w tau) R(w (t - tau)) = R(w t).
  AnalyticEphemeris eph;
  const Geodetic rx{-45.8776, 170.5001, 100.0};
  const Eigen::Vector3d rxEcef = geodeticToEcef(rx);
  const EnuFrame f(rx);
  eph.inertial[{'G', 1}] = f.toEcef({5000e3, 8000e3, 18000e3});
  const GpsTime t = GpsTime::fromSeconds(3600.0);
  const auto views = visibleSatellites(eph, rxEcef, t);
  ASSERT_EQ(views.size(), 1U);
  // Tolerance 1 mm: three fixed-point steps leave a travel-time error far below 1e-12 s.
  EXPECT_LT((views[0].apparentEcef - views[0].ecefAtT).norm(), 1e-3);
  EXPECT_NEAR(views[0].lightTimeS, (views[0].ecefAtT - rxEcef).norm() / kSpeedOfLight, 1e-12);
}

TEST(Sky, EarthFixedSatelliteIsRotatedBySagnacAngle) {
  AnalyticEphemeris eph;
  const Geodetic rx{0.0, 0.0, 0.0};
  const Eigen::Vector3d rxEcef = geodeticToEcef(rx);
  const Eigen::Vector3d geo(42164e3, 0.0, 0.0); // a geostationary satellite over the receiver
  eph.fixed[{'C', 1}] = geo;
  const auto views = visibleSatellites(eph, rxEcef, GpsTime::fromSeconds(100.0));
  ASSERT_EQ(views.size(), 1U);
  const double tau = (42164e3 - 6378137.0) / kSpeedOfLight;
  EXPECT_NEAR(views[0].lightTimeS, tau, 1e-9);
  // The frame turns by omega*tau while the signal travels: the source appears 0.0006 deg west
  // of the zenith (y = -r sin(omega tau), about -367 m at 42164 km).
  EXPECT_NEAR(views[0].apparentEcef.y(), -42164e3 * std::sin(kEarthRotationRate * tau), 1e-3);
  EXPECT_NEAR(views[0].look.elevationDeg, 90.0, 0.01);
  SkyOptions off;
  off.lightTime = false;
  const auto plain = visibleSatellites(eph, rxEcef, GpsTime::fromSeconds(100.0), off);
  EXPECT_EQ(plain[0].apparentEcef, geo);
  EXPECT_EQ(plain[0].lightTimeS, 0.0);
}

TEST(Sky, MaskSystemsAndCoverage) {
  AnalyticEphemeris eph;
  const Geodetic rx{45.0, 7.0, 0.0};
  const EnuFrame f(rx);
  eph.fixed[{'G', 2}] = f.toEcef(20000e3 * enuUnitVector(10.0, 30.0));
  eph.fixed[{'E', 3}] = f.toEcef(20000e3 * enuUnitVector(200.0, 4.0));
  eph.fixed[{'R', 4}] = f.toEcef(20000e3 * enuUnitVector(300.0, -10.0));
  const auto t = GpsTime::fromSeconds(500.0);
  SkyOptions o;
  o.lightTime = false;
  auto v = visibleSatellites(eph, f.originEcef(), t, o);
  ASSERT_EQ(v.size(), 1U); // E03 is under the 5 deg mask, R04 below the horizon
  EXPECT_EQ(v[0].sat.str(), "G02");
  EXPECT_NEAR(v[0].look.azimuthDeg, 10.0, 1e-9);
  EXPECT_NEAR(v[0].look.elevationDeg, 30.0, 1e-9);
  o.elevationMaskDeg = 0.0;
  EXPECT_EQ(visibleSatellites(eph, f.originEcef(), t, o).size(), 2U);
  o.systems = "E";
  EXPECT_EQ(visibleSatellites(eph, f.originEcef(), t, o).size(), 1U);
  EXPECT_THROW(visibleSatellites(eph, f.originEcef(), GpsTime::fromSeconds(90000.0)), ProcessingError);
  // At the very first epoch the transmission instant precedes the coverage: a clear error.
  EXPECT_THROW(visibleSatellites(eph, f.originEcef(), GpsTime::fromSeconds(0.0)), ProcessingError);
  EXPECT_THROW(validateSystems("GX"), ConfigurationError);
  EXPECT_NO_THROW(validateSystems("GRECJ"));
}

TEST(Sky, SnapshotMatchesPerReceiverComputation) {
  // Satellites fixed in inertial space move at ~2 km/s in ECEF at these radii: the snapshot's
  // linear motion about the reference transmission instant must reproduce the full per-receiver
  // iteration to well under a micrometre for receivers up to 50 km away.
  AnalyticEphemeris eph;
  const Geodetic ref{37.1, -76.4, 10.0};
  const EnuFrame f(ref);
  eph.inertial[{'G', 1}] = f.toEcef({5000e3, 8000e3, 18000e3});
  eph.inertial[{'G', 2}] = f.toEcef({-12000e3, 3000e3, 15000e3});
  eph.inertial[{'R', 3}] = f.toEcef({2000e3, -16000e3, 9000e3});
  const GpsTime t = GpsTime::fromSeconds(7200.0);
  const SkySnapshot snap(eph, t, f.originEcef());
  std::vector<SatelliteView> views;
  for (const Eigen::Vector3d& enu :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5000, -3000, 40), Eigen::Vector3d(-50e3, 20e3, 300)}) {
    const Eigen::Vector3d rx = f.toEcef(enu);
    const EnuFrame rxFrame(ecefToGeodetic(rx));
    snap.viewsFrom(rx, rxFrame, views);
    const auto exact = visibleSatellites(eph, rx, t);
    ASSERT_EQ(views.size(), exact.size());
    for (std::size_t n = 0; n < views.size(); ++n) {
      EXPECT_EQ(views[n].sat, exact[n].sat);
      EXPECT_LT((views[n].apparentEcef - exact[n].apparentEcef).norm(), 1e-6);
      EXPECT_NEAR(views[n].look.elevationDeg, exact[n].look.elevationDeg, 1e-9);
      EXPECT_NEAR(views[n].lightTimeS, exact[n].lightTimeS, 1e-13);
    }
  }
}

namespace {

// Every field of two view lists, floats by their bits.
void expectSameViews(const std::vector<SatelliteView>& a, const std::vector<SatelliteView>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a[n].sat, b[n].sat);
    EXPECT_EQ(std::memcmp(a[n].ecefAtT.data(), b[n].ecefAtT.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a[n].apparentEcef.data(), b[n].apparentEcef.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a[n].look, &b[n].look, sizeof(LookAngles)), 0);
    EXPECT_EQ(std::memcmp(&a[n].lightTimeS, &b[n].lightTimeS, sizeof(double)), 0);
  }
}

// 60 satellites moving with the Earth's inertial frame, 20,000 to 26,000 km from a receiver at
// 48 N: a third of them within 0.05 deg of the 5 deg mask at the reference, the rest spread from
// -60 to 80 deg, so a wrong cull (too small a bound) shows up as a missing satellite.
struct CullScene {
  test::AnalyticEphemeris eph;
  EnuFrame ref{Geodetic{48.2, 11.6, 520.0}};
  GpsTime t = GpsTime::fromSeconds(5000.0);
  std::mt19937 rng{12};

  CullScene() {
    std::uniform_real_distribution<double> az(0.0, 360.0), wide(-60.0, 80.0), near(-0.05, 0.05), r(20000e3, 26000e3);
    for (int n = 1; n <= 60; ++n) {
      const double el = n % 3 == 0 ? 5.0 + near(rng) : wide(rng);
      const Eigen::Vector3d atT = ref.toEcef(r(rng) * enuUnitVector(az(rng), el));
      eph.inertial[{n <= 30 ? 'G' : 'R', n <= 30 ? n : n - 30}] =
          rotateEarthFrame(atT, -kEarthRotationRate * t.seconds());
    }
  }
};

} // namespace

TEST(Sky, CullingKeepsEveryViewBitForBit) {
  // Receivers within 20 km of the reference (heights -300 m to 3 km) against the uncull
  // solve: the same satellites, every field identical by its bits. The reference elevations
  // bound each receiver's: |e - e0| <= elevationBoundDeg (checked on every satellite, with the
  // mask at -90 so all are compared), and the bound is no looser than 3x its geometric value
  // d / 6,335 km (vertical) + d / 20,000 km (direction), so the cull does cull.
  CullScene s;
  for (const bool lightTime : {true, false}) {
    SkyOptions opts;
    opts.systems = "GR";
    opts.lightTime = lightTime;
    const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
    SkyOptions all = opts;
    all.elevationMaskDeg = -90.0;
    const SkySnapshot every(s.eph, s.t, s.ref.originEcef(), all);
    std::vector<SatelliteView> reference;
    every.viewsFromAll(s.ref.originEcef(), s.ref, reference);
    ASSERT_EQ(reference.size(), 60U);
    std::uniform_real_distribution<double> h(-20e3, 20e3), up(-300.0, 3000.0);
    std::size_t solved = 0, receivers = 0;
    std::vector<SatelliteView> culled, uncull, seen;
    for (int k = 0; k < 400; ++k) {
      const double scale = k < 200 ? 0.01 : 1.0; // half within 200 m, half within 20 km
      const Geodetic g = ecefToGeodetic(s.ref.toEcef({scale * h(s.rng), scale * h(s.rng), 0.0}));
      const Eigen::Vector3d rx = geodeticToEcef({g.latDeg, g.lonDeg, up(s.rng)});
      const EnuFrame frame(ecefToGeodetic(rx));
      solved += snap.viewsFrom(rx, frame, culled);
      ++receivers;
      snap.viewsFromAll(rx, frame, uncull);
      expectSameViews(culled, uncull);
      const double bound = snap.elevationBoundDeg(rx, frame);
      const double d = (rx - s.ref.originEcef()).norm();
      EXPECT_LT(bound, 3.0 * (d / 6335e3 + d / 20000e3) / kRadPerDeg + 1e-6);
      every.viewsFromAll(rx, frame, seen);
      ASSERT_EQ(seen.size(), reference.size());
      for (std::size_t n = 0; n < seen.size(); ++n) {
        EXPECT_LE(seen[n].look.elevationDeg - reference[n].look.elevationDeg, bound) << seen[n].sat.str();
      }
    }
    // Most of the 60 are far below the mask: the cull skips them (about 18 of 60 here).
    EXPECT_LT(solved, receivers * 50);
  }
}

TEST(Sky, CullingStopsWhereTheBoundEnds) {
  // Beyond 1,000 km (or with a vertical 60 deg away) no bound is claimed and nothing is culled:
  // every satellite is solved and the views are still the uncull ones.
  CullScene s;
  SkyOptions opts;
  opts.systems = "GR";
  const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
  std::vector<SatelliteView> culled, uncull;
  for (const Eigen::Vector3d& enu : {Eigen::Vector3d(1500e3, 0, 0), Eigen::Vector3d(0, -3000e3, 100e3)}) {
    const Eigen::Vector3d rx = s.ref.toEcef(enu);
    const EnuFrame frame(ecefToGeodetic(rx));
    EXPECT_TRUE(std::isinf(snap.elevationBoundDeg(rx, frame)));
    EXPECT_EQ(snap.viewsFrom(rx, frame, culled), snap.satelliteCount());
    snap.viewsFromAll(rx, frame, uncull);
    expectSameViews(culled, uncull);
  }
  // A receiver given a frame far from it: the frame's own origin and vertical count.
  const EnuFrame far(Geodetic{-30.0, 100.0, 0.0});
  EXPECT_TRUE(std::isinf(snap.elevationBoundDeg(s.ref.originEcef(), far)));
  EXPECT_EQ(snap.viewsFrom(s.ref.originEcef(), far, culled), snap.satelliteCount());
}

namespace {

// The snapshot as it was before the culling and the shared first light-time step (an
// independent transcription: reference light time from the ephemeris, then for the receiver
// three fixed-point steps and a final rotation on the linear motion, every step with its own
// rotation, every satellite solved, then the mask). viewsFrom must give these bits.
std::vector<SatelliteView> plainSnapshotViews(const Ephemeris& eph, GpsTime t, const Eigen::Vector3d& ref,
                                              const Eigen::Vector3d& rx, const EnuFrame& frame, const SkyOptions& opts,
                                              std::size_t* repeats = nullptr, std::size_t* steps = nullptr) {
  std::vector<SatelliteView> out;
  for (const SatId& sat : eph.satellites()) {
    if (opts.systems.find(sat.system) == std::string::npos) continue;
    const auto now = eph.state(sat, t);
    Eigen::Vector3d atTransmit = now->positionM, velocity = now->velocityMps;
    double tauRef = 0.0;
    SatelliteView v;
    v.sat = sat;
    v.ecefAtT = now->positionM;
    v.apparentEcef = now->positionM;
    if (opts.lightTime) {
      double tau = (now->positionM - ref).norm() / kSpeedOfLight;
      for (int iter = 0; iter < 3; ++iter) {
        const auto s = eph.state(sat, t - tau);
        atTransmit = s->positionM;
        velocity = s->velocityMps;
        tauRef = tau;
        tau = (rotateEarthFrame(s->positionM, kEarthRotationRate * tau) - ref).norm() / kSpeedOfLight;
      }
      tau = tauRef;
      for (int iter = 0; iter < 3; ++iter) {
        v.apparentEcef = rotateEarthFrame(atTransmit - velocity * (tau - tauRef), kEarthRotationRate * tau);
        const double next = (v.apparentEcef - rx).norm() / kSpeedOfLight;
        if (repeats && next == tau) {
          ++*repeats; // a step that changed nothing (viewsFrom skips its successors' rotations)
        }
        if (steps) {
          ++*steps;
        }
        tau = next;
      }
      v.apparentEcef = rotateEarthFrame(atTransmit - velocity * (tau - tauRef), kEarthRotationRate * tau);
      v.lightTimeS = tau;
    }
    v.look = lookAngles(frame, v.apparentEcef);
    if (v.look.elevationDeg < opts.elevationMaskDeg) continue;
    out.push_back(v);
  }
  return out;
}

} // namespace

TEST(Sky, SnapshotViewsKeepThePlainComputationsBits) {
  // Receivers from 0 to 20 km: the culled, shared-first-step views equal the plain
  // transcription above field by field, floats by their bits (no tolerance: the speed-ups only
  // skip work whose result is known).
  CullScene s;
  for (const bool lightTime : {true, false}) {
    SkyOptions opts;
    opts.systems = "GR";
    opts.lightTime = lightTime;
    const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
    std::uniform_real_distribution<double> h(-20e3, 20e3), up(-300.0, 3000.0);
    std::vector<SatelliteView> views;
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d rx = s.ref.toEcef({h(s.rng) * (k % 2 ? 1.0 : 0.001), h(s.rng), up(s.rng)});
      const EnuFrame frame(ecefToGeodetic(rx));
      snap.viewsFrom(rx, frame, views);
      expectSameViews(views, plainSnapshotViews(s.eph, s.t, s.ref.originEcef(), rx, frame, opts));
    }
  }
}

TEST(Sky, SnapshotViewsKeepTheirBitsWhereTheLightTimeSettles) {
  // Receivers 0-300 m from the reference, as in a forecast grid: the light time usually settles
  // (a step reproduces its input bit for bit) before the last steps, whose rotations viewsFrom
  // then skips. Every view must still be the plain transcription's, and the settling must
  // actually occur here (counted on the transcription), or the test would not test the skip;
  // the farther receivers (1-100 km) exercise the steps that do not settle.
  CullScene s;
  SkyOptions opts;
  opts.systems = "GR";
  const SkySnapshot snap(s.eph, s.t, s.ref.originEcef(), opts);
  std::uniform_real_distribution<double> h(-1.0, 1.0), up(-50.0, 300.0);
  std::vector<SatelliteView> views;
  std::size_t repeats[2] = {0, 0}, steps[2] = {0, 0}; // [near, far]
  for (int k = 0; k < 600; ++k) {
    const bool near = k < 400;
    const double scale = near ? 300.0 * (k % 4 == 0 ? 0.01 : 1.0) : 1e3 + 99e3 * (h(s.rng) + 1.0) / 2.0;
    const Eigen::Vector3d rx = s.ref.toEcef({scale * h(s.rng), scale * h(s.rng), up(s.rng)});
    const EnuFrame frame(ecefToGeodetic(rx));
    snap.viewsFrom(rx, frame, views);
    expectSameViews(
        views, plainSnapshotViews(s.eph, s.t, s.ref.originEcef(), rx, frame, opts, &repeats[!near], &steps[!near]));
  }
  std::printf("light-time steps that settled: %zu of %zu near, %zu of %zu far\n", repeats[0], steps[0], repeats[1],
              steps[1]);
  EXPECT_GT(repeats[0], steps[0] / 4);
  EXPECT_LT(repeats[1], steps[1] * 3 / 4);
}
