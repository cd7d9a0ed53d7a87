// loadOrbits() with the new sources: told apart by content (not by name), and merged with the
// best class answering per satellite and instant; the report and the provenance of a merge.
#include "gnssray/core/error.hpp"
#include "gnssray/orbits/broadcast.hpp"
#include "gnssray/orbits/merged.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

using namespace gnssray;
using gnssray::test::sharedData;
using gnssray::test::TempDir;
using gnssray::test::testData;

namespace {
const GpsTime kNoon = GpsTime::fromWeekSeconds(1590, 388800.0); // 2010-07-01 12:00 GPST
}

TEST(OrbitSources, RegistryListsEveryKindWithItsClass) {
  const auto kinds = orbitSourceKinds();
  std::vector<std::string> names;
  for (const auto& k : kinds) {
    names.push_back(k.name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"sp3", "rinex-nav", "yuma", "galileo-almanac", "tle", "sem", "nominal"}));
  EXPECT_EQ(kinds[1].orbitClass, OrbitClass::Broadcast);
  EXPECT_EQ(kinds[4].orbitClass, OrbitClass::Tle);
  EXPECT_FALSE(kinds.back().file);
}

TEST(OrbitSources, ToldApartByContentNotName) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> files{
      {"orbits/brdc1820_noon.yuma", "yuma"},          {"orbits/brdc1820_noon.sem", "sem"},
      {"orbits/galileo_test.xml", "galileo-almanac"}, {"orbits/brdc1820_noon.tle", "tle"},
      {"orbits/mixed_304.rnx", "rinex-nav"},          {"orbits/mixed_401.rnx", "rinex-nav"}};
  OrbitLoadOptions opts;
  opts.near = kNoon;
  for (const auto& [file, kind] : files) {
    // Every file under a misleading name: the content decides.
    const auto p = dir.write("misleading.sp3", test::slurp(testData() / file));
    OrbitLoadReport rep;
    const auto eph = loadOrbits({p.string()}, &rep, opts);
    ASSERT_EQ(rep.sources.size(), 1u);
    EXPECT_EQ(rep.sources[0].kind, kind) << file;
    EXPECT_GT(eph->satellites().size(), 0u) << file;
  }
}

TEST(OrbitSources, PreciseWinsWhereItCoversBroadcastElsewhere) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  GNSSRAY_REQUIRE_SHARED("orbits/igs15904.sp3");
  const std::string nav = (sharedData() / "nav/brdc1820.10n").string();
  const std::string sp3 = (sharedData() / "orbits/igs15904.sp3").string();
  OrbitLoadReport rep;
  const auto eph = loadOrbits({nav, sp3}, &rep);
  EXPECT_EQ(rep.classes, "precise + broadcast");
  const auto* merged = dynamic_cast<const MergedEphemeris*>(eph.get());
  ASSERT_NE(merged, nullptr);
  EXPECT_EQ(merged->description(), "SP3 file igs15904.sp3 + RINEX navigation file brdc1820.10n");
  const Sp3Ephemeris precise({readSp3(sp3)});
  const BroadcastEphemeris broadcast({readRinexNav(nav)});
  // Inside the SP3 day the SP3 answers, bit for bit, even for G01 (unhealthy in the broadcast).
  for (const SatId sat : {SatId{'G', 1}, SatId{'G', 5}, SatId{'G', 30}}) {
    const auto a = eph->state(sat, kNoon), b = precise.state(sat, kNoon);
    ASSERT_TRUE(a.has_value()) << sat.str();
    ASSERT_TRUE(b.has_value()) << sat.str();
    EXPECT_EQ(a->positionM, b->positionM) << sat.str();
  }
  // After the SP3's last epoch (23:45) the broadcast answers, bit for bit.
  const GpsTime late = precise.coverage().last + 600.0; // G05: its 22:00 record holds to 24:00
  const auto a = eph->state({'G', 5}, late), b = broadcast.state({'G', 5}, late);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->positionM, b->positionM);
  EXPECT_FALSE(eph->state({'G', 1}, late).has_value()); // the broadcast says unhealthy there
  EXPECT_EQ(eph->provenance(kNoon, kNoon + 3600.0).label(), "precise");
  EXPECT_EQ(eph->provenance(kNoon, late).label(), "precise + broadcast");
  EXPECT_FALSE(eph->approximate(kNoon, late));
  EXPECT_EQ(describeOrbits(*eph, kNoon, late),
            "SP3 file igs15904.sp3 + RINEX navigation file brdc1820.10n (precise + broadcast)");
}

TEST(OrbitSources, AlmanacAnswersDaysLaterWithItsAge) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  const std::string nav = (sharedData() / "nav/brdc1820.10n").string();
  const std::string yuma = (testData() / "orbits/brdc1820_noon.yuma").string();
  OrbitLoadOptions opts;
  opts.near = kNoon;
  const auto eph = loadOrbits({yuma, nav}, nullptr, opts);
  EXPECT_EQ(eph->provenance(kNoon, kNoon).label(), "broadcast");
  const GpsTime later = kNoon + 3.0 * 86400.0;
  EXPECT_EQ(eph->provenance(later, later).label(), "almanac 3.0 days old");
  EXPECT_TRUE(eph->state({'G', 8}, later).has_value());
  EXPECT_THROW(eph->state({'G', 5}, kNoon + 100.0 * 86400.0), ProcessingError);
}

TEST(OrbitSources, HoleBetweenSourcesIsOutsideTheCoverage) {
  GNSSRAY_REQUIRE_SHARED("nav/brdc1820.10n");
  GNSSRAY_REQUIRE_SHARED("orbits/esa15253.sp3");
  const auto eph =
      loadOrbits({(sharedData() / "orbits/esa15253.sp3").string(), (sharedData() / "nav/brdc1820.10n").string()});
  const GpsTime between = fromCalendar({2010, 1, 1, 0, 0, 0.0}, TimeScale::UTC);
  EXPECT_TRUE(eph->coverage().contains(between));
  EXPECT_FALSE(eph->covers(between));
  try {
    eph->state({'G', 5}, between);
    ADD_FAILURE() << "expected ProcessingError";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("is outside the orbit coverage"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nothing is valid from 2009-04-01T23:44:45Z to 2010-06-30T21:59:45Z"),
              std::string::npos)
        << e.what();
  }
}

TEST(OrbitSources, UnknownAndEmptyFiles) {
  TempDir dir;
  try {
    loadOrbits({dir.write("notes.txt", "hello\nworld\n").string()});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("not an orbit source gnssray reads"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the file starts 'hello'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadOrbits({"nominal:GE", (testData() / "orbits/brdc1820_noon.tle").string()}), ConfigurationError);
}
