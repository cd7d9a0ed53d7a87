#include "gnssray/raycast/raycaster.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace gnssray {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFU;
constexpr int kSuperShift = 6; // a super cell is 64^3 voxels = 8^3 bricks
constexpr std::size_t kSlotsPerBlock = 512;
// Super grids above this many cells (1 GiB of indices) are refused: such a map spans tens of
// kilometres of ECEF-aligned bounding box and wants tiling, not one grid.
constexpr std::size_t kMaxSuperCells = std::size_t{1} << 28;

// Portable population count (the build targets baseline x86-64, where std::popcount becomes a
// libgcc call).
inline unsigned popcount64(std::uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ULL);
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  return static_cast<unsigned>((x * 0x0101010101010101ULL) >> 56);
}

inline unsigned localOf(std::int32_t i, std::int32_t j, std::int32_t k) {
  return static_cast<unsigned>((i & 7) | ((j & 7) << 3) | ((k & 7) << 6));
}

inline unsigned slotOfBrick(std::int32_t bx, std::int32_t by, std::int32_t bz) {
  return static_cast<unsigned>((bx & 7) | ((by & 7) << 3) | ((bz & 7) << 6));
}

template <typename B>
inline bool testBit(const B& b, unsigned local) {
  return (b.mask[local >> 6] >> (local & 63)) & 1U;
}

const VoxelLayer& emptyLayer() {
  static const VoxelLayer empty;
  return empty;
}

std::int32_t axisOf(const VoxelIndex& v, int a) { return a == 0 ? v.i : a == 1 ? v.j : v.k; }

// Calls f.template operator()<L>() for each layer L whose bit is set in kPresent, in order, until
// one returns true; true when one did. With kPresent a constant, absent layers cost nothing.
template <unsigned kPresent, typename F>
inline bool anyPresent(F&& f) {
  return [&]<std::size_t... L>(std::index_sequence<L...>) {
    return ((((kPresent >> L) & 1U) != 0 && f.template operator()<L>()) || ...);
  }
  (std::make_index_sequence<kMaxLayers>{});
}

} // namespace

bool RayStats::operator==(const RayStats& o) const {
  for (std::size_t l = 0; l < kLayerRoleCount; ++l) {
    const auto& a = layers[l];
    const auto& b = o.layers[l];
    if (a.voxels != b.voxels || a.lengthM != b.lengthM || a.points != b.points || a.firstM != b.firstM) {
      return false;
    }
  }
  return true;
}

namespace {

std::vector<RaycastLayer> layersOfMap(const VoxelMap& map) {
  if (map.layers.size() > kMaxLayers) {
    throw ProcessingError("raycaster: the map has " + std::to_string(map.layers.size()) + " layers, at most " +
                          std::to_string(kMaxLayers) + " are supported");
  }
  std::vector<RaycastLayer> out;
  for (const auto& l : map.layers) {
    out.push_back({&l.voxels, l.role});
  }
  return out;
}

} // namespace

VoxelRaycaster::VoxelRaycaster(const GridFrame& frame, const VoxelLayer& building, const VoxelLayer& foliage)
    : VoxelRaycaster(frame, std::array<RaycastLayer, 2>{{{&building, Layer::Building}, {&foliage, Layer::Foliage}}}) {}

VoxelRaycaster::VoxelRaycaster(const VoxelMap& map) : VoxelRaycaster(map.frame, layersOfMap(map)) {}

