// Exports: CSV parsed back, and OctoMap files read back through OctoMap, against the layer.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/voxel/export.hpp"
#include "voxel/octomap_readback.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>

using namespace gnssray;
namespace fs = std::filesystem;

namespace {

VoxelLayer sampleLayer(int spread, int n = 20000) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> d(-spread, spread);
  VoxelLayerBuilder b;
  for (int k = 0; k < n; ++k) {
    b.add({d(rng) + 1000, d(rng) - 3000, d(rng) / 2 + 7}, 1 + static_cast<std::uint32_t>(k % 7));
  }
  // A full 8x8x8 block, which OctoMap prunes into one leaf: the read-back must expand it.
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      for (int k = 0; k < 8; ++k) {
        b.add({1000 + 16 + i, -3000 + 16 + j, 7 + 16 + k});
      }
    }
  }
  return b.build();
}

} // namespace

TEST(Export, CsvParsesBackToTheLayer) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const VoxelLayer layer = sampleLayer(60);
  exportCsv(layer, dir / "l.csv");
  std::ifstream in(dir / "l.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "i,j,k,count");
  std::map<VoxelIndex, std::uint16_t> got;
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    ASSERT_EQ(f.size(), 4U) << line;
    const VoxelIndex v{static_cast<int>(*parseInt(f[0])), static_cast<int>(*parseInt(f[1])),
                       static_cast<int>(*parseInt(f[2]))};
    EXPECT_TRUE(got.emplace(v, static_cast<std::uint16_t>(*parseInt(f[3]))).second) << "duplicate " << line;
  }
  EXPECT_EQ(got.size(), layer.voxelCount());
  for (const auto& [v, c] : got) {
    EXPECT_EQ(layer.count(v), c);
  }
}

TEST(Export, OctomapBinaryAndFullReadBack) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const VoxelLayer layer = sampleLayer(300);
  GridFrame frame;
  frame.anchorEcef = {4283000.0, 647000.0, 4670000.0};
  frame.voxelSizeM = 0.5;
  for (const char* name : {"l.bt", "l.ot"}) {
    const auto info = exportOctomap(layer, frame, dir / name);
    EXPECT_EQ(info.voxels, layer.voxelCount());
    EXPECT_DOUBLE_EQ(info.resolutionM, 0.5);
    const auto& b = layer.bounds();
    EXPECT_EQ(info.centre.i, (b.min.i + b.max.i + 1) >> 1);
    EXPECT_EQ(info.originEcef, frame.anchorEcef + Eigen::Vector3d(info.centre.i, info.centre.j, info.centre.k) * 0.5);
    const auto back = detail::readOctomapOccupied(dir / name);
    EXPECT_DOUBLE_EQ(back.resolutionM, 0.5) << name;
    std::vector<std::array<int, 3>> want;
    layer.forEach([&](const VoxelIndex& v, std::uint16_t) {
      want.push_back({v.i - info.centre.i, v.j - info.centre.j, v.k - info.centre.k});
    });
    std::sort(want.begin(), want.end());
    EXPECT_EQ(back.occupied, want) << name;
  }
}

TEST(Export, RefusesSpansBeyondOctomapKeysAndBadExtensions) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  GridFrame frame;
  VoxelLayerBuilder b;
  b.add({-40000, 0, 0});
  b.add({30000, 0, 0}); // 70001 voxels across x
  const VoxelLayer wide = b.build();
  try {
    exportOctomap(wide, frame, dir / "w.bt");
    FAIL();
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("70001 voxels on ECEF x"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "w.bt"));
  // Exactly 65536 across fits: keys 0 and 65535.
  VoxelLayerBuilder c;
  c.add({-32768, 5, 5});
  c.add({32767, 5, 5});
  const auto info = exportOctomap(c.build(), frame, dir / "edge.bt");
  EXPECT_EQ(info.centre.i, 0);
  const auto back = detail::readOctomapOccupied(dir / "edge.bt");
  ASSERT_EQ(back.occupied.size(), 2U);
  EXPECT_EQ(back.occupied[0][0], -32768);
  EXPECT_EQ(back.occupied[1][0], 32767);
  EXPECT_THROW(exportOctomap(c.build(), frame, dir / "x.vtk"), ConfigurationError);
  // An empty layer gives an empty, readable tree.
  exportOctomap(VoxelLayer(), frame, dir / "empty.ot");
  EXPECT_TRUE(detail::readOctomapOccupied(dir / "empty.ot").occupied.empty());
}
