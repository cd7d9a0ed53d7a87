// Visibility maps: an open sky gives v_hat = usable = the satellites above the mask at each cell
// (counted independently by visibleSatellites), a wall takes satellites away only on its side,
// cells outside the terrain are nodata, and the raster is a UTM grid of the asked cell size.
#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/time/time.hpp"
#include "gnssray/visibility/visibility_map.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

const Geodetic kOrigin{47.0, 8.0, 400.0};

// 40 m x 40 m of flat terrain at the origin's height (1 m cells), a 0.5 m grid.
VoxelMap flatMap(const Geodetic& origin = kOrigin) {
  VoxelMap m;
  m.frame.voxelSizeM = 0.5;
  m.frame.anchorEcef = geodeticToEcef(origin);
  m.layers = VoxelMap::standardLayers();
  std::vector<TerrainCell> cells;
  for (std::uint32_t r = 0; r < 40; ++r) {
    for (std::uint32_t c = 0; c < 40; ++c) {
      cells.push_back({c, r, 0.0});
    }
  }
  m.terrain = TerrainModel(m.anchorGeodetic(), 1.0, 0, 0, 40, 40, std::move(cells));
  return m;
}

VisibilityMapOptions options() {
  VisibilityMapOptions o;
  o.cellM = 4.0;
  o.times = {parseIso8601("2026-01-01T00:00:00Z", TimeScale::UTC)};
  o.sky.elevationMaskDeg = 10.0;
  o.threads = 2;
  return o;
}

} // namespace

TEST(VisibilityMap, OpenSkyKeepsEverySatelliteAboveTheMask) {
  const VoxelMap map = flatMap();
  const NominalConstellation eph("GE");
  auto model = makeSignalModel("skymap");
  model->attachMap(&map);
  const VisibilityMapOptions o = options();
  const VisibilityMap v = computeVisibilityMap(map, eph, *model, o);
  EXPECT_EQ(v.utmZone, 32);
  EXPECT_EQ(v.raster.epsg, 32632);
  EXPECT_DOUBLE_EQ(v.raster.pixelX, 4.0);
  EXPECT_GE(v.raster.cols, 10); // 40 m at 4 m, plus the snapping and the grid's rotation
  EXPECT_LE(v.raster.cols, 12);
  ASSERT_EQ(v.raster.bands.size(), 3U);
  std::size_t inside = 0, outside = 0;
  for (std::size_t k = 0; k < v.latDeg.size(); ++k) {
    const bool onTerrain = map.terrain.heightAt(v.latDeg[k], v.lonDeg[k]).has_value();
    ASSERT_EQ(onTerrain, !std::isnan(v.raster.bands[0].values[k])) << k;
    if (!onTerrain) {
      ++outside;
      continue;
    }
    ++inside;
    const Geodetic rx{v.latDeg[k], v.lonDeg[k], kOrigin.heightM + o.heightAboveGroundM};
    const auto views = visibleSatellites(eph, geodeticToEcef(rx), o.times[0], o.sky);
    EXPECT_EQ(v.raster.bands[2].values[k], static_cast<float>(views.size())) << k;
    EXPECT_EQ(v.raster.bands[1].values[k], v.raster.bands[2].values[k]) << k; // nothing blocks
    EXPECT_NEAR(v.raster.bands[0].values[k], v.raster.bands[2].values[k], 1e-5) << k;
  }
  EXPECT_EQ(inside, v.cellsInside);
  EXPECT_GT(inside, 60U);
  EXPECT_GT(outside, 0U); // the UTM box of the terrain has corners off it
}

TEST(VisibilityMap, AWallReducesTheSkyBesideIt) {
  VoxelMap map = flatMap();
  // A wall 10 m high along the north edge (north 36-37 m, east 0-40 m).
  const EnuFrame enu(kOrigin);
  VoxelLayerBuilder b;
  for (double e = 0.25; e < 40; e += 0.5) {
    for (double z = 0.25; z < 10; z += 0.5) {
      b.add(map.frame.indexOf(enu.toEcef({e, 36.25, z})));
      b.add(map.frame.indexOf(enu.toEcef({e, 36.75, z})));
    }
  }
  map.layers[0].voxels = b.build();
  const NominalConstellation eph("GE");
  auto model = makeSignalModel("skymap");
  model->attachMap(&map);
  const VisibilityMap v = computeVisibilityMap(map, eph, *model, options());
  double nearWall = 0, farWall = 0;
  int nNear = 0, nFar = 0;
  for (std::size_t k = 0; k < v.latDeg.size(); ++k) {
    if (std::isnan(v.heightM[k])) {
      continue;
    }
    const double north = enu.toEnu(geodeticToEcef({v.latDeg[k], v.lonDeg[k], kOrigin.heightM})).y();
    const double lost = v.raster.bands[2].values[k] - v.raster.bands[0].values[k];
    EXPECT_GE(lost, -1e-5);
    (north > 28 && north < 35 ? nearWall : farWall) += lost;
    (north > 28 && north < 35 ? nNear : nFar) += 1;
  }
  ASSERT_GT(nNear, 0);
  EXPECT_GT(nearWall / nNear, 0.3);                // the wall hides part of the northern sky
  EXPECT_GT(nearWall / nNear, 2 * farWall / nFar); // and less so farther away
}

