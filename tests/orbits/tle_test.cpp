// Two-line elements: the reader (fields, checksums, names to satellites), SGP4 through the
// vendored reference code against Vallado's verification output where the Python package ships
// it (tests/python/test_orbit_sources.py compares with the Python sgp4 package as well), and
// the ECEF state's internal consistency.
#include "gnssray/orbits/tle.hpp"

#include "gnssray/core/error.hpp"

#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace gnssray;
using gnssray::test::testData;

namespace {

// Vallado's first verification case (SGP4-VER.TLE, catalogue 00005), named for the reader.
const std::string kVanguard = "G05\n"
                              "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753\n"
                              "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667\n";

} // namespace

TEST(Tle, ReadsFieldsAndTellsSatellites) {
  const TleFile f = parseTle(test::slurp(testData() / "orbits/brdc1820_noon.tle"), "a.tle");
  ASSERT_EQ(f.records.size(), 28u);
  EXPECT_EQ(f.records[0].sat, (SatId{'G', 2}));
  EXPECT_EQ(f.records[0].catalog, "30002");
  EXPECT_EQ(formatIso8601Utc(f.records[0].epoch), "2010-07-01T11:59:45Z");
  const TleFile v = parseTle(kVanguard, "v.tle");
  ASSERT_EQ(v.records.size(), 1u);
  const auto& r = v.records[0];
  EXPECT_DOUBLE_EQ(r.bstar, 0.28098e-4);
  EXPECT_DOUBLE_EQ(r.eccentricity, 0.1859667);
  EXPECT_DOUBLE_EQ(r.meanMotionRevPerDay, 10.82419157);
  EXPECT_DOUBLE_EQ(r.ndotRevPerDay2, 0.00000023);
  EXPECT_EQ(*satelliteFromTleName("GPS BIIR-2  (PRN 13)"), (SatId{'G', 13}));
  EXPECT_EQ(*satelliteFromTleName("GSAT0101 (PRN E11)"), (SatId{'E', 11}));
  EXPECT_EQ(*satelliteFromTleName("BEIDOU-3 M1 (C19)"), (SatId{'C', 19}));
  EXPECT_EQ(*satelliteFromTleName("QZS-1 (MICHIBIKI) PRN 193"), (SatId{'J', 193}));
  EXPECT_EQ(*satelliteFromTleName("R07"), (SatId{'R', 7}));
  EXPECT_FALSE(satelliteFromTleName("COSMOS 2456 (730)").has_value()); // a GLONASS number, not a slot
  EXPECT_FALSE(satelliteFromTleName("ISS (ZARYA)").has_value());
}

TEST(Tle, VerificationCaseOfValladoEtAl) {
  // tcppver.out, catalogue 00005 at 0 and 360 min (TEME, km), produced by the reference code in
  // its improved mode with WGS-72: our TEME state must reproduce it (the vendored code, our field
  // reading and unit conversions); published to 8 decimals (1e-5 m).
  const TleRecord r = parseTle(kVanguard, "v.tle").records[0];
  struct Row {
    double minutes, x, y, z, vx, vy, vz;
  };
  for (const Row& row :
       {Row{0.0, 7022.46529266, -1400.08296755, 0.03995155, 1.893841015, 6.405893759, 4.534807250},
        Row{360.0, -7154.03120202, -3783.17682504, -3536.19412294, 4.741887409, -4.151817765, -2.093935425}}) {
    const SatState s = tleTemeState(r, row.minutes);
    EXPECT_NEAR(s.positionM.x(), row.x * 1e3, 1e-3);
    EXPECT_NEAR(s.positionM.y(), row.y * 1e3, 1e-3);
    EXPECT_NEAR(s.positionM.z(), row.z * 1e3, 1e-3);
    EXPECT_NEAR(s.velocityMps.x(), row.vx * 1e3, 1e-5);
    EXPECT_NEAR(s.velocityMps.y(), row.vy * 1e3, 1e-5);
    EXPECT_NEAR(s.velocityMps.z(), row.vz * 1e3, 1e-5);
  }
}

TEST(Tle, EcefVelocityIsTheDerivativeOfPosition) {
  const TleFile f = parseTle(test::slurp(testData() / "orbits/brdc1820_noon.tle"), "a.tle");
  const TleEphemeris eph({f});
  const GpsTime t = f.records[3].epoch + 5000.0;
  const SatId sat = f.records[3].sat;
  const auto s = eph.state(sat, t), a = eph.state(sat, t + 0.5), b = eph.state(sat, t - 0.5);
  ASSERT_TRUE(s && a && b);
  // SGP4's velocity is its own analytic expression, not the exact derivative of its positions
  // (here a centimetre per second apart); the rotation to ECEF must add nothing to that gap.
  // Central differences over 1 s: truncation ~ |r'''| / 24 < 1e-4 m/s at GNSS radii.
  const TleRecord& r = f.records[3];
  const double m = (t - r.epoch) / 60.0; // no leap second within the hour
  const Eigen::Vector3d temeGap = tleTemeState(r, m).velocityMps -
                                  (tleTemeState(r, m + 0.5 / 60).positionM - tleTemeState(r, m - 0.5 / 60).positionM);
  const Eigen::Vector3d ecefGap = s->velocityMps - (a->positionM - b->positionM);
  EXPECT_LT(temeGap.norm(), 0.05);
  EXPECT_NEAR(ecefGap.norm(), temeGap.norm(), 1e-3);
  EXPECT_NEAR(s->positionM.norm(), 26.56e6, 0.2e6);
  EXPECT_EQ(eph.provenance(t, t + 86400.0).label(), "TLE 0.1 to 1.1 days old");
}

TEST(Tle, MalformedLinesNameFileLineAndField) {
  std::string bad = kVanguard;
  bad[bad.find("4753") + 3] = '4'; // checksum 3 -> 4
  EXPECT_EQ(test::inputErrorOf([&] { parseTle(bad, "bad.tle"); }),
            "bad.tle:2: checksum in column 69 is '4', the line sums to 3");
  bad = kVanguard;
  bad.replace(bad.find("34.2682"), 7, "34.2X82");
  const auto line2 = bad.substr(bad.rfind("2 00005"), 68);
  int sum = 0;
  for (char c : line2) {
    sum += std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : c == '-' ? 1 : 0;
  }
  bad[bad.size() - 2] = static_cast<char>('0' + sum % 10);
  EXPECT_EQ(test::inputErrorOf([&] { parseTle(bad, "bad.tle"); }),
            "bad.tle:3: expected a number (inclination, deg) in columns 9-16, got '34.2X82'");
  EXPECT_EQ(test::inputErrorOf([&] { parseTle("G05\n" + kVanguard.substr(4, 70), "one.tle"); }),
            "one.tle:2: line 1 of an element set without its line 2 after it");
}
