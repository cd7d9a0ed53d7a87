// loadOrbits(): sources, merging, the report (summary and JSON) and its errors.
#include "gnssray/orbits/orbits.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "core/json.hpp"
#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

using namespace gnssray;
using gnssray::test::sharedData;
using gnssray::test::TempDir;

namespace {
const std::string kOrbits = "orbits/";
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
} // namespace

TEST(LoadOrbits, TwoDaysMerged) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3");
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const std::string d1 = (sharedData() / kOrbits / "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3").string();
  const std::string d2 = (sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3").string();
  OrbitLoadReport rep;
  const auto eph = loadOrbits({d1, d2}, &rep);
  ASSERT_TRUE(eph);
  EXPECT_FALSE(eph->approximate());
  EXPECT_EQ(eph->description(),
            "2 SP3 files, WUM0MGXFIN_20191010000_01D_15M_ORB.SP3, WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  ASSERT_EQ(rep.sources.size(), 2u);
  EXPECT_EQ(rep.sources[0].format, "SP3-c");
  EXPECT_EQ(rep.sources[0].timeSystem, "GPS");
  EXPECT_EQ(rep.sources[0].coordinateFrame, "IGb08");
  EXPECT_EQ(rep.sources[0].agency, "WHU");
  EXPECT_EQ(rep.sources[0].epochs, 96u);
  EXPECT_DOUBLE_EQ(rep.sources[0].intervalS, 900.0);
  // The data README: day 1 C31 E22 G32 J4 R22, day 2 C30 E22 G30 J4 R22.
  EXPECT_EQ(rep.sources[0].satellitesPerSystem.at('C'), 31u);
  EXPECT_EQ(rep.sources[1].satellitesPerSystem.at('G'), 30u);
  EXPECT_EQ(rep.sources[0].satelliteTotal(), 111u);
  EXPECT_EQ(rep.sources[1].satelliteTotal(), 108u);
  EXPECT_EQ(rep.satelliteTotal(), eph->satellites().size());
  EXPECT_EQ(rep.satellitesPerSystem.at('G'), 32u); // union of both days
  EXPECT_EQ(rep.coverage.first, rep.sources[0].coverage.first);
  EXPECT_EQ(rep.coverage.last, rep.sources[1].coverage.last);
  EXPECT_EQ(formatIso8601Utc(rep.coverage.first), "2019-04-10T23:59:42Z");
  EXPECT_EQ(formatGpst(rep.coverage.last), "2019-04-12T23:45:00 GPST");

  const std::string text = rep.summary();
  EXPECT_TRUE(contains(text, "source 2: " + d2));
  EXPECT_TRUE(contains(text, "coverage UTC   2019-04-10T23:59:42Z to 2019-04-12T23:44:42Z"));
  EXPECT_TRUE(contains(text, "coverage GPST  2019-04-11T00:00:00 GPST to 2019-04-12T23:45:00 GPST"));
  EXPECT_TRUE(contains(text, "satellites     108 (GPS 30, GLONASS 22, Galileo 22, BeiDou 30, QZSS 4)"));
  EXPECT_TRUE(contains(text, "interval       900 s"));
  EXPECT_TRUE(contains(text, "merged: 2 SP3 files"));
  const Json json = parseJson(rep.json(), "report");
  EXPECT_EQ(json.at("coverage").at("first_utc"), "2019-04-10T23:59:42Z");
  // Day 1 alone, in system order (the merged store has the union: 33 BeiDou satellites).
  EXPECT_EQ(json.at("sources").at(0).at("satellites").dump(), R"({"G":32,"R":22,"E":22,"C":31,"J":4})");
  EXPECT_EQ(json.at("satellites").at("C"), rep.satellitesPerSystem.at('C'));
  EXPECT_EQ(json.at("satellites").at("G"), 32);
  EXPECT_EQ(json.at("approximate"), false);
  EXPECT_EQ(json.at("interval_s"), 900);
}

TEST(LoadOrbits, GzipAndSkippedRecordsInTheReport) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "edge_cases/issue1327-136-sats.sp3");
  OrbitLoadReport rep;
  loadOrbits({(sharedData() / kOrbits / "edge_cases/issue1327-136-sats.sp3").string()}, &rep);
  EXPECT_EQ(rep.sources[0].skippedTotal(), 68u);
  EXPECT_EQ(rep.skippedTotal(), 68u);
  EXPECT_TRUE(contains(rep.summary(), "skipped        68 records (LEO 68)"));
  const Json json = parseJson(rep.json(), "report");
  EXPECT_EQ(json.at("skipped_records"), 68);
  EXPECT_EQ(json.at("sources").at(0).at("skipped_records"), Json({{"L", 68}}));
  // Four epochs cannot feed an 11-sample window: said, not silently unavailable.
  EXPECT_TRUE(contains(rep.summary(), "only 4 epochs"));
}