// The terrain's 40 m cross the equator (its south-west corner 22 m south of it), its centre lies
// south of it: the northern corners must take the southern zone's false northing (+10,000 km),
// so the raster stays 40 m tall (it once took the opposite sign and spanned 20,000 km).
TEST(VisibilityMap, AMapAcrossTheEquatorKeepsItsSize) {
  const VoxelMap map = flatMap({-0.0002, 8.0, 0.0});
  const NominalConstellation eph("GE");
  auto model = makeSignalModel("voxel-sum");
  const VisibilityMap v = computeVisibilityMap(map, eph, *model, options());
  EXPECT_FALSE(v.northernHemisphere);
  EXPECT_EQ(v.raster.epsg, 32732);
  EXPECT_GE(v.raster.rows, 10);
  EXPECT_LE(v.raster.rows, 12);
  EXPECT_GT(v.cellsInside, 60U);
}

// A city model beside the voxels (--mesh): one wall written as OBJ across the terrain, the plane
// north = 20 m (ENU of the origin), east -1000..1000 m, up -10..1000 m. Truth: per cell, the
// satellites whose direction from the receiver meets the wall's rectangle (closed form) are
// blocked, the others usable. A direction within 2 deg of east or west meets the plane more than
// 500 m away, where the receiver's own ENU frame (up to 6e-6 rad from the origin's) could decide
// the edge: those are counted as either. Cells within 0.5 m of the wall are skipped.
TEST(VisibilityMap, ACityModelBlocksTheDirectionsThatMeetIt) {
  const VoxelMap map = flatMap();
  test::TempDir dir;
  MeshOptions mo;
  mo.crs.crsOverride = "enu:" + std::to_string(kOrigin.latDeg) + "," + std::to_string(kOrigin.lonDeg) + "," +
                       std::to_string(kOrigin.heightM);
  const CityMesh mesh = loadMesh(
      dir.write("wall.obj", "v -1000 20 -10\nv 1000 20 -10\nv 1000 20 1000\nv -1000 20 1000\nf 1 2 3 4\n"), mo);
  const MeshScene scene(mesh);
  const NominalConstellation eph("GE");
  auto model = makeSignalModel("voxel-sum");
  VisibilityMapOptions o = options();
  const VisibilityMap open = computeVisibilityMap(map, eph, *model, o);
  o.mesh = &scene;
  const VisibilityMap walled = computeVisibilityMap(map, eph, *model, o);
  const EnuFrame enu(kOrigin);
  std::size_t compared = 0, lost = 0;
  for (std::size_t k = 0; k < walled.latDeg.size(); ++k) {
    if (std::isnan(walled.raster.bands[1].values[k])) {
      continue;
    }
    const Eigen::Vector3d rxEcef = geodeticToEcef({walled.latDeg[k], walled.lonDeg[k], walled.heightM[k]});
    const Eigen::Vector3d rx = enu.toEnu(rxEcef);
    if (std::abs(rx.y() - 20.0) < 0.5) {
      continue;
    }
    int clear = 0, either = 0;
    for (const auto& v : visibleSatellites(eph, rxEcef, o.times[0], o.sky)) {
      const Eigen::Vector3d d = enuUnitVector(v.look.azimuthDeg, v.look.elevationDeg);
      const double t = (20.0 - rx.y()) / d.y();
      const Eigen::Vector3d p = rx + t * d;
      const bool meets = t > 0.0 && std::abs(p.x()) < 1000.0 && p.z() > -10.0 && p.z() < 1000.0;
      const double fromEastWest = std::abs(std::remainder(v.look.azimuthDeg - 90.0, 180.0));
      if (fromEastWest < 2.0) {
        ++either;
      } else if (!meets) {
        ++clear;
      }
    }
    const float usable = walled.raster.bands[1].values[k];
    EXPECT_GE(usable, static_cast<float>(clear)) << k;
    EXPECT_LE(usable, static_cast<float>(clear + either)) << k;
    EXPECT_EQ(walled.raster.bands[2].values[k], open.raster.bands[2].values[k]) << k; // above the mask: unchanged
    lost += open.raster.bands[1].values[k] > usable ? 1 : 0;
    ++compared;
  }
  EXPECT_GT(compared, 60U);
  EXPECT_GT(lost, compared / 2); // the wall takes satellites from most cells
}

TEST(VisibilityMap, RefusesAMapWithoutTerrain) {
  VoxelMap map = flatMap();
  map.terrain = TerrainModel();
  const NominalConstellation eph("G");
  auto model = makeSignalModel("voxel-sum");
  EXPECT_THROW(computeVisibilityMap(map, eph, *model, options()), InputError);
  VisibilityMapOptions none = options();
  none.times.clear();
  EXPECT_THROW(computeVisibilityMap(flatMap(), eph, *model, none), ConfigurationError);
}
