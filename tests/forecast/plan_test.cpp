// Plan inputs: every format read back to known coordinates; grids and densification against
// geodesic distances (GeographicLib) as the independent truth.
#include "gnssray/core/error.hpp"
#include "gnssray/forecast/plan.hpp"

#include "support/temp_dir.hpp"
#include <GeographicLib/Geodesic.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace gnssray;

namespace {
double distanceM(const Waypoint& a, const Waypoint& b) {
  double d = 0;
  GeographicLib::Geodesic::WGS84().Inverse(a.latDeg, a.lonDeg, b.latDeg, b.lonDeg, d);
  return d;
}
} // namespace

TEST(Plan, CsvWithAndWithoutHeader) {
  const test::TempDir tmp;
  auto p = loadPlan(tmp.write("a.csv", "# NASA-like path\n37.1,-76.3,10,start\n37.2,-76.4\n37.3,-76.5,tower\n"));
  ASSERT_EQ(p.waypoints.size(), 3U);
  EXPECT_EQ(p.waypoints[0].name, "start");
  EXPECT_EQ(p.waypoints[0].altM, 10.0);
  EXPECT_EQ(p.waypoints[1].name, "WP2");
  EXPECT_FALSE(p.waypoints[1].altM);
  EXPECT_EQ(p.waypoints[2].name, "tower");
  EXPECT_TRUE(p.ordered);
  p = loadPlan(tmp.write("b.csv", "name,lon,lat,alt\nA,-76.3,37.1,5\nB,-76.4,37.2,\n"));
  ASSERT_EQ(p.waypoints.size(), 2U);
  EXPECT_DOUBLE_EQ(p.waypoints[0].latDeg, 37.1);
  EXPECT_DOUBLE_EQ(p.waypoints[0].lonDeg, -76.3);
  EXPECT_EQ(p.waypoints[1].name, "B");
  try {
    loadPlan(tmp.write("c.csv", "lat,lon\n37.1,-76.3\n37.x,-76\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3U);
  }
  EXPECT_THROW(loadPlan(tmp.write("d.csv", "lat,lon\n95,0\n")), InputError);
  EXPECT_THROW(loadPlan(tmp.write("e.csv", "x,y\n1,2\n")), InputError);
  EXPECT_THROW(loadPlan(tmp.write("f.csv", "# nothing\n")), InputError);
  EXPECT_THROW(loadPlan(tmp.write("g.gpx", "")), InputError);
}

TEST(Plan, GeoJsonPointsAndLines) {
  const test::TempDir tmp;
  const auto p = loadPlan(tmp.write("a.geojson", R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{"name":"pad"},"geometry":{"type":"Point","coordinates":[-76.3,37.1,2.5]}},
    {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[-76.31,37.11],[-76.32,37.12]]}}]})"));
  ASSERT_EQ(p.waypoints.size(), 3U);
  EXPECT_EQ(p.waypoints[0].name, "pad");
  EXPECT_EQ(p.waypoints[0].altM, 2.5);
  EXPECT_DOUBLE_EQ(p.waypoints[2].latDeg, 37.12);
  EXPECT_THROW(loadPlan(tmp.write("b.geojson", R"({"type":"Feature","geometry":{"type":"Polygon","coordinates":[]}})")),
               InputError);
  EXPECT_THROW(loadPlan(tmp.write("c.geojson", R"({"type":"Feature","geometry":{"type":"Point","coordinates":[1]}})")),
               InputError);
}

