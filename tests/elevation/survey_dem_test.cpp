// A DEM written from a survey's own ground points gives the same AGL altitudes as the terrain
// the survey builds itself: fusa.laz (EPSG:32754, orthometric heights read through EGM96 in both
// paths) voxelized as `gnssray voxelize` would, against a 1 m UTM GeoTIFF of the mean height of
// its ground points (written here), read with --dem; on the open ground (cells whose 5 x 5
// neighbourhood holds ground points only) the AGL heights agree within 0.2 m.
#include "gnssray/core/error.hpp"
#include "gnssray/elevation/elevation.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/raster/geotiff.hpp"
#include "gnssray/voxel/build_map.hpp"

#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

using namespace gnssray;

namespace {

constexpr double kCellM = 1.0;

struct Grid {
  double x0 = 0, y0 = 0;
  int cols = 0, rows = 0;
  std::map<std::pair<int, int>, std::pair<double, int>> ground; ///< (col, row) -> sum of z, count
  std::set<std::pair<int, int>> other;                          ///< cells with non-ground points
};

Grid gridOf(const std::vector<LidarPoint>& pts) {
  Grid g;
  double x1 = -1e300, y1 = -1e300;
  g.x0 = g.y0 = 1e300;
  for (const auto& p : pts) {
    g.x0 = std::min(g.x0, p.x);
    g.y0 = std::min(g.y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  g.x0 = std::floor(g.x0);
  g.y0 = std::floor(g.y0);
  g.cols = static_cast<int>(std::floor(x1 - g.x0)) + 1;
  g.rows = static_cast<int>(std::floor(y1 - g.y0)) + 1;
  for (const auto& p : pts) {
    const std::pair<int, int> cell{static_cast<int>(std::floor(p.x - g.x0)), static_cast<int>(std::floor(p.y - g.y0))};
    if (p.classification == 2) {
      auto& s = g.ground[cell];
      s.first += p.z;
      ++s.second;
    } else {
      g.other.insert(cell);
    }
  }
  return g;
}

} // namespace

TEST(SurveyDem, AglAltitudesMatchTheLidarTerrainOnOpenGround) {
  GNSSRAY_REQUIRE_SHARED("lidar/fusa.laz");
  const auto laz = test::sharedData() / "lidar/fusa.laz";
  auto reader = openPointCloud(laz);
  const auto pts = readAllPoints(*reader);
  const Grid g = gridOf(pts);

  GeoRaster dem;
  dem.rows = g.rows;
  dem.cols = g.cols;
  dem.originX = g.x0;
  dem.originY = g.y0 + g.rows * kCellM;
  dem.pixelX = dem.pixelY = kCellM;
  dem.epsg = 32754;
  RasterBand band{"ground_m", std::vector<float>(static_cast<std::size_t>(g.rows * g.cols), std::nanf(""))};
  for (const auto& [cell, s] : g.ground) {
    const int row = g.rows - 1 - cell.second;
    band.values[static_cast<std::size_t>(row * g.cols + cell.first)] = static_cast<float>(s.first / s.second);
  }
  dem.bands.push_back(std::move(band));
  const test::TempDir dir;
  const auto demPath = dir.path() / "fusa_dem.tif";
  writeGeoTiff(demPath, dem);

  BuildOptions bo;
  bo.threads = 2;
  BuildResult built = buildMap({openLidarSource(laz, SourceRole::Classified, {})}, bo);
  VoxelMap& lidar = built.map;
  ASSERT_FALSE(lidar.terrain.empty());
  const ElevationRaster raster(demPath, RasterValues::Elevation);
  VoxelMap withDem = lidar;
  withDem.terrain = terrainFromDem(raster, lidar.anchorGeodetic(), kCellM, raster.bounds());

  // Open ground: the cell and its 5 x 5 neighbourhood hold ground points and nothing else.
  const CrsTransformer crs(reader->info(), {});
  std::vector<LidarPoint> centres;
  for (const auto& [cell, s] : g.ground) {
    bool open = true;
    for (int dx = -2; dx <= 2 && open; ++dx) {
      for (int dy = -2; dy <= 2 && open; ++dy) {
        const std::pair<int, int> q{cell.first + dx, cell.second + dy};
        open = g.ground.count(q) > 0 && g.other.count(q) == 0;
      }
    }
    if (open) centres.push_back({g.x0 + cell.first + 0.5, g.y0 + cell.second + 0.5, 0.0});
  }
  ASSERT_GT(centres.size(), 1000u);
  std::vector<Eigen::Vector3d> ecef(centres.size());
  crs.toEcef(centres, ecef);
  double worst = 0.0;
  std::size_t compared = 0;
  for (const auto& e : ecef) {
    const Geodetic at = ecefToGeodetic(e);
    const Waypoint wp{"p", at.latDeg, at.lonDeg, std::nullopt};
    double a = 0.0, b = 0.0;
    try {
      a = resolveHeight(wp, 10.0, AltitudeMode::Agl, &lidar);
      b = resolveHeight(wp, 10.0, AltitudeMode::Agl, &withDem);
    } catch (const InputError&) {
      continue; // outside one terrain's extent (the lidar terrain's is its measured box)
    }
    worst = std::max(worst, std::abs(a - b));
    ++compared;
  }
  RecordProperty("open_ground_cells", static_cast<int>(compared));
  RecordProperty("max_agl_difference_mm", static_cast<int>(std::lround(worst * 1000.0)));
  EXPECT_GT(compared, centres.size() * 9 / 10);
  EXPECT_LT(worst, 0.2) << "largest AGL difference " << worst << " m over " << compared << " open-ground cells";
}
