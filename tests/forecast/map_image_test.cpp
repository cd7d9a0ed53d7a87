// The top-down map raster against scenes whose answer is known by construction: a building of
// known height and a tree crown of known top on a sloping terrain plane.

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/map_image.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace gnssray;

namespace {

constexpr double kSlope = 0.1; // terrain: 0.1 m up per metre east

struct Box {
  double e0, e1, n0, n1, up0, up1; // ENU (m) above the terrain plane: up is height above ground
  bool contains(const Eigen::Vector3d& p) const {
    const double ground = kSlope * p.x();
    return p.x() >= e0 && p.x() <= e1 && p.y() >= n0 && p.y() <= n1 && p.z() - ground >= up0 && p.z() - ground <= up1;
  }
};

// Every voxel whose centre lies in the box (tested one by one over the index box of its corners).
VoxelLayer fill(const GridFrame& frame, const EnuFrame& enu, const Box& box) {
  VoxelIndex lo{kMaxVoxelIndex, kMaxVoxelIndex, kMaxVoxelIndex}, hi{-kMaxVoxelIndex, -kMaxVoxelIndex, -kMaxVoxelIndex};
  for (double e : {box.e0, box.e1}) {
    for (double n : {box.n0, box.n1}) {
      for (double u : {box.up0 + kSlope * e, box.up1 + kSlope * e}) {
        const VoxelIndex v = frame.indexOf(enu.toEcef({e, n, u}));
        lo = {std::min(lo.i, v.i - 1), std::min(lo.j, v.j - 1), std::min(lo.k, v.k - 1)};
        hi = {std::max(hi.i, v.i + 1), std::max(hi.j, v.j + 1), std::max(hi.k, v.k + 1)};
      }
    }
  }
  VoxelLayerBuilder b;
  for (int i = lo.i; i <= hi.i; ++i) {
    for (int j = lo.j; j <= hi.j; ++j) {
      for (int k = lo.k; k <= hi.k; ++k) {
        if (box.contains(enu.toEnu(frame.centerEcef({i, j, k})))) {
          b.add({i, j, k});
        }
      }
    }
  }
  return b.build();
}

struct Scene {
  VoxelMap map;
  Box building{5, 15, -5, 5, 0, 12}; // a 10 m x 10 m building 12 m tall
  Box crown{-15, -7, -4, 4, 4, 20};  // a tree crown from 4 m to 20 m above the ground
};

Scene scene() {
  Scene s;
  s.map.frame.anchorEcef = {1184000.0, -4957000.0, 3817000.0}; // near 37 N, 76.6 W
  s.map.frame.voxelSizeM = 0.5;
  const Geodetic origin = ecefToGeodetic(s.map.frame.anchorEcef);
  const std::uint32_t n = 60;
  std::vector<float> heights(n * n);
  for (std::uint32_t r = 0; r < n; ++r) {
    for (std::uint32_t c = 0; c < n; ++c) {
      heights[r * n + c] = static_cast<float>(kSlope * (-30.0 + c + 0.5)); // at the cell centre
    }
  }
  s.map.terrain = TerrainModel(origin, 1.0, -30, -30, n, n, heights, std::vector<std::uint8_t>(n * n, 1));
  const EnuFrame enu(origin);
  s.map.layers = VoxelMap::standardLayers(fill(s.map.frame, enu, s.building), fill(s.map.frame, enu, s.crown));
  return s;
}

// Pixels wholly inside the box shrunk by `inset`, and pixels wholly outside it grown by 0.25 m.
void forPixels(const MapRaster& r, const Box& b, double inset,
               const std::function<void(std::size_t, bool inside, bool outside)>& fn) {
  for (std::uint32_t row = 0; row < r.height; ++row) {
    for (std::uint32_t col = 0; col < r.width; ++col) {
      const double w = r.westM + col * r.pixelSizeM, e = w + r.pixelSizeM;
      const double nn = r.northM - row * r.pixelSizeM, s = nn - r.pixelSizeM;
      const bool inside = w >= b.e0 + inset && e <= b.e1 - inset && s >= b.n0 + inset && nn <= b.n1 - inset;
      // A voxel also marks pixel centres within half its edge (0.25 m) of its centre.
      const bool outside = e < b.e0 - 0.25 || w > b.e1 + 0.25 || nn < b.n0 - 0.25 || s > b.n1 + 0.25;
      fn(r.index(col, row), inside, outside);
    }
  }
}

void checkHeights(const Scene& s, const MapRaster& r, double tol) {
  std::size_t inB = 0, inC = 0;
  forPixels(r, s.building, 0.5, [&](std::size_t i, bool inside, bool outside) {
    if (inside) {
      ++inB;
      EXPECT_NEAR(r.buildingM[i], 12.0, tol) << "pixel " << i;
    } else if (outside) {
      EXPECT_TRUE(std::isnan(r.buildingM[i])) << "building outside its footprint at pixel " << i;
    }
  });
  forPixels(r, s.crown, 0.5, [&](std::size_t i, bool inside, bool outside) {
    if (inside) {
      ++inC;
      EXPECT_NEAR(r.canopyM[i], 20.0, tol) << "pixel " << i;
    } else if (outside) {
      EXPECT_TRUE(std::isnan(r.canopyM[i])) << "canopy outside the crown at pixel " << i;
    }
  });
  const auto across = [&](double m) { return static_cast<std::size_t>(std::lround(m / r.pixelSizeM)); };
  EXPECT_EQ(inB, across(9) * across(9)); // (10 m - 2 x 0.5 m) each way
  EXPECT_EQ(inC, across(7) * across(7));
}

} // namespace