VoxelRaycaster::VoxelRaycaster(const GridFrame& frame, std::span<const RaycastLayer> layers)
    : m_frame(frame), m_layerCount(layers.size()) {
  if (!(frame.voxelSizeM > 0.0)) {
    throw ProcessingError("raycaster: voxel size must be > 0 m");
  }
  if (layers.size() > kMaxLayers) {
    throw ProcessingError("raycaster: " + std::to_string(layers.size()) + " layers, at most " +
                          std::to_string(kMaxLayers) + " are supported");
  }
  for (std::size_t l = 0; l < kMaxLayers; ++l) {
    m_layers[l] = l < layers.size() && layers[l].voxels ? layers[l].voxels : &emptyLayer();
    m_roles[l] = l < layers.size() ? layers[l].role : Layer::Building;
    if (static_cast<std::size_t>(m_roles[l]) >= kLayerRoleCount) {
      throw ProcessingError("raycaster: layer " + std::to_string(l) + " has an unknown role");
    }
    if (!m_layers[l]->empty()) {
      m_bounds.extend(m_layers[l]->bounds().min);
      m_bounds.extend(m_layers[l]->bounds().max);
    }
  }
  if (m_bounds.empty()) {
    return;
  }
  std::size_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    m_superMin[a] = axisOf(m_bounds.min, a) >> kSuperShift;
    m_superDim[a] = (axisOf(m_bounds.max, a) >> kSuperShift) - m_superMin[a] + 1;
    cells *= static_cast<std::size_t>(m_superDim[a]);
  }
  if (cells > kMaxSuperCells) {
    throw ProcessingError("raycaster: the layers span " + std::to_string(m_superDim[0] * 64) + " x " +
                          std::to_string(m_superDim[1] * 64) + " x " + std::to_string(m_superDim[2] * 64) +
                          " voxels; split the map into tiles");
  }
  m_super.assign(cells, kNone);
  Slot none;
  none.brick.fill(kNone);
  for (std::size_t l = 0; l < m_layerCount; ++l) {
    const auto bricks = m_layers[l]->bricks();
    m_bricks[l].resize(bricks.size());
    m_meta[l].resize(bricks.size());
    for (std::size_t n = 0; n < bricks.size(); ++n) {
      const VoxelBrick& b = bricks[n];
      const std::size_t sx = static_cast<std::size_t>((b.bx >> 3) - m_superMin[0]);
      const std::size_t sy = static_cast<std::size_t>((b.by >> 3) - m_superMin[1]);
      const std::size_t sz = static_cast<std::size_t>((b.bz >> 3) - m_superMin[2]);
      std::uint32_t& block =
          m_super[(sz * static_cast<std::size_t>(m_superDim[1]) + sy) * static_cast<std::size_t>(m_superDim[0]) + sx];
      if (block == kNone) {
        block = static_cast<std::uint32_t>(m_slots.size() / kSlotsPerBlock);
        m_slots.resize(m_slots.size() + kSlotsPerBlock, none);
        m_blockMasks.push_back({});
      }
      const unsigned slot = slotOfBrick(b.bx, b.by, b.bz);
      m_slots[block * kSlotsPerBlock + slot].brick[l] = static_cast<std::uint32_t>(n);
      m_blockMasks[block].bits[slot >> 6] |= std::uint64_t{1} << (slot & 63);
      m_bricks[l][n].mask = b.mask;
      BrickMeta& meta = m_meta[l][n];
      meta.firstCount = b.firstCount;
      std::uint16_t run = 0;
      for (std::size_t w = 0; w < 8; ++w) {
        meta.prefix[w] = run;
        run = static_cast<std::uint16_t>(run + popcount64(b.mask[w]));
      }
    }
  }
  m_slots.shrink_to_fit();
  m_blockMasks.shrink_to_fit();

  // The height slab: the local vertical at the middle of the bounds, and the lowest and highest
  // corner of any occupied voxel along it.
  const Eigen::Vector3d mid(0.5 * (m_bounds.min.i + m_bounds.max.i + 1), 0.5 * (m_bounds.min.j + m_bounds.max.j + 1),
                            0.5 * (m_bounds.min.k + m_bounds.max.k + 1));
  const Geodetic g = ecefToGeodetic(frame.toEcef(mid));
  const double lat = g.latDeg * M_PI / 180.0;
  const double lon = g.lonDeg * M_PI / 180.0;
  m_up = Eigen::Vector3d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const double half = 0.5 * (std::abs(m_up.x()) + std::abs(m_up.y()) + std::abs(m_up.z()));
  double lo = kInfiniteRange;
  double hi = -kInfiniteRange;
  for (std::size_t l = 0; l < m_layerCount; ++l) {
    for (const VoxelBrick& b : m_layers[l]->bricks()) {
      const double base = m_up.x() * (b.bx * 8 + 0.5) + m_up.y() * (b.by * 8 + 0.5) + m_up.z() * (b.bz * 8 + 0.5);
      for (unsigned w = 0; w < 8; ++w) {
        std::uint64_t bits = b.mask[w];
        while (bits) {
          const unsigned local = w * 64 + static_cast<unsigned>(__builtin_ctzll(bits));
          bits &= bits - 1;
          const double h = base + m_up.x() * (local & 7) + m_up.y() * ((local >> 3) & 7) + m_up.z() * (local >> 6);
          lo = std::min(lo, h);
          hi = std::max(hi, h);
        }
      }
    }
  }
  // The margin dwarfs the rounding of h (|h| < 2^21 voxels, ulp < 1e-9) and of the clip
  // parameters, so no occupied voxel ever reaches outside the slab.
  const double margin = 1e-5 + 1e-12 * std::max(std::abs(lo), std::abs(hi));
  m_slabLo = lo - half - margin;
  m_slabHi = hi + half + margin;
}

std::size_t VoxelRaycaster::occupiedVoxels() const {
  std::size_t n = 0;
  for (std::size_t l = 0; l < m_layerCount; ++l) {
    n += m_layers[l]->voxelCount();
  }
  return n;
}

std::size_t VoxelRaycaster::memoryBytes() const {
  std::size_t n = m_super.capacity() * sizeof(std::uint32_t) + m_slots.capacity() * sizeof(Slot) + sizeof(*this);
  n += m_blockMasks.capacity() * sizeof(BlockMask);
  for (std::size_t l = 0; l < m_layerCount; ++l) {
    n += m_bricks[l].capacity() * sizeof(Brick) + m_meta[l].capacity() * sizeof(BrickMeta);
  }
  return n;
}

std::size_t VoxelRaycaster::layerBytes() const {
  std::size_t n = 0;
  for (std::size_t l = 0; l < m_layerCount; ++l) {
    n += m_layers[l]->memoryBytes();
  }
  return n;
}

const VoxelRaycaster::Slot* VoxelRaycaster::slotOf(std::int32_t i, std::int32_t j, std::int32_t k) const {
  if (m_super.empty()) {
    return nullptr;
  }
  const std::int32_t sx = (i >> kSuperShift) - m_superMin[0];
  const std::int32_t sy = (j >> kSuperShift) - m_superMin[1];
  const std::int32_t sz = (k >> kSuperShift) - m_superMin[2];
  if (sx < 0 || sy < 0 || sz < 0 || sx >= m_superDim[0] || sy >= m_superDim[1] || sz >= m_superDim[2]) {
    return nullptr;
  }
  const std::uint32_t block =
      m_super[(static_cast<std::size_t>(sz) * static_cast<std::size_t>(m_superDim[1]) + static_cast<std::size_t>(sy)) *
                  static_cast<std::size_t>(m_superDim[0]) +
              static_cast<std::size_t>(sx)];
  if (block == kNone) {
    return nullptr;
  }
  return &m_slots[block * kSlotsPerBlock + slotOfBrick(i >> 3, j >> 3, k >> 3)];
}

