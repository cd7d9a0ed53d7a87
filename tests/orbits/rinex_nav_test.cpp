// The RINEX navigation reader: versions 3 and 4 against version 2 (the fixtures hold the records
// of the shared RINEX 2 files rewritten by tests/data/orbits/make_fixtures.py, so both readings
// must give the same orbits), the made-up Galileo, BeiDou and QZSS records field by field, the
// record rules, and the errors.
#include "gnssray/orbits/rinex_nav.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/broadcast.hpp"

#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace gnssray;
using gnssray::test::sharedData;
using gnssray::test::testData;

namespace {

const NavRecord* find(const NavFile& f, const SatId& sat) {
  for (const auto& r : f.records) {
    if (r.sat == sat) {
      return &r;
    }
  }
  return nullptr;
}

} // namespace

TEST(RinexNav, Versions3And4ReadTheRecordsOfVersion2) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  GNSSRAY_REQUIRE_SHARED("nav/brdc0910.09g");
  const BroadcastEphemeris gps({readRinexNav(sharedData() / "nav/brdc1820.10n")});
  const BroadcastEphemeris glo({readRinexNav(sharedData() / "nav/brdc0910.09g")});
  for (const char* name : {"orbits/mixed_304.rnx", "orbits/mixed_401.rnx"}) {
    const NavFile f = readRinexNav(testData() / name);
    EXPECT_EQ(f.systemLetter, 'M');
    ASSERT_EQ(f.records.size(), 11u) << name;
    for (const auto& r : f.records) {
      if (r.sat.system != 'G' && r.sat.system != 'R') {
        continue;
      }
      const BroadcastEphemeris& v2 = r.sat.system == 'G' ? gps : glo;
      const NavRecord* same = v2.recordFor(r.sat, r.toe);
      ASSERT_NE(same, nullptr) << name << " " << r.sat.str();
      EXPECT_EQ(same->toe, r.toe) << r.sat.str();
      const BroadcastEphemeris one({f});
      for (double dt : {-600.0, 0.0, 600.0}) {
        const auto a = one.state(r.sat, r.toe + dt);
        const auto b = v2.state(r.sat, r.toe + dt);
        ASSERT_TRUE(a && b) << name << " " << r.sat.str();
        // Both files write 12 or 13 significant digits of the same values.
        EXPECT_LT((a->positionM - b->positionM).norm(), 1e-3) << name << " " << r.sat.str();
      }
    }
  }
}

TEST(RinexNav, GalileoBeidouQzssFieldsAndTimes) {
  const NavFile f = readRinexNav(testData() / "orbits/mixed_304.rnx");
  const NavRecord* e = find(f, {'E', 11});
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->messageType, "INAV"); // data sources 517 = I/NAV E1-B | E5b (bits 0, 2, 9)
  EXPECT_DOUBLE_EQ(e->kepler.sqrtA, 5440.61);
  EXPECT_DOUBLE_EQ(e->kepler.crs, -150.0);
  EXPECT_DOUBLE_EQ(e->kepler.omegaDot, -5.6e-9);
  EXPECT_EQ(e->validityS, 7200.0);
  EXPECT_EQ(formatGpst(e->toe), "2010-07-01T12:00:00 GPST");
  // BeiDou: the epoch 11:59:46 BDT is 12:00:00 GPST, and toe 388786 s of the BDT week too.
  const NavRecord* c = find(f, {'C', 3});
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->messageType, "D2"); // a GEO (PRN 1-5)
  EXPECT_EQ(formatGpst(c->toc), "2010-07-01T12:00:00 GPST");
  EXPECT_EQ(formatGpst(c->toe), "2010-07-01T12:00:00 GPST");
  EXPECT_EQ(find(f, {'C', 11})->messageType, "D1");
  // QZSS: fit interval 2 h written, so 1 h either side.
  const NavRecord* j = find(f, {'J', 1});
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->validityS, 3600.0);
  EXPECT_EQ(f.skipped.at("SBAS"), 1u);
  const NavFile f4 = readRinexNav(testData() / "orbits/mixed_401.rnx");
  EXPECT_EQ(f4.skipped.at("STO"), 1u);
  EXPECT_EQ(f4.skipped.at("ION"), 1u);
  EXPECT_EQ(f4.skipped.at("EOP"), 1u);
  EXPECT_EQ(f4.skipped.at("G CNAV"), 1u);
  EXPECT_EQ(f4.skipped.at("S SBAS"), 1u);
  EXPECT_EQ(find(f4, {'E', 11})->messageType, "INAV");
  for (const auto& r : f4.records) {
    if (r.sat.system == 'R') {
      EXPECT_EQ(r.messageType, "FDMA");
    }
  }
}

