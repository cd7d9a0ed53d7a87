#include "gnssray/voxel/voxel_layer.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

namespace gnssray {

namespace {

constexpr std::int32_t kBrickBias = 1 << 17; // brick coordinates in [-2^17, 2^17) -> 18 bits
constexpr std::uint64_t kField = (1U << 18) - 1;

std::int32_t brickOf(std::int32_t i) { return i >> kBrickShift; } // arithmetic shift: floor division
unsigned localOf(const VoxelIndex& v) { return static_cast<unsigned>((v.i & 7) | ((v.j & 7) << 3) | ((v.k & 7) << 6)); }

std::uint64_t packKey(const VoxelIndex& v) {
  const auto bx = static_cast<std::uint64_t>(brickOf(v.i) + kBrickBias);
  const auto by = static_cast<std::uint64_t>(brickOf(v.j) + kBrickBias);
  const auto bz = static_cast<std::uint64_t>(brickOf(v.k) + kBrickBias);
  return (bz << 45) | (by << 27) | (bx << 9) | localOf(v);
}

std::uint64_t brickPart(std::uint64_t key) { return key >> 9; }

void unpackBrick(std::uint64_t key, std::int32_t& bx, std::int32_t& by, std::int32_t& bz) {
  bx = static_cast<std::int32_t>((key >> 9) & kField) - kBrickBias;
  by = static_cast<std::int32_t>((key >> 27) & kField) - kBrickBias;
  bz = static_cast<std::int32_t>((key >> 45) & kField) - kBrickBias;
}

VoxelIndex voxelOf(const VoxelBrick& b, unsigned local) {
  return {b.bx * kBrickSize + static_cast<std::int32_t>(local & 7),
          b.by * kBrickSize + static_cast<std::int32_t>((local >> 3) & 7),
          b.bz * kBrickSize + static_cast<std::int32_t>(local >> 6)};
}

bool brickLess(const VoxelBrick& b, std::int32_t bx, std::int32_t by, std::int32_t bz) {
  if (b.bz != bz) return b.bz < bz;
  if (b.by != by) return b.by < by;
  return b.bx < bx;
}

} // namespace

std::string_view layerName(Layer layer) { return layer == Layer::Building ? "building" : "foliage"; }

std::optional<Layer> layerFromName(std::string_view name) {
  for (std::size_t r = 0; r < kLayerRoleCount; ++r) {
    if (layerName(static_cast<Layer>(r)) == name) {
      return static_cast<Layer>(r);
    }
  }
  return std::nullopt;
}

VoxelIndex GridFrame::indexOf(const Eigen::Vector3d& ecef) const {
  const Eigen::Vector3d g = toGrid(ecef);
  return {static_cast<std::int32_t>(std::floor(g.x())), static_cast<std::int32_t>(std::floor(g.y())),
          static_cast<std::int32_t>(std::floor(g.z()))};
}

unsigned VoxelBrick::rank(unsigned local) const {
  unsigned r = 0;
  const unsigned word = local >> 6;
  for (unsigned w = 0; w < word; ++w) {
    r += static_cast<unsigned>(std::popcount(mask[w]));
  }
  const unsigned bit = local & 63;
  if (bit) {
    r += static_cast<unsigned>(std::popcount(mask[word] & ((std::uint64_t{1} << bit) - 1)));
  }
  return r;
}

unsigned VoxelBrick::population() const {
  unsigned r = 0;
  for (auto w : mask) {
    r += static_cast<unsigned>(std::popcount(w));
  }
  return r;
}

void IndexBox::extend(const VoxelIndex& v) {
  min = {std::min(min.i, v.i), std::min(min.j, v.j), std::min(min.k, v.k)};
  max = {std::max(max.i, v.i), std::max(max.j, v.j), std::max(max.k, v.k)};
}

namespace {

// Extends `box` by the occupied voxels of a brick (not its corners, which would overstate the
// bounds by up to 7 voxels). The bounds of a set are its least and greatest index along each
// axis apart, so they follow from which layers (mask words: k), rows (bytes of a word: j) and
// columns (bit i of each byte) hold any voxel, without visiting the voxels.
void extendByOccupied(IndexBox& box, const VoxelBrick& b) {
  std::uint64_t any = 0;
  int kLo = kBrickSize, kHi = -1;
  for (int w = 0; w < 8; ++w) {
    const std::uint64_t word = b.mask[static_cast<std::size_t>(w)];
    any |= word;
    if (word != 0) {
      kLo = std::min(kLo, w);
      kHi = w;
    }
  }
  if (any == 0) {
    return;
  }
  std::uint8_t columns = 0, rows = 0; // bit i: column i occupied; bit j: row j occupied
  for (int j = 0; j < 8; ++j) {
    const auto row = static_cast<std::uint8_t>(any >> (8 * j));
    columns |= row;
    rows |= static_cast<std::uint8_t>((row != 0) << j);
  }
  const int iLo = std::countr_zero(columns), iHi = 7 - std::countl_zero(columns);
  const int jLo = std::countr_zero(rows), jHi = 7 - std::countl_zero(rows);
  box.extend({b.bx * kBrickSize + iLo, b.by * kBrickSize + jLo, b.bz * kBrickSize + kLo});
  box.extend({b.bx * kBrickSize + iHi, b.by * kBrickSize + jHi, b.bz * kBrickSize + kHi});
}

} // namespace

VoxelLayer::VoxelLayer(std::vector<VoxelBrick> bricks, std::vector<std::uint16_t> counts)
    : m_bricks(std::move(bricks)), m_counts(std::move(counts)) {
  std::uint64_t expected = 0;
  for (std::size_t n = 0; n < m_bricks.size(); ++n) {
    const auto& b = m_bricks[n];
    if (n > 0 && !brickLess(m_bricks[n - 1], b.bx, b.by, b.bz)) {
      throw Error("voxel layer: bricks are not sorted or not unique at brick " + std::to_string(n));
    }
    if (b.firstCount != expected) {
      throw Error("voxel layer: brick " + std::to_string(n) + " count offset " + std::to_string(b.firstCount) +
                  ", expected " + std::to_string(expected));
    }
    const unsigned pop = b.population();
    if (pop == 0) {
      throw Error("voxel layer: brick " + std::to_string(n) + " is empty");
    }
    expected += pop;
    extendByOccupied(m_bounds, b);
  }
  if (expected != m_counts.size()) {
    throw Error("voxel layer: " + std::to_string(m_counts.size()) + " counts for " + std::to_string(expected) +
                " occupied voxels");
  }
  for (std::size_t n = 0; n < m_counts.size(); ++n) {
    if (m_counts[n] == 0) {
      throw Error("voxel layer: occupied voxel " + std::to_string(n) + " has a zero count");
    }
  }
}

std::ptrdiff_t VoxelLayer::findBrick(std::int32_t bx, std::int32_t by, std::int32_t bz) const {
  const auto it = std::lower_bound(m_bricks.begin(), m_bricks.end(), 0,
                                   [&](const VoxelBrick& b, int) { return brickLess(b, bx, by, bz); });
  if (it == m_bricks.end() || it->bx != bx || it->by != by || it->bz != bz) {
    return -1;
  }
  return it - m_bricks.begin();
}

std::ptrdiff_t VoxelLayer::rankOf(const VoxelIndex& v) const {
  const auto n = findBrick(brickOf(v.i), brickOf(v.j), brickOf(v.k));
  if (n < 0) {
    return -1;
  }
  const auto& b = m_bricks[static_cast<std::size_t>(n)];
  const unsigned local = localOf(v);
  if (!b.occupied(local)) {
    return -1;
  }
  return static_cast<std::ptrdiff_t>(b.firstCount + b.rank(local));
}

std::uint16_t VoxelLayer::count(const VoxelIndex& v) const {
  const auto r = rankOf(v);
  return r < 0 ? 0 : m_counts[static_cast<std::size_t>(r)];
}

void VoxelLayer::forEach(const std::function<void(const VoxelIndex&, std::uint16_t)>& fn) const {
  for (const auto& b : m_bricks) {
    std::uint32_t c = b.firstCount;
    for (unsigned w = 0; w < 8; ++w) {
      std::uint64_t bits = b.mask[w];
      while (bits) {
        const unsigned local = w * 64 + static_cast<unsigned>(std::countr_zero(bits));
        bits &= bits - 1;
        fn(voxelOf(b, local), m_counts[c++]);
      }
    }
  }
}

std::size_t VoxelLayer::memoryBytes() const {
  return m_bricks.size() * sizeof(VoxelBrick) + m_counts.size() * sizeof(std::uint16_t);
}

VoxelLayerBuilder::VoxelLayerBuilder(std::size_t stagingKeys) : m_stagingLimit(std::max<std::size_t>(stagingKeys, 1)) {}

void VoxelLayerBuilder::add(const VoxelIndex& v, std::uint32_t n) {
  if (std::abs(v.i) > kMaxVoxelIndex || std::abs(v.j) > kMaxVoxelIndex || std::abs(v.k) > kMaxVoxelIndex) {
    throw ProcessingError("voxel (" + std::to_string(v.i) + ", " + std::to_string(v.j) + ", " + std::to_string(v.k) +
                          ") is more than " + std::to_string(kMaxVoxelIndex) +
                          " voxels from the anchor; use a larger voxel size or split the survey");
  }
  const std::uint64_t key = packKey(v);
  for (std::uint32_t c = 0; c < n; ++c) {
    if (m_staging.size() >= m_stagingLimit) {
      flush();
    }
    m_staging.push_back(key);
  }
}

void VoxelLayerBuilder::flush() {
  if (m_staging.empty()) {
    return;
  }
  std::sort(m_staging.begin(), m_staging.end());
  std::vector<std::uint64_t> keys;
  std::vector<std::uint16_t> counts;
  keys.reserve(m_keys.size() + m_staging.size());
  counts.reserve(m_keys.size() + m_staging.size());
  std::size_t a = 0;
  std::size_t s = 0;
  const auto push = [&](std::uint64_t key, std::uint32_t n) {
    if (!keys.empty() && keys.back() == key) {
      counts.back() = static_cast<std::uint16_t>(std::min<std::uint32_t>(65535U, counts.back() + n));
    } else {
      keys.push_back(key);
      counts.push_back(static_cast<std::uint16_t>(std::min<std::uint32_t>(65535U, n)));
    }
  };
  while (a < m_keys.size() || s < m_staging.size()) {
    if (s >= m_staging.size() || (a < m_keys.size() && m_keys[a] <= m_staging[s])) {
      push(m_keys[a], m_keyCounts[a]);
      ++a;
    } else {
      push(m_staging[s], 1);
      ++s;
    }
  }
  m_keys = std::move(keys);
  m_keyCounts = std::move(counts);
  m_keys.shrink_to_fit();
  m_keyCounts.shrink_to_fit();
  m_staging.clear();
}

void VoxelLayerBuilder::merge(VoxelLayerBuilder&& other) {
  other.flush();
  flush();
  // Stage the other's distinct keys with their counts by merging the sorted arrays directly.
  std::vector<std::uint64_t> keys;
  std::vector<std::uint16_t> counts;
  keys.reserve(m_keys.size() + other.m_keys.size());
  counts.reserve(keys.capacity());
  std::size_t a = 0, b = 0;
  while (a < m_keys.size() || b < other.m_keys.size()) {
    if (b >= other.m_keys.size() || (a < m_keys.size() && m_keys[a] < other.m_keys[b])) {
      keys.push_back(m_keys[a]);
      counts.push_back(m_keyCounts[a++]);
    } else if (a >= m_keys.size() || other.m_keys[b] < m_keys[a]) {
      keys.push_back(other.m_keys[b]);
      counts.push_back(other.m_keyCounts[b++]);
    } else {
      keys.push_back(m_keys[a]);
      counts.push_back(static_cast<std::uint16_t>(
          std::min<std::uint32_t>(65535U, std::uint32_t{m_keyCounts[a]} + other.m_keyCounts[b])));
      ++a;
      ++b;
    }
  }
  m_keys = std::move(keys);
  m_keyCounts = std::move(counts);
  other.m_keys.clear();
  other.m_keyCounts.clear();
}

std::size_t VoxelLayerBuilder::distinctVoxels() {
  flush();
  return m_keys.size();
}

VoxelLayer VoxelLayerBuilder::build() {
  flush();
  std::vector<VoxelBrick> bricks;
  for (std::size_t n = 0; n < m_keys.size(); ++n) {
    const std::uint64_t key = m_keys[n];
    if (bricks.empty() || brickPart(m_keys[n - 1]) != brickPart(key) || n == 0) {
      VoxelBrick b;
      unpackBrick(key, b.bx, b.by, b.bz);
      b.firstCount = static_cast<std::uint32_t>(n);
      bricks.push_back(b);
    }
    const unsigned local = static_cast<unsigned>(key & 511U);
    bricks.back().mask[local >> 6] |= std::uint64_t{1} << (local & 63);
  }
  std::vector<std::uint16_t> counts = std::move(m_keyCounts);
  m_keys = {};
  m_keyCounts = {};
  return VoxelLayer(std::move(bricks), std::move(counts));
}

} // namespace gnssray
