// The voxelizer on real files, through the lidar readers and CRS transformer: every shared
// lidar file voxelizes (with --crs where the file has none), files of unknown CRS fail with the
// no-CRS error, and the printed extent matches the LAS header bounds projected independently
// (GeographicLib's own UTM, Lambert and transverse Mercator, not PROJ). Plus a synthetic scene
// written to LAS and read back, against the scene module's own voxelizer.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/scene/las_writer.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/build_map.hpp"
#include "test_config.hpp"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/LambertConformalConic.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>

using namespace gnssray;
namespace fs = std::filesystem;

namespace {

BuildOptions quietOptions() {
  BuildOptions o;
  o.maxMemoryBytes = std::uint64_t{8} << 30;
  return o;
}

// The LAS public header's bounds: doubles max X, min X, max Y, min Y, max Z, min Z at offset 179
// (LAS 1.0-1.4; a LAZ file starts with the same uncompressed header).
std::array<double, 6> headerBounds(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::array<char, 227> h{};
  in.read(h.data(), h.size());
  std::array<double, 6> v{};
  std::memcpy(v.data(), h.data() + 179, sizeof v);
  return v;
}

// For each side of the extent, the range of that coordinate along the matching edge of the
// header rectangle, through an independent inverse projection: min latitude along y = min Y,
// max latitude along y = max Y, min longitude along x = min X, max longitude along x = max X
// (x east, y north). The points' extreme on a side lies on that edge, so the printed value must
// fall in the edge's range; on a full rectangular tile it is at the edge's outer corner.
struct SideRanges {
  std::array<std::array<double, 2>, 4> range; // minLat, maxLat, minLon, maxLon: {lo, hi}
  std::array<double, 4> corner;               // the outermost corner value of each side
};

SideRanges headerSides(const fs::path& p,
                       const std::function<void(double x, double y, double& lat, double& lon)>& inv) {
  const auto b = headerBounds(p); // max X, min X, max Y, min Y, ...
  const auto at = [&](double x, double y) {
    double lat = 0, lon = 0;
    inv(x, y, lat, lon);
    return std::array<double, 2>{lat, lon};
  };
  const auto sw = at(b[1], b[3]), se = at(b[0], b[3]), nw = at(b[1], b[2]), ne = at(b[0], b[2]);
  SideRanges r;
  r.range[0] = {std::min(sw[0], se[0]), std::max(sw[0], se[0])};
  r.range[1] = {std::min(nw[0], ne[0]), std::max(nw[0], ne[0])};
  r.range[2] = {std::min(sw[1], nw[1]), std::max(sw[1], nw[1])};
  r.range[3] = {std::min(se[1], ne[1]), std::max(se[1], ne[1])};
  r.corner = {r.range[0][0], r.range[1][1], r.range[2][0], r.range[3][1]};
  return r;
}

// Runs the gnssray command; returns stdout+stderr and sets the exit code.
std::string runCli(const std::string& args, int& code) {
  const std::string cmd = std::string(GNSSRAY_CLI) + " " + args + " 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (f && std::fgets(buf, sizeof buf, f)) {
    out += buf;
  }
  const int status = f ? pclose(f) : -1;
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

} // namespace