inline std::uint16_t VoxelRaycaster::countOf(std::size_t layer, const Brick& b, unsigned local) const {
  const BrickMeta& meta = m_meta[layer][static_cast<std::size_t>(&b - m_bricks[layer].data())];
  const unsigned w = local >> 6;
  const std::uint64_t below = b.mask[w] & ((std::uint64_t{1} << (local & 63)) - 1);
  return m_layers[layer]->counts()[meta.firstCount + meta.prefix[w] + popcount64(below)];
}

RayInterval VoxelRaycaster::clipToData(const GridRay& ray) const {
  RayInterval iv = ray.clip(m_bounds);
  if (!iv.crossed()) {
    return iv;
  }
  const double uo = m_up.dot(ray.originGrid());
  const double ud = m_up.dot(ray.directionGrid());
  if (ud > 0.0) {
    iv.lo = std::max(iv.lo, (m_slabLo - uo) / ud);
    iv.hi = std::min(iv.hi, (m_slabHi - uo) / ud);
  } else if (ud < 0.0) {
    iv.lo = std::max(iv.lo, (m_slabHi - uo) / ud);
    iv.hi = std::min(iv.hi, (m_slabLo - uo) / ud);
  } else if (uo < m_slabLo || uo > m_slabHi) {
    return {0.0, -1.0};
  }
  return iv;
}

// ---- the traversal engine ----------------------------------------------------------------------
//
// One ray's hierarchical DDA is a Cursor advanced stage by stage: find the current brick's slot
// (skipping empty super cells and bricks, which needs only cached data), read the slot, read
// the masks, step the voxels of the brick. Between stages it may yield after prefetching what
// the next stage reads, so a batch keeps several rays in flight and their cache misses overlap
// (a miss costs about 200 ns on the machines measured; a brick's voxel steps about 50 ns). A
// single ray runs the same stages back to back. Every ray parameter comes from the plane formula
// (n - o) * inverse with GridRay's o and inverse, so results equal the plain traversal's.
//
// Visitors: visit(layer, brick, local, v, enterM, exitM) for each occupied voxel of the layers
// in the mask, in order, returning false to stop (layer is the raycaster's layer index; roles()
// maps it to its role); or, with kDense, visit.step<present>(bricks, local, enterM, exitM) on
// every voxel step inside occupied bricks (bricks[l] for each layer l in present), so it can
// accumulate without branching on occupancy. kCounts asks for the count arrays to be fetched.

namespace {

template <typename V>
concept DenseVisitor = requires {
  requires V::kDense;
};
template <typename V>
concept CountingVisitor = requires {
  requires V::kCounts;
};

// Statistics without point counts. Adding (exit - enter) * 0 adds +0.0, so the sums equal those
// of the sparse path.
// Accumulates per raycaster layer (the role lookup would sit in the step loop otherwise) and
// folds the layers into their roles at the end: with one layer per role, a plain copy.
struct DenseStats {
  static constexpr bool kDense = true;
  const Layer* roles = nullptr; // role of each raycaster layer
  std::array<LayerRayStats, kMaxLayers> perLayer{};
  RayStats result() const {
    RayStats out;
    for (std::size_t l = 0; l < kMaxLayers; ++l) {
      const LayerRayStats& p = perLayer[l];
      if (p.voxels == 0) {
        continue;
      }
      LayerRayStats& s = out.layers[static_cast<std::size_t>(roles[l])];
      if (s.voxels == 0) {
        s = p;
        continue;
      }
      s.voxels += p.voxels;
      s.lengthM += p.lengthM;
      s.points += p.points;
      s.firstM = std::min(s.firstM, p.firstM);
    }
    return out;
  }
  void add(std::size_t l, bool bit, double enter, double exit) {
    LayerRayStats& s = perLayer[l];
    if ((s.voxels == 0) & bit) {
      s.firstM = enter;
    }
    s.voxels += bit;
    s.lengthM += (exit - enter) * static_cast<double>(bit);
  }
  template <unsigned kPresent, typename B>
  void step(const B* const* bricks, unsigned local, double enter, double exit) {
    anyPresent<kPresent>([&]<std::size_t L>() {
      add(L, testBit(*bricks[L], local), enter, exit);
      return false;
    });
  }
  template <typename B>
  bool operator()(int l, const B&, unsigned, const std::int32_t*, double enter, double exit) {
    add(static_cast<std::size_t>(l), true, enter, exit);
    return true;
  }
};

struct HitVisit {
  const Layer* roles = nullptr;
  FirstHit hit;
  template <typename B>
  bool operator()(int l, const B&, unsigned, const std::int32_t* v, double enter, double) {
    hit.hit = true;
    hit.layer = roles[l];
    hit.layerIndex = static_cast<std::uint8_t>(l);
    hit.voxel = {v[0], v[1], v[2]};
    hit.distanceM = enter;
    return false;
  }
};

struct WorkVisit {
  MarchWork* work;
  template <typename B>
  bool operator()(int, const B&, unsigned, const std::int32_t*, double, double) {
    ++work->occupied;
    return true;
  }
};

} // namespace

