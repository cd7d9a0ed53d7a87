#include "gnssray/forecast/map_cloud.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>

namespace gnssray {

namespace {

constexpr double kEarthRadiusM = 6371000.0; // mean radius, for the curvature term only

// One 8 x 8 x 8 block of cubes of a level: word z of a mask holds the slice z, bit y * 8 + x
// (the layout of VoxelBrick). Building and foliage are kept apart; a cube is occupied when
// either bit is set.
struct Block {
  std::int32_t bx = 0, by = 0, bz = 0;
  std::array<std::uint64_t, 8> building{}, foliage{};
  std::uint64_t occupied(int z) const {
    return building[static_cast<std::size_t>(z)] | foliage[static_cast<std::size_t>(z)];
  }
};

auto blockKey(const Block& b) { return std::make_tuple(b.bz, b.by, b.bx); }

// Sorts blocks by (bz, by, bx) and merges blocks of equal coordinates (masks OR-ed).
void sortAndMerge(std::vector<Block>& blocks) {
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return blockKey(a) < blockKey(b); });
  std::size_t out = 0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    if (out > 0 && blockKey(blocks[out - 1]) == blockKey(blocks[i])) {
      for (std::size_t w = 0; w < 8; ++w) {
        blocks[out - 1].building[w] |= blocks[i].building[w];
        blocks[out - 1].foliage[w] |= blocks[i].foliage[w];
      }
    } else {
      blocks[out++] = blocks[i];
    }
  }
  blocks.resize(out);
}

const Block* findBlock(const std::vector<Block>& blocks, std::int32_t bx, std::int32_t by, std::int32_t bz) {
  const auto key = std::make_tuple(bz, by, bx);
  const auto it = std::lower_bound(blocks.begin(), blocks.end(), key,
                                   [](const Block& b, const auto& k) { return blockKey(b) < k; });
  return it != blocks.end() && blockKey(*it) == key ? &*it : nullptr;
}

// The next level: each 2 x 2 x 2 group of cubes becomes one cube, occupied by a role when any of
// the eight is. Block (bx, by, bz) lands in octant (bx & 1, by & 1, bz & 1) of block
// (bx >> 1, by >> 1, bz >> 1) (arithmetic shifts: floor division, also for negative indices).
std::vector<Block> coarsen(const std::vector<Block>& blocks) {
  constexpr std::uint64_t kEvenX = 0x5555555555555555ULL, kEvenY = 0x00FF00FF00FF00FFULL;
  std::vector<Block> parents;
  parents.reserve(blocks.size() / 4 + 1);
  const auto reduce = [](const std::array<std::uint64_t, 8>& m, int zz) {
    std::uint64_t w = m[static_cast<std::size_t>(2 * zz)] | m[static_cast<std::size_t>(2 * zz + 1)];
    w |= w >> 1;
    w |= w >> 8;
    return w & kEvenX & kEvenY; // bit (2 y2) * 8 + 2 x2 set when the 2 x 2 x 2 group holds any
  };
  for (const Block& b : blocks) {
    Block p;
    p.bx = b.bx >> 1;
    p.by = b.by >> 1;
    p.bz = b.bz >> 1;
    const int ox = (b.bx & 1) * 4, oy = (b.by & 1) * 4, oz = (b.bz & 1) * 4;
    for (int zz = 0; zz < 4; ++zz) {
      const std::uint64_t wb = reduce(b.building, zz), wf = reduce(b.foliage, zz);
      for (int y2 = 0; y2 < 4; ++y2) {
        for (int x2 = 0; x2 < 4; ++x2) {
          const std::uint64_t from = std::uint64_t{1} << (2 * y2 * 8 + 2 * x2);
          const std::uint64_t to = std::uint64_t{1} << ((oy + y2) * 8 + ox + x2);
          if (wb & from) {
            p.building[static_cast<std::size_t>(oz + zz)] |= to;
          }
          if (wf & from) {
            p.foliage[static_cast<std::size_t>(oz + zz)] |= to;
          }
        }
      }
    }
    parents.push_back(p);
  }
  sortAndMerge(parents);
  return parents;
}