TEST(MapRaster, BuildingAndCanopyHeightsAboveTheTerrainAtTheirPixels) {
  const Scene s = scene();
  const MapRaster r = rasterizeMap(s.map, {0.5, 2048});
  ASSERT_GT(r.width, 100U); // the 60 m terrain at 0.5 m
  EXPECT_DOUBLE_EQ(r.pixelSizeM, 0.5);
  // The highest voxel centre in a pixel lies within one voxel's vertical extent (0.5 m times
  // the sum of |up| components, at most 0.87 m) below the box top, and its top half that above
  // the centre: so the raster is within 0.9 m of the true height.
  checkHeights(s, r, 0.9);
  // The terrain under a pixel centre is the plane (bilinear interpolation reproduces it).
  const auto [c, row] = r.pixelOf(-20.2, 10.3);
  ASSERT_GE(c, 0);
  const double east = r.westM + (c + 0.5) * r.pixelSizeM;
  EXPECT_NEAR(r.terrainM[r.index(c, row)], kSlope * east, 1e-4);
}

// Pixels smaller than the voxels: a voxel marks every pixel centre under it, so the building
// and the crown still show without gaps (a voxel's centre alone would leave three pixels in four
// empty at 0.25 m).
TEST(MapRaster, PixelsSmallerThanVoxelsLeaveNoGaps) {
  const Scene s = scene();
  const MapRaster r = rasterizeMap(s.map, {0.25, 2048});
  EXPECT_DOUBLE_EQ(r.pixelSizeM, 0.25);
  // The voxel covering a small pixel need not be the top of the column (only voxels whose centres
  // lie within 0.25 m of the pixel centre count): two voxel diagonals, 1.75 m, bound it here (the
  // worst pixel measured 1.38 m low). The point of this test is coverage: every inside pixel set.
  checkHeights(s, r, 1.75);
}

TEST(MapRaster, CapsTheLongSideByGrowingThePixel) {
  const Scene s = scene();
  const MapRaster r = rasterizeMap(s.map, {0.1, 100});
  EXPECT_LE(std::max(r.width, r.height), 100U);
  EXPECT_GE(r.pixelSizeM, 60.0 / 100);
  EXPECT_THROW(rasterizeMap(s.map, {0.0, 100}), ConfigurationError);
  EXPECT_THROW(rasterizeMap(s.map, {0.5, 4}), ConfigurationError);
  EXPECT_EQ(rasterizeMap(VoxelMap{}).width, 0U);
}

TEST(MapImage, PngWithRampColoursAndCorners) {
  const Scene s = scene();
  const MapRaster r = rasterizeMap(s.map);
  const MapImage img = renderMapImage(r);
  ASSERT_GT(img.png.size(), 8U);
  EXPECT_EQ(img.png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // Ramps end at the next multiple of 5 m at or above the highest value.
  float highest = 0;
  for (float h : r.canopyM) {
    highest = std::isnan(h) ? highest : std::max(highest, h);
  }
  EXPECT_EQ(img.building.maxM, 15.0); // 12 m (+- 0.9) rounds up to 15 m
  EXPECT_EQ(img.canopy.maxM, std::ceil(highest / 5.0) * 5.0);
  const double top_m = img.canopy.maxM;
  const auto top = img.canopy.at(top_m + 1), bottom = img.canopy.at(-3.0), mid = img.canopy.at(top_m / 2);
  EXPECT_EQ(top, (std::array<std::uint8_t, 3>{0x00, 0x45, 0x29}));
  EXPECT_EQ(bottom, (std::array<std::uint8_t, 3>{0xd9, 0xf0, 0xa3}));
  EXPECT_EQ(mid, (std::array<std::uint8_t, 3>{0x41, 0xab, 0x5d}));
  // The north-west corner is the raster's west/north edge in the ENU frame.
  const EnuFrame enu(r.origin);
  const Eigen::Vector3d nw =
      enu.toEnu(geodeticToEcef({img.cornersLatLon[0].first, img.cornersLatLon[0].second, r.origin.heightM}));
  EXPECT_NEAR(nw.x(), r.westM, 1e-3);
  EXPECT_NEAR(nw.y(), r.northM, 1e-3);
}

TEST(MapImage, EmbeddedInThePageWithItsGeoreferencing) {
  const Scene s = scene();
  ForecastResult r;
  r.plan.waypoints = {{"A", 37.0, -76.6, std::nullopt}};
  r.altitudesM = {0};
  r.heightsM = {0};
  r.mapImage = renderMapImage(rasterizeMap(s.map));
  const std::string page = forecastHtml(r);
  EXPECT_NE(page.find("\"png\":\"data:image/png;base64," + base64(r.mapImage->png) + "\""), std::string::npos);
  EXPECT_NE(page.find("\"pixel_m\":0.5"), std::string::npos);
  EXPECT_NE(page.find("\"corners\":[["), std::string::npos);
  r.mapImage.reset();
  EXPECT_EQ(forecastHtml(r).find("\"map_image\":{"), std::string::npos); // open sky: no picture
}
