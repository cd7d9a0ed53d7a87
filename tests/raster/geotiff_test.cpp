// The raster module: EPSG codes parsed and named; WGS 84 -> UTM through GDAL's OSR (PROJ) against
// GeographicLib's UTM (Karney's series, an independent implementation; both are exact to well
// below a millimetre, so they must agree to 1 mm); a rotated raster with metadata written, read
// back by gdalinfo -json (geotransform to the digit, size, names, NaN nodata) and gdal_translate
// (every value exactly); a writer destroyed before commit leaves nothing.
#include "gnssray/core/error.hpp"
#include "gnssray/raster/geotiff.hpp"

#include "core/json.hpp"
#include "support/temp_dir.hpp"

#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

using namespace gnssray;

namespace {

bool haveGdalTools() { return std::system("gdalinfo --version > /dev/null 2>&1") == 0; }

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) {
    out.append(buf, n);
  }
  EXPECT_EQ(pclose(p), 0) << cmd;
  return out;
}

} // namespace

TEST(Raster, EpsgCodes) {
  EXPECT_EQ(parseEpsgCode("EPSG:32610"), 32610);
  EXPECT_EQ(parseEpsgCode("epsg:4326"), 4326);
  for (const char* bad : {"32610", "EPSG:", "EPSG:12x", "EPSG:-5", "EPSG:0", "UTM:32610", "EPSG: 4326"}) {
    EXPECT_THROW(parseEpsgCode(bad), ConfigurationError) << bad;
  }
  EXPECT_EQ(crsName(32610), "WGS 84 / UTM zone 10N");
  EXPECT_EQ(crsName(4326), "WGS 84");
  try {
    crsName(999999);
    ADD_FAILURE() << "EPSG:999999 named";
  } catch (const ConfigurationError& e) {
    EXPECT_NE(std::string(e.what()).find("EPSG:999999"), std::string::npos) << e.what();
  }
}

TEST(Raster, ProjectionEqualsGeographicLibUtm) {
  for (const int zone : {18, 10, 56}) {
    // Points up to 2.5 degrees from the central meridian, on both sides of the equator.
    const double cm = -183.0 + 6.0 * zone;
    const std::vector<std::array<double, 2>> pts = {{37.0861, cm - 1.38}, {44.0507, cm + 2.5}, {-33.9, cm - 2.5},
                                                    {0.001, cm},          {-0.001, cm + 0.3},  {60.5, cm + 2.1}};
    for (const bool north : {true, false}) {
      const int epsg = (north ? 32600 : 32700) + zone;
      const auto xy = projectFromWgs84(epsg, pts);
      ASSERT_EQ(xy.size(), pts.size());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        int z = 0;
        bool n = true;
        double x = 0, y = 0;
        GeographicLib::UTMUPS::Forward(pts[k][0], pts[k][1], z, n, x, y, zone);
        if (n != north) {
          y += n ? 10'000'000.0 : -10'000'000.0; // GeographicLib: false northing in the south only
        }
        EXPECT_NEAR(xy[k][0], x, 1e-3) << epsg << " point " << k;
        EXPECT_NEAR(xy[k][1], y, 1e-3) << epsg << " point " << k;
      }
    }
  }
  const std::vector<std::array<double, 2>> pts = {{37.0861, -76.3799}};
  // EPSG:4326 keeps longitude, latitude (the GeoTIFF's axis order).
  const auto ll = projectFromWgs84(4326, pts);
  EXPECT_DOUBLE_EQ(ll[0][0], -76.3799);
  EXPECT_DOUBLE_EQ(ll[0][1], 37.0861);
  EXPECT_THROW(projectFromWgs84(999999, pts), ConfigurationError);
}

TEST(Raster, RotatedRasterReadsBack) {
  if (!haveGdalTools()) {
    GTEST_SKIP() << "gdalinfo / gdal_translate not installed";
  }
  GeoRaster g;
  g.rows = 3;
  g.cols = 4;
  g.originX = 377346.25;
  g.originY = 4105326.5;
  g.pixelX = 4.998399178184627;
  g.pixelY = 4.998399178299588;
  g.xPerRow = -0.07260532989021158;
  g.yPerCol = -0.07260533001972362;
  g.epsg = 32618;
  g.metadata = {{"GNSSRAY_TEST", "a value, with comma"}};
  g.bands = {{"first", {}}, {"second", {}}};
  for (int k = 0; k < 12; ++k) {
    g.bands[0].values.push_back(k == 5 ? std::nanf("") : 0.1F * static_cast<float>(k));
    g.bands[1].values.push_back(-1e6F + static_cast<float>(k));
  }
  const test::TempDir dir;
  const auto tif = dir.path() / "r.tif";
  writeGeoTiff(tif, g);
  const Json info = Json::parse(run("gdalinfo -json '" + tif.string() + "'"));
  EXPECT_EQ(info["size"], Json::array({4, 3}));
  const double want[6] = {g.originX, g.pixelX, g.xPerRow, g.originY, g.yPerCol, -g.pixelY};
  for (int k = 0; k < 6; ++k) {
    // gdalinfo prints 16 significant digits.
    EXPECT_NEAR(info["geoTransform"][k].get<double>(), want[k], 1e-15 * std::abs(want[k])) << k;
  }
  EXPECT_NE(info["coordinateSystem"]["wkt"].get<std::string>().find("ID[\"EPSG\",32618]]"), std::string::npos);
  EXPECT_EQ(info["metadata"][""]["GNSSRAY_TEST"], "a value, with comma");
  ASSERT_EQ(info["bands"].size(), 2u);
  EXPECT_EQ(info["bands"][0]["description"], "first");
  EXPECT_EQ(info["bands"][1]["description"], "second");
  EXPECT_EQ(info["bands"][1]["noDataValue"], "NaN");
  run("gdal_translate -q -of ENVI -co INTERLEAVE=BSQ '" + tif.string() + "' '" + (dir.path() / "r.bin").string() + "'");
  std::ifstream in(dir.path() / "r.bin", std::ios::binary);
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 12; ++k) {
      float v = 0;
      ASSERT_TRUE(in.read(reinterpret_cast<char*>(&v), sizeof v));
      const float expected = g.bands[static_cast<std::size_t>(b)].values[static_cast<std::size_t>(k)];
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(v)) << b << " " << k;
      } else {
        EXPECT_EQ(v, expected) << b << " " << k;
      }
    }
  }
}

TEST(Raster, WriterChecksAndLeavesNothingWithoutCommit) {
  const test::TempDir dir;
  GeoRaster g;
  g.rows = 2;
  g.cols = 3;
  g.epsg = 32618;
  g.bands = {{"b", {}}};
  {
    GeoTiffWriter w(dir.path() / "x.tif", g);
    const std::vector<float> row(3, 1.0F);
    w.writeRows(0, 1, 1, row);
    EXPECT_THROW(w.writeRows(1, 0, 1, row), ConfigurationError); // no band 1
    EXPECT_THROW(w.writeRows(0, 2, 1, row), ConfigurationError); // no row 2
    EXPECT_THROW(w.writeRows(0, 0, 2, row), ConfigurationError); // 3 values for 2 rows
    // The data goes to a temporary file of its own beside x.tif (x.tif.tmp-TAG), not to x.tif.
    std::size_t temporaries = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      temporaries += e.path().filename().string().rfind("x.tif.tmp-", 0) == 0;
    }
    EXPECT_EQ(temporaries, 1u);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.tif"));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  g.bands[0].values.assign(5, 0.0F); // 2 x 3 needs 6
  EXPECT_THROW(writeGeoTiff(dir.path() / "y.tif", g), ConfigurationError);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}
