// The info report: JSON keys and values against the map, escaping, and locale independence.
#include "gnssray/core/json_value.hpp"
#include "gnssray/voxel/map_info.hpp"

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

std::vector<double> numbers(const JsonValue& v) {
  std::vector<double> out;
  for (const auto& e : v.asArray()) {
    out.push_back(e.asNumber());
  }
  return out;
}

} // namespace

TEST(MapInfo, JsonKeysAndValues) {
  const VoxelMap m = sample();
  const JsonValue j = parseJson(mapInfoJson(m, "m.gvx", 1234), "info");
  EXPECT_EQ(j.find("voxel_size_m")->asNumber(), 0.5);
  const auto anchor = numbers(*j.find("anchor_ecef_m"));
  ASSERT_EQ(anchor.size(), 3U);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(anchor[static_cast<std::size_t>(a)], m.frame.anchorEcef[a], 1e-4);
  }
  const auto lla = numbers(*j.find("anchor_lla"));
  const Geodetic g = ecefToGeodetic(m.frame.anchorEcef);
  EXPECT_NEAR(lla[0], g.latDeg, 1e-9);
  EXPECT_NEAR(lla[1], g.lonDeg, 1e-9);
  EXPECT_NEAR(lla[2], g.heightM, 1e-3);
  const JsonValue& layers = *j.find("layers");
  EXPECT_EQ(layers.find("building")->find("voxels")->asNumber(), 2.0);
  EXPECT_EQ(layers.find("foliage")->find("voxels")->asNumber(), 0.0);
  EXPECT_TRUE(layers.find("foliage")->find("index_min")->isNull());
  EXPECT_EQ(numbers(*layers.find("building")->find("index_min")), (std::vector<double>{-3, -7, 0}));
  EXPECT_EQ(numbers(*layers.find("building")->find("index_max")), (std::vector<double>{10, 4, 5}));
  // ECEF box: anchor + [min, max + 1] * size.
  const auto box = numbers(*j.find("bbox_ecef_m"));
  EXPECT_NEAR(box[0], m.frame.anchorEcef.x() - 1.5, 1e-4);
  EXPECT_NEAR(box[5], m.frame.anchorEcef.z() + 3.0, 1e-4);
  const auto bbox = numbers(*j.find("bbox_lla"));
  const auto truth = *m.geodeticBounds();
  EXPECT_NEAR(bbox[0], truth.minLatDeg, 1e-9);
  EXPECT_NEAR(bbox[1], truth.minLonDeg, 1e-9);
  EXPECT_NEAR(bbox[2], truth.maxLatDeg, 1e-9);
  EXPECT_NEAR(bbox[3], truth.maxLonDeg, 1e-9);
  const JsonValue& t = *j.find("terrain");
  EXPECT_EQ(t.find("resolution_m")->asNumber(), 1.0);
  EXPECT_EQ(t.find("columns")->asNumber(), 4.0);
  EXPECT_EQ(t.find("measured_cells")->asNumber(), 12.0);
  const JsonValue& src = j.find("provenance")->find("sources")->asArray().at(0);
  EXPECT_EQ(src.find("path")->asString(), "dir/a \"quoted\"\tfile.las");
  EXPECT_EQ(src.find("crs")->asString(), "EPSG:2056\nLN02");
  EXPECT_EQ(src.find("points")->asNumber(), 42.0);
}

TEST(MapInfo, EmptyMapHasNullBoxes) {
  VoxelMap m;
  m.frame.anchorEcef = {0.0, 0.0, 6378137.0};
  const JsonValue j = parseJson(mapInfoJson(m, "e.gvx", 0), "info");
  EXPECT_TRUE(j.find("bbox_lla")->isNull());
  EXPECT_TRUE(j.find("bbox_ecef_m")->isNull());
  EXPECT_TRUE(j.find("terrain")->isNull());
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
