// Nominal constellations against closed forms: sidereal time against published values, Kepler's
// third law, constant radius, inclination from the angular momentum, Walker spacing and the GPS
// slot table, the GPS ground-track repeat, and velocity as the derivative of position.
#include "gnssray/orbits/nominal.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

GpsTime utc(int y, int mo, int d, int h = 0, int mi = 0, double s = 0.0) {
  return fromCalendar({y, mo, d, h, mi, s}, TimeScale::UTC);
}

// Inertial-like velocity expressed in ECEF axes: v + omega x r with the model's own rotation rate.
Eigen::Vector3d inertialVelocity(const SatState& s) {
  return s.velocityMps + Eigen::Vector3d(-kGmstRateRadPerS * s.positionM.y(), kGmstRateRadPerS * s.positionM.x(), 0.0);
}

double wrapDeg(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) {
    a -= 360.0;
  }
  if (a <= -180.0) {
    a += 360.0;
  }
  return a;
}

// Node longitude (in ECEF axes) and argument of latitude of a state, degrees.
void nodeAndArgLat(const SatState& s, double& nodeDeg, double& argLatDeg) {
  const Eigen::Vector3d h = s.positionM.cross(inertialVelocity(s));
  const Eigen::Vector3d node = Eigen::Vector3d::UnitZ().cross(h).normalized();
  nodeDeg = std::atan2(node.y(), node.x()) / kDeg;
  const Eigen::Vector3d r = s.positionM.normalized();
  const double cosU = node.dot(r);
  const double sinU = h.normalized().cross(node).dot(r);
  argLatDeg = std::atan2(sinU, cosU) / kDeg;
}

} // namespace

TEST(Nominal, SiderealTimeMatchesPublishedValues) {
  // Meeus, Astronomical Algorithms (1998), examples 12.a and 12.b: 1987-04-10 0h UT gives
  // 13h10m46.3668s; 19h21m UT gives 8h34m57.0896s. UT taken as UTC here (no leap second that day
  // matters: the formula is evaluated on the UTC count). Tolerance 1 ms of time.
  const double a = greenwichMeanSiderealTimeRad(utc(1987, 4, 10)) / kDeg / 15.0 * 3600.0;
  EXPECT_NEAR(a, 13 * 3600 + 10 * 60 + 46.3668, 1e-3);
  const double b = greenwichMeanSiderealTimeRad(utc(1987, 4, 10, 19, 21)) / kDeg / 15.0 * 3600.0;
  EXPECT_NEAR(b, 8 * 3600 + 34 * 60 + 57.0896, 1e-3);
  // The GPS slot table's epoch 1993-07-01 0h: "Greenwich hour angle 18h 36m 14.4s". UT1 - UTC
  // (up to 0.9 s) and the table's rounding allow 2 s.
  const double c = greenwichMeanSiderealTimeRad(utc(1993, 7, 1)) / kDeg / 15.0 * 3600.0;
  EXPECT_NEAR(c, 18 * 3600 + 36 * 60 + 14.4, 2.0);
}

TEST(Nominal, SatellitesDescriptionAndCoverage) {
  const NominalConstellation all;
  EXPECT_EQ(all.systems(), "GREC");
  EXPECT_EQ(all.satellites().size(), 96u);
  EXPECT_TRUE(all.approximate());
  EXPECT_EQ(all.description(), "nominal GPS+GLONASS+Galileo+BeiDou constellations (approximate)");
  const NominalConstellation ge("eg");
  EXPECT_EQ(ge.systems(), "GE");
  EXPECT_EQ(ge.satellites().size(), 48u);
  EXPECT_NE(ge.description().find("(approximate)"), std::string::npos);
  EXPECT_THROW(NominalConstellation("GX"), ConfigurationError);
  EXPECT_THROW(NominalConstellation(""), ConfigurationError);
  EXPECT_EQ(all.coverage().first, GpsTime::fromNanoseconds(0));
  EXPECT_EQ(all.coverage().last, utc(2100, 1, 1));
  EXPECT_THROW(all.state(SatId{'G', 1}, utc(2100, 1, 1) + 1.0), ProcessingError);
  EXPECT_FALSE(all.state(SatId{'G', 25}, utc(2020, 1, 1)));
  EXPECT_FALSE(all.state(SatId{'J', 1}, utc(2020, 1, 1)));
  EXPECT_FALSE(ge.state(SatId{'R', 1}, utc(2020, 1, 1)));
  EXPECT_TRUE(all.state(SatId{'C', 24}, utc(2020, 1, 1)));
}

