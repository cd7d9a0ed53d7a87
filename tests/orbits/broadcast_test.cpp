// Broadcast ephemerides against the truth: GPS and GLONASS against the IGS/ESA SP3 of the same
// day (shared data), Galileo and BeiDou against a second implementation of their ICDs' equations
// written here, GLONASS integration against a finer integration, and the record rules.
#include "gnssray/orbits/broadcast.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/rinex_nav.hpp"
#include "gnssray/orbits/sp3.hpp"

#include "orbit_compare.hpp"
#include "test_config.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

using namespace gnssray;
using gnssray::test::sharedData;

namespace {

// 3-D differences of the broadcast positions from the SP3 positions at every SP3 epoch where
// both have the satellite (SP3 gives the centre of mass; broadcast orbits the antenna phase
// centre: no offset is applied, see docs/orbits.md).
test::OrbitStats compare(const BroadcastEphemeris& nav, const Sp3File& sp3, char system) {
  test::OrbitStats stats;
  for (const auto& e : sp3.epochs) {
    if (!nav.covers(e.time)) {
      continue;
    }
    for (const auto& r : e.records) {
      if (r.sat.system != system || !r.hasPosition) {
        continue;
      }
      const auto s = nav.state(r.sat, e.time);
      if (s) {
        stats.add(r.sat, s->positionM, r.positionM);
      }
    }
  }
  return stats;
}

} // namespace

TEST(Broadcast, GpsAgainstIgsFinalSameDay) {
  // Done-when: GPS broadcast positions within 4 m RMS (3-D) of the SP3 of the same day.
  for (const auto& [navName, sp3Name] :
       {std::pair{"nav/brdc1820.10n", "orbits/igs15904.sp3"}, std::pair{"nav/brdc1830.10n", "orbits/igs15905.sp3"}}) {
    GNSSRAY_REQUIRE_SHARED(navName);
    GNSSRAY_REQUIRE_SHARED(sp3Name);
    const NavFile nav = readRinexNav(sharedData() / navName);
    EXPECT_EQ(nav.version, 2.0);
    EXPECT_GT(nav.records.size(), 300u);
    const BroadcastEphemeris eph({nav});
    if (std::string(navName) == "nav/brdc1820.10n") {
      // brdc1820.10n holds a record labelled PRN 1 at 06:00 (line 937) whose orbit is another
      // satellite's, 20000 km from G01's records before and after it: it is dropped, and said so.
      ASSERT_EQ(eph.notes().size(), 1u);
      EXPECT_NE(eph.notes()[0].find("brdc1820.10n:937: record of G01"), std::string::npos) << eph.notes()[0];
    }
    // G01 (SVN 49) was set unhealthy (health 63) all day: left out, and reported.
    const auto bad = eph.unhealthy();
    ASSERT_FALSE(bad.empty());
    EXPECT_EQ(bad.front().first, (SatId{'G', 1}));
    EXPECT_FALSE(eph.state({'G', 1}, eph.coverage().first + 3600.0).has_value());
    const Sp3File sp3 = readSp3(sharedData() / sp3Name);
    const auto stats = compare(eph, sp3, 'G');
    stats.print(std::string(navName) + " vs " + sp3Name + " (GPS, no antenna offset)");
    EXPECT_GT(stats.count(), 2500u);
    // IGS: broadcast orbits are ~1 m RMS per coordinate against the final orbits; the 4 m bound is
    // the acceptance figure and leaves room for the antenna offset (1-2 m, mostly radial).
    EXPECT_LT(stats.rms(), 4.0);
    EXPECT_LT(stats.max(), 15.0);
  }
}