// The visible cubes of a block, slice by slice: occupied with at least one empty face neighbour
// (the neighbours across the block's faces are looked up in the adjacent blocks).
struct Visible {
  std::array<std::uint64_t, 8> building{}, foliage{};
  /// Per slice, the cubes whose neighbour is empty across each face (+i, -i, +j, -j, +k, -k).
  std::array<std::array<std::uint64_t, 6>, 8> open{};
};

Visible visibleCubes(const std::vector<Block>& blocks, const Block& b) {
  constexpr std::uint64_t kCol0 = 0x0101010101010101ULL, kCol7 = kCol0 << 7;
  constexpr std::uint64_t kRow0 = 0xFFULL, kRow7 = kRow0 << 56;
  const Block* xp = findBlock(blocks, b.bx + 1, b.by, b.bz);
  const Block* xm = findBlock(blocks, b.bx - 1, b.by, b.bz);
  const Block* yp = findBlock(blocks, b.bx, b.by + 1, b.bz);
  const Block* ym = findBlock(blocks, b.bx, b.by - 1, b.bz);
  const Block* zp = findBlock(blocks, b.bx, b.by, b.bz + 1);
  const Block* zm = findBlock(blocks, b.bx, b.by, b.bz - 1);
  Visible v;
  for (int z = 0; z < 8; ++z) {
    const std::uint64_t occ = b.occupied(z);
    if (!occ) {
      continue;
    }
    const std::uint64_t px = ((occ >> 1) & ~kCol7) | (xp ? (xp->occupied(z) & kCol0) << 7 : 0);
    const std::uint64_t mx = ((occ << 1) & ~kCol0) | (xm ? (xm->occupied(z) & kCol7) >> 7 : 0);
    const std::uint64_t py = (occ >> 8) | (yp ? (yp->occupied(z) & kRow0) << 56 : 0);
    const std::uint64_t my = (occ << 8) | (ym ? (ym->occupied(z) & kRow7) >> 56 : 0);
    const std::uint64_t pz = z < 7 ? b.occupied(z + 1) : (zp ? zp->occupied(0) : 0);
    const std::uint64_t mz = z > 0 ? b.occupied(z - 1) : (zm ? zm->occupied(7) : 0);
    const std::uint64_t shown = occ & ~(px & mx & py & my & pz & mz);
    const auto w = static_cast<std::size_t>(z);
    v.open[w] = {~px, ~mx, ~py, ~my, ~pz, ~mz};
    v.building[w] = b.building[w] & shown;
    v.foliage[w] = b.foliage[w] & ~b.building[w] & shown;
  }
  return v;
}

/// The occupied and kept cubes of a level, and the smallest cube index of the kept cubes per
/// axis (the cloud's origin, should this level be the one kept).
struct Counts {
  std::size_t occupied = 0, kept = 0;
  std::array<std::int32_t, 3> minCell = {std::numeric_limits<std::int32_t>::max(),
                                         std::numeric_limits<std::int32_t>::max(),
                                         std::numeric_limits<std::int32_t>::max()};
};

/// The counts of blocks [first, last).
Counts countRange(const std::vector<Block>& blocks, std::size_t first, std::size_t last) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(first, last, 256), Counts{},
      [&](const tbb::blocked_range<std::size_t>& range, Counts c) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          const Block& b = blocks[i];
          const Visible v = visibleCubes(blocks, b);
          for (int z = 0; z < 8; ++z) {
            const auto w = static_cast<std::size_t>(z);
            c.occupied += static_cast<std::size_t>(std::popcount(b.occupied(z)));
            c.kept += static_cast<std::size_t>(std::popcount(v.building[w]) + std::popcount(v.foliage[w]));
            const std::uint64_t any = v.building[w] | v.foliage[w];
            if (!any) {
              continue;
            }
            c.minCell[2] = std::min(c.minCell[2], b.bz * kBrickSize + z);
            c.minCell[1] = std::min(c.minCell[1], b.by * kBrickSize + std::countr_zero(any) / 8);
            std::uint64_t columns = any | any >> 32;
            columns |= columns >> 16;
            columns |= columns >> 8;
            c.minCell[0] = std::min(c.minCell[0], b.bx * kBrickSize + std::countr_zero(columns & 0xFF));
          }
        }
        return c;
      },
      [](Counts a, const Counts& b) {
        a.occupied += b.occupied;
        a.kept += b.kept;
        for (std::size_t axis = 0; axis < 3; ++axis) {
          a.minCell[axis] = std::min(a.minCell[axis], b.minCell[axis]);
        }
        return a;
      });
}

