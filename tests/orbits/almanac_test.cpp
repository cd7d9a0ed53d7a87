// Almanacs: YUMA, SEM and Galileo XML written from the broadcast ephemerides of brdc1820.10n
// (tests/orbits/almanac_writer.hpp says how), read back and propagated, against the IGS final SP3
// of the same and the next day; the week rollover; the readers' errors.
#include "gnssray/orbits/almanac.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/broadcast.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "almanac_writer.hpp"
#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace gnssray;
using gnssray::test::sharedData;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The GPS almanac of brdc1820.10n: for every healthy satellite the record with toe 12:00 GPST of
// 2010-07-01 (GPS week 1590, 388800 s), written as YUMA.
std::vector<test::TestAlmanac> brdcAlmanac(const NavFile& nav) {
  std::vector<test::TestAlmanac> out;
  const GpsTime noon = GpsTime::fromWeekSeconds(1590, 388800.0);
  for (const auto& r : nav.records) {
    if (r.toe == noon && r.healthy) {
      out.push_back(test::almanacFromBroadcast(r));
    }
  }
  return out;
}

// Largest angle (deg) between the directions to each satellite from `station` given by `eph` and
// by `truth`, over the satellites above 5 degrees at `t`.
double worstDirectionErrorDeg(const Ephemeris& eph, const Ephemeris& truth, const Geodetic& station, GpsTime t,
                              int* count = nullptr) {
  const EnuFrame frame(station);
  double worst = 0.0;
  for (const auto& sat : eph.satellites()) {
    const auto a = eph.state(sat, t);
    const auto b = truth.state(sat, t);
    if (!a || !b || lookAngles(frame, b->positionM).elevationDeg < 5.0) {
      continue;
    }
    const Eigen::Vector3d da = (a->positionM - frame.originEcef()).normalized();
    const Eigen::Vector3d db = (b->positionM - frame.originEcef()).normalized();
    worst = std::max(worst, std::atan2(da.cross(db).norm(), da.dot(db)) * kRadToDeg);
    if (count) {
      ++*count;
    }
  }
  return worst;
}

const Geodetic kWettzell{49.1442, 12.8789, 666.0};

} // namespace

TEST(Almanac, YumaWithinSixHoursOfToaWithinFiveHundredthsOfADegree) {
  // Done-when: a GPS YUMA almanac propagated within 6 h of its toa gives directions within
  // 0.05 deg of the SP3's at a station.
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  GNSSRAY_REQUIRE_SHARED("orbits/igs15904.sp3");
  const auto alms = brdcAlmanac(readRinexNav(sharedData() / "nav/brdc1820.10n"));
  ASSERT_GE(alms.size(), 28u);
  AlmanacReadOptions opts;
  opts.near = GpsTime::fromWeekSeconds(1590, 388800.0);
  const AlmanacFile file = parseYuma(test::writeYuma(alms, 1590), "brdc1820.yuma", opts);
  EXPECT_EQ(file.weekInFile, 1590 % 1024);
  EXPECT_EQ(file.gpsWeek, 1590);
  EXPECT_NE(file.weekNote.find("week 566 (modulo 1024) read as GPS week 1590"), std::string::npos) << file.weekNote;
  const AlmanacEphemeris alm({file});
  const Sp3Ephemeris sp3({readSp3(sharedData() / "orbits/igs15904.sp3")});
  double worst = 0.0;
  int n = 0;
  for (double h = -6.0; h <= 6.0; h += 0.25) {
    worst = std::max(worst, worstDirectionErrorDeg(alm, sp3, kWettzell, opts.near.value() + h * 3600.0, &n));
  }
  std::printf("YUMA from brdc1820.10n, toa 2010-07-01 12:00 GPST, within 6 h: %d directions at Wettzell, "
              "worst %.4f deg\n",
              n, worst);
  EXPECT_GT(n, 300);
  EXPECT_LT(worst, 0.05);
  const auto prov = alm.provenance(opts.near.value() - 4.8 * 3600.0, opts.near.value() + 3 * 3600.0);
  ASSERT_EQ(prov.parts.size(), 1u);
  EXPECT_EQ(prov.label(), "almanac 0.0 to 0.2 days old");
  EXPECT_FALSE(prov.approximate());
}