TEST(Broadcast, GlonassAgainstEsaAndIglSameDay) {
  // Done-when: GLONASS within 10 m RMS of the SP3 of the same day.
  GNSSRAY_REQUIRE_SHARED("nav/brdc0910.09g");
  const NavFile nav = readRinexNav(sharedData() / "nav/brdc0910.09g");
  EXPECT_EQ(nav.systemLetter, 'R');
  const BroadcastEphemeris eph({nav});
  for (const char* sp3Name : {"orbits/esa15253.sp3", "orbits/igl15253.sp3"}) {
    GNSSRAY_REQUIRE_SHARED(sp3Name);
    const Sp3File sp3 = readSp3(sharedData() / sp3Name);
    const auto stats = compare(eph, sp3, 'R');
    stats.print(std::string("brdc0910.09g vs ") + sp3Name + " (GLONASS, no antenna offset)");
    EXPECT_GT(stats.count(), 1000u);
    EXPECT_LT(stats.rms(), 10.0);
    EXPECT_LT(stats.max(), 40.0);
  }
}

TEST(Broadcast, GlonassIntegrationConvergesWithStep) {
  // RK4's error falls as h^4: 30 s steps agree with 1 s steps to well under a millimetre over the
  // 15 minutes of validity.
  GNSSRAY_REQUIRE_SHARED("nav/brdc0910.09g");
  const NavFile nav = readRinexNav(sharedData() / "nav/brdc0910.09g");
  const auto& r = nav.records.front();
  const GpsTime t = r.toe + 900.0;
  const auto coarse = glonassBroadcastState(r.glo, r.toe, t, 30.0);
  const auto fine = glonassBroadcastState(r.glo, r.toe, t, 1.0);
  EXPECT_LT((coarse.positionM - fine.positionM).norm(), 1e-4);
  EXPECT_LT((coarse.velocityMps - fine.velocityMps).norm(), 1e-6);
}

namespace {

// A second implementation of the Keplerian broadcast algorithm, written from the ICDs with
// rotation matrices instead of the closed forms, velocities by central differences: Galileo OS
// SIS ICD 5.1.1 and BDS-SIS-ICD 5.2.4.12 (GEO: Rz(OmegaE tk) Rx(-5 deg) of the inclined frame).
Eigen::Vector3d secondImplementation(const SatId& sat, const KeplerElements& k, double toeSow, double tk) {
  const double mu = 3.986004418e14;
  const double we = sat.system == 'C' ? 7.292115e-5 : 7.2921151467e-5;
  const bool geo = sat.system == 'C' && (sat.prn <= 5 || sat.prn >= 59);
  const double a = k.sqrtA * k.sqrtA;
  const double m = k.m0 + (std::sqrt(mu / std::pow(a, 3)) + k.deltaN) * tk;
  double e = m; // fixed-point iteration E = M + e sin E (converges for e < 1, slowly)
  for (int i = 0; i < 200; ++i) {
    e = m + k.eccentricity * std::sin(e);
  }
  const double v = 2.0 * std::atan(std::sqrt((1 + k.eccentricity) / (1 - k.eccentricity)) * std::tan(e / 2));
  const double phi = v + k.omega;
  const double u = phi + k.cuc * std::cos(2 * phi) + k.cus * std::sin(2 * phi);
  const double r = a * (1 - k.eccentricity * std::cos(e)) + k.crc * std::cos(2 * phi) + k.crs * std::sin(2 * phi);
  const double i = k.i0 + k.iDot * tk + k.cic * std::cos(2 * phi) + k.cis * std::sin(2 * phi);
  const double node = k.omega0 + (geo ? k.omegaDot : k.omegaDot - we) * tk - we * toeSow;
  const Eigen::Vector3d inPlane(r * std::cos(u), r * std::sin(u), 0.0);
  // Frame rotations: the plane tilted by i about its node line, the node turned by `node`.
  const Eigen::Vector3d p =
      Eigen::AngleAxisd(node, Eigen::Vector3d::UnitZ()) * (Eigen::AngleAxisd(i, Eigen::Vector3d::UnitX()) * inPlane);
  if (!geo) {
    return p;
  }
  const double tilt = -5.0 * M_PI / 180.0;
  // Rx and Rz of the ICD rotate the frame (passive): as vector rotations, by the opposite angle.
  return Eigen::AngleAxisd(-we * tk, Eigen::Vector3d::UnitZ()) *
         (Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitX()) * p);
}

struct Case {
  SatId sat;
  KeplerElements k;
};