TEST(Nominal, RadiusKeplerPeriodAndInclination) {
  const NominalConstellation all;
  for (const auto& slot : all.slots()) {
    SCOPED_TRACE(slot.sat.str());
    const double a = slot.semiMajorAxisM;
    const double i = slot.inclinationDeg * kDeg;
    const GpsTime t0 = utc(2021, 4, 28, 19);
    // Radius is constant (circular orbits): rounding only.
    for (double dt : {0.0, 1234.5, 40000.0, 86400.0 * 3}) {
      EXPECT_NEAR(all.state(slot.sat, t0 + dt)->positionM.norm(), a, 1e-6);
    }
    // Nodal period from two successive ascending crossings of the equator. z is the same in
    // ECEF and inertial axes, so this does not depend on the sidereal-time model.
    const auto z = [&](double s) { return all.state(slot.sat, t0 + s)->positionM.z(); };
    const auto vz = [&](double s) { return all.state(slot.sat, t0 + s)->velocityMps.z(); };
    const double kepler = 2.0 * kPi * std::sqrt(a * a * a / kEarthGm);
    std::vector<double> crossings;
    for (double s = 0.0; s < 2.2 * kepler && crossings.size() < 2; s += 60.0) {
      if (z(s) < 0.0 && z(s + 60.0) >= 0.0) {
        double lo = s, hi = s + 60.0;
        for (int k = 0; k < 60; ++k) {
          const double mid = 0.5 * (lo + hi);
          (z(mid) < 0.0 ? lo : hi) = mid;
        }
        crossings.push_back(0.5 * (lo + hi));
        EXPECT_GT(vz(crossings.back()), 0.0);
      }
    }
    ASSERT_EQ(crossings.size(), 2u);
    const double nodal = crossings[1] - crossings[0];
    // J2 changes the nodal period relative to Kepler's by 3/4 J2 (Re/a)^2 (|5c^2 - 1| + |3c^2 - 1|)
    // at most (argument of perigee and mean anomaly rates); that bound is the tolerance.
    const double c2 = std::cos(i) * std::cos(i);
    const double j2 = 0.75 * kEarthJ2 * std::pow(kEarthEquatorialRadiusM / a, 2) *
                      (std::abs(5.0 * c2 - 1.0) + std::abs(3.0 * c2 - 1.0));
    EXPECT_NEAR(nodal / kepler, 1.0, j2 + 1e-9);
    EXPECT_GT(std::abs(nodal / kepler - 1.0), 0.1 * j2); // the J2 rate is really applied
    // Inclination from the angular momentum h = r x v (inertial velocity). The node drift adds a
    // velocity component that tilts h by at most |dRAAN/dt| / n rad.
    const auto st = *all.state(slot.sat, t0 + 5000.0);
    const Eigen::Vector3d h = st.positionM.cross(inertialVelocity(st));
    const double inc = std::acos(h.z() / h.norm());
    const double tilt = std::abs(NominalConstellation::nodeRateRadPerS(a, i)) / std::sqrt(kEarthGm / (a * a * a));
    EXPECT_NEAR(inc / kDeg, slot.inclinationDeg, tilt / kDeg + 1e-9);
  }
}

TEST(Nominal, WalkerSpacing) {
  // Walker 24/3/1: planes 120 deg apart in node, 45 deg between slots of a plane, and 15 deg of
  // phase from one plane to the next. Tolerance 0.01 deg: the node drift tilts h by < 0.004 deg.
  const NominalConstellation ecr("ECR");
  const GpsTime t = utc(2023, 2, 19, 6);
  for (char sys : {'E', 'R', 'C'}) {
    SCOPED_TRACE(sys);
    double node[3][8], u[3][8];
    for (int p = 0; p < 3; ++p) {
      for (int s = 0; s < 8; ++s) {
        nodeAndArgLat(*ecr.state(SatId{sys, p * 8 + s + 1}, t), node[p][s], u[p][s]);
      }
    }
    for (int p = 0; p < 3; ++p) {
      for (int s = 0; s < 8; ++s) {
        EXPECT_NEAR(wrapDeg(node[p][s] - node[0][0] - 120.0 * p), 0.0, 0.01);
        EXPECT_NEAR(wrapDeg(u[p][s] - u[0][0] - 45.0 * s - 15.0 * p), 0.0, 0.01);
      }
    }
  }
}

