// Sky rays, the obstruction raster and the sky-plot files on the wall scene: a 10 m wall whose
// near face is 20 m north of the receiver (top edge at atan(10/20) = 26.57 deg, the far face at
// atan(10/22) = 24.4 deg), 40 m wide (+/-45 deg of azimuth at the near face).
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/scene/scene.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <numbers>

using namespace gnssray;

namespace {

std::uint32_t be32(const std::string& s, std::size_t off) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[off])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[off + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[off + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[off + 3]));
}

struct WallFixture {
  SceneLayers scene;
  VoxelRaycaster caster;
  EnuFrame receiver;
  WallFixture()
      : scene(voxelizeScene(SceneRequest{"wall", {}, 0.25, 0.5, false, 1}, defaultSceneOrigin(), 0.5)),
        caster(scene.frame, scene.layer(Layer::Building), scene.layer(Layer::Foliage)),
        receiver(ecefToGeodetic(scene.enu.toEcef({0.0, 0.0, 1.0}))) {}
};

} // namespace

TEST(SkyRaster, WallShadowMatchesItsGeometry) {
  const WallFixture f;
  const SkyRaster r = skyRaster(f.caster, f.receiver, 2);
  constexpr double kDeg = 180.0 / std::numbers::pi;
  // The receiver stands 1 m above the wall's foot: the top edge is 9 m up at 20-22 m. Voxels
  // quantise the wall by up to one voxel diagonal (0.87 m) outward; allow 2.5 deg either side.
  const double top = std::atan(9.0 / 22.0) * kDeg; // lowest edge angle of the top (far face)
  const double topNear = std::atan(9.9 / 20.0) * kDeg;
  int checked = 0;
  for (int az : {350, 355, 0, 5, 10}) {
    for (int el = 0; el < 90; ++el) {
      const double c = el + 0.5;
      if (c < top - 2.5) {
        EXPECT_GT(r.building(az, el), 0.0f) << "az " << az << " el " << el;
        ++checked;
      } else if (c > topNear + 2.5) {
        EXPECT_EQ(r.building(az, el), 0.0f) << "az " << az << " el " << el;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 400);
  // Behind the receiver (south) the sky is open at every elevation.
  for (int el = 0; el < 90; ++el) {
    EXPECT_EQ(r.building(180, el), 0.0f);
    EXPECT_EQ(r.foliage(180, el), 0.0f);
  }
  // A low ray through the whole 2 m thickness crosses about 2 m of wall (within 1.5 voxels).
  EXPECT_NEAR(r.building(0, 2), 2.0 / std::cos(2.5 / kDeg), 0.75);
}

TEST(SkyPlot, SvgAndPngAreWellFormed) {
  const WallFixture f;
  SkyPlotInput in;
  in.raster = skyRaster(f.caster, f.receiver, 1);
  in.title = "wall test";
  in.subtitle = "synthetic";
  // Two satellites: one behind the wall (blocked), one south (clear).
  const VoxelSumModel model;
  std::vector<SatelliteView> views(2);
  views[0].sat = {'G', 1};
  views[0].apparentEcef = f.receiver.toEcef(20000e3 * enuUnitVector(0.0, 10.0));
  views[0].look = lookAngles(f.receiver, views[0].apparentEcef);
  views[1].sat = {'R', 2};
  views[1].apparentEcef = f.receiver.toEcef(20000e3 * enuUnitVector(180.0, 30.0));
  views[1].look = lookAngles(f.receiver, views[1].apparentEcef);
  in.satellites = castSatelliteRays(f.caster, model, f.receiver.originEcef(), views);
  ASSERT_EQ(in.satellites.size(), 2U);
  EXPECT_EQ(in.satellites[0].signal.status, SignalStatus::Blocked);
  EXPECT_GT(in.satellites[0].ray[Layer::Building].voxels, 0U);
  EXPECT_EQ(in.satellites[1].signal.status, SignalStatus::Clear);
  const std::string csv = formatRaysCsv(in.satellites, model);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "sat,az_deg,el_deg,building_voxels,foliage_voxels,building_depth_m,"
                                           "foliage_depth_m,alpha,atten_db,status,usable");
  EXPECT_NE(csv.find("\nR02,180.0000,30.0000,0,0,0.000,0.000,0.000,,clear,1\n"), std::string::npos) << csv;

  const std::string svg = renderSkyPlotSvg(in);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0U);
  EXPECT_NE(svg.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos); // the embedded raster
  EXPECT_NE(svg.find("data-sat=\"G01\" data-status=\"blocked\""), std::string::npos);
  EXPECT_NE(svg.find("data-sat=\"R02\" data-status=\"clear\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);

  // PNG: signature, IHDR of the requested size, chunk CRCs, and an IDAT that inflates to one
  // filter byte plus three bytes per pixel for every row.
  const std::string png = renderSkyPlotPng(in, 400);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t pos = 8;
  std::uint32_t w = 0, h = 0;
  std::string idat;
  while (pos + 12 <= png.size()) {
    const std::uint32_t len = be32(png, pos);
    const std::string type = png.substr(pos + 4, 4);
    const auto crc = static_cast<std::uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(png.data() + pos + 4), static_cast<uInt>(len + 4)));
    EXPECT_EQ(crc, be32(png, pos + 8 + len)) << type;
    if (type == "IHDR") {
      w = be32(png, pos + 8);
      h = be32(png, pos + 12);
    } else if (type == "IDAT") {
      idat += png.substr(pos + 8, len);
    }
    pos += 12 + len;
  }
  EXPECT_EQ(pos, png.size());
  EXPECT_EQ(w, 400U);
  EXPECT_EQ(h, 440U); // a tenth of the size above the plot for the titles
  std::string raw(static_cast<std::size_t>(h) * (1 + 3 * w), '\0');
  uLongf rawLen = static_cast<uLongf>(raw.size());
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &rawLen, reinterpret_cast<const Bytef*>(idat.data()),
                       static_cast<uLong>(idat.size())),
            Z_OK);
  EXPECT_EQ(rawLen, raw.size());
}
