// The brick storage against a brute-force std::map of the same random voxels.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_layer.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>

using namespace gnssray;

TEST(VoxelLayer, MatchesBruteForceMap) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> d(-40, 40);
  std::map<VoxelIndex, std::uint32_t> truth;
  VoxelLayerBuilder b(1000); // small staging buffer: exercises many merges
  for (int n = 0; n < 20000; ++n) {
    const VoxelIndex v{d(rng), d(rng), d(rng) / 4};
    truth[v] += 1;
    b.add(v);
  }
  // A saturating voxel.
  b.add({3, 3, 3}, 70000);
  truth[{3, 3, 3}] += 70000;
  const VoxelLayer layer = b.build();
  ASSERT_EQ(layer.voxelCount(), truth.size());
  IndexBox box;
  for (const auto& [v, c] : truth) {
    EXPECT_EQ(layer.count(v), std::min<std::uint32_t>(c, 65535U));
    box.extend(v);
  }
  EXPECT_EQ(layer.bounds().min, box.min);
  EXPECT_EQ(layer.bounds().max, box.max);
  // Every voxel visited once, with its count; a voxel beside an occupied one reads empty.
  std::size_t visited = 0;
  layer.forEach([&](const VoxelIndex& v, std::uint16_t c) {
    ++visited;
    EXPECT_EQ(c, std::min<std::uint32_t>(truth.at(v), 65535U));
  });
  EXPECT_EQ(visited, truth.size());
  EXPECT_EQ(layer.count({1000, 0, 0}), 0);
  // Rebuilding from the raw arrays validates and reproduces the layer.
  const VoxelLayer copy({layer.bricks().begin(), layer.bricks().end()}, {layer.counts().begin(), layer.counts().end()});
  EXPECT_EQ(copy.voxelCount(), layer.voxelCount());
}

TEST(VoxelLayer, NegativeIndicesAndBrickEdges) {
  VoxelLayerBuilder b;
  for (int i : {-9, -8, -1, 0, 7, 8}) {
    b.add({i, -i, i});
  }
  const auto layer = b.build();
  for (int i : {-9, -8, -1, 0, 7, 8}) {
    EXPECT_EQ(layer.count({i, -i, i}), 1) << i;
  }
  EXPECT_EQ(layer.count({-2, 2, -2}), 0);
}

TEST(VoxelLayer, MergeAddsCounts) {
  VoxelLayerBuilder a, b;
  a.add({1, 2, 3}, 2);
  b.add({1, 2, 3}, 5);
  b.add({-1, 0, 0});
  a.merge(std::move(b));
  const auto layer = a.build();
  EXPECT_EQ(layer.count({1, 2, 3}), 7);
  EXPECT_EQ(layer.count({-1, 0, 0}), 1);
}

TEST(VoxelLayer, RejectsOutOfRangeAndCorruptArrays) {
  VoxelLayerBuilder b;
  EXPECT_THROW(b.add({kMaxVoxelIndex + 1, 0, 0}), ProcessingError);
  VoxelBrick brick;
  brick.mask[0] = 3; // two voxels
  EXPECT_THROW(VoxelLayer({brick}, {1}), Error);
  EXPECT_THROW(VoxelLayer({brick}, {1, 0}), Error);
  EXPECT_NO_THROW(VoxelLayer({brick}, {1, 2}));
}

TEST(GridFrame, IndexOfIsFloor) {
  GridFrame f;
  f.anchorEcef = {1000.0, -2000.0, 3000.0};
  f.voxelSizeM = 0.5;
  EXPECT_EQ(f.indexOf({1000.0, -2000.0, 3000.0}), (VoxelIndex{0, 0, 0}));
  EXPECT_EQ(f.indexOf({999.999, -2000.5, 3000.49}), (VoxelIndex{-1, -1, 0}));
  EXPECT_EQ(f.indexOf({1000.5, -1999.5, 3000.5}), (VoxelIndex{1, 1, 1}));
}
