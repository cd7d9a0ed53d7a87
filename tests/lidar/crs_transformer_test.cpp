// CrsTransformer against independent truths: GeographicLib (gnssray geodeticToEcef) for
// geographic input and enu:, published worked examples of EPSG Guidance Note 7-2 for projected
// input (metres and US survey feet), NGA's EGM96 test values for orthometric heights, and the
// known place of a real survey (Autzen Stadium, Eugene, Oregon) for a real file in feet.
#include "las_writer.hpp"
#include "test_config.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/geodesy/geodesy.hpp>
#include <gnssray/lidar/point_cloud.hpp>

#include "support/errors.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace gnssray;

namespace {

CloudInfo infoWith(const std::string& crs, const std::string& source = "WKT VLR") {
  CloudInfo info;
  info.path = "synthetic.las";
  info.crsWkt = crs;
  info.crsSource = source;
  return info;
}

Eigen::Vector3d toEcef(const CrsTransformer& t, double x, double y, double z) {
  const LidarPoint p{x, y, z};
  Eigen::Vector3d out;
  t.toEcef(std::span(&p, 1), std::span(&out, 1));
  return out;
}

bool anyWarningHas(const CrsTransformer& t, const char* text) {
  for (const auto& w : t.warnings()) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

using test::inputErrorOf;

constexpr double kUsFoot = 1200.0 / 3937.0;
constexpr double kFoot = 0.3048;

} // namespace

TEST(CrsTransformer, GeographicInputMatchesGeographicLib) {
  // EPSG:4979 (x = lon, y = lat, z = ellipsoidal h) and EPSG:4326 read with ellipsoidal heights
  // must land where GeographicLib puts the same geodetic coordinates. Both are exact closed
  // forms on the WGS84 ellipsoid; 1 mm allows for PROJ's and GeographicLib's rounding.
  for (const char* crs : {"EPSG:4979", "EPSG:4326"}) {
    CrsOptions options;
    options.crsOverride = crs;
    options.heights = HeightMode::Ellipsoidal;
    const CrsTransformer t(infoWith(""), options);
    for (const auto& g : {Geodetic{47.3769, 8.5417, 408.0}, Geodetic{-45.8776, 170.5001, -12.5},
                          Geodetic{0.0, -179.9, 0.0}, Geodetic{89.5, 45.0, 1000.0}}) {
      const Eigen::Vector3d got = toEcef(t, g.lonDeg, g.latDeg, g.heightM);
      EXPECT_LT((got - geodeticToEcef(g)).norm(), 1e-3) << crs << " at " << g.latDeg << "," << g.lonDeg;
    }
    EXPECT_EQ(t.heights(), HeightMode::Ellipsoidal);
  }
  // Auto on a geographic CRS without a vertical datum means ellipsoidal (GNSS-derived clouds).
  CrsOptions autoOptions;
  autoOptions.crsOverride = "EPSG:4979";
  EXPECT_EQ(CrsTransformer(infoWith(""), autoOptions).heights(), HeightMode::Ellipsoidal);
}

TEST(CrsTransformer, EnuFrameAboutAWgs84Origin) {
  CrsOptions options;
  options.crsOverride = "enu:46.5,6.6,500";
  const CrsTransformer t(infoWith(""), options);
  const Geodetic origin{46.5, 6.6, 500.0};
  // The origin, then a point straight up: both on the ellipsoid normal (GeographicLib).
  EXPECT_LT((toEcef(t, 0, 0, 0) - geodeticToEcef(origin)).norm(), 1e-6);
  EXPECT_LT((toEcef(t, 0, 0, 25) - geodeticToEcef({46.5, 6.6, 525.0})).norm(), 1e-6);
  // 100 m east: along the closed-form east unit vector (-sin lon, cos lon, 0).
  const double lon = 6.6 * M_PI / 180.0;
  const Eigen::Vector3d east(-std::sin(lon), std::cos(lon), 0.0);
  EXPECT_LT((toEcef(t, 100, 0, 0) - (geodeticToEcef(origin) + 100.0 * east)).norm(), 1e-6);
  // Bad enu strings are clear errors.
  for (const char* bad : {"enu:46.5,6.6", "enu:95,0,0", "enu:a,b,c"}) {
    CrsOptions o;
    o.crsOverride = bad;
    EXPECT_NE(inputErrorOf([&] { CrsTransformer(infoWith(""), o); }).find("expected enu:LAT,LON,H"), std::string::npos)
        << bad;
  }
}

TEST(CrsTransformer, LambertConicConformalInUsSurveyFeet) {
  // EPSG Guidance Note 7-2 (IOGP Publication 373-7-2), Lambert Conic Conformal (2SP) worked
  // example, NAD27 / Texas South Central on Clarke 1866: E = 2963503.91 ftUS, N = 254759.80 ftUS
  // is latitude 28d30'00"N, longitude 96d00'00"W. The CRS is given without a datum so that PROJ
  // keeps latitude and longitude as they are (a ballpark datum shift, warned about): the test
  // checks the projection and the units, not a datum shift. E, N are rounded to 0.01 ftUS (3 mm),
  // so 1e-7 degrees (1 cm) is the tolerance; z = 100 ftUS ellipsoidal is 30.48006 m exactly.
  CrsOptions options;
  options.crsOverride = "+proj=lcc +lat_1=28.383333333333333 +lat_2=30.283333333333333 +lat_0=27.833333333333333 "
                        "+lon_0=-99 +x_0=609601.2192024384 +y_0=0 +ellps=clrk66 +units=us-ft";
  options.heights = HeightMode::Ellipsoidal;
  const CrsTransformer t(infoWith(""), options);
  const Geodetic g = ecefToGeodetic(toEcef(t, 2963503.91, 254759.80, 100.0));
  EXPECT_NEAR(g.latDeg, 28.5, 1e-7);
  EXPECT_NEAR(g.lonDeg, -96.0, 1e-7);
  EXPECT_NEAR(g.heightM, 100.0 * kUsFoot, 1e-3);
  EXPECT_TRUE(anyWarningHas(t, "ballpark")) << "a datum-less CRS gets a ballpark datum shift, which is said";
}

TEST(CrsTransformer, TransverseMercatorInMetresAndInternationalFeet) {
  // EPSG Guidance Note 7-2, Transverse Mercator worked example (OSGB 1936 / British National
  // Grid, Airy 1830): E = 577274.99 m, N = 69740.50 m is latitude 50d30'N, longitude 0d30'E.
  // The guidance note's series formulas and PROJ's exact ones differ by about 1 cm this far
  // (2.5 degrees) from the central meridian, hence 3e-7 degrees (3 cm).
  const std::string tm = "+proj=tmerc +lat_0=49 +lon_0=-2 +k=0.9996012717 +x_0=400000 +y_0=-100000 +ellps=airy";
  CrsOptions metres;
  metres.crsOverride = tm + " +units=m";
  metres.heights = HeightMode::Ellipsoidal;
  const Geodetic g = ecefToGeodetic(toEcef(CrsTransformer(infoWith(""), metres), 577274.99, 69740.50, 10.0));
  EXPECT_NEAR(g.latDeg, 50.5, 3e-7);
  EXPECT_NEAR(g.lonDeg, 0.5, 3e-7);
  EXPECT_NEAR(g.heightM, 10.0, 1e-3);
  // The same CRS in international feet: x, y and z in feet (z follows the horizontal unit).
  CrsOptions feet = metres;
  feet.crsOverride = tm + " +units=ft";
  const Geodetic f =
      ecefToGeodetic(toEcef(CrsTransformer(infoWith(""), feet), 577274.99 / kFoot, 69740.50 / kFoot, 10.0 / kFoot));
  EXPECT_NEAR(f.latDeg, 50.5, 3e-7);
  EXPECT_NEAR(f.lonDeg, 0.5, 3e-7);
  EXPECT_NEAR(f.heightM, 10.0, 1e-3);
}

TEST(CrsTransformer, GeoTiffUnitKeysOverrideTheEpsgUnit) {
  // NAD83 / Nebraska (EPSG:32104) is metric; LAS writers pair it with ProjLinearUnitsGeoKey =
  // US survey foot (9003), as file_with_both_wkt_and_geotiff_vlrs.las does. The same place given
  // in metres without the key and in US survey feet with it must coincide (1 mm).
  CrsOptions options;
  options.heights = HeightMode::Ellipsoidal;
  CloudInfo metric = infoWith("EPSG:32104", "GeoTIFF keys");
  CloudInfo feet = metric;
  feet.horizontalUnitCode = 9003;
  feet.verticalUnitCode = 9003;
  const Eigen::Vector3d a = toEcef(CrsTransformer(metric, options), 745000.0, 184000.0, 400.0);
  const Eigen::Vector3d b =
      toEcef(CrsTransformer(feet, options), 745000.0 / kUsFoot, 184000.0 / kUsFoot, 400.0 / kUsFoot);
  EXPECT_LT((a - b).norm(), 1e-3);
  // Unsupported unit: a clear error naming the key and the supported units.
  CloudInfo fathoms = metric;
  fathoms.horizontalUnitCode = 9014;
  const auto msg = inputErrorOf([&] { CrsTransformer(fathoms, options); });
  EXPECT_NE(msg.find("unsupported linear unit EPSG:9014"), std::string::npos) << msg;
  EXPECT_NE(msg.find("US survey foot (9003)"), std::string::npos) << msg;
}

TEST(CrsTransformer, OrthometricHeightsThroughEgm96) {
  // NGA's EGM96 test values (file outintpt.dat of the EGM96 distribution): geoid undulation
  // -31.628 m at 38.6281550N 269.7791550E and 15.871 m at 23.6174460S 133.8747120E. PROJ
  // interpolates the 15' grid egm96_15.gtx bilinearly and NGA's values come from their own
  // interpolation; they differ by up to about 6 cm, hence 0.1 m (the undulations are tens of m).
  struct Case {
    double lat, lon, undulation;
  };
  const Case cases[] = {{38.6281550, 269.7791550 - 360.0, -31.628}, {-23.6174460, 133.8747120, 15.871}};
  // EGM96 height as the CRS's own vertical datum (its grid is installed): no fallback warning.
  CrsOptions own;
  own.crsOverride = "EPSG:4326+5773";
  const CrsTransformer t(infoWith(""), own);
  EXPECT_EQ(t.heights(), HeightMode::Orthometric);
  EXPECT_FALSE(anyWarningHas(t, "instead")) << t.description();
  // A geographic CRS read as orthometric: EGM96 fallback, with a warning naming it.
  CrsOptions fallback;
  fallback.crsOverride = "EPSG:4326";
  fallback.heights = HeightMode::Orthometric;
  const CrsTransformer f(infoWith(""), fallback);
  EXPECT_TRUE(anyWarningHas(f, "EGM96"));
  EXPECT_TRUE(anyWarningHas(f, "about 1 m"));
  // NAVD88 (EPSG:5703) needs NOAA's GEOID grids, not installed: PROJ's only path is a ballpark
  // vertical transformation, which must be replaced by EGM96, with a message.
  CrsOptions navd;
  navd.crsOverride = "EPSG:4326+5703";
  const CrsTransformer n(infoWith(""), navd);
  EXPECT_TRUE(anyWarningHas(n, "ballpark")) << n.description();
  EXPECT_TRUE(anyWarningHas(n, "EGM96")) << n.description();
  for (const CrsTransformer* tr : {&t, &f, &n}) {
    for (const Case& c : cases) {
      const double orthometric = 120.0;
      const Geodetic g = ecefToGeodetic(toEcef(*tr, c.lon, c.lat, orthometric));
      EXPECT_NEAR(g.latDeg, c.lat, 1e-9);
      EXPECT_NEAR(g.heightM, orthometric + c.undulation, 0.1) << tr->description();
    }
  }
}

TEST(CrsTransformer, AutoHeightsOnProjectedGridsAreOrthometric) {
  // A projected national grid without a vertical datum: Auto reads z as orthometric (EGM96).
  CrsOptions options;
  options.crsOverride = "EPSG:2154";
  const CrsTransformer t(infoWith(""), options);
  EXPECT_EQ(t.heights(), HeightMode::Orthometric);
  EXPECT_TRUE(anyWarningHas(t, "no vertical datum"));
  // NGF-IGN69 (EPSG:5720) needs IGN's RAF grid, not installed: ballpark replaced by EGM96, so
  // the two give the same heights (the horizontal part is the same Lambert-93).
  CrsOptions compound;
  compound.crsOverride = "EPSG:2154+5720";
  const CrsTransformer c(infoWith(""), compound);
  EXPECT_TRUE(anyWarningHas(c, "ballpark"));
  const Eigen::Vector3d a = toEcef(t, 652000.0, 6862000.0, 35.0);
  const Eigen::Vector3d b = toEcef(c, 652000.0, 6862000.0, 35.0);
  EXPECT_LT((a - b).norm(), 1e-3);
  // And not as ellipsoidal: near Paris the EGM96 undulation is about 44-45 m (NGA EGM96 maps);
  // the orthometric reading must sit 40-50 m above the ellipsoidal one.
  CrsOptions ellipsoidal = options;
  ellipsoidal.heights = HeightMode::Ellipsoidal;
  const Geodetic ge = ecefToGeodetic(toEcef(CrsTransformer(infoWith(""), ellipsoidal), 652000.0, 6862000.0, 35.0));
  const Geodetic go = ecefToGeodetic(a);
  EXPECT_NEAR(ge.latDeg, 48.85, 0.05) << "Lambert-93 (652000, 6862000) is in Paris";
  EXPECT_GT(go.heightM - ge.heightM, 40.0);
  EXPECT_LT(go.heightM - ge.heightM, 50.0);
}

TEST(CrsTransformer, ErrorsNameTheFix) {
  auto msg = inputErrorOf([] { CrsTransformer(infoWith("", ""), CrsOptions{}); });
  EXPECT_NE(msg.find("synthetic.las"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a CRS in the file"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--crs EPSG:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--crs enu:LAT,LON,H"), std::string::npos) << msg;

  CrsOptions unknown;
  unknown.crsOverride = "EPSG:999999";
  msg = inputErrorOf([&] { CrsTransformer(infoWith(""), unknown); });
  EXPECT_NE(msg.find("EPSG:999999"), std::string::npos) << msg;
  EXPECT_NE(msg.find("is not a CRS PROJ knows"), std::string::npos) << msg;

  msg = inputErrorOf([] { CrsTransformer(infoWith("EPSG:123456", "GeoTIFF keys"), CrsOptions{}); });
  EXPECT_NE(msg.find("synthetic.las"), std::string::npos) << msg;
  EXPECT_NE(msg.find("GeoTIFF keys"), std::string::npos) << msg;

  CrsOptions vertical;
  vertical.crsOverride = "EPSG:5703";
  msg = inputErrorOf([&] { CrsTransformer(infoWith(""), vertical); });
  EXPECT_NE(msg.find("vertical CRS"), std::string::npos) << msg;

  // Non-finite points and points outside the projection's domain.
  CrsOptions geo;
  geo.crsOverride = "EPSG:4979";
  const CrsTransformer t(infoWith(""), geo);
  const LidarPoint bad[2] = {{1, 2, 3}, {NAN, 2, 3}};
  Eigen::Vector3d out[2];
  msg = inputErrorOf([&] { t.toEcef(bad, out, 41); });
  EXPECT_NE(msg.find("point record 43"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NaN or infinite"), std::string::npos) << msg;
  const LidarPoint far[1] = {{10.0, 95.0, 0.0}}; // latitude 95
  msg = inputErrorOf([&] { t.toEcef(far, std::span(out, 1)); });
  EXPECT_NE(msg.find("cannot be transformed"), std::string::npos) << msg;
}

TEST(CrsTransformer, ConcurrentCallsAgreeWithASingleThread) {
  CrsOptions options;
  options.crsOverride = "EPSG:2154";
  const CrsTransformer t(infoWith(""), options);
  std::vector<LidarPoint> pts;
  for (int i = 0; i < 20000; ++i) {
    pts.push_back({600000.0 + i, 6800000.0 + 2.0 * i, 10.0 + 0.001 * i});
  }
  std::vector<Eigen::Vector3d> reference(pts.size());
  t.toEcef(pts, reference);
  std::vector<std::vector<Eigen::Vector3d>> results(4, std::vector<Eigen::Vector3d>(pts.size()));
  std::vector<std::thread> threads;
  for (auto& r : results) {
    threads.emplace_back([&] {
      for (int rep = 0; rep < 3; ++rep)
        t.toEcef(pts, r);
    });
  }
  for (auto& th : threads)
    th.join();
  for (const auto& r : results) {
    for (std::size_t i = 0; i < pts.size(); i += 997) {
      EXPECT_EQ(r[i], reference[i]);
    }
  }
}

TEST(CrsTransformer, AutzenHeaderBoundsLandInEugeneOregon) {
  // autzen_class.las covers Autzen Stadium, Eugene, Oregon (the stadium is at 44.0582N,
  // 123.0686W per its published coordinates; PDAL's sample data is named after it). The file's
  // WKT is Oregon Lambert on NAD83(HARN) in international feet, z in feet too. The centre of the
  // header bounds must fall within 0.03 degrees (about 3 km) of the stadium, and the ground
  // (z 406-521 ft) near the Willamette's 120-150 m.
  GNSSRAY_REQUIRE_SHARED("lidar/autzen_class.las");
  auto reader = openPointCloud(test::sharedData() / "lidar/autzen_class.las");
  CrsOptions ellipsoidal;
  ellipsoidal.heights = HeightMode::Ellipsoidal;
  const CrsTransformer t(reader->info(), ellipsoidal);
  const Eigen::Vector3d c = 0.5 * (reader->info().minXyz + reader->info().maxXyz);
  const Geodetic g = ecefToGeodetic(toEcef(t, c.x(), c.y(), c.z()));
  EXPECT_NEAR(g.latDeg, 44.0582, 0.03) << t.description();
  EXPECT_NEAR(g.lonDeg, -123.0686, 0.03) << t.description();
  EXPECT_NEAR(g.heightM, c.z() * kFoot, 1.5) << "ellipsoidal: z in feet, datum shift NAD83(HARN)->WGS84 ~1 m";
  // Auto: projected grid, orthometric through EGM96 (geoid about -21 m in western Oregon).
  const CrsTransformer a(reader->info(), CrsOptions{});
  EXPECT_EQ(a.heights(), HeightMode::Orthometric);
  const Geodetic ga = ecefToGeodetic(toEcef(a, c.x(), c.y(), c.z()));
  EXPECT_LT(ga.heightM - c.z() * kFoot, -15.0);
  EXPECT_GT(ga.heightM - c.z() * kFoot, -28.0);
}

TEST(CrsTransformer, NebraskaWktInUsSurveyFeetMatchesEpsg6880) {
  // file_with_both_wkt_and_geotiff_vlrs.las: the README names EPSG:6880 (NAD83(2011) / Nebraska
  // (ftUS)). The file's ESRI-style WKT must give the same positions as that EPSG code (1 cm).
  GNSSRAY_REQUIRE_SHARED("lidar/file_with_both_wkt_and_geotiff_vlrs.las");
  auto reader = openPointCloud(test::sharedData() / "lidar/file_with_both_wkt_and_geotiff_vlrs.las");
  CrsOptions fromFile;
  fromFile.heights = HeightMode::Ellipsoidal;
  CrsOptions epsg = fromFile;
  epsg.crsOverride = "EPSG:6880";
  const CrsTransformer a(reader->info(), fromFile);
  const CrsTransformer b(reader->info(), epsg);
  const auto pts = readAllPoints(*reader);
  std::vector<Eigen::Vector3d> ea(pts.size()), eb(pts.size());
  a.toEcef(pts, ea);
  b.toEcef(pts, eb);
  double worst = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    worst = std::max(worst, (ea[i] - eb[i]).norm());
  EXPECT_LT(worst, 0.01) << a.description() << "\n" << b.description();
  const Geodetic g = ecefToGeodetic(ea[0]);
  EXPECT_NEAR(g.heightM, pts[0].z * kUsFoot, 2.0) << "z in US survey feet";
  EXPECT_GT(g.latDeg, 40.0);
  EXPECT_LT(g.latDeg, 43.1); // Nebraska: 40N to 43N
  EXPECT_GT(g.lonDeg, -104.1);
  EXPECT_LT(g.lonDeg, -95.3);
}

// A span longer than one chunk (65,536 points) is converted on the TBB workers: every position
// equals the one the point gets on its own (bit for bit: each point is converted alone either
// way), and of two bad records in different chunks the error names the one earlier in the file.
TEST(CrsTransformer, LongSpansInChunksGiveThePointsOwnPositions) {
  CrsOptions options;
  options.crsOverride = "EPSG:32632"; // UTM 32N, Zurich
  options.heights = HeightMode::Ellipsoidal;
  const CrsTransformer t(infoWith(""), options);
  std::vector<LidarPoint> pts;
  for (int n = 0; n < 200000; ++n) {
    pts.push_back({463000.0 + (n % 1000) * 0.37, 5247000.0 + (n / 1000) * 1.9, 400.0 + (n % 97) * 0.5});
  }
  std::vector<Eigen::Vector3d> all(pts.size());
  t.toEcef(pts, all);
  for (std::size_t n = 0; n < pts.size(); n += 997) {
    EXPECT_EQ(toEcef(t, pts[n].x, pts[n].y, pts[n].z), all[n]) << "point " << n;
  }
  EXPECT_EQ(toEcef(t, pts.back().x, pts.back().y, pts.back().z), all.back());
  pts[150000].z = std::nan("");
  pts[70000].x = std::numeric_limits<double>::infinity();
  const std::string message = inputErrorOf([&] { t.toEcef(pts, all, 10); });
  EXPECT_NE(message.find("point record 70011 "), std::string::npos) << message;
}
