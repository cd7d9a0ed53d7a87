// The 3-D view's decimation against a brute force of its stated rule (map_cloud.hpp): cubes of
// 2^L voxels by floor division of the voxel indices, building over foliage, cubes with all six
// face neighbours occupied hidden, L the smallest level with at most maxCubes kept. Positions
// are checked against the ENU of each cube's centre computed from the grid frame directly.

#include "gnssray/core/error.hpp"
#include "gnssray/forecast/map_cloud.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <tuple>

using namespace gnssray;

namespace {

using Cell = std::tuple<int, int, int>;

int floorDiv(int v, int level) { return v >= 0 ? v >> level : -((-v + (1 << level) - 1) >> level); }

// A solid building block (interior hidden at fine levels), a second one across negative
// indices, scattered foliage voxels, some of them inside building voxels.
VoxelMap testMap() {
  VoxelLayerBuilder building, foliage;
  for (int i = 3; i < 23; ++i)
    for (int j = -6; j < 9; ++j)
      for (int k = 0; k < 13; ++k)
        building.add({i, j, k});
  for (int i = -40; i < -31; ++i)
    for (int j = -20; j < -9; ++j)
      for (int k = -5; k < 3; ++k)
        building.add({i, j, k});
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> d(-60, 60), h(-10, 40);
  for (int n = 0; n < 3000; ++n) {
    foliage.add({d(rng), d(rng), h(rng)});
  }
  foliage.add({5, 0, 4}); // inside the first block: building wins
  VoxelMap map;
  map.frame.anchorEcef = geodeticToEcef({44.05, -123.07, 120.0});
  map.frame.voxelSizeM = 0.5;
  map.layers = VoxelMap::standardLayers(building.build(), foliage.build());
  return map;
}

struct Expected {
  int level = 0;
  std::size_t occupied = 0;
  std::set<Cell> building, foliage; // kept cubes, absolute cube indices
  std::map<Cell, int> faces;        // open faces of each kept cube (bit per direction)
};

// The corner (i0, j0, k0) of the lowest brick: 8 floor(min / 8) per axis.
VoxelIndex lowestCorner(const VoxelMap& map) {
  const IndexBox box = map.indexBounds();
  return {8 * floorDiv(box.min.i, 3), 8 * floorDiv(box.min.j, 3), 8 * floorDiv(box.min.k, 3)};
}

std::set<Cell> cellsOf(const VoxelLayer& layer, const VoxelIndex& o, int level) {
  std::set<Cell> out;
  layer.forEach([&](const VoxelIndex& v, std::uint16_t) {
    out.insert({floorDiv(v.i - o.i, level), floorDiv(v.j - o.j, level), floorDiv(v.k - o.k, level)});
  });
  return out;
}

Expected bruteForce(const VoxelMap& map, std::size_t maxCubes) {
  const VoxelIndex o = lowestCorner(map);
  for (int level = 0;; ++level) {
    const auto b = cellsOf(map.layer(Layer::Building), o, level);
    const auto f = cellsOf(map.layer(Layer::Foliage), o, level);
    std::set<Cell> occupied = b;
    occupied.insert(f.begin(), f.end());
    Expected e;
    e.level = level;
    e.occupied = occupied.size();
    for (const auto& [x, y, z] : occupied) {
      const Cell around[6] = {{x + 1, y, z}, {x - 1, y, z}, {x, y + 1, z}, {x, y - 1, z}, {x, y, z + 1}, {x, y, z - 1}};
      bool hidden = true;
      int faces = 0;
      for (int f = 0; f < 6; ++f) {
        hidden = hidden && occupied.count(around[f]);
        faces |= occupied.count(around[f]) ? 0 : 1 << f;
      }
      if (!hidden) {
        e.faces[{x, y, z}] = faces;
        (b.count({x, y, z}) ? e.building : e.foliage).insert({x, y, z});
      }
    }
    if (e.building.size() + e.foliage.size() <= maxCubes) {
      return e;
    }
  }
}

// ENU (m) of a cube's centre rounded to 0.1 mm, straight from the grid frame.
std::tuple<long, long, long> key(const Eigen::Vector3d& enu) {
  return {std::lround(enu.x() * 1e4), std::lround(enu.y() * 1e4), std::lround(enu.z() * 1e4)};
}

std::set<std::tuple<long, long, long>> expectedCentres(const VoxelMap& map, const EnuFrame& enu,
                                                       const std::set<Cell>& cells, int level) {
  std::set<std::tuple<long, long, long>> out;
  const double s = std::ldexp(1.0, level);
  const VoxelIndex o = lowestCorner(map);
  for (const auto& [x, y, z] : cells) {
    const Eigen::Vector3d grid(o.i + (x + 0.5) * s, o.j + (y + 0.5) * s, o.k + (z + 0.5) * s);
    out.insert(key(enu.toEnu(map.frame.toEcef(grid))));
  }
  return out;
}

std::set<std::tuple<long, long, long>> cloudCentres(const MapCloud& c, const std::vector<CloudCube>& cubes) {
  std::set<std::tuple<long, long, long>> out;
  const auto& m = c.matrix;
  for (const auto& cube : cubes) {
    const auto& q = cube.at;
    Eigen::Vector3d p;
    for (int r = 0; r < 3; ++r) {
      p(r) = m[r] * q[0] + m[4 + r] * q[1] + m[8 + r] * q[2] + m[12 + r];
    }
    out.insert(key(p));
  }
  return out;
}

} // namespace