struct VoxelRaycaster::PointStats {
  static constexpr bool kCounts = true;
  const VoxelRaycaster* rc = nullptr;
  RayStats stats;
  bool operator()(int l, const Brick& b, unsigned local, const std::int32_t*, double enter, double exit) {
    LayerRayStats& s = stats.layers[static_cast<std::size_t>(rc->m_roles[static_cast<std::size_t>(l)])];
    if (s.voxels == 0) {
      s.firstM = enter;
    }
    ++s.voxels;
    s.lengthM += exit - enter;
    s.points += rc->countOf(static_cast<std::size_t>(l), b, local);
    return true;
  }
};

struct VoxelRaycaster::ListVisit {
  static constexpr bool kCounts = true;
  const VoxelRaycaster* rc = nullptr;
  std::vector<OccupiedCrossing>* out = nullptr;
  bool operator()(int l, const Brick& b, unsigned local, const std::int32_t* v, double enter, double exit) {
    const auto n = static_cast<std::size_t>(l);
    out->push_back(
        {{v[0], v[1], v[2]}, rc->m_roles[n], static_cast<std::uint8_t>(l), enter, exit, rc->countOf(n, b, local)});
    return true;
  }
};

// Sparse statistics (DenseStats' sums, visited voxel by voxel) that stop at a layer of `stop`.
struct VoxelRaycaster::UntilVisit {
  LayerMask stop = 0;
  DenseStats acc;
  bool stopped = false;
  bool operator()(int l, const Brick& b, unsigned local, const std::int32_t* v, double enter, double exit) {
    if ((stop >> static_cast<unsigned>(acc.roles[l])) & 1U) {
      stopped = true;
      return false;
    }
    return acc(l, b, local, v, enter, exit);
  }
};

struct VoxelRaycaster::Cursor {
  enum Stage : std::uint8_t { kFind, kSlot, kMeta, kBricks };
  // The ray, copied from its GridRay.
  double o[3];
  double g[3];
  double inv[3];
  int s[3];
  int exitOff[3];
  double tEnd;
  bool use[kMaxLayers];
  // Where it is.
  double t;
  std::int32_t v[3];
  Stage stage;
  std::uint32_t block;
  unsigned slotIndex;
  unsigned present; // bit l: layer l has a brick here (and is in use)
  std::uint32_t brick[kMaxLayers];

  double plane(int a, std::int64_t n) const { return (static_cast<double>(n) - o[a]) * inv[a]; }
  // GridRay::locate, on the copied values: the same bits.
  std::int32_t locate(int a, double at) const {
    const double guess = std::floor(o[a] + at * g[a]);
    constexpr double kLimit = 2.0 * kMaxVoxelIndex;
    auto i = static_cast<std::int32_t>(guess < -kLimit ? -kLimit : guess > kLimit ? kLimit : guess);
    const auto entry = [&](std::int32_t k) { return s[a] > 0 ? std::int64_t{k} : std::int64_t{k} + 1; };
    const auto exit = [&](std::int32_t k) { return s[a] > 0 ? std::int64_t{k} + 1 : std::int64_t{k}; };
    while (plane(a, exit(i)) <= at) {
      i += s[a];
    }
    while (plane(a, entry(i)) > at) {
      i -= s[a];
    }
    return i;
  }
};

// Sets a cursor on a ray. False when nothing is left to do: the ray misses the data, or it lies
// in a voxel face and was walked here and now by the plain traversal.
template <typename Visit>
bool VoxelRaycaster::begin(Cursor& c, const Ray& ray, LayerMask mask, Visit& visit, MarchWork* work) const {
  if (m_super.empty()) {
    return false;
  }
  const GridRay r(m_frame, ray);
  const RayInterval iv = clipToData(r);
  if (!iv.crossed()) {
    return false;
  }
  for (int a = 0; a < 3; ++a) {
    c.o[a] = r.originGrid()[a];
    c.g[a] = r.directionGrid()[a];
    c.s[a] = r.step(a);
    c.inv[a] = r.inverse(a);
    c.exitOff[a] = c.s[a] > 0 ? 1 : 0;
    if (c.s[a] == 0 && std::floor(c.o[a]) == c.o[a]) {
      // A ray in a voxel face crosses two columns of voxels at once; rare enough for the plain walk.
      marchPlain(r, mask, visit);
      if (work) {
        work->plainFallback = true;
      }
      return false;
    }
  }
  for (std::size_t l = 0; l < kMaxLayers; ++l) {
    c.use[l] = l < m_layerCount && ((mask >> static_cast<unsigned>(m_roles[l])) & 1U) && !m_layers[l]->empty();
  }
  c.t = iv.lo;
  c.tEnd = iv.hi;
  for (int a = 0; a < 3; ++a) {
    c.v[a] = c.s[a] != 0 ? c.locate(a, c.t) : static_cast<std::int32_t>(std::floor(c.o[a]));
  }
  c.stage = Cursor::kFind;
  return true;
}

