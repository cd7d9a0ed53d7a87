// Light time and Earth rotation against closed forms with analytic orbits.
#include "gnssray/core/error.hpp"
#include "gnssray/nav/sky.hpp"

#include "support/analytic_ephemeris.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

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
