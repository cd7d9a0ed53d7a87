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

// A layer's bounds come from which layers, rows and columns of each brick hold voxels (not from
// the voxels one by one): against the brute-force box over bricks of few voxels at random places,
// a full brick and bricks of one voxel at each corner.
TEST(VoxelLayer, BoundsEqualTheBoxOfTheVoxels) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> local(0, 7), brick(-3, 3), many(1, 6);
  for (int trial = 0; trial < 300; ++trial) {
    VoxelLayerBuilder b;
    IndexBox box;
    const auto add = [&](const VoxelIndex& v) {
      b.add(v);
      box.extend(v);
    };
    if (trial == 0) {
      for (int n = 0; n < 512; ++n)
        add({n & 7, (n >> 3) & 7, n >> 6});
    } else if (trial <= 8) {
      const int c = trial - 1;
      add({8 + (c & 1 ? 7 : 0), -8 + (c & 2 ? 7 : 0), 16 + (c & 4 ? 7 : 0)});
    } else {
      const int bricks = many(rng);
      for (int k = 0; k < bricks; ++k) {
        const int bx = brick(rng), by = brick(rng), bz = brick(rng);
        for (int n = many(rng); n > 0; --n)
          add({bx * 8 + local(rng), by * 8 + local(rng), bz * 8 + local(rng)});
      }
    }
    const VoxelLayer layer = b.build();
    ASSERT_EQ(layer.bounds().min, box.min) << "trial " << trial;
    ASSERT_EQ(layer.bounds().max, box.max) << "trial " << trial;
  }
}