// Runs the cursor to its next yield point. False when the ray is done.
template <bool kCount, typename Visit>
bool VoxelRaycaster::advance(Cursor& c, Visit& visit, MarchWork* work) const {
  const std::size_t dimX = static_cast<std::size_t>(m_superDim[0]);
  const std::size_t dimXY = dimX * static_cast<std::size_t>(m_superDim[1]);
  for (;;) {
    switch (c.stage) {
    case Cursor::kFind: {
      // Skip empty super cells and empty bricks (cached data only) until a brick of some layer.
      for (;;) {
        c.block = m_super[static_cast<std::size_t>((c.v[2] >> kSuperShift) - m_superMin[2]) * dimXY +
                          static_cast<std::size_t>((c.v[1] >> kSuperShift) - m_superMin[1]) * dimX +
                          static_cast<std::size_t>((c.v[0] >> kSuperShift) - m_superMin[0])];
        c.slotIndex = slotOfBrick(c.v[0] >> 3, c.v[1] >> 3, c.v[2] >> 3);
        int shift = kSuperShift;
        if (c.block != kNone) {
          if ((m_blockMasks[c.block].bits[c.slotIndex >> 6] >> (c.slotIndex & 63)) & 1U) {
            break;
          }
          shift = 3;
        }
        if constexpr (kCount) {
          ++(shift == kSuperShift ? work->superSkips : work->brickSkips);
        }
        if (!skip(c, shift)) {
          return false;
        }
      }
      __builtin_prefetch(&m_slots[c.block * kSlotsPerBlock + c.slotIndex]);
      c.stage = Cursor::kSlot;
      return true;
    }
    case Cursor::kSlot: {
      const Slot& slot = m_slots[c.block * kSlotsPerBlock + c.slotIndex];
      c.present = 0;
      for (std::size_t l = 0; l < kMaxLayers; ++l) {
        c.brick[l] = slot.brick[l];
        if (c.use[l] && slot.brick[l] != kNone) {
          c.present |= 1U << l;
          __builtin_prefetch(&m_bricks[l][c.brick[l]]);
          if constexpr (CountingVisitor<Visit>) {
            __builtin_prefetch(&m_meta[l][c.brick[l]]);
          }
        }
      }
      if (c.present == 0) {
        // Only layers outside the mask here.
        if constexpr (kCount) {
          ++work->brickSkips;
        }
        if (!skip(c, 3)) {
          return false;
        }
        c.stage = Cursor::kFind;
        continue;
      }
      c.stage = CountingVisitor<Visit> ? Cursor::kMeta : Cursor::kBricks;
      return true;
    }
    case Cursor::kMeta: {
      for (std::size_t l = 0; l < kMaxLayers; ++l) {
        if ((c.present >> l) & 1U) {
          __builtin_prefetch(m_layers[l]->counts().data() + m_meta[l][c.brick[l]].firstCount);
        }
      }
      c.stage = Cursor::kBricks;
      return true;
    }
    case Cursor::kBricks: {
      if constexpr (kCount) {
        ++work->bricksVisited;
      }
      if (dispatchBrick<(1U << kMaxLayers) - 1, kCount>(c.present, c, visit, work)) {
        return false;
      }
      c.stage = Cursor::kFind;
      continue;
    }
    }
  }
}

// Skips the empty cell of 2^shift voxels the cursor is in. False when the ray ends first.
bool VoxelRaycaster::skip(Cursor& c, int shift) const {
  double tp[3];
  std::int64_t cellPlane[3] = {0, 0, 0};
  double tx = kInfiniteRange;
  for (int a = 0; a < 3; ++a) {
    if (c.s[a] == 0) {
      tp[a] = kInfiniteRange;
      continue;
    }
    cellPlane[a] = ((std::int64_t{c.v[a]} >> shift) + c.exitOff[a]) << shift;
    tp[a] = c.plane(a, cellPlane[a]);
    tx = std::min(tx, tp[a]);
  }
  if (tx >= c.tEnd) {
    return false;
  }
  for (int a = 0; a < 3; ++a) {
    if (c.s[a] != 0) {
      c.v[a] = tp[a] == tx ? static_cast<std::int32_t>(c.s[a] > 0 ? cellPlane[a] : cellPlane[a] - 1) : c.locate(a, tx);
    }
  }
  c.t = tx;
  return true;
}