/// The counts of a level, a sixteenth of the blocks at a time: once more than `limit` cubes are
/// kept the level is too fine whatever the rest holds, and counting stops (`complete` false;
/// the counts are then partial and not used).
struct LevelCounts {
  Counts counts;
  bool complete = true;
};

LevelCounts countCubes(const std::vector<Block>& blocks, std::size_t limit) {
  LevelCounts out;
  const std::size_t slice = std::max<std::size_t>(4096, blocks.size() / 16);
  for (std::size_t first = 0; first < blocks.size(); first += slice) {
    const Counts c = countRange(blocks, first, std::min(blocks.size(), first + slice));
    out.counts.occupied += c.occupied;
    out.counts.kept += c.kept;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      out.counts.minCell[axis] = std::min(out.counts.minCell[axis], c.minCell[axis]);
    }
    if (out.counts.kept > limit && first + slice < blocks.size()) {
      out.complete = false;
      break;
    }
  }
  return out;
}

/// The kept cubes of `blocks` relative to `minCell`, in block order (building, then foliage),
/// emitted a run of blocks at a time in parallel and joined in order.
void emitCubes(const std::vector<Block>& blocks, const std::array<std::int32_t, 3>& minCell, MapCloud& cloud,
               std::size_t kept) {
  constexpr std::size_t kRun = 512; // blocks per run
  const std::size_t runs = (blocks.size() + kRun - 1) / kRun;
  std::vector<std::array<std::vector<CloudCube>, 2>> parts(runs);
  tbb::parallel_for(std::size_t{0}, runs, [&](std::size_t run) {
    for (std::size_t i = run * kRun; i < std::min(blocks.size(), (run + 1) * kRun); ++i) {
      const Block& b = blocks[i];
      const Visible v = visibleCubes(blocks, b);
      const auto emit = [&](const std::array<std::uint64_t, 8>& mask, std::vector<CloudCube>& out) {
        for (int z = 0; z < 8; ++z) {
          for (std::uint64_t bits = mask[static_cast<std::size_t>(z)]; bits; bits &= bits - 1) {
            const int local = std::countr_zero(bits);
            std::uint8_t faces = 0;
            for (unsigned f = 0; f < 6; ++f) {
              faces |= static_cast<std::uint8_t>(((v.open[static_cast<std::size_t>(z)][f] >> local) & 1U) << f);
            }
            out.push_back({{static_cast<std::uint16_t>(b.bx * kBrickSize + (local & 7) - minCell[0]),
                            static_cast<std::uint16_t>(b.by * kBrickSize + (local >> 3) - minCell[1]),
                            static_cast<std::uint16_t>(b.bz * kBrickSize + z - minCell[2])},
                           faces});
          }
        }
      };
      emit(v.building, parts[run][0]);
      emit(v.foliage, parts[run][1]);
    }
  });
  std::size_t building = 0, foliage = 0;
  for (const auto& part : parts) {
    building += part[0].size();
    foliage += part[1].size();
  }
  if (building + foliage != kept) {
    throw ProcessingError("3-D view: " + std::to_string(building + foliage) + " cubes emitted, " +
                          std::to_string(kept) + " counted");
  }
  cloud.building.reserve(building);
  cloud.foliage.reserve(foliage);
  for (const auto& part : parts) {
    cloud.building.insert(cloud.building.end(), part[0].begin(), part[0].end());
    cloud.foliage.insert(cloud.foliage.end(), part[1].begin(), part[1].end());
  }
}