TEST(LidarIntegration, PrintedExtentMatchesIndependentProjectionOfHeaderBounds) {
  using GeographicLib::Constants;
  struct Case {
    const char* file;
    const char* crs; // "" when the file has its own
    bool fullTile;   // points fill the header rectangle up to its corners
    std::function<void(double, double, double&, double&)> inverse;
  };
  // UTM zones on WGS84; Lambert-93 (RGF93, GRS80) and PL-1992 (ETRF2000-PL, GRS80) taken as
  // WGS84, as PROJ's transformations to WGS84 for both datums are null (the flattening of GRS80
  // differs from WGS84's by 1e-11).
  const GeographicLib::LambertConformalConic lambert93(Constants::WGS84_a(), Constants::WGS84_f(), 44.0, 49.0, 1.0);
  const GeographicLib::TransverseMercator pl1992(Constants::WGS84_a(), Constants::WGS84_f(), 0.9993);
  const std::vector<Case> cases{
      {"lidar/fusa.laz", "", true,
       [](double x, double y, double& lat, double& lon) { GeographicLib::UTMUPS::Reverse(54, false, x, y, lat, lon); }},
      {"lidar/house.laz", "", true,
       [](double x, double y, double& lat, double& lon) { GeographicLib::UTMUPS::Reverse(55, false, x, y, lat, lon); }},
      // A clipped, irregular footprint (62% of its terrain cells measured): sides only.
      {"lidar/las_with_several_extra_byte_bloc.laz", "", false,
       [&](double x, double y, double& lat, double& lon) {
         // Lambert-93: lat0 46.5, lon0 3, false easting 700 km, false northing 6600 km.
         double x0 = 0, y0 = 0;
         lambert93.Forward(3.0, 46.5, 3.0, x0, y0);
         lambert93.Reverse(3.0, x - 700000.0 + x0, y - 6600000.0 + y0, lat, lon);
       }},
      {"lidar/warsaw_small.las", "EPSG:2180", false,
       [&](double x, double y, double& lat, double& lon) {
         // PL-1992: lon0 19, k0 0.9993, false easting 500 km, false northing -5300 km.
         pl1992.Reverse(19.0, x - 500000.0, y + 5300000.0, lat, lon);
       }},
  };
  for (const auto& c : cases) {
    if (!fs::exists(test::sharedData() / c.file)) {
      GTEST_SKIP() << "shared data file " << (test::sharedData() / c.file) << " is absent; skipping";
    }
    if (std::string(c.file).ends_with(".laz") && !lazSupported()) {
      continue;
    }
    const test::TempDir scratch;
    const auto& dir = scratch.path();
    int code = 0;
    const std::string out =
        runCli("voxelize " + (test::sharedData() / c.file).string() + " -o " + (dir / "m.gvx").string() + " --quiet" +
                   (std::string(c.crs).empty() ? "" : std::string(" --crs ") + c.crs),
               code);
    ASSERT_EQ(code, 0) << out;
    // "extent:      lat A .. B, lon C .. D, h ..."
    const auto at = out.find("extent:");
    ASSERT_NE(at, std::string::npos) << out;
    const std::string line = out.substr(at, out.find('\n', at) - at);
    std::array<double, 4> got{};
    std::size_t cursor = 0;
    for (std::size_t n = 0; n < 4; ++n) {
      const char* before = n % 2 == 0 ? (n == 0 ? "lat " : "lon ") : " .. ";
      cursor = line.find(before, cursor);
      ASSERT_NE(cursor, std::string::npos) << line;
      cursor += std::strlen(before);
      const auto end = line.find_first_of(" ,", cursor);
      const auto v = parseDouble(line.substr(cursor, end - cursor));
      ASSERT_TRUE(v) << line;
      got[n] = *v;
    }
    const SideRanges want = headerSides(test::sharedData() / c.file, c.inverse);
    // 1 m horizontally: the header box bounds all points, the printed extent the kept points
    // (ignored classes excluded); degrees to metres at the tile's latitude.
    const double mLat = 111'000.0, mLon = 111'000.0 * std::cos(want.corner[0] * M_PI / 180.0);
    for (int side = 0; side < 4; ++side) {
      const double scale = side < 2 ? mLat : mLon;
      const auto& r = want.range[static_cast<std::size_t>(side)];
      const double v = got[static_cast<std::size_t>(side)];
      EXPECT_GE(v * scale, r[0] * scale - 1.0) << c.file << " side " << side;
      EXPECT_LE(v * scale, r[1] * scale + 1.0) << c.file << " side " << side;
      if (c.fullTile) {
        EXPECT_NEAR(v * scale, want.corner[static_cast<std::size_t>(side)] * scale, 1.0) << c.file << " side " << side;
      }
    }
  }
}