TEST(Plan, KmlPlacemarks) {
  const test::TempDir tmp;
  const auto p = loadPlan(tmp.write("a.kml", R"(<?xml version="1.0"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document>
<Placemark><name>Tower</name><Point><coordinates>-76.3,37.1,12</coordinates></Point></Placemark>
<Placemark><name>Route</name><LineString><coordinates>
  -76.31,37.11,0 -76.32,37.12,0
  -76.33,37.13,0</coordinates></LineString></Placemark>
<Placemark><name>Area</name><Polygon/></Placemark>
</Document></kml>)"));
  ASSERT_EQ(p.waypoints.size(), 4U);
  EXPECT_EQ(p.waypoints[0].name, "Tower");
  EXPECT_EQ(p.waypoints[0].altM, 12.0);
  EXPECT_EQ(p.waypoints[3].name, "Route-3");
  EXPECT_DOUBLE_EQ(p.waypoints[3].lonDeg, -76.33);
  // Namespace-prefixed elements read the same.
  const auto q = loadPlan(tmp.write("b.kml", "<kml:kml><kml:Placemark><kml:Point><kml:coordinates>1,2</kml:coordinates>"
                                             "</kml:Point></kml:Placemark></kml:kml>"));
  ASSERT_EQ(q.waypoints.size(), 1U);
  EXPECT_DOUBLE_EQ(q.waypoints[0].latDeg, 2.0);
  EXPECT_THROW(loadPlan(tmp.write("c.kml", "<kml></kml>")), InputError);
  EXPECT_THROW(loadPlan(tmp.write("d.kml", "<Placemark><Point><coordinates>x,y</coordinates></Point></Placemark>")),
               InputError);
}

TEST(Plan, GridSpacingIsMetres) {
  const auto g = parseGridPlan("37.0,-76.0,37.001,-75.999,10");
  ASSERT_GT(g.gridColumns, 1);
  ASSERT_GT(g.gridRows, 1);
  EXPECT_EQ(g.waypoints.size(), static_cast<std::size_t>(g.gridColumns * g.gridRows));
  EXPECT_FALSE(g.ordered);
  // 0.001 deg of latitude is ~111 m, of longitude at 37 N ~89 m: 12 rows, 9 columns of 10 m.
  EXPECT_EQ(g.gridRows, 12);
  EXPECT_EQ(g.gridColumns, 9);
  // Neighbours are 10 m apart within 1 mm (tangent-plane grid projected on the ellipsoid).
  EXPECT_NEAR(distanceM(g.waypoints[0], g.waypoints[1]), 10.0, 1e-3);
  EXPECT_NEAR(distanceM(g.waypoints[0], g.waypoints[static_cast<std::size_t>(g.gridColumns)]), 10.0, 1e-3);
  EXPECT_THROW(parseGridPlan("37,-76,36,-75,10"), ConfigurationError);
  EXPECT_THROW(parseGridPlan("37,-76,38,-75,0"), ConfigurationError);
  EXPECT_THROW(parseGridPlan("37,-76,38,-75"), ConfigurationError);
  EXPECT_THROW(gridPlan(0, 0, 10, 10, 1.0), ConfigurationError); // billions of points
}

TEST(Plan, DensifyAlongGeodesic) {
  Plan p;
  p.waypoints = {{"A", 37.0, -76.0, 0.0}, {"B", 37.0, -75.99, 10.0}};
  const double total = distanceM(p.waypoints[0], p.waypoints[1]);
  const auto d = densify(p, 100.0);
  ASSERT_EQ(d.waypoints.size(), static_cast<std::size_t>(std::ceil(total / 100.0)) + 1);
  for (std::size_t i = 1; i + 1 < d.waypoints.size(); ++i) {
    EXPECT_NEAR(distanceM(d.waypoints[0], d.waypoints[i]), 100.0 * static_cast<double>(i), 1e-6);
  }
  EXPECT_EQ(d.waypoints[1].name, "A+100m");
  EXPECT_NEAR(*d.waypoints[1].altM, 10.0 * 100.0 / total, 1e-9);
  EXPECT_EQ(d.waypoints.back().name, "B");
}

TEST(Plan, Altitudes) {
  EXPECT_EQ(parseAltitudes("0:40:10"), (std::vector<double>{0, 10, 20, 30, 40}));
  EXPECT_EQ(parseAltitudes("0,10,25"), (std::vector<double>{0, 10, 25}));
  EXPECT_EQ(parseAltitudes("5"), (std::vector<double>{5}));
  EXPECT_EQ(parseAltitudes("0:45:10"), (std::vector<double>{0, 10, 20, 30, 40}));
  for (const char* bad : {"", "a", "0:10", "10:0:5", "0:10:0", "1,,2"}) {
    EXPECT_THROW(parseAltitudes(bad), ConfigurationError) << bad;
  }
  // A range with non-finite ends or step, or whose step count overflows std::size_t (UB in the
  // cast before the fix; found while writing the fuzz_time target), is refused too.
  for (const char* bad : {"0:inf:1", "0:1e308:1e-300", "-1e308:1e308:1e-10", "0:10:nan"}) {
    EXPECT_THROW(parseAltitudes(bad), ConfigurationError) << bad;
  }
  EXPECT_EQ(parseAltitudes("0:9999:1").size(), 10000u); // the limit itself is allowed
}