/// The map's bricks as blocks sorted by (bz, by, bx), one per brick position with the masks of
/// every layer OR-ed by role. Each layer's bricks are sorted already (VoxelLayer), so the layers
/// are merged in one pass each; sortAndMerge gives the same blocks from any order.
std::vector<Block> mapBlocks(const VoxelMap& map) {
  std::vector<Block> blocks, merged;
  for (const auto& layer : map.layers) {
    const auto bricks = layer.voxels.bricks();
    const bool building = layer.role == Layer::Building;
    const auto toBlock = [&](const VoxelBrick& brick) {
      Block b;
      b.bx = brick.bx;
      b.by = brick.by;
      b.bz = brick.bz;
      (building ? b.building : b.foliage) = brick.mask;
      return b;
    };
    const auto brickKey = [](const VoxelBrick& b) { return std::make_tuple(b.bz, b.by, b.bx); };
    if (!std::is_sorted(bricks.begin(), bricks.end(),
                        [&](const VoxelBrick& a, const VoxelBrick& b) { return brickKey(a) < brickKey(b); })) {
      for (const VoxelBrick& brick : bricks) {
        blocks.push_back(toBlock(brick));
      }
      sortAndMerge(blocks);
      continue;
    }
    merged.clear();
    merged.reserve(blocks.size() + bricks.size());
    const auto append = [&](const Block& b) {
      if (!merged.empty() && blockKey(merged.back()) == blockKey(b)) {
        for (std::size_t w = 0; w < 8; ++w) {
          merged.back().building[w] |= b.building[w];
          merged.back().foliage[w] |= b.foliage[w];
        }
      } else {
        merged.push_back(b);
      }
    };
    std::size_t i = 0, j = 0;
    while (i < blocks.size() || j < bricks.size()) {
      if (j == bricks.size() || (i < blocks.size() && blockKey(blocks[i]) <= brickKey(bricks[j]))) {
        append(blocks[i++]);
      } else {
        append(toBlock(bricks[j++]));
      }
    }
    blocks.swap(merged);
  }
  return blocks;
}

void appendLittleEndian(std::string& out, const void* value, std::size_t bytes) {
  static_assert(std::endian::native == std::endian::little, "packed page data assumes a little-endian host");
  out.append(static_cast<const char*>(value), bytes);
}

void sampleTerrain(const VoxelMap& map, const EnuFrame& enu, std::uint32_t maxSide, MapCloud& cloud) {
  const TerrainModel& t = map.terrain;
  if (t.empty()) {
    return;
  }
  const double cell = t.cellSizeM();
  const double west = t.firstCellEast() * cell, south = t.firstCellNorth() * cell;
  const double width = t.columns() * cell, height = t.rows() * cell;
  // Samples at the terrain cells' centres, or spaced wider so that the long side has maxSide.
  const double step = std::max(cell, std::max(width, height) / (maxSide - 1));
  cloud.terrainStepM = step;
  cloud.terrainWestM = west + std::min(cell, step) / 2;
  cloud.terrainSouthM = south + std::min(cell, step) / 2;
  cloud.terrainColumns = static_cast<std::uint32_t>(std::floor((width - std::min(cell, step)) / step)) + 1;
  cloud.terrainRows = static_cast<std::uint32_t>(std::floor((height - std::min(cell, step)) / step)) + 1;
  cloud.terrainUpM.assign(std::size_t{cloud.terrainColumns} * cloud.terrainRows,
                          std::numeric_limits<float>::quiet_NaN());
  const double originHeight = enu.originGeodetic().heightM;
  for (std::uint32_t r = 0; r < cloud.terrainRows; ++r) {
    for (std::uint32_t c = 0; c < cloud.terrainColumns; ++c) {
      const double e = cloud.terrainWestM + c * step, n = cloud.terrainSouthM + r * step;
      if (const auto g = t.heightAtEnu(e, n)) {
        // Heights are above the ellipsoid; the ENU plane falls below it by (e^2 + n^2) / 2R.
        cloud.terrainUpM[std::size_t{r} * cloud.terrainColumns + c] =
            static_cast<float>(g->heightM - originHeight - (e * e + n * n) / (2 * kEarthRadiusM));
      }
    }
  }
}

} // namespace