// Voxel steps from the brick the cursor is in through the following occupied bricks with the
// same layers present, without data-dependent branches (the axis a ray steps on next is
// unpredictable, and a mispredicted branch costs more than a whole step). Per axis, a ring of
// the next 8 plane parameters is kept filled ahead, off the critical path, so a step only picks
// the smallest. Plane parameters are positive doubles, so their bit patterns order like
// integers: the minimum and the tie test run on integers. Axes tied at the minimum step
// together, as in the plain traversal. kPresent: bit l set when layer l has the bricks.
// True when the ray is done (it ended, or the visitor stopped it); false when it reached a
// brick that is empty or has other layers (the cursor is left there).
template <unsigned kPresent, bool kCount, typename Visit>
bool VoxelRaycaster::runBrick(Cursor& c, Visit& visit, MarchWork* work) const {
  using U = std::uint64_t;
  static const Brick kEmptyBrick{};
  const Brick* bricks[kMaxLayers];
  for (std::size_t l = 0; l < kMaxLayers; ++l) {
    bricks[l] = ((kPresent >> l) & 1U) ? &m_bricks[l][c.brick[l]] : &kEmptyBrick;
  }
  // ring[a][j & 7] = parameter of plane n0 + j * s on axis a, for j in [k, k + 7].
  // n0 + j * s is an exact integer in a double, as is the index planeM converts: same bits.
  const auto refill = [](U* r, double first, double step, double o, double inv) {
    for (int j = 0; j < 8; ++j) {
      r[j] = std::bit_cast<U>((first + j * step - o) * inv);
    }
  };
  alignas(16) U ring[3][8];
  double n0[3];
  for (int a = 0; a < 3; ++a) {
    n0[a] = static_cast<double>(std::int64_t{c.v[a]} + c.exitOff[a]);
    refill(ring[a], n0[a], c.s[a], c.o[a], c.inv[a]);
    if (c.s[a] == 0) {
      ring[a][0] = std::bit_cast<U>(kInfiniteRange); // never stepped: stays the minimum's loser
    }
  }
  const double sd0 = c.s[0], sd1 = c.s[1], sd2 = c.s[2];
  const double o0 = c.o[0], o1 = c.o[1], o2 = c.o[2];
  const double i0 = c.inv[0], i1 = c.inv[1], i2 = c.inv[2];
  const U end = std::bit_cast<U>(c.tEnd);
  U t = std::bit_cast<U>(c.t);
  int k0 = 0, k1 = 0, k2 = 0;
  U t0 = ring[0][0], t1 = ring[1][0], t2 = ring[2][0];
  // Voxels left in the brick along each axis before its boundary (an axis with step 0 never
  // reaches it).
  int r0 = c.s[0] > 0 ? 7 - (c.v[0] & 7) : c.s[0] < 0 ? c.v[0] & 7 : 1 << 30;
  int r1 = c.s[1] > 0 ? 7 - (c.v[1] & 7) : c.s[1] < 0 ? c.v[1] & 7 : 1 << 30;
  int r2 = c.s[2] > 0 ? 7 - (c.v[2] & 7) : c.s[2] < 0 ? c.v[2] & 7 : 1 << 30;
  const unsigned dl0 = static_cast<unsigned>(c.s[0]), dl1 = static_cast<unsigned>(8 * c.s[1]),
                 dl2 = static_cast<unsigned>(64 * c.s[2]);
  std::int32_t base0 = c.v[0] & ~7, base1 = c.v[1] & ~7, base2 = c.v[2] & ~7;
  unsigned local = localOf(c.v[0], c.v[1], c.v[2]);
  const std::size_t dimX = static_cast<std::size_t>(m_superDim[0]);
  const std::size_t dimXY = dimX * static_cast<std::size_t>(m_superDim[1]);
  for (;;) {
    if constexpr (kCount) {
      ++work->voxelSteps;
    }
    const U tx = std::min(t0, std::min(t1, t2));
    const double enterM = std::bit_cast<double>(t);
    const double exitM = std::bit_cast<double>(std::min(tx, end));
    if constexpr (DenseVisitor<Visit>) {
      visit.template step<kPresent>(bricks, local, enterM, exitM);
    } else {
      const bool stopped = anyPresent<kPresent>([&]<std::size_t L>() {
        if (!testBit(*bricks[L], local)) {
          return false;
        }
        const std::int32_t vv[3] = {base0 + static_cast<std::int32_t>(local & 7),
                                    base1 + static_cast<std::int32_t>((local >> 3) & 7),
                                    base2 + static_cast<std::int32_t>(local >> 6)};
        return !visit(static_cast<int>(L), *bricks[L], local, vv, enterM, exitM);
      });
      if (stopped) {
        return true;
      }
    }
    if (tx >= end) {
      return true;
    }
    // Steps of 0 or 1 per axis, from the tie test, applied with arithmetic (a compiler turns
    // conditional moves of this kind back into branches).
    const int d0 = static_cast<int>(t0 == tx), d1 = static_cast<int>(t1 == tx), d2 = static_cast<int>(t2 == tx);
    k0 += d0;
    k1 += d1;
    k2 += d2;
    r0 -= d0;
    r1 -= d1;
    r2 -= d2;
    const unsigned prev = local;
    local += (dl0 & (0U - static_cast<unsigned>(d0))) + (dl1 & (0U - static_cast<unsigned>(d1))) +
             (dl2 & (0U - static_cast<unsigned>(d2)));
    t = tx;
    t0 = ring[0][k0 & 7];
    t1 = ring[1][k1 & 7];
    t2 = ring[2][k2 & 7];
    // Refill the slot just consumed with the plane 8 ahead (for an axis that did not step this
    // rewrites the value it already holds).
    ring[0][(k0 + 7) & 7] = std::bit_cast<U>((n0[0] + (k0 + 7) * sd0 - o0) * i0);
    ring[1][(k1 + 7) & 7] = std::bit_cast<U>((n0[1] + (k1 + 7) * sd1 - o1) * i1);
    ring[2][(k2 + 7) & 7] = std::bit_cast<U>((n0[2] + (k2 + 7) * sd2 - o2) * i2);
    if ((r0 | r1 | r2) < 0) {
      // Into the next brick (across one face, or an edge or corner).
      std::int32_t v0 = base0 + static_cast<std::int32_t>(prev & 7) + d0 * c.s[0];
      std::int32_t v1 = base1 + static_cast<std::int32_t>((prev >> 3) & 7) + d1 * c.s[1];
      std::int32_t v2 = base2 + static_cast<std::int32_t>(prev >> 6) + d2 * c.s[2];
      c.v[0] = v0;
      c.v[1] = v1;
      c.v[2] = v2;
      c.t = std::bit_cast<double>(t);
      const std::uint32_t block = m_super[static_cast<std::size_t>((v2 >> kSuperShift) - m_superMin[2]) * dimXY +
                                          static_cast<std::size_t>((v1 >> kSuperShift) - m_superMin[1]) * dimX +
                                          static_cast<std::size_t>((v0 >> kSuperShift) - m_superMin[0])];
      if (block == kNone) {
        return false;
      }
      const unsigned si = slotOfBrick(v0 >> 3, v1 >> 3, v2 >> 3);
      if (!((m_blockMasks[block].bits[si >> 6] >> (si & 63)) & 1U)) {
        return false;
      }
      const Slot& slot = m_slots[block * kSlotsPerBlock + si];
      unsigned present = 0;
      for (std::size_t l = 0; l < kMaxLayers; ++l) {
        present |= static_cast<unsigned>(c.use[l] && slot.brick[l] != kNone) << l;
      }
      if (present != kPresent) {
        return false; // empty for these layers, or other layers: the stage machine decides
      }
      if constexpr (kCount) {
        ++work->bricksVisited;
      }
      for (std::size_t l = 0; l < kMaxLayers; ++l) {
        c.brick[l] = slot.brick[l];
        if ((kPresent >> l) & 1U) {
          bricks[l] = &m_bricks[l][slot.brick[l]];
        }
      }
      r0 = r0 < 0 ? 7 : r0;
      r1 = r1 < 0 ? 7 : r1;
      r2 = r2 < 0 ? 7 : r2;
      base0 = v0 & ~7;
      base1 = v1 & ~7;
      base2 = v2 & ~7;
      local = localOf(v0, v1, v2);
    }
  }
}

