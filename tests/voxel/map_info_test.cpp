// The info report: JSON keys and values against the map, escaping, and locale independence.
#include "gnssray/voxel/map_info.hpp"

#include "core/json.hpp"

#include <gtest/gtest.h>

#include <clocale>

using namespace gnssray;

namespace {

VoxelMap sample() {
  VoxelMap m;
  m.frame.anchorEcef = {4283000.25, 647000.5, 4670000.0};
  m.frame.voxelSizeM = 0.5;
  VoxelLayerBuilder b;
  b.add({-3, 4, 5}, 2);
  b.add({10, -7, 0});
  m.layers = VoxelMap::standardLayers(b.build());
  const Geodetic a = ecefToGeodetic(m.frame.anchorEcef);
  m.terrain = TerrainModel(a, 1.0, -2, -1, 4, 3, std::vector<float>(12, 1.5F), std::vector<std::uint8_t>(12, 1));
  m.provenance.sources = {{"dir/a \"quoted\"\tfile.las", "LAS 1.2", "classified", 42, "EPSG:2056\nLN02"}};
  m.provenance.classMap = "building=6 foliage=3-5 ground=2";
  m.provenance.sourceCrs = "PROJCS[\"x\"]";
  return m;
}

std::vector<double> numbers(const Json& v) {
  std::vector<double> out;
  for (const auto& e : v) {
    out.push_back(e.get<double>());
  }
  return out;
}

} // namespace

TEST(MapInfo, JsonKeysAndValues) {
  const VoxelMap m = sample();
  const Json j = parseJson(mapInfoJson(m, "m.gvx", 1234), "info");
  EXPECT_EQ(j.at("voxel_size_m").get<double>(), 0.5);
  const auto anchor = numbers(j.at("anchor_ecef_m"));
  ASSERT_EQ(anchor.size(), 3U);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(anchor[static_cast<std::size_t>(a)], m.frame.anchorEcef[a], 1e-4);
  }
  const auto lla = numbers(j.at("anchor_lla"));
  const Geodetic g = ecefToGeodetic(m.frame.anchorEcef);
  EXPECT_NEAR(lla[0], g.latDeg, 1e-9);
  EXPECT_NEAR(lla[1], g.lonDeg, 1e-9);
  EXPECT_NEAR(lla[2], g.heightM, 1e-3);
  const Json& layers = j.at("layers");
  EXPECT_EQ(layers.at("building").at("voxels").get<double>(), 2.0);
  EXPECT_EQ(layers.at("foliage").at("voxels").get<double>(), 0.0);
  EXPECT_TRUE(layers.at("foliage").at("index_min").is_null());
  EXPECT_EQ(numbers(layers.at("building").at("index_min")), (std::vector<double>{-3, -7, 0}));
  EXPECT_EQ(numbers(layers.at("building").at("index_max")), (std::vector<double>{10, 4, 5}));
  // ECEF box: anchor + [min, max + 1] * size.
  const auto box = numbers(j.at("bbox_ecef_m"));
  EXPECT_NEAR(box[0], m.frame.anchorEcef.x() - 1.5, 1e-4);
  EXPECT_NEAR(box[5], m.frame.anchorEcef.z() + 3.0, 1e-4);
  const auto bbox = numbers(j.at("bbox_lla"));
  const auto truth = *m.geodeticBounds();
  EXPECT_NEAR(bbox[0], truth.minLatDeg, 1e-9);
  EXPECT_NEAR(bbox[1], truth.minLonDeg, 1e-9);
  EXPECT_NEAR(bbox[2], truth.maxLatDeg, 1e-9);
  EXPECT_NEAR(bbox[3], truth.maxLonDeg, 1e-9);
  const Json& t = j.at("terrain");
  EXPECT_EQ(t.at("resolution_m").get<double>(), 1.0);
  EXPECT_EQ(t.at("columns").get<double>(), 4.0);
  EXPECT_EQ(t.at("measured_cells").get<double>(), 12.0);
  const Json& src = j.at("provenance").at("sources").at(0);
  EXPECT_EQ(src.at("path").get<std::string>(), "dir/a \"quoted\"\tfile.las");
  EXPECT_EQ(src.at("crs").get<std::string>(), "EPSG:2056\nLN02");
  EXPECT_EQ(src.at("points").get<double>(), 42.0);
}

TEST(MapInfo, EmptyMapHasNullBoxes) {
  VoxelMap m;
  m.frame.anchorEcef = {0.0, 0.0, 6378137.0};
  const Json j = parseJson(mapInfoJson(m, "e.gvx", 0), "info");
  EXPECT_TRUE(j.at("bbox_lla").is_null());
  EXPECT_TRUE(j.at("bbox_ecef_m").is_null());
  EXPECT_TRUE(j.at("terrain").is_null());
  EXPECT_NE(mapInfoText(m, "e.gvx", 0).find("empty map"), std::string::npos);
}

TEST(MapInfo, DecimalCommaLocaleChangesNothing) {
  const VoxelMap m = sample();
  const std::string before = mapInfoJson(m, "m.gvx", 1);
  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  if (!std::setlocale(LC_ALL, "de_DE.UTF-8") && !std::setlocale(LC_ALL, "fr_FR.UTF-8")) {
    GTEST_SKIP() << "no decimal-comma locale installed";
  }
  const std::string after = mapInfoJson(m, "m.gvx", 1);
  const std::string text = mapInfoText(m, "m.gvx", 1);
  std::setlocale(LC_ALL, saved.c_str());
  EXPECT_EQ(before, after);
  EXPECT_NE(text.find("0.500 m"), std::string::npos) << text;
}