TEST(MapCloud, MatchesTheBruteForceRuleAtEveryLevel) {
  const VoxelMap map = testMap();
  const EnuFrame enu(map.anchorGeodetic()); // no terrain: the anchor's frame
  std::set<int> levels;
  for (std::size_t maxCubes : {1'000'000, 5000, 2500, 600, 150, 20, 1}) {
    SCOPED_TRACE("maxCubes " + std::to_string(maxCubes));
    const Expected e = bruteForce(map, maxCubes);
    const MapCloud c = decimateMap(map, {maxCubes, 64});
    levels.insert(c.level);
    EXPECT_EQ(c.level, e.level);
    EXPECT_EQ(c.occupiedCubes, e.occupied);
    EXPECT_EQ(c.mapVoxels, map.layer(Layer::Building).voxelCount() + map.layer(Layer::Foliage).voxelCount());
    EXPECT_DOUBLE_EQ(c.cubeEdgeM, 0.5 * std::ldexp(1.0, e.level));
    ASSERT_EQ(c.building.size(), e.building.size());
    ASSERT_EQ(c.foliage.size(), e.foliage.size());
    EXPECT_LE(c.keptCubes(), maxCubes);
    EXPECT_EQ(cloudCentres(c, c.building), expectedCentres(map, enu, e.building, e.level));
    EXPECT_EQ(cloudCentres(c, c.foliage), expectedCentres(map, enu, e.foliage, e.level));
    // Open faces, cube by cube: a kept cube's absolute index is its coordinates plus the lowest
    // kept index along each axis.
    std::map<Cell, int> faces;
    std::array<int, 3> low{1 << 30, 1 << 30, 1 << 30};
    for (const auto& [cell, f] : e.faces) {
      low = {std::min(low[0], std::get<0>(cell)), std::min(low[1], std::get<1>(cell)),
             std::min(low[2], std::get<2>(cell))};
    }
    for (const auto* cubes : {&c.building, &c.foliage}) {
      for (const auto& q : *cubes) {
        faces[{q.at[0] + low[0], q.at[1] + low[1], q.at[2] + low[2]}] = q.faces;
      }
    }
    EXPECT_EQ(faces, e.faces);
    // The cube's edge columns: one cube of 2^L voxels along each grid axis, in ENU.
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d edge(c.matrix[a * 4], c.matrix[a * 4 + 1], c.matrix[a * 4 + 2]);
      EXPECT_NEAR(edge.norm(), c.cubeEdgeM, 1e-9);
    }
  }
  // The limits above reach the voxels themselves, levels inside a brick and beyond it.
  EXPECT_TRUE(levels.count(0));
  EXPECT_GE(*levels.rbegin(), 4);
}

TEST(MapCloud, SolidInteriorIsHiddenAtTheVoxelLevel) {
  VoxelLayerBuilder b;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k)
        b.add({i, j, k});
  VoxelMap map;
  map.frame.anchorEcef = geodeticToEcef({10.0, 20.0, 0.0});
  map.layers = VoxelMap::standardLayers(b.build());
  const MapCloud c = decimateMap(map);
  EXPECT_EQ(c.level, 0);
  EXPECT_EQ(c.occupiedCubes, 1000u);
  EXPECT_EQ(c.building.size(), 1000u - 8u * 8u * 8u); // the shell of a 10^3 cube
  EXPECT_TRUE(c.foliage.empty());
  // Packed: 7 bytes a cube, little-endian x, y, z relative to the smallest kept cube, then the
  // open faces; a corner cube of the block has three open faces, a face-centre cube one.
  const std::string bytes = packCubes(c);
  ASSERT_EQ(bytes.size(), 7 * c.building.size());
  std::size_t corners = 0, faceCentres = 0;
  for (std::size_t n = 0; n < c.building.size(); ++n) {
    std::uint16_t at[3];
    std::memcpy(at, bytes.data() + 7 * n, 6);
    EXPECT_EQ(at[0], c.building[n].at[0]);
    EXPECT_EQ(at[1], c.building[n].at[1]);
    EXPECT_EQ(at[2], c.building[n].at[2]);
    const int open = std::popcount(static_cast<unsigned>(static_cast<std::uint8_t>(bytes[7 * n + 6])));
    const int onBoundary = (at[0] % 9 == 0) + (at[1] % 9 == 0) + (at[2] % 9 == 0);
    EXPECT_EQ(open, onBoundary);
    corners += onBoundary == 3;
    faceCentres += onBoundary == 1;
  }
  EXPECT_EQ(corners, 8u);
  EXPECT_EQ(faceCentres, 6u * 8u * 8u);
}

