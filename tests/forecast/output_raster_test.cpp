// The GeoTIFFs of grid forecasts: file names, the CRS chosen (the UTM zone of the grid's centre,
// zones from the UTM definition including the Norway exception), and the pixels of a hand-built
// result read back by GDAL's gdal_translate (band-sequential raw Float32) against closed forms:
// usable = 3 * waypoint + 4 * altitude + epoch, so min, mean and the fractions are known exactly.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/raster/geotiff.hpp"

#include "forecast/output_raster.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <vector>

using namespace gnssray;

namespace {

Plan gridAround(double lat, double lon) { return gridPlan(lat, lon, lat + 0.0002, lon + 0.0002, 10.0); }

std::vector<float> readBands(const std::filesystem::path& tif, const std::filesystem::path& raw) {
  const std::string cmd = "gdal_translate -q -of ENVI -co INTERLEAVE=BSQ '" + tif.string() + "' '" + raw.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << cmd;
    return {};
  }
  std::ifstream in(raw, std::ios::binary);
  std::vector<float> out;
  float v = 0;
  while (in.read(reinterpret_cast<char*>(&v), sizeof v)) {
    out.push_back(v);
  }
  return out;
}

} // namespace

TEST(ForecastRasters, NamesPerAltitude) {
  EXPECT_EQ(forecastRasterNames({0.0, 10.0, 2.5, -5.0, 12.25}, false),
            (std::vector<std::string>{"summary_0m.tif", "summary_10m.tif", "summary_2.5m.tif", "summary_-5m.tif",
                                      "summary_12.25m.tif"}));
  EXPECT_EQ(forecastRasterNames({1.0}, true), (std::vector<std::string>{"summary_1m.tif", "usable_1m.tif"}));
  EXPECT_THROW(forecastRasterNames({1.001, 1.004}, false), ConfigurationError);
}

TEST(ForecastRasters, CrsIsTheUtmZoneOfTheGridCentre) {
  const RasterOptions utm;
  EXPECT_EQ(forecastRasterEpsg(gridAround(37.0, -76.38), utm), 32618);               // zone 18: -78 to -72
  EXPECT_EQ(forecastRasterEpsg(gridAround(-33.9, 151.2), utm), 32756);               // Sydney, south
  EXPECT_EQ(forecastRasterEpsg(gridAround(60.0, 5.0), utm), 32632);                  // Norway: zone 32 widened
  EXPECT_EQ(forecastRasterEpsg(gridAround(44.05, -123.07), utm), 32610);             // Autzen
  EXPECT_THROW(forecastRasterEpsg(gridAround(85.0, 10.0), utm), ConfigurationError); // UPS
  RasterOptions mercator;
  mercator.epsg = 3857;
  EXPECT_EQ(forecastRasterEpsg(gridAround(37.0, -76.38), mercator), 3857);
  RasterOptions unknown;
  unknown.epsg = 999999;
  try {
    forecastRasterEpsg(gridAround(37.0, -76.38), unknown);
    ADD_FAILURE() << "EPSG:999999 accepted";
  } catch (const ConfigurationError& e) {
    EXPECT_NE(std::string(e.what()).find("EPSG:999999"), std::string::npos) << e.what();
  }
  Plan path;
  path.waypoints = {{"A", 37.0, -76.0, std::nullopt}};
  EXPECT_THROW(forecastRasterEpsg(path, utm), ConfigurationError);
}