// runBrick for the set of layers present, as a compile-time constant (kPresent counts down from
// every layer; present is never 0 here).
template <unsigned kPresent, bool kCount, typename Visit>
bool VoxelRaycaster::dispatchBrick(unsigned present, Cursor& c, Visit& visit, MarchWork* work) const {
  if constexpr (kPresent == 0) {
    return true;
  } else {
    if (present == kPresent) {
      return runBrick<kPresent, kCount>(c, visit, work);
    }
    return dispatchBrick<kPresent - 1, kCount>(present, c, visit, work);
  }
}

template <bool kCount, typename Visit>
void VoxelRaycaster::march(const Ray& ray, LayerMask mask, Visit& visit, MarchWork* work) const {
  Cursor c;
  if (begin(c, ray, mask, visit, work)) {
    while (advance<kCount>(c, visit, work)) {
    }
  }
}

// Traces rays[order[n]] with kInFlight cursors interleaved; make() gives a fresh visitor,
// done(index, visitor) takes a finished one.
template <typename Visit, typename Make, typename Done>
void VoxelRaycaster::interleave(std::span<const Ray> rays, std::span<const std::uint32_t> order, LayerMask mask,
                                const Make& make, const Done& done) const {
  constexpr int kInFlight = 8;
  Cursor cursors[kInFlight];
  std::optional<Visit> visits[kInFlight];
  std::uint32_t index[kInFlight];
  bool active[kInFlight] = {};
  std::size_t next = 0;
  const auto refill = [&](int k) {
    active[k] = false;
    while (next < order.size()) {
      const std::uint32_t r = order[next++];
      visits[k].emplace(make());
      index[k] = r;
      if (begin(cursors[k], rays[r], mask, *visits[k], nullptr)) {
        active[k] = true;
        return;
      }
      done(r, *visits[k]);
    }
  };
  int live = 0;
  for (int k = 0; k < kInFlight; ++k) {
    refill(k);
    live += active[k];
  }
  while (live > 0) {
    for (int k = 0; k < kInFlight; ++k) {
      if (active[k] && !advance<false>(cursors[k], *visits[k], nullptr)) {
        done(index[k], *visits[k]);
        refill(k);
        live -= !active[k];
      }
    }
  }
}

template <typename Visit>
void VoxelRaycaster::marchPlain(const GridRay& ray, LayerMask mask, Visit& visit) const {
  VoxelWalker walker(ray, m_bounds);
  VoxelCrossing c;
  while (walker.next(c)) {
    const Slot* slot = slotOf(c.voxel.i, c.voxel.j, c.voxel.k);
    if (!slot) {
      continue;
    }
    const unsigned local = localOf(c.voxel.i, c.voxel.j, c.voxel.k);
    const std::int32_t v[3] = {c.voxel.i, c.voxel.j, c.voxel.k};
    for (std::size_t l = 0; l < m_layerCount; ++l) {
      if (!((mask >> static_cast<unsigned>(m_roles[l])) & 1U) || slot->brick[l] == kNone) {
        continue;
      }
      const Brick& b = m_bricks[l][slot->brick[l]];
      if (testBit(b, local) && !visit(static_cast<int>(l), b, local, v, c.enterM, c.exitM)) {
        return;
      }
    }
  }
}

RayStats VoxelRaycaster::cast(const Ray& ray, const CastOptions& options) const {
  if (options.points) {
    PointStats visit{this, {}};
    march<false>(ray, options.layers, visit, nullptr);
    return visit.stats;
  }
  DenseStats visit{m_roles.data(), {}};
  march<false>(ray, options.layers, visit, nullptr);
  return visit.result();
}

MarchWork VoxelRaycaster::work(const Ray& ray) const {
  MarchWork w;
  WorkVisit visit{&w};
  march<true>(ray, kAllLayers, visit, &w);
  return w;
}

