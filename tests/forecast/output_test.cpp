// Forecast files from a hand-built result: exact CSV header, one row per estimate in the
// documented order, summaries recomputed by brute force, GeoJSON parsed back.
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/output.hpp"

#include "core/json.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using namespace gnssray;

namespace {

ForecastResult sampleResult() {
  ForecastResult r;
  r.plan.waypoints = {
      {"A", 37.1, -76.3, std::nullopt}, {"B, east", 37.1, -76.299, std::nullopt}, {"C", 37.1, -76.298, std::nullopt}};
  r.altitudesM = {0, 20};
  r.altitudeMode = AltitudeMode::Agl;
  for (int t = 0; t < 4; ++t) {
    r.times.push_back(parseIso8601("2021-04-28T19:00:00Z") + 600.0 * t);
  }
  r.sky.systems = "GR";
  r.orbitDescription = "test orbits";
  r.modelDescription = "voxel-sum";
  r.mapDescription = "test map";
  for (std::size_t w = 0; w < 3; ++w) {
    for (std::size_t a = 0; a < 2; ++a) {
      r.heightsM.push_back(10.0 + 20.0 * static_cast<double>(a));
    }
  }
  // usable = 3*w + 4*a + t: spans every class.
  for (std::size_t w = 0; w < 3; ++w) {
    for (std::size_t a = 0; a < 2; ++a) {
      for (std::size_t t = 0; t < 4; ++t) {
        Estimate e;
        e.usable = static_cast<std::uint16_t>(3 * w + 4 * a + t);
        e.aboveMask = static_cast<std::uint16_t>(e.usable + 2);
        e.blocked = 2;
        e.clear = e.usable;
        e.aboveMaskBySystem[0] = static_cast<std::uint16_t>(e.aboveMask - 1);
        e.aboveMaskBySystem[1] = 1;
        e.hdop = e.usable >= 4 ? static_cast<float>(20.0 / e.usable) : std::numeric_limits<float>::quiet_NaN();
        e.cls = r.thresholds.classify(e.usable);
        r.estimates.push_back(e);
      }
    }
  }
  r.footprintLatLon = {{37.099, -76.301}, {37.101, -76.301}, {37.101, -76.297}, {37.099, -76.297}};
  return r;
}

} // namespace

TEST(ForecastOutput, CsvHeaderAndRows) {
  const auto r = sampleResult();
  const std::string csv = forecastCsv(r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "waypoint,lat_deg,lon_deg,alt_m,height_m,time,n_above_mask,n_clear,n_attenuated,n_blocked,n_usable,"
                  "gdop,pdop,hdop,vdop,class,n_above_G,n_above_R");
  std::size_t rows = 0;
  std::getline(in, line);
  ++rows;
  EXPECT_EQ(line, "A,37.10000000,-76.30000000,0.00,10.000,2021-04-28T19:00:00Z,2,0,0,2,0,NaN,NaN,NaN,NaN,red,1,1");
  while (std::getline(in, line)) {
    ++rows;
    if (rows == 2 * 4 + 2) {
      // Second waypoint, first altitude, second time: a quoted name, usable 3 + 1.
      EXPECT_EQ(line.substr(0, 10), "\"B, east\",");
      EXPECT_NE(line.find(",4,NaN,NaN,5.000,NaN,red,"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(rows, r.estimates.size());
}

TEST(ForecastOutput, SummariesAndFixLoss) {
  const auto r = sampleResult();
  const auto s = summarize(r);
  ASSERT_EQ(s.size(), 6U);
  for (std::size_t w = 0; w < 3; ++w) {
    for (std::size_t a = 0; a < 2; ++a) {
      const auto& p = s[r.pointIndex(w, a)];
      const int base = static_cast<int>(3 * w + 4 * a);
      EXPECT_EQ(p.minUsable, base);
      EXPECT_DOUBLE_EQ(p.meanUsable, base + 1.5);
      EXPECT_EQ(p.worstTimeIndex, 0U);
      int ok = 0;
      for (int t = 0; t < 4; ++t)
        ok += base + t >= 4 && 20.0 / (base + t) < 10.0 ? 1 : 0;
      EXPECT_DOUBLE_EQ(p.fractionHdopBelow, ok / 4.0);
    }
  }
  const auto loss = firstFixLoss(r);
  ASSERT_EQ(loss.size(), 2U);
  ASSERT_TRUE(loss[0]);
  EXPECT_EQ(loss[0]->waypoint, 0U); // usable 0..3 at A, 0 m
  // At 20 m: A has usable 4..7 with HDOP 5..2.9: a fix throughout; B and C too.
  EXPECT_FALSE(loss[1]);
}

TEST(ForecastOutput, GeoJsonParsesBack) {
  const auto r = sampleResult();
  const auto doc = parseJson(forecastGeoJson(r), "forecast.geojson");
  const auto& features = doc.at("features");
  ASSERT_EQ(features.size(), 6U);
  const auto& f = features[3]; // waypoint B, 20 m
  const auto& c = f.at("geometry").at("coordinates");
  EXPECT_DOUBLE_EQ(c[0].get<double>(), -76.299);
  EXPECT_DOUBLE_EQ(c[2].get<double>(), 30.0);
  const auto& usable = f.at("properties").at("n_usable");
  ASSERT_EQ(usable.size(), 4U);
  EXPECT_DOUBLE_EQ(usable[2].get<double>(), 3 + 4 + 2);
  EXPECT_EQ(f.at("properties").at("class")[3].get<std::string>(), "green");
}

TEST(ForecastOutput, FilesWrittenTogether) {
  const test::TempDir tmp;
  const auto dir = tmp.path() / "out"; // not there yet: the writer makes it
  writeForecastOutputs(sampleResult(), dir);
  for (const char* f : {"forecast.csv", "summary.csv", "forecast.geojson", "forecast.kml", "forecast.html"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++n;
  EXPECT_EQ(n, 5U); // no temporary files left
  const std::string html = readTextFile(dir / "forecast.html");
  EXPECT_EQ(html.find("/*GNSSRAY_DATA*/"), std::string::npos);
  EXPECT_NE(html.find("\"usable\":[0,1,2,3"), std::string::npos);
  // Nothing is fetched: no external script, style, image or request (the SVG namespace URI is
  // an identifier, not a fetch). The inlined three.js holds loaders (fetch, XMLHttpRequest) the
  // page never calls: the page's own script is checked for requests, the whole page for
  // external references (page_chromium_test.py watches the requests at run time).
  const std::size_t threeBegin = html.find("const THREE = (function () {");
  const std::size_t threeEnd = html.find("})();\n</script>", threeBegin);
  ASSERT_NE(threeBegin, std::string::npos);
  ASSERT_NE(threeEnd, std::string::npos);
  const std::string ownScript = html.substr(0, threeBegin) + html.substr(threeEnd);
  for (const char* fetch : {"src=\"http", "href=\"http", "url(http", "@import"}) {
    EXPECT_EQ(html.find(fetch), std::string::npos) << fetch;
  }
  for (const char* fetch : {"fetch(", "XMLHttpRequest", "import("}) {
    EXPECT_EQ(ownScript.find(fetch), std::string::npos) << fetch;
  }
  const std::string kml = readTextFile(dir / "forecast.kml");
  EXPECT_NE(kml.find("<TimeSpan><begin>2021-04-28T19:00:00Z</begin><end>2021-04-28T19:10:00Z</end></TimeSpan>"),
            std::string::npos);
  EXPECT_NE(kml.find("<extrude>1</extrude>"), std::string::npos);
}