// Elements of the size of real ones (a Galileo MEO, a BeiDou IGSO and MEO, a BeiDou GEO); the
// harmonic terms are a few times larger than broadcast so that mistakes in them show.
std::vector<Case> cases() {
  KeplerElements gal{5440.61, 0.00032, 0.9736, -1.8346, 0.4671, 2.2183, 2.9e-9, 1.1e-10,
                     -5.6e-9, 1.2e-5,  4.5e-6, 210.0,   -150.0, 2.3e-7, -1.5e-7};
  KeplerElements igso{6493.48, 0.0061,  0.9523, 0.5135, -2.8713, 1.0011,  1.6e-9, -2.1e-10,
                      -1.9e-9, -6.1e-6, 2.7e-5, 98.5,   -510.0,  -3.1e-8, 8.2e-8};
  KeplerElements meo{5282.62, 0.0011, 0.9606, -2.1184, 0.9841, -0.4411, 3.8e-9, 4.2e-10,
                     -6.6e-9, 4.4e-6, 1.0e-5, 170.1,   55.3,   9.3e-9,  -2.7e-8};
  KeplerElements geo{6493.43, 0.00054, 0.0873, -3.0213, 2.3341, 0.4411, 4.2e-10, 1.2e-10,
                     4.1e-9,  -3.2e-6, 1.9e-6, -58.1,   301.2,  1.4e-8, 3.9e-8};
  return {{{'E', 11}, gal}, {{'C', 8}, igso}, {{'C', 20}, meo}, {{'C', 3}, geo}};
}

} // namespace

TEST(Broadcast, GalileoAndBeidouAgainstSecondImplementation) {
  const GpsTime toe = GpsTime::fromWeekSeconds(2050, 302400.0);
  for (const auto& c : cases()) {
    const double toeSow = c.sat.system == 'C' ? 302400.0 - 14.0 : 302400.0;
    for (double tk : {-7200.0, -1800.0, 0.0, 900.0, 3600.0, 7200.0}) {
      const GpsTime t = toe + tk;
      const SatState s = keplerBroadcastState(c.sat, c.k, toe, t);
      const Eigen::Vector3d ref = secondImplementation(c.sat, c.k, toeSow, tk);
      EXPECT_LT((s.positionM - ref).norm(), 1e-4) << c.sat.str() << " tk " << tk;
      // Velocity: the closed-form derivative against a central difference of the second
      // implementation (h = 0.5 s: truncation ~ h^2 |r'''| / 6 < 1e-5 m/s).
      const Eigen::Vector3d fd =
          (secondImplementation(c.sat, c.k, toeSow, tk + 0.5) - secondImplementation(c.sat, c.k, toeSow, tk - 0.5));
      EXPECT_LT((s.velocityMps - fd).norm(), 1e-3) << c.sat.str() << " tk " << tk;
    }
  }
}

TEST(Broadcast, BeidouGeoStaysOverItsLongitude) {
  // Physics, not the formula: a GEO satellite's Earth-fixed position barely moves (under 100 km
  // and 20 m/s for an inclination below 1 degree), which the -5 degree frame rotation must give.
  auto geo = cases().back();
  const GpsTime toe = GpsTime::fromWeekSeconds(2050, 302400.0);
  // The broadcast frame is inclined by 5 degrees: a node at 180 degrees in it (at toe) is the
  // equatorial orbit once rotated back.
  geo.k.omega0 = std::remainder(M_PI + 7.292115e-5 * (302400.0 - 14.0), 2 * M_PI);
  geo.k.i0 = 5.0 * M_PI / 180.0;
  const SatState s0 = keplerBroadcastState(geo.sat, geo.k, toe, toe - 3600.0);
  const SatState s1 = keplerBroadcastState(geo.sat, geo.k, toe, toe + 3600.0);
  EXPECT_LT((s1.positionM - s0.positionM).norm(), 100e3);
  EXPECT_LT(s0.velocityMps.norm(), 20.0);
  EXPECT_NEAR(s0.positionM.norm(), 42.16e6, 0.05e6);
  EXPECT_LT(std::abs(std::asin(s0.positionM.z() / s0.positionM.norm())) * 180 / M_PI, 1.0);
}
