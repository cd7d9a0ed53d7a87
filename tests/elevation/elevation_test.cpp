// Elevation rasters against closed forms: a DEM of a plane written through GDAL in UTM, sampled
// at positions projected by GDAL's own OSR (an independent transformation); its terrain model;
// the geoid between orthometric and ellipsoidal readings; nodata and the extent.
#include "gnssray/core/error.hpp"
#include "gnssray/elevation/elevation.hpp"
#include "gnssray/geodesy/geoid.hpp"
#include "gnssray/raster/geotiff.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace gnssray;

namespace {

// UTM zone 32N near Zurich: 100 x 80 pixels of 2 m, z = 400 + 0.05 dx - 0.02 dy at pixel centres.
constexpr int kEpsg = 32632;
constexpr double kX0 = 465000.0, kY0 = 5247000.0, kPixel = 2.0;
constexpr int kCols = 100, kRows = 80;

double plane(double x, double y) { return 400.0 + 0.05 * (x - kX0) - 0.02 * (y - kY0); }

std::filesystem::path writePlaneDem(const test::TempDir& dir, bool holes) {
  GeoRaster g;
  g.rows = kRows;
  g.cols = kCols;
  g.originX = kX0;
  g.originY = kY0 + kRows * kPixel; // the top-left corner (row 0 is the north edge)
  g.pixelX = g.pixelY = kPixel;
  g.epsg = kEpsg;
  RasterBand b{"height", std::vector<float>(static_cast<std::size_t>(kRows * kCols))};
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const double x = kX0 + (c + 0.5) * kPixel, y = g.originY - (r + 0.5) * kPixel;
      const bool hole = holes && r >= 30 && r < 34 && c >= 40 && c < 44;
      b.values[static_cast<std::size_t>(r * kCols + c)] = hole ? std::nanf("") : static_cast<float>(plane(x, y));
    }
  }
  g.bands.push_back(std::move(b));
  const auto path = dir.path() / "plane_dem.tif";
  writeGeoTiff(path, g);
  return path;
}

/// The latitude/longitude of UTM (x, y): GDAL's forward projection inverted by Newton steps
/// (GDAL only goes from WGS 84 to UTM here), from a start near Zurich.
std::array<double, 2> latLonOf(double x, double y) {
  double lat = 47.37, lon = 8.54;
  for (int it = 0; it < 6; ++it) {
    const std::array<double, 2> q[] = {{lat, lon}, {lat + 1e-5, lon}, {lat, lon + 1e-5}};
    const auto p = projectFromWgs84(kEpsg, q);
    const double a = (p[1][0] - p[0][0]) / 1e-5, b = (p[2][0] - p[0][0]) / 1e-5;
    const double c = (p[1][1] - p[0][1]) / 1e-5, d = (p[2][1] - p[0][1]) / 1e-5;
    const double ex = x - p[0][0], ey = y - p[0][1], det = a * d - b * c;
    lat += (ex * d - ey * b) / det;
    lon += (ey * a - ex * c) / det;
  }
  return {lat, lon};
}

/// Positions inside the DEM, away from its outer half pixel.
struct Probe {
  double lat, lon, x, y;
};
std::vector<Probe> probes(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(kX0 + 2.0, kX0 + kCols * kPixel - 2.0),
      uy(kY0 + 2.0, kY0 + kRows * kPixel - 2.0);
  std::vector<Probe> out;
  for (int k = 0; k < n; ++k) {
    const double x = ux(rng), y = uy(rng);
    const auto ll = latLonOf(x, y);
    out.push_back({ll[0], ll[1], x, y});
  }
  return out;
}

ElevationOptions ellipsoidal() {
  ElevationOptions o;
  o.crs.heights = HeightMode::Ellipsoidal;
  return o;
}

} // namespace