TEST(Almanac, OneDayAgainstTheNextDaysSp3) {
  // Measured, documented (docs/orbits.md): the same almanac a day later, against igs15905.sp3.
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  GNSSRAY_REQUIRE_SHARED("orbits/igs15905.sp3");
  const auto alms = brdcAlmanac(readRinexNav(sharedData() / "nav/brdc1820.10n"));
  AlmanacReadOptions opts;
  opts.near = GpsTime::fromWeekSeconds(1590, 388800.0);
  const AlmanacEphemeris alm({parseYuma(test::writeYuma(alms, 1590), "brdc1820.yuma", opts)});
  const Sp3Ephemeris sp3({readSp3(sharedData() / "orbits/igs15905.sp3")});
  double worst = 0.0;
  int n = 0;
  for (double h = 18.0; h <= 30.0; h += 0.25) {
    worst = std::max(worst, worstDirectionErrorDeg(alm, sp3, kWettzell, opts.near.value() + h * 3600.0, &n));
  }
  std::printf("same almanac 18-30 h after its toa, against igs15905.sp3: %d directions, worst %.4f deg\n", n, worst);
  EXPECT_GT(n, 300);
  // Not an acceptance bound: a guard that the figure of docs/orbits.md (0.1 deg) stays what it was.
  EXPECT_LT(worst, 0.2);
}

TEST(Almanac, SemAndGalileoXmlReadTheSameElements) {
  // The same elements through the three writers and readers give the same positions (the SEM and
  // XML semicircle conversions and references against YUMA's radians).
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  const auto alms = brdcAlmanac(readRinexNav(sharedData() / "nav/brdc1820.10n"));
  AlmanacReadOptions opts;
  opts.near = GpsTime::fromWeekSeconds(1590, 388800.0);
  const AlmanacEphemeris yuma({parseYuma(test::writeYuma(alms, 1590), "a.yuma", opts)});
  const AlmanacEphemeris sem({parseSem(test::writeSem(alms, 1590), "a.sem", opts)});
  const GpsTime t = opts.near.value() + 5000.0;
  for (const auto& sat : yuma.satellites()) {
    const auto a = yuma.state(sat, t), b = sem.state(sat, t);
    ASSERT_TRUE(a && b) << sat.str();
    // YUMA keeps 10 significant digits (1e-10 rad: 3 mm at GPS radii, a few times that through
    // the angles), SEM 15: 5 cm bounds the difference.
    EXPECT_LT((a->positionM - b->positionM).norm(), 0.05) << sat.str();
  }
  // Galileo XML: the satellites relabelled E (constants of Galileo: mu differs by 6e5 m^3/s^2, so
  // compare against almanacState of the YUMA elements with the E label).
  std::vector<test::TestAlmanac> gal = alms;
  for (auto& a : gal) {
    a.sat.system = 'E';
  }
  const AlmanacFile xml = parseGalileoAlmanacXml(test::writeGalileoXml(gal, 1590, "2010-06-30T10:00:00"), "a.xml");
  EXPECT_EQ(xml.gpsWeek, 1590); // from the issue date, not today
  EXPECT_NE(xml.weekNote.find("nearest the issue date 2010-06-30"), std::string::npos) << xml.weekNote;
  for (const auto& e : xml.entries) {
    AlmanacEntry ref = e;
    const auto& src = *std::find_if(gal.begin(), gal.end(), [&](const auto& a) { return a.sat == e.sat; });
    ref.elements = src.k;
    // The writer keeps 9 significant digits of delta sqrt(A) (1e-6 m^1/2: 1 cm of A) and 12 of the
    // angles: 5 cm bounds the difference.
    EXPECT_LT((almanacState(e, t).positionM - almanacState(ref, t).positionM).norm(), 0.05) << e.sat.str();
  }
}

TEST(Almanac, WeekEraFollowsTheTimeAsked) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  const auto alms = brdcAlmanac(readRinexNav(sharedData() / "nav/brdc1820.10n"));
  const std::string text = test::writeYuma(alms, 1590);
  AlmanacReadOptions opts;
  opts.near = GpsTime::fromWeekSeconds(1590 + 1024, 0.0); // 2030: the next era
  EXPECT_EQ(parseYuma(text, "a.yuma", opts).gpsWeek, 1590 + 1024);
  opts.near = GpsTime::fromWeekSeconds(1590 + 400, 0.0); // nearer 1590 than 2614
  EXPECT_EQ(parseYuma(text, "a.yuma", opts).gpsWeek, 1590);
  opts.near = GpsTime::fromWeekSeconds(100, 0.0);
  EXPECT_EQ(parseYuma(text, "a.yuma", opts).gpsWeek, 566);
}