MapCloud decimateMap(const VoxelMap& map, const MapCloudOptions& options) {
  if (options.maxCubes < 1) {
    throw ConfigurationError("3-D view: at least one cube must be allowed (maxCubes >= 1)");
  }
  if (options.maxTerrainSide < 2) {
    throw ConfigurationError("3-D view: the terrain height field needs at least 2 samples a side, got " +
                             std::to_string(options.maxTerrainSide));
  }
  const EnuFrame enu = map.terrain.empty() ? EnuFrame(map.anchorGeodetic()) : map.terrain.frame();
  MapCloud cloud;
  cloud.origin = enu.originGeodetic();
  cloud.voxelSizeM = map.frame.voxelSizeM;
  cloud.maxCubes = options.maxCubes;
  sampleTerrain(map, enu, options.maxTerrainSide, cloud);

  for (const auto& layer : map.layers) {
    cloud.mapVoxels += layer.voxels.voxelCount();
  }
  std::vector<Block> blocks = mapBlocks(map);
  // Cubes count from the corner of the lowest brick (i0, j0, k0), so that indices are
  // non-negative and coarsening ends in one cube.
  std::int32_t first[3] = {0, 0, 0};
  if (!blocks.empty()) {
    first[0] = first[1] = first[2] = std::numeric_limits<std::int32_t>::max();
    for (const Block& b : blocks) {
      first[0] = std::min(first[0], b.bx);
      first[1] = std::min(first[1], b.by);
      first[2] = std::min(first[2], b.bz);
    }
    for (Block& b : blocks) {
      b.bx -= first[0];
      b.by -= first[1];
      b.bz -= first[2];
    }
  }

  int level = 0;
  // A partial count (LevelCounts::complete false) has more than maxCubes kept, so the loop goes
  // on: the counts it ends with are complete.
  Counts counts = countCubes(blocks, options.maxCubes).counts;
  const auto fits = [&] {
    if (blocks.empty()) {
      return true;
    }
    std::int64_t lo[3] = {blocks[0].bx, blocks[0].by, blocks[0].bz}, hi[3] = {lo[0], lo[1], lo[2]};
    for (const Block& b : blocks) {
      const std::int64_t c[3] = {b.bx, b.by, b.bz};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c[a]);
        hi[a] = std::max(hi[a], c[a]);
      }
    }
    for (int a = 0; a < 3; ++a) {
      if ((hi[a] - lo[a] + 1) * kBrickSize > kMaxCloudSide) {
        return false;
      }
    }
    return true;
  };
  while (counts.kept > options.maxCubes || !fits()) {
    blocks = coarsen(blocks);
    counts = countCubes(blocks, options.maxCubes).counts;
    ++level;
  }
  cloud.level = level;
  cloud.cubeEdgeM = std::ldexp(map.frame.voxelSizeM, level);
  cloud.occupiedCubes = counts.occupied;

  std::array<std::int32_t, 3> minCell = {0, 0, 0};
  if (!blocks.empty()) {
    minCell = counts.minCell; // the kept cubes of the level kept, found while counting them
    emitCubes(blocks, minCell, cloud, counts.kept);
  }

  // ENU of the centre of cube a (absolute cube index): the centre of the voxel whose continuous
  // index is a 2^L + (2^L - 1) / 2 from voxel (0, 0, 0)'s centre.
  const double scale = std::ldexp(1.0, level);
  const Eigen::Matrix3d voxelStep = enu.ecefToEnuRotation() * map.frame.voxelSizeM;
  const Eigen::Vector3d base = enu.toEnu(map.frame.centerEcef({0, 0, 0}));
  const Eigen::Vector3d corner(first[0] * kBrickSize, first[1] * kBrickSize, first[2] * kBrickSize);
  const Eigen::Vector3d lowest(minCell[0], minCell[1], minCell[2]);
  const Eigen::Vector3d translation =
      base + voxelStep * (corner + lowest * scale + Eigen::Vector3d::Constant((scale - 1) / 2));
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      cloud.matrix[static_cast<std::size_t>(c * 4 + r)] = voxelStep(r, c) * scale;
    }
    cloud.matrix[static_cast<std::size_t>(12 + c)] = translation(c);
  }
  cloud.matrix[15] = 1;
  return cloud;
}

std::string packCubes(const MapCloud& cloud) {
  std::string out;
  out.reserve(cloud.keptCubes() * 7);
  for (const auto* cubes : {&cloud.building, &cloud.foliage}) {
    for (const auto& c : *cubes) {
      appendLittleEndian(out, c.at.data(), 6);
      out.push_back(static_cast<char>(c.faces));
    }
  }
  return out;
}

std::string packTerrain(const MapCloud& cloud) {
  std::string out;
  out.reserve(cloud.terrainUpM.size() * 4);
  appendLittleEndian(out, cloud.terrainUpM.data(), cloud.terrainUpM.size() * sizeof(float));
  return out;
}

} // namespace gnssray