TEST(MapCloud, TerrainHeightFieldIsTheTerrainInTrueEnu) {
  const Geodetic origin{44.0, -123.0, 100.0};
  const std::uint32_t columns = 40, rows = 30;
  std::vector<float> heights(columns * rows);
  for (std::uint32_t r = 0; r < rows; ++r)
    for (std::uint32_t c = 0; c < columns; ++c)
      heights[r * columns + c] = 2.0f + 0.25f * static_cast<float>(c); // a slope east
  VoxelMap map;
  map.frame.anchorEcef = geodeticToEcef(origin);
  map.terrain =
      TerrainModel(origin, 2.0, -20, -15, columns, rows, heights, std::vector<std::uint8_t>(columns * rows, 1));
  const MapCloud fine = decimateMap(map, {100, 256});
  EXPECT_EQ(fine.terrainColumns, columns); // one sample per cell centre
  EXPECT_EQ(fine.terrainRows, rows);
  EXPECT_DOUBLE_EQ(fine.terrainStepM, 2.0);
  for (std::uint32_t r : {0u, 7u, rows - 1}) {
    for (std::uint32_t c : {0u, 13u, columns - 1}) {
      const double e = fine.terrainWestM + c * 2.0, n = fine.terrainSouthM + r * 2.0;
      // At a cell centre the terrain is that cell's height (above the origin); the ENU plane lies
      // (e^2 + n^2) / 2R below the ellipsoid there.
      const double want = 2.0 + 0.25 * c - (e * e + n * n) / (2 * 6371000.0);
      EXPECT_NEAR(fine.terrainUpM[r * columns + c], want, 1e-4);
      EXPECT_NEAR(e, -40.0 + 1.0 + 2.0 * c, 1e-9);
    }
  }
  const MapCloud coarse = decimateMap(map, {100, 9});
  EXPECT_LE(std::max(coarse.terrainColumns, coarse.terrainRows), 9u);
  EXPECT_EQ(packTerrain(coarse).size(), 4u * coarse.terrainColumns * coarse.terrainRows);
  EXPECT_TRUE(coarse.building.empty() && coarse.foliage.empty());
}

TEST(MapCloud, RejectsBadOptions) {
  const VoxelMap map;
  EXPECT_THROW(decimateMap(map, {0, 64}), ConfigurationError);
  EXPECT_THROW(decimateMap(map, {10, 1}), ConfigurationError);
}

// The rule takes every layer of a role ("any layer of role building"): a map whose building and
// foliage voxels are split over several layers each (interleaved bricks, an empty layer, voxels
// in two layers at once) gives the cloud of the map with one layer per role, byte for byte.
TEST(MapCloud, SeveralLayersOfARoleGiveTheCloudOfTheirUnion) {
  const VoxelMap whole = testMap();
  std::vector<VoxelLayerBuilder> building(2, VoxelLayerBuilder(1 << 12)), foliage(2, VoxelLayerBuilder(1 << 12));
  std::size_t n = 0;
  const auto spread = [&](const VoxelLayer& from, std::vector<VoxelLayerBuilder>& to) {
    from.forEach([&](const VoxelIndex& v, std::uint16_t) {
      const int part = (v.i >> 3) & 1; // bricks alternate between the two layers along i
      to[static_cast<std::size_t>(part)].add(v);
      if (n++ % 7 == 0) {
        to[static_cast<std::size_t>(1 - part)].add(v); // and some voxels are in both
      }
    });
  };
  spread(whole.layer(Layer::Building), building);
  spread(whole.layer(Layer::Foliage), foliage);
  VoxelMap split;
  split.frame = whole.frame;
  const auto add = [&](Layer role, VoxelLayer voxels) {
    MapLayer l;
    l.name = std::string(layerName(role)) + std::to_string(split.layers.size());
    l.role = role;
    l.voxels = std::move(voxels);
    split.layers.push_back(std::move(l));
  };
  add(Layer::Foliage, foliage[1].build());
  add(Layer::Building, building[0].build());
  add(Layer::Foliage, VoxelLayerBuilder(1 << 12).build());
  add(Layer::Building, building[1].build());
  add(Layer::Foliage, foliage[0].build());
  for (std::size_t maxCubes : {1'000'000, 2500, 150}) {
    SCOPED_TRACE("maxCubes " + std::to_string(maxCubes));
    const MapCloud a = decimateMap(whole, {maxCubes, 64});
    const MapCloud b = decimateMap(split, {maxCubes, 64});
    EXPECT_EQ(b.level, a.level);
    EXPECT_EQ(b.occupiedCubes, a.occupiedCubes);
    EXPECT_EQ(b.building.size(), a.building.size());
    EXPECT_EQ(packCubes(b), packCubes(a));
    EXPECT_EQ(b.matrix, a.matrix);
  }
}