/// A hand-built result on a 2 x 3 grid: usable = 3 * waypoint + 4 * altitude + epoch, HDOP 20 /
/// usable; the footprint leaves out the grid's northern row (waypoints 4 and 5).
static ForecastResult closedFormGridResult() {
  ForecastResult r;
  r.plan = gridAround(37.0, -76.38); // 10 m spacing over about 22 x 18 m: 2 columns, 3 rows
  r.altitudesM = {0.0, 20.0};
  for (int t = 0; t < 4; ++t) {
    r.times.push_back(parseIso8601("2021-04-28T19:00:00Z") + 600.0 * t);
  }
  r.sky.systems = "G";
  r.availability = {5, 4.0}; // 5 usable; HDOP < 4 (20 / usable < 4: 6 usable and more)
  const std::size_t nW = r.plan.waypoints.size();
  for (std::size_t w = 0; w < nW; ++w) {
    for (std::size_t a = 0; a < 2; ++a) {
      r.heightsM.push_back(r.altitudesM[a]);
      for (std::size_t t = 0; t < 4; ++t) {
        Estimate e;
        e.usable = static_cast<std::uint16_t>(3 * w + 4 * a + t);
        e.hdop = e.usable >= 4 ? static_cast<float>(20.0 / e.usable) : std::numeric_limits<float>::quiet_NaN();
        r.estimates.push_back(e);
      }
    }
  }
  // The footprint leaves out the grid's northern row (waypoints 4 and 5).
  const double north = 0.5 * (r.plan.waypoints[2].latDeg + r.plan.waypoints[4].latDeg);
  r.footprintLatLon = {{36.9, -76.5}, {north, -76.5}, {north, -76.2}, {36.9, -76.2}};
  return r;
}