RayStats VoxelRaycaster::castPlain(const Ray& ray) const {
  PointStats visit{this, {}};
  if (!m_super.empty()) {
    marchPlain(GridRay(m_frame, ray), kAllLayers, visit);
  }
  return visit.stats;
}

VoxelRaycaster::Until VoxelRaycaster::castUntil(const Ray& ray, LayerMask stop) const {
  UntilVisit visit{stop, DenseStats{m_roles.data(), {}}, false};
  march<false>(ray, kAllLayers, visit, nullptr);
  return {visit.acc.result(), visit.stopped};
}

FirstHit VoxelRaycaster::firstHit(const Ray& ray, LayerMask mask) const {
  HitVisit visit{m_roles.data(), {}};
  march<false>(ray, mask, visit, nullptr);
  return visit.hit;
}

void VoxelRaycaster::list(const Ray& ray, std::vector<OccupiedCrossing>& out, LayerMask mask) const {
  ListVisit visit{this, &out};
  march<false>(ray, mask, visit, nullptr);
}

namespace {

template <typename Body>
void runBatch(std::size_t n, unsigned threads, const Body& body) {
  constexpr std::size_t kGrain = 4096;
  if (threads == 1 || n <= kGrain) {
    body(0, n);
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  });
}

void checkSizes(std::size_t rays, std::size_t out) {
  if (out != rays) {
    throw ProcessingError("raycaster: " + std::to_string(rays) + " rays but room for " + std::to_string(out) +
                          " results");
  }
}

} // namespace

std::vector<std::uint32_t> VoxelRaycaster::traceOrder(std::span<const Ray> rays) const {
  if (rays.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw ProcessingError("raycaster: more than 2^32 rays in one batch");
  }
  // Counting sort on the origin's super cell, and for big batches on its brick within the
  // super cell too; origins outside the grid go last. Stable: a receiver's rays stay together.
  const bool fine = rays.size() >= 65536;
  const std::size_t per = fine ? kSlotsPerBlock : 1;
  const std::size_t buckets = m_super.size() * per;
  std::vector<std::uint32_t> key(rays.size());
  std::vector<std::uint32_t> start(buckets + 2, 0);
  for (std::size_t n = 0; n < rays.size(); ++n) {
    const Eigen::Vector3d g = m_frame.toGrid(rays[n].originEcef);
    std::size_t k = buckets;
    if (!m_super.empty() && (g.array().abs() < 4.0 * kMaxVoxelIndex).all()) {
      const std::int64_t i = static_cast<std::int64_t>(std::floor(g.x()));
      const std::int64_t j = static_cast<std::int64_t>(std::floor(g.y()));
      const std::int64_t kk = static_cast<std::int64_t>(std::floor(g.z()));
      const std::int64_t sx = (i >> kSuperShift) - m_superMin[0];
      const std::int64_t sy = (j >> kSuperShift) - m_superMin[1];
      const std::int64_t sz = (kk >> kSuperShift) - m_superMin[2];
      if (sx >= 0 && sy >= 0 && sz >= 0 && sx < m_superDim[0] && sy < m_superDim[1] && sz < m_superDim[2]) {
        k = static_cast<std::size_t>((sz * m_superDim[1] + sy) * m_superDim[0] + sx) * per;
        if (fine) {
          k += slotOfBrick(static_cast<std::int32_t>(i >> 3), static_cast<std::int32_t>(j >> 3),
                           static_cast<std::int32_t>(kk >> 3));
        }
      }
    }
    key[n] = static_cast<std::uint32_t>(k);
    ++start[k + 1];
  }
  for (std::size_t k = 1; k < start.size(); ++k) {
    start[k] += start[k - 1];
  }
  std::vector<std::uint32_t> order(rays.size());
  for (std::size_t n = 0; n < rays.size(); ++n) {
    order[start[key[n]]++] = static_cast<std::uint32_t>(n);
  }
  return order;
}

void VoxelRaycaster::cast(std::span<const Ray> rays, std::span<RayStats> out, unsigned threads,
                          const CastOptions& options) const {
  checkSizes(rays.size(), out.size());
  const auto order = traceOrder(rays);
  runBatch(rays.size(), threads, [&](std::size_t b, std::size_t e) {
    const std::span<const std::uint32_t> part(order.data() + b, e - b);
    if (options.points) {
      interleave<PointStats>(
          rays, part, options.layers,
          [&] {
            return PointStats{this, {}};
          },
          [&](std::uint32_t r, const PointStats& v) { out[r] = v.stats; });
    } else {
      interleave<DenseStats>(
          rays, part, options.layers,
          [&] {
            return DenseStats{m_roles.data(), {}};
          },
          [&](std::uint32_t r, const DenseStats& v) { out[r] = v.result(); });
    }
  });
}

void VoxelRaycaster::firstHit(std::span<const Ray> rays, std::span<FirstHit> out, LayerMask mask,
                              unsigned threads) const {
  checkSizes(rays.size(), out.size());
  const auto order = traceOrder(rays);
  runBatch(rays.size(), threads, [&](std::size_t b, std::size_t e) {
    const std::span<const std::uint32_t> part(order.data() + b, e - b);
    interleave<HitVisit>(
        rays, part, mask,
        [&] {
          return HitVisit{m_roles.data(), {}};
        },
        [&](std::uint32_t r, const HitVisit& v) { out[r] = v.hit; });
  });
}

} // namespace gnssray
