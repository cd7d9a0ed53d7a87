// Canopy columns against the point cloud they stand for: a synthetic forest (the `corridor`
// scene, ellipsoidal crowns from 6 m to 20 m on a 4 m grid, half their lattice points kept)
// voxelized from its points, and the same forest as a canopy height raster (per 0.5 m pixel the
// highest foliage point above the ground) filled by canopyLayer from half the height to the top.
// Both maps block the satellites of receivers in the clearing alike: the usable counts (voxel-sum:
// any foliage voxel makes a satellite unusable) differ by at most 2 per estimate (measured: 2,
// also with seeds 2 and 3; 841 usable in all from the cloud, 857 from the raster).
// Why half: a column reaches from crownBase x h to h, while an ellipsoid crown's underside at
// normalised radius s is at c - a sqrt(1 - s^2) under a top of c + a sqrt(1 - s^2) (c 13 m, a
// 7 m): the fraction is 0.3 at the axis, 0.51 at s = 0.8, 0.62 at s = 0.9, about 0.5 weighted by
// the crown's area (with 0.3, the columns' fuller rims block up to 3 more; 0.4: 3 more).
#include "gnssray/elevation/elevation.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raster/geotiff.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

using namespace gnssray;

namespace {

constexpr double kPixelM = 0.5;
constexpr double kExtentM = 80.0; // the scene's forest square, centred on the origin

SceneRequest forest() {
  SceneRequest r;
  r.kind = "corridor";
  r.params = {{"extent", kExtentM},  {"clearing-length", 40.0}, {"crown-base", 6.0},
              {"trunk-radius", 0.0}, {"tree-spacing", 4.0},     {"fill", 0.5}};
  return r;
}

/// The canopy height raster of the forest in its own ENU frame (x east, y north, metres; read
/// back with the CRS enu:LAT,LON,H): per pixel the highest foliage point (the ground is z = 0).
std::filesystem::path writeCanopy(const std::vector<ScenePoint>& points, const test::TempDir& dir) {
  const int n = static_cast<int>(std::ceil(kExtentM / kPixelM)) + 8;
  const double x0 = -0.5 * n * kPixelM;
  std::vector<float> top(static_cast<std::size_t>(n * n), std::numeric_limits<float>::quiet_NaN());
  for (const auto& p : points) {
    if (p.classification != kClassHighVegetation) continue;
    const int c = static_cast<int>(std::floor((p.x - x0) / kPixelM));
    const int r = static_cast<int>(std::floor((-x0 - p.y) / kPixelM)); // row 0 at the north edge
    if (c < 0 || r < 0 || c >= n || r >= n) continue;
    float& v = top[static_cast<std::size_t>(r * n + c)];
    if (std::isnan(v) || p.z > v) v = static_cast<float>(p.z);
  }
  GeoRaster g;
  g.rows = g.cols = n;
  g.originX = x0;
  g.originY = -x0;
  g.pixelX = g.pixelY = kPixelM;
  g.epsg = 4326; // a placeholder: the raster is read with the scene's enu: frame as its CRS
  g.bands.push_back({"canopy_height_m", top});
  const auto path = dir.path() / "canopy.tif";
  writeGeoTiff(path, g);
  return path;
}

std::vector<int> usableCounts(const VoxelMap& map, const Ephemeris& eph, const std::vector<Eigen::Vector3d>& rx,
                              const std::vector<GpsTime>& times) {
  const VoxelRaycaster caster(map);
  const auto model = makeSignalModel("voxel-sum");
  std::vector<int> out;
  for (const auto& t : times) {
    for (const auto& r : rx) {
      std::vector<Eigen::Vector3d> sats;
      for (const auto& v : visibleSatellites(eph, r, t))
        sats.push_back(v.apparentEcef);
      int usable = 0;
      for (const auto& s : predictSignals(caster, *model, r, sats))
        usable += s.signal.usable ? 1 : 0;
      out.push_back(usable);
    }
  }
  return out;
}

} // namespace

TEST(Canopy, ColumnsBlockTheSatellitesTheirPointCloudBlocks) {
  const Geodetic origin = defaultSceneOrigin();
  PointCollector points;
  const SceneSummary summary = generateScene(forest(), points);
  ASSERT_GT(summary.perClass.at(kClassHighVegetation), 100000u);

  // Map A: the cloud voxelized (0.5 m), with the terrain of its ground points.
  const EnuFrame enu(origin);
  const GridFrame grid = sceneGrid(origin, 0.5);
  SceneVoxelizer voxelizer(origin, grid);
  voxelizer.add(points.points());
  TerrainBuilder ground(EnuFrame(ecefToGeodetic(grid.anchorEcef)), 1.0);
  for (const auto& p : points.points()) {
    if (p.classification == kClassGround) ground.add(ecefToGeodetic(enu.toEcef({p.x, p.y, p.z})));
  }
  VoxelMap cloud;
  cloud.frame = grid;
  cloud.layers = voxelizer.build();
  cloud.terrain = ground.build();

  // Map B: the same grid and terrain, foliage from the canopy raster alone.
  ElevationOptions eo;
  eo.crs.crsOverride = enuFrameString(origin);
  const test::TempDir dir;
  const ElevationRaster canopy(writeCanopy(points.points(), dir), RasterValues::HeightAboveGround, eo);
  EXPECT_NEAR(canopy.pixelSizeM(), kPixelM, 1e-6);
  VoxelMap raster;
  raster.frame = grid;
  raster.terrain = cloud.terrain;
  raster.layers = VoxelMap::standardLayers();
  CanopyOptions co;
  co.crownBase = 0.5;
  CanopySummary cs;
  raster.layers.push_back(canopyLayer(canopy, raster.terrain, grid, co, &cs));
  EXPECT_GT(cs.columns, 10000u);
  EXPECT_EQ(cs.withoutGround, 0u);
  // Columns fill whole pixels from 0.3 h: more voxels than the crowns' ellipsoids, same order.
  const auto cloudVoxels = cloud.voxelCount(Layer::Foliage);
  EXPECT_GT(raster.voxelCount(Layer::Foliage), cloudVoxels / 2);
  EXPECT_LT(raster.voxelCount(Layer::Foliage), cloudVoxels * 4);

  // Receivers 1.5 m above the ground in the clearing (40 m x 13 m, on a 5 m x 4 m grid), where the
  // forest around it decides the sky; nominal GPS+Galileo over two hours.
  std::vector<Eigen::Vector3d> rx;
  for (double e = -15.0; e <= 15.0; e += 5.0) {
    for (double n = -4.0; n <= 4.0; n += 4.0)
      rx.push_back(enu.toEcef({e, n, 1.5}));
  }
  const auto eph = loadOrbits({"nominal:GE"});
  const GpsTime t0 = parseIso8601("2026-01-01T12:00:00Z", TimeScale::UTC);
  std::vector<GpsTime> times;
  for (int k = 0; k < 8; ++k)
    times.push_back(t0 + 900.0 * k);
  const auto a = usableCounts(cloud, *eph, rx, times);
  const auto b = usableCounts(raster, *eph, rx, times);
  ASSERT_EQ(a.size(), b.size());
  int worst = 0, sumA = 0, sumB = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, std::abs(a[k] - b[k]));
    sumA += a[k];
    sumB += b[k];
  }
  RecordProperty("usable_cloud", sumA);
  RecordProperty("usable_canopy", sumB);
  RecordProperty("max_usable_difference", worst);
  EXPECT_LE(worst, 2) << "usable counts differ by up to " << worst << " per estimate";
  EXPECT_GT(sumA, 0); // the clearing sees satellites: the comparison is not of two empty skies
}