TEST(ForecastRasters, PixelsEqualClosedForms) {
  if (std::system("gdal_translate --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gdal_translate not installed";
  }
  const ForecastResult r = closedFormGridResult();
  const int cols = r.plan.gridColumns, rows = r.plan.gridRows;
  ASSERT_EQ(cols, 2);
  ASSERT_EQ(rows, 3);
  const std::size_t nW = r.plan.waypoints.size();
  RasterOptions options;
  options.epochs = true;
  const test::TempDir dir;
  writeForecastOutputs(r, dir.path(), options);
  const std::size_t px = nW;
  for (std::size_t a = 0; a < 2; ++a) {
    const std::string alt = a == 0 ? "0" : "20";
    const auto summary = readBands(dir.path() / ("summary_" + alt + "m.tif"), dir.path() / "s.bin");
    const auto epochs = readBands(dir.path() / ("usable_" + alt + "m.tif"), dir.path() / "e.bin");
    ASSERT_EQ(summary.size(), 4 * px);
    ASSERT_EQ(epochs.size(), 4 * px);
    for (std::size_t w = 0; w < nW; ++w) {
      const std::size_t row = static_cast<std::size_t>(rows) - 1 - w / static_cast<std::size_t>(cols);
      const std::size_t k = row * static_cast<std::size_t>(cols) + w % static_cast<std::size_t>(cols);
      const double u0 = static_cast<double>(3 * w + 4 * a); // usable at epoch 0; epochs add 0..3
      if (w >= 4) {
        for (std::size_t b = 0; b < 4; ++b) {
          EXPECT_TRUE(std::isnan(summary[b * px + k]) && std::isnan(epochs[b * px + k])) << w << " band " << b;
        }
        continue;
      }
      // Epochs with at least 5 usable, and with HDOP = 20 / usable below 4 (6 usable and more).
      int atLeast5 = 0, hdopOk = 0;
      for (int t = 0; t < 4; ++t) {
        atLeast5 += u0 + t >= 5 ? 1 : 0;
        hdopOk += u0 + t >= 6 ? 1 : 0;
        EXPECT_EQ(epochs[static_cast<std::size_t>(t) * px + k], static_cast<float>(u0 + t)) << w << " epoch " << t;
      }
      EXPECT_EQ(summary[k], static_cast<float>(u0)) << w;
      EXPECT_EQ(summary[px + k], static_cast<float>(u0 + 1.5)) << w;
      EXPECT_EQ(summary[2 * px + k], static_cast<float>(atLeast5 / 4.0)) << w;
      EXPECT_EQ(summary[3 * px + k], static_cast<float>(hdopOk / 4.0)) << w;
    }
  }
}

// A later forecast into the same folder removes the outputs of an earlier one that it does not
// rewrite (rasters of other altitudes, usable_*.tif without epochs, every raster after a plan that
// is no grid), and nothing else: not a GeoTIFF of the same name that no forecast wrote (its GDAL
// metadata lacks the forecast's GNSSRAY_CONTENT item), not a text file of such a name that holds
// the item's text, not a folder of such a name, not other names. The truth is the list of names
// each run leaves, written out by hand.
TEST(ForecastOutputs, LaterRunRemovesOnlyTheStaleOutputsOfAnEarlierOne) {
  const test::TempDir dir;
  const auto files = [&] {
    std::vector<std::string> out;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      out.push_back(entry.path().filename().string() + (entry.is_directory() ? "/" : ""));
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  const std::vector<std::string> documents = {"forecast.csv", "forecast.geojson", "forecast.html", "forecast.kml",
                                              "summary.csv"};
  ForecastResult r = closedFormGridResult();
  RasterOptions epochs;
  epochs.epochs = true;
  EXPECT_TRUE(writeForecastOutputs(r, dir.path(), epochs).removedStale.empty());
  EXPECT_TRUE(isForecastRaster(dir.path() / "summary_0m.tif"));
  EXPECT_TRUE(isForecastRaster(dir.path() / "usable_20m.tif"));
  // Files of others with names a forecast could write: a GeoTIFF of another program, text, a folder.
  GeoRaster other;
  other.rows = other.cols = 2;
  other.bands = {{"height", {1.0F, 2.0F, 3.0F, 4.0F}}};
  other.metadata = {{"GNSSRAY_ALTITUDE_M", "5.00"}, {"SOURCE", "another program"}};
  writeGeoTiff(dir.path() / "summary_5m.tif", other);
  EXPECT_FALSE(isForecastRaster(dir.path() / "summary_5m.tif"));
  writeFileAtomic(dir.path() / "usable_7m.tif",
                  "<Item name=\"GNSSRAY_CONTENT\">usable satellites per grid point, one band per epoch (UTC)</Item>");
  EXPECT_FALSE(isForecastRaster(dir.path() / "usable_7m.tif"));
  std::filesystem::create_directory(dir.path() / "summary_9m.tif");
  std::filesystem::copy_file(dir.path() / "summary_0m.tif", dir.path() / "summary_0m.tif.bak");
  writeFileAtomic(dir.path() / "notes.txt", "mine");
  const std::vector<std::string> others = {"notes.txt", "summary_0m.tif.bak", "summary_5m.tif", "summary_9m.tif/",
                                           "usable_7m.tif"};
  const auto with = [&](std::vector<std::string> names) {
    names.insert(names.end(), documents.begin(), documents.end());
    names.insert(names.end(), others.begin(), others.end());
    std::sort(names.begin(), names.end());
    return names;
  };
  ASSERT_EQ(files(), with({"summary_0m.tif", "summary_20m.tif", "usable_0m.tif", "usable_20m.tif"}));

  // The same grid at 0 m and 35 m without epochs: 20 m and the usable rasters are stale.
  r.altitudesM = {0.0, 35.0};
  EXPECT_EQ(writeForecastOutputs(r, dir.path()).removedStale,
            (std::vector<std::string>{"summary_20m.tif", "usable_0m.tif", "usable_20m.tif"}));
  EXPECT_EQ(files(), with({"summary_0m.tif", "summary_35m.tif"}));

  // The same points as a plan, not a grid: no raster, so every raster of the grid is stale.
  r.plan.gridColumns = r.plan.gridRows = 0;
  EXPECT_EQ(writeForecastOutputs(r, dir.path()).removedStale,
            (std::vector<std::string>{"summary_0m.tif", "summary_35m.tif"}));
  EXPECT_EQ(files(), with({}));
  EXPECT_TRUE(writeForecastOutputs(r, dir.path()).removedStale.empty());
}