// A plane sampled bilinearly is the plane: 1 mm (float storage of 400 m heights is 0.03 mm;
// the rest is the position, projected by GDAL to well under 1 mm).
TEST(ElevationRaster, PlaneDemSampledAtGdalProjectedPositions) {
  const test::TempDir dir;
  const auto path = writePlaneDem(dir, false);
  const ElevationRaster dem(path, RasterValues::Elevation, ellipsoidal());
  EXPECT_NEAR(dem.pixelSizeM(), kPixel, 0.01); // UTM scale near the central meridian
  for (const auto& p : probes(200, 1)) {
    const auto h = dem.sample(p.lat, p.lon);
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(*h, plane(p.x, p.y), 1e-3);
  }
  EXPECT_FALSE(dem.sample(47.0, 8.0).has_value()); // kilometres outside
}

// Orthometric reading (the CRS has no vertical datum: EGM96, with the lidar reader's warning)
// adds the EGM96 undulation, which the geodesy module's own grid gives independently (its
// bilinear interpolation against PROJ's: agreement to 1 cm).
TEST(ElevationRaster, OrthometricAddsTheGeoid) {
  const test::TempDir dir;
  const auto path = writePlaneDem(dir, false);
  ElevationOptions o;
  o.crs.heights = HeightMode::Orthometric;
  const ElevationRaster dem(path, RasterValues::Elevation, o);
  ASSERT_FALSE(dem.warnings().empty());
  for (const auto& p : probes(20, 2)) {
    const auto h = dem.sample(p.lat, p.lon);
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(*h, plane(p.x, p.y) + GeoidGrid::egm96().undulationM(p.lat, p.lon), 0.01);
  }
}

// Nodata: a block of 4 x 4 missing pixels has no value at its middle; beside it the valid
// neighbours are renormalised (within a pixel's slope of the plane: 0.05 x 2 m).
TEST(ElevationRaster, NodataIsLeftOut) {
  const test::TempDir dir;
  const auto path = writePlaneDem(dir, true);
  const ElevationRaster dem(path, RasterValues::Elevation, ellipsoidal());
  // Pixel columns 40-43, rows 30-33: the middle is at column 42, row 32 (pixel corners).
  const double x = kX0 + 42.0 * kPixel, y = kY0 + kRows * kPixel - 32.0 * kPixel;
  auto ll = latLonOf(x, y);
  EXPECT_FALSE(dem.sample(ll[0], ll[1]).has_value());
  ll = latLonOf(x - 2.9 * kPixel, y); // half a pixel out of the hole: two valid neighbours
  const auto h = dem.sample(ll[0], ll[1]);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, plane(x - 2.9 * kPixel, y), 0.05 * kPixel);
}

// The DEM as a terrain model: its cells at the DEM's values, queries bilinear again: the plane to
// 2 mm (two exact interpolations of a plane; UTM to the local frame is affine to 1e-7 here).
TEST(ElevationRaster, TerrainFromDemIsThePlane) {
  const test::TempDir dir;
  const auto path = writePlaneDem(dir, false);
  const ElevationRaster dem(path, RasterValues::Elevation, ellipsoidal());
  const Geodetic origin{47.37, 8.54, 350.0};
  const TerrainModel terrain = terrainFromDem(dem, origin, 2.0, dem.bounds());
  for (const auto& p : probes(200, 4)) {
    const auto t = terrain.heightAt(p.lat, p.lon);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR(t->heightM, plane(p.x, p.y), 2e-3);
  }
  EXPECT_THROW(terrainFromDem(dem, origin, 0.01, dem.bounds()), ConfigurationError);
}

TEST(ElevationRaster, ErrorsNameTheFile) {
  const test::TempDir dir;
  const auto path = dir.write("not_a_raster.tif", "not a raster");
  try {
    ElevationRaster bad(path, RasterValues::Elevation);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  const auto dem = writePlaneDem(dir, false);
  ElevationOptions far = ellipsoidal();
  far.region = LatLonBox{10.0, 10.0, 10.1, 10.1};
  EXPECT_THROW(ElevationRaster(dem, RasterValues::Elevation, far), InputError);
}