TEST(RinexNav, RecordRules) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  const BroadcastEphemeris eph({readRinexNav(sharedData() / "nav/brdc1820.10n")});
  // G05 has records with toe 10:00:00 and 11:59:12 (and 14:00:00): at 13:00 the nearest is the
  // 11:59:12 one, at 13:00:00 + 1 s past the midpoint the 14:00 one.
  const GpsTime day = fromCalendar({2010, 7, 1, 0, 0, 0.0}, TimeScale::GPST);
  const SatId g05{'G', 5};
  EXPECT_EQ(formatGpst(eph.recordFor(g05, day + 12.5 * 3600)->toe), "2010-07-01T11:59:12 GPST");
  const GpsTime mid = day + 0.5 * ((11 * 3600 + 59 * 60 + 12) + 14 * 3600.0);
  EXPECT_EQ(formatGpst(eph.recordFor(g05, mid)->toe), "2010-07-01T14:00:00 GPST"); // a tie: the later
  EXPECT_EQ(formatGpst(eph.recordFor(g05, mid - 1.0)->toe), "2010-07-01T11:59:12 GPST");
  // Coverage: from the first toe - 2 h to the last toe + 2 h; never beyond.
  const auto cov = eph.coverage();
  EXPECT_THROW(eph.state(g05, cov.last + 1.0), ProcessingError);
  EXPECT_NO_THROW(eph.state(g05, cov.last));
  // The last record of the file (a 24:00 toe) answers at the very end of the coverage.
  bool any = false;
  for (const auto& sat : eph.satellites()) {
    any = any || eph.state(sat, cov.last).has_value();
  }
  EXPECT_TRUE(any);
}

TEST(RinexNav, GlonassChannelWrittenAsUnsignedByte) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc0910.09g");
  const NavFile f = readRinexNav(sharedData() / "nav/brdc0910.09g");
  // brdc0910.09g line 458 writes R22's channel as 253: -3.
  bool seen = false;
  for (const auto& r : f.records) {
    if (r.line == 456) {
      EXPECT_EQ(r.sat, (SatId{'R', 22}));
      EXPECT_EQ(r.glo.frequencyChannel, -3);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
}

TEST(RinexNav, MalformedFilesNameFileLineAndField) {
  const std::string head = "     3.04           N: GNSS NAV DATA    G                   RINEX VERSION / TYPE\n"
                           "                                                            END OF HEADER\n";
  const std::string l1 = "G05 2010 07 01 12 00 00-1.079495996240E-05-2.728484105320E-12 0.000000000000E+00\n";
  std::string orbit = "     2.700000000000E+01-1.350000000000E+01 4.911990318400E-09-2.982626650070E+00\n"
                      "    -6.780028343200E-07 1.814650255250E-03 6.489455699920E-06 5.153730293270E+03\n"
                      "     3.887520000000E+05-8.009374141690E-08-2.149377027320E-01-2.980232238770E-08\n"
                      "     9.581185241570E-01 2.550937500000E+02 2.429345783550E-01-8.138910446860E-09\n"
                      "    -3.078699668770E-10 1.000000000000E+00 1.590000000000E+03 0.000000000000E+00\n"
                      "     2.000000000000E+00 0.000000000000E+00-8.847564458850E-09 2.700000000000E+01\n"
                      "     3.822000000000E+05 0.000000000000E+00 0.000000000000E+00 0.000000000000E+00\n";
  EXPECT_NO_THROW(parseRinexNav(head + l1 + orbit, "ok.rnx"));
  std::string bad = orbit;
  bad.replace(bad.find("5.153730293270E+03"), 18, "5.15373029327XE+03");
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav(head + l1 + bad, "bad.rnx"); }),
            "bad.rnx:5: expected a number (sqrt(A), m^1/2) in columns 62-80, got ' 5.15373029327XE+03'");
  bad = orbit;
  bad.replace(bad.find(" 1.814650255250E-03"), 19, " 1.814650255250E+03");
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav(head + l1 + bad, "bad.rnx"); }),
            "bad.rnx:5: eccentricity in columns 24-42 must be from 0 to below 1, got 1814.650255250");
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav(head + l1 + orbit.substr(0, 240), "short.rnx"); }),
            "short.rnx:6: record of G05 ends after 4 lines; expected 8 lines (epoch and 7 broadcast orbit lines)");
  EXPECT_EQ(
      test::inputErrorOf([&] { parseRinexNav(head + "G05 2010 13 01 12 00 00" + l1.substr(23) + orbit, "date.rnx"); }),
      "date.rnx:3: impossible date or time 'G05 2010 13 01 12 00 00'");
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav(head.substr(0, 81), "nohead.rnx"); }),
            "nohead.rnx:1: no 'END OF HEADER' line: expected the header to end before the records");
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav("", "empty.rnx"); }).substr(0, 23), "empty.rnx:1: empty file");
  const std::string v4 = "     4.01           N: GNSS NAV DATA    M                   RINEX VERSION / TYPE\n"
                         "                                                            END OF HEADER\n";
  EXPECT_EQ(test::inputErrorOf([&] { parseRinexNav(v4 + "> XYZ G05 LNAV\n", "v4.rnx"); }),
            "v4.rnx:3: unknown record type 'XYZ'; expected EPH, STO, EOP or ION");
  EXPECT_EQ(
      test::inputErrorOf([&] { parseRinexNav(v4 + "> EPH G05 LNAV\n" + "G06" + l1.substr(3) + orbit, "v4.rnx"); }),
      "v4.rnx:4: record of G06 under the record line of G05");
}