TEST(Nominal, GpsSlotTable) {
  // Differences between slots are preserved by the common drift: at any time the node
  // differences are multiples of 60 deg and the argument-of-latitude differences those of the
  // SPS table (A1 272.847/268.126, B1 332.847/80.956, ..., F4 212.847/135.346).
  const NominalConstellation g("G");
  const GpsTime t = utc(2019, 4, 12, 0, 40);
  const auto& slots = g.slots();
  ASSERT_EQ(slots.size(), 24u);
  double n0 = 0.0, u0 = 0.0;
  nodeAndArgLat(*g.state(slots[0].sat, t), n0, u0);
  for (const auto& s : slots) {
    SCOPED_TRACE(s.name);
    double n = 0.0, u = 0.0;
    nodeAndArgLat(*g.state(s.sat, t), n, u);
    EXPECT_NEAR(wrapDeg(n - n0 - (s.raanDeg - slots[0].raanDeg)), 0.0, 0.01);
    EXPECT_NEAR(wrapDeg(u - u0 - (s.argLatitudeDeg - slots[0].argLatitudeDeg)), 0.0, 0.01);
  }
  EXPECT_EQ(slots[3].name, "A4");
  EXPECT_DOUBLE_EQ(slots[3].argLatitudeDeg, 41.806);
  EXPECT_DOUBLE_EQ(slots[23].raanDeg, 212.847);
  // At the table's epoch the elements are the table's (node measured from the vernal equinox:
  // ECEF node longitude + sidereal time).
  const GpsTime epoch = utc(1993, 7, 1);
  for (const auto& s : slots) {
    double n = 0.0, u = 0.0;
    nodeAndArgLat(*g.state(s.sat, epoch), n, u);
    EXPECT_NEAR(wrapDeg(n + greenwichMeanSiderealTimeRad(epoch) / kDeg - s.raanDeg), 0.0, 0.01) << s.name;
    EXPECT_NEAR(wrapDeg(u - s.argLatitudeDeg), 0.0, 0.01) << s.name;
  }
}

TEST(Nominal, GpsGroundTrackRepeatsEverySiderealDay) {
  // GPS makes two revolutions per sidereal day, so its ECEF position nearly repeats one sidereal
  // day later. The mismatch the model allows: the argument of latitude advances by
  // du/dt * T instead of 4 pi, and the node regresses by dRAAN/dt * T, each moving the satellite
  // by at most a times the angle. That bound (about 70 km) is the tolerance; a model without
  // Earth rotation, or with the wrong rate, would miss by thousands of km.
  const NominalConstellation g("G");
  const double a = 26'559'700.0, i = 55.0 * kDeg;
  const double siderealDay = 2.0 * kPi / kGmstRateRadPerS;
  const double du = std::abs(NominalConstellation::argLatitudeRateRadPerS(a, i) * siderealDay - 4.0 * kPi);
  const double dnode = std::abs(NominalConstellation::nodeRateRadPerS(a, i) * siderealDay);
  const double bound = a * (du + dnode);
  EXPECT_LT(bound, 100e3);
  for (const auto& s : g.slots()) {
    const GpsTime t = utc(2024, 6, 1, 3);
    const double moved = (g.state(s.sat, t + siderealDay)->positionM - g.state(s.sat, t)->positionM).norm();
    EXPECT_LT(moved, bound) << s.name;
    EXPECT_GT(moved, 0.5 * a * std::abs(du - dnode)); // and the drift is there
    // Half a sidereal day later it is on the other side of the orbit, not repeated.
    EXPECT_GT((g.state(s.sat, t + 0.25 * siderealDay)->positionM - g.state(s.sat, t)->positionM).norm(), a);
  }
}

TEST(Nominal, VelocityIsTheDerivativeOfPosition) {
  const NominalConstellation all;
  const GpsTime t = utc(2030, 3, 3, 3, 3, 3.0);
  for (const auto& sat : all.satellites()) {
    const auto s = *all.state(sat, t);
    const Eigen::Vector3d numeric = all.state(sat, t + 0.5)->positionM - all.state(sat, t - 0.5)->positionM;
    // Central difference over 1 s: |jerk| / 24 ~ 1e-5 m/s.
    EXPECT_LT((numeric - s.velocityMps).norm(), 1e-4) << sat.str();
    EXPECT_NEAR(inertialVelocity(s).norm(), std::sqrt(kEarthGm / s.positionM.norm()), 0.5) << sat.str();
  }
}