TEST(Almanac, AgeCoverageAndStaleness) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  const auto alms = brdcAlmanac(readRinexNav(sharedData() / "nav/brdc1820.10n"));
  AlmanacReadOptions opts;
  const GpsTime toa = GpsTime::fromWeekSeconds(1590, 388800.0);
  opts.near = toa;
  const AlmanacEphemeris alm({parseYuma(test::writeYuma(alms, 1590), "a.yuma", opts)});
  EXPECT_EQ(alm.coverage().first, toa - kAlmanacMaxAgeDays * 86400.0);
  EXPECT_EQ(alm.coverage().last, toa + kAlmanacMaxAgeDays * 86400.0);
  const GpsTime later = toa + 7.5 * 86400.0;
  const auto prov = alm.provenance(later, later + 3600.0);
  EXPECT_EQ(prov.label(), "almanac 7.5 days old");
  EXPECT_TRUE(prov.approximate());
  EXPECT_EQ(prov.approximateReason(), "almanac 7.5 days old, beyond the 7 days it is good for");
  EXPECT_FALSE(alm.approximate(toa + 86400.0, toa + 2 * 86400.0));
  // Over the whole coverage (90 days either side) the ages reach 90 days: approximate there.
  EXPECT_EQ(alm.provenance(alm.coverage().first, alm.coverage().last).label(), "almanac 0.0 to 90.0 days old");
  EXPECT_TRUE(alm.approximate());
  EXPECT_TRUE(alm.state(alms.front().sat, alm.coverage().first).has_value());
  EXPECT_THROW(alm.state(alms.front().sat, toa + 91.0 * 86400.0), ProcessingError);
  try {
    alm.state(alms.front().sat, toa - 100.0 * 86400.0);
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("is outside the orbit coverage"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("YUMA almanac a.yuma"), std::string::npos) << e.what();
  }
}

namespace {} // namespace

TEST(Almanac, MalformedFilesNameFileLineAndField) {
  AlmanacReadOptions opts;
  opts.near = GpsTime::fromWeekSeconds(1590, 0.0);
  const test::TestAlmanac a{{'G', 5}, 388800.0, {5153.6, 0.01, 0.96, 1.0, 0.5, 2.0}, 0};
  std::string y = test::writeYuma({a}, 1590);
  std::string bad = y;
  bad.replace(bad.find("0.9600000000"), 12, "0.96OOOOOOOO");
  EXPECT_EQ(test::inputErrorOf([&] { parseYuma(bad, "bad.alm", opts); }),
            "bad.alm:6: expected a number (Orbital Inclination, rad) after 'Orbital Inclination(rad):', got "
            "'0.96OOOOOOOO'");
  bad = y;
  bad.erase(bad.find("Mean Anom"), bad.find("Af0") - bad.find("Mean Anom"));
  EXPECT_EQ(test::inputErrorOf([&] { parseYuma(bad, "bad.alm", opts); }),
            "bad.alm:1: almanac block without its 'Mean Anom, rad' line");
  std::string s = test::writeSem({a}, 1590);
  std::string badSem = s;
  badSem.replace(badSem.find("5.15360000000000E+03"), 20, "5.15360000000000X+03");
  EXPECT_EQ(test::inputErrorOf([&] { parseSem(badSem, "bad.sem", opts); }),
            "bad.sem:7: expected a number (sqrt(A), m^1/2) as value 4 of the line, got '5.15360000000000X+03'");
  std::string x = test::writeGalileoXml({{{'E', 11}, 388800.0, {5440.6, 0.0003, 0.97, 1.0, 0.5, 2.0}, 0}}, 1590, "");
  x.replace(x.find("<ecc>"), 5, "<ecc>x");
  EXPECT_EQ(test::inputErrorOf([&] { parseGalileoAlmanacXml(x, "bad.xml", opts); }).substr(0, 42),
            "bad.xml:13: expected a number (eccentricit");
  EXPECT_EQ(test::inputErrorOf([&] { parseYuma("", "empty.alm", opts); }).substr(0, 29),
            "empty.alm:1: no almanac block");
}