TEST(LoadOrbits, LeoOnlyFileIsAWarningNotAFailure) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "edge_cases/issue895-no-eof.sp3");
  OrbitLoadReport rep;
  const auto eph = loadOrbits({(sharedData() / kOrbits / "edge_cases/issue895-no-eof.sp3").string()}, &rep);
  EXPECT_TRUE(eph->satellites().empty());
  EXPECT_EQ(rep.sources[0].skippedRecords.at('L'), 2u);
  bool warned = false;
  for (const auto& w : rep.sources[0].warnings) {
    warned = warned || contains(w, "no position of a GNSS satellite");
  }
  EXPECT_TRUE(warned);
}

TEST(LoadOrbits, Nominal) {
  OrbitLoadReport rep;
  const auto eph = loadOrbits({"nominal"}, &rep);
  EXPECT_TRUE(eph->approximate());
  EXPECT_EQ(eph->satellites().size(), 96u);
  EXPECT_TRUE(rep.approximate);
  EXPECT_TRUE(contains(rep.summary(), "nominal constellation (approximate)"));
  const auto ge = loadOrbits({"nominal:G", "NOMINAL:e"});
  EXPECT_EQ(ge->satellites().size(), 48u);
  EXPECT_EQ(ge->description(), "nominal GPS+Galileo constellations (approximate)");
  EXPECT_TRUE(isNominalSource("Nominal:GR"));
  EXPECT_FALSE(isNominalSource("nominal.sp3"));
}

TEST(LoadOrbits, Errors) {
  EXPECT_THROW(loadOrbits({}), ConfigurationError);
  EXPECT_THROW(loadOrbits({"nominal:"}), ConfigurationError);
  EXPECT_THROW(loadOrbits({"nominal:GX"}), ConfigurationError);
  TempDir dir;
  EXPECT_THROW(loadOrbits({(dir.path() / "missing.sp3").string()}), InputError);
  EXPECT_THROW(loadOrbits({dir.path().string()}), InputError);
  const auto empty = dir.write("empty.sp3", "");
  try {
    loadOrbits({empty.string()});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), empty.string());
    EXPECT_EQ(e.line(), 1u);
  }
  GNSSRAY_REQUIRE_SHARED(kOrbits + "igs15904.sp3");
  EXPECT_THROW(loadOrbits({"nominal", (sharedData() / kOrbits / "igs15904.sp3").string()}), ConfigurationError);
}

TEST(LoadOrbits, JsonEscapesPaths) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "edge_cases/three-hours.sp3");
  TempDir dir;
  const auto p = dir.write("odd \"name\".sp3", test::slurp(sharedData() / kOrbits / "edge_cases/three-hours.sp3"));
  OrbitLoadReport rep;
  loadOrbits({p.string()}, &rep);
  EXPECT_TRUE(contains(rep.json(), "odd \\\"name\\\".sp3"));
}