TEST(LidarIntegration, EverySharedFileVoxelizesOrNamesTheMissingCrs) {
  GNSSRAY_REQUIRE_SHARED("lidar/zurich.laz");
  struct Case {
    const char* file;
    const char* crs;
    bool ok;
  };
  const std::vector<Case> cases{
      {"Megaplot.laz", "", true},
      {"MixedConifer.laz", "", true},
      {"Topography.laz", "", true},
      {"autzen_class.las", "", true},
      {"file_with_both_wkt_and_geotiff_vlrs.las", "", true},
      {"fusa.laz", "", true},
      {"house.laz", "", true},
      {"las_with_several_extra_byte_bloc.laz", "", true},
      {"zurich.laz", "EPSG:21781+5728", true}, // Swiss LV03 + LN02 heights, per the data README
      {"warsaw_small.las", "EPSG:2180", true},
      {"lake.laz", "", false},
      {"sample_c.las", "", false},
  };
  for (const auto& c : cases) {
    const fs::path path = test::sharedData() / "lidar" / c.file;
    if (path.extension() == ".laz" && !lazSupported()) {
      continue;
    }
    CrsOptions crs;
    crs.crsOverride = c.crs;
    if (!c.ok) {
      try {
        openLidarSource(path, SourceRole::Classified, crs);
        ADD_FAILURE() << c.file << " opened without a CRS";
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_NE(std::string(e.what()).find("--crs"), std::string::npos) << e.what();
      }
      continue;
    }
    const auto r = buildMap({openLidarSource(path, SourceRole::Classified, crs)}, quietOptions());
    const auto& s = r.summary;
    EXPECT_GT(s.pointsRead, 0U) << c.file;
    EXPECT_EQ(s.pointsRead, r.map.provenance.sources.at(0).pointsRead);
    std::uint64_t perClass = 0;
    for (const auto n : s.pointsPerClass) {
      perClass += n;
    }
    EXPECT_EQ(perClass, s.pointsRead) << c.file;
    EXPECT_EQ(s.pointsPerLayer[0] + s.pointsPerLayer[1] + s.groundPoints + s.ignoredPoints, s.pointsRead);
    // Every file here has ground points, and layers exactly where its classes say so.
    EXPECT_GT(s.groundPoints, 0U) << c.file;
    EXPECT_EQ(s.voxelsPerLayer[0] > 0, s.pointsPerClass[6] > 0) << c.file;
    EXPECT_EQ(s.voxelsPerLayer[1] > 0, s.pointsPerClass[3] + s.pointsPerClass[4] + s.pointsPerClass[5] > 0) << c.file;
    EXPECT_FALSE(r.map.terrain.empty()) << c.file;
    // The anchor is near the data: within the point extent horizontally (a voxel of slack).
    ASSERT_TRUE(s.pointExtent);
    EXPECT_GE(s.anchor.latDeg, s.pointExtent->minLatDeg - 1e-5);
    EXPECT_LE(s.anchor.latDeg, s.pointExtent->maxLatDeg + 1e-5);
    EXPECT_LT(std::abs(s.anchor.heightM - s.pointExtent->minHeightM), 2.0) << c.file;
  }
}

TEST(LidarIntegration, SyntheticSceneThroughALasFileMatchesTheSceneVoxelizer) {
  // A street canyon written to LAS in its ENU frame (the gnssray VLR carries the frame), read
  // back by the LAS reader and voxelized by buildMap on the scene's grid; the truth is the scene
  // module's own voxelizer fed the same file points, so the comparison is exact.
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const Geodetic origin = defaultSceneOrigin();
  SceneRequest req;
  req.kind = "canyon";
  LasWriterOptions lo;
  lo.enuOrigin = origin;
  {
    LasWriter w(dir / "canyon.las", lo);
    generateScene(req, w);
    w.finish();
  }
  const GridFrame grid = sceneGrid(origin, 0.5);
  BuildOptions o = quietOptions();
  o.anchorEcef = grid.anchorEcef;
  o.chunkPoints = 10007;
  // The LAS reader does not read the gnssray ENU-frame VLR yet: the frame is given as --crs is.
  CrsOptions crs;
  crs.crsOverride = enuFrameString(origin);
  const auto r = buildMap({openLidarSource(dir / "canyon.las", SourceRole::Classified, crs)}, o);

  SceneVoxelizer truth(origin, grid);
  auto reader = openPointCloud(dir / "canyon.las");
  std::vector<LidarPoint> buf(4096);
  std::vector<ScenePoint> pts;
  while (const std::size_t n = reader->read(buf)) {
    pts.clear();
    for (std::size_t k = 0; k < n; ++k) {
      pts.push_back({buf[k].x, buf[k].y, buf[k].z, buf[k].classification});
    }
    truth.add(pts);
  }
  const auto layers = truth.build();
  ASSERT_EQ(r.map.layers.size(), layers.size());
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const VoxelLayer& got = r.map.layers[l].voxels;
    const VoxelLayer& want = layers[l].voxels;
    EXPECT_EQ(r.map.layers[l].name, layers[l].name);
    ASSERT_EQ(got.voxelCount(), want.voxelCount()) << l;
    std::size_t same = 0;
    want.forEach([&](const VoxelIndex& v, std::uint16_t c) { same += got.count(v) == c; });
    EXPECT_EQ(same, want.voxelCount()) << l;
  }
  EXPECT_GT(r.map.layer(Layer::Building).voxelCount(), 1000U);
  // The scene's ground is z = 0 in its ENU frame: the terrain reads the origin height there,
  // up to the curvature of the tangent plane (d^2 / 2R: under 2 mm within 150 m).
  const auto g = r.map.terrain.heightAt(origin.latDeg, origin.lonDeg);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->heightM, origin.heightM, 0.002);
  EXPECT_TRUE(g->measured);
}
