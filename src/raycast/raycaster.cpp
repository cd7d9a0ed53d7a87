#include "gnssray/raycast/raycaster.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>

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

inline bool testBit(const VoxelBrick& b, unsigned local) { return (b.mask[local >> 6] >> (local & 63)) & 1U; }

const VoxelLayer& emptyLayer() {
  static const VoxelLayer empty;
  return empty;
}

std::int32_t axisOf(const VoxelIndex& v, int a) { return a == 0 ? v.i : a == 1 ? v.j : v.k; }

} // namespace

bool RayStats::operator==(const RayStats& o) const {
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto& a = layers[l];
    const auto& b = o.layers[l];
    if (a.voxels != b.voxels || a.lengthM != b.lengthM || a.points != b.points || a.firstM != b.firstM) {
      return false;
    }
  }
  return true;
}

VoxelRaycaster::VoxelRaycaster(const GridFrame& frame, std::array<const VoxelLayer*, kLayerCount> layers)
    : m_frame(frame) {
  if (!(frame.voxelSizeM > 0.0)) {
    throw ProcessingError("raycaster: voxel size must be > 0 m");
  }
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    m_layers[l] = layers[l] ? layers[l] : &emptyLayer();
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
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto bricks = m_layers[l]->bricks();
    m_prefix[l].resize(bricks.size());
    for (std::size_t n = 0; n < bricks.size(); ++n) {
      const VoxelBrick& b = bricks[n];
      const std::size_t sx = static_cast<std::size_t>((b.bx >> 3) - m_superMin[0]);
      const std::size_t sy = static_cast<std::size_t>((b.by >> 3) - m_superMin[1]);
      const std::size_t sz = static_cast<std::size_t>((b.bz >> 3) - m_superMin[2]);
      std::uint32_t& block =
          m_super[(sz * static_cast<std::size_t>(m_superDim[1]) + sy) * static_cast<std::size_t>(m_superDim[0]) + sx];
      if (block == kNone) {
        block = static_cast<std::uint32_t>(m_slots.size() / kSlotsPerBlock);
        m_slots.resize(m_slots.size() + kSlotsPerBlock, Slot{{kNone, kNone}});
      }
      m_slots[block * kSlotsPerBlock + slotOfBrick(b.bx, b.by, b.bz)].brick[l] = static_cast<std::uint32_t>(n);
      std::uint16_t run = 0;
      for (int w = 0; w < 8; ++w) {
        m_prefix[l][n][static_cast<std::size_t>(w)] = run;
        run = static_cast<std::uint16_t>(run + popcount64(b.mask[static_cast<std::size_t>(w)]));
      }
    }
  }
  m_slots.shrink_to_fit();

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
  for (std::size_t l = 0; l < kLayerCount; ++l) {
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
  for (const auto* l : m_layers) {
    n += l->voxelCount();
  }
  return n;
}

std::size_t VoxelRaycaster::memoryBytes() const {
  std::size_t n = m_super.capacity() * sizeof(std::uint32_t) + m_slots.capacity() * sizeof(Slot) + sizeof(*this);
  for (const auto& p : m_prefix) {
    n += p.capacity() * sizeof(p[0]);
  }
  return n;
}

std::size_t VoxelRaycaster::layerBytes() const {
  std::size_t n = 0;
  for (const auto* l : m_layers) {
    n += l->memoryBytes();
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

std::uint16_t VoxelRaycaster::countOf(std::size_t layer, std::uint32_t brick, unsigned local) const {
  const VoxelBrick& b = m_layers[layer]->bricks()[brick];
  const unsigned w = local >> 6;
  const std::uint64_t below = b.mask[w] & ((std::uint64_t{1} << (local & 63)) - 1);
  return m_layers[layer]->counts()[b.firstCount + m_prefix[layer][brick][w] + popcount64(below)];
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

// The hierarchical DDA. Visit is called as visit(layer, brickIndex, local, v, enterM, exitM) for
// each occupied voxel of the layers in mask, in order; it returns false to stop.
template <typename Visit>
void VoxelRaycaster::march(const GridRay& ray, LayerMask mask, Visit& visit) const {
  if (m_super.empty()) {
    return;
  }
  const RayInterval iv = clipToData(ray);
  if (!iv.crossed()) {
    return;
  }
  double o[3];
  int s[3];
  int exitOff[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = ray.originGrid()[a];
    s[a] = ray.step(a);
    if (s[a] == 0 && std::floor(o[a]) == o[a]) {
      // A ray in a voxel face crosses two columns of voxels at once; rare enough for the plain walk.
      marchPlain(ray, mask, visit);
      return;
    }
    exitOff[a] = s[a] > 0 ? 1 : 0;
  }
  const auto plane = [&](int a, std::int64_t n) { return ray.planeM(a, n); };

  const VoxelBrick* bricks[kLayerCount];
  bool use[kLayerCount];
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    bricks[l] = m_layers[l]->bricks().data();
    use[l] = ((mask >> l) & 1U) && !m_layers[l]->empty();
  }

  double t = iv.lo;
  const double tEnd = iv.hi;
  std::int32_t v[3];
  for (int a = 0; a < 3; ++a) {
    v[a] = s[a] != 0 ? ray.locate(a, t) : static_cast<std::int32_t>(std::floor(o[a]));
  }
  const std::size_t dimX = static_cast<std::size_t>(m_superDim[0]);
  const std::size_t dimXY = dimX * static_cast<std::size_t>(m_superDim[1]);

  for (;;) {
    int shift = kSuperShift;
    const std::uint32_t block = m_super[static_cast<std::size_t>((v[2] >> kSuperShift) - m_superMin[2]) * dimXY +
                                        static_cast<std::size_t>((v[1] >> kSuperShift) - m_superMin[1]) * dimX +
                                        static_cast<std::size_t>((v[0] >> kSuperShift) - m_superMin[0])];
    if (block != kNone) {
      const Slot& slot = m_slots[block * kSlotsPerBlock + slotOfBrick(v[0] >> 3, v[1] >> 3, v[2] >> 3)];
      const VoxelBrick* b0 = use[0] && slot.brick[0] != kNone ? bricks[0] + slot.brick[0] : nullptr;
      const VoxelBrick* b1 = use[1] && slot.brick[1] != kNone ? bricks[1] + slot.brick[1] : nullptr;
      if (b0 || b1) {
        // Voxel steps inside an occupied brick.
        double tn[3];
        std::int32_t base[3];
        for (int a = 0; a < 3; ++a) {
          tn[a] = s[a] != 0 ? plane(a, std::int64_t{v[a]} + exitOff[a]) : kInfiniteRange;
          base[a] = v[a] >> 3;
        }
        for (;;) {
          const double tx = std::min(tn[0], std::min(tn[1], tn[2]));
          const unsigned local = localOf(v[0], v[1], v[2]);
          const double exitM = tx < tEnd ? tx : tEnd;
          if (b0 && testBit(*b0, local) && !visit(0, slot.brick[0], local, v, t, exitM)) {
            return;
          }
          if (b1 && testBit(*b1, local) && !visit(1, slot.brick[1], local, v, t, exitM)) {
            return;
          }
          if (tx >= tEnd) {
            return;
          }
          bool leave = false;
          for (int a = 0; a < 3; ++a) {
            if (tn[a] == tx) {
              v[a] += s[a];
              tn[a] = plane(a, std::int64_t{v[a]} + exitOff[a]);
              leave |= (v[a] >> 3) != base[a];
            }
          }
          t = tx;
          if (leave) {
            break;
          }
        }
        continue;
      }
      shift = 3;
    }
    // Skip an empty cell (a super cell or a brick) in one step.
    double tp[3];
    std::int64_t cellPlane[3] = {0, 0, 0};
    double tx = kInfiniteRange;
    for (int a = 0; a < 3; ++a) {
      if (s[a] == 0) {
        tp[a] = kInfiniteRange;
        continue;
      }
      cellPlane[a] = ((std::int64_t{v[a]} >> shift) + exitOff[a]) << shift;
      tp[a] = plane(a, cellPlane[a]);
      tx = std::min(tx, tp[a]);
    }
    if (tx >= tEnd) {
      return;
    }
    for (int a = 0; a < 3; ++a) {
      if (s[a] == 0) {
        continue;
      }
      v[a] = tp[a] == tx ? static_cast<std::int32_t>(s[a] > 0 ? cellPlane[a] : cellPlane[a] - 1) : ray.locate(a, tx);
    }
    t = tx;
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
    for (std::size_t l = 0; l < kLayerCount; ++l) {
      if (!((mask >> l) & 1U) || slot->brick[l] == kNone) {
        continue;
      }
      if (testBit(m_layers[l]->bricks()[slot->brick[l]], local) &&
          !visit(static_cast<int>(l), slot->brick[l], local, v, c.enterM, c.exitM)) {
        return;
      }
    }
  }
}

RayStats VoxelRaycaster::cast(const Ray& ray) const {
  RayStats stats;
  const GridRay r(m_frame, ray);
  auto visit = [&](int l, std::uint32_t brick, unsigned local, const std::int32_t*, double enter, double exit) {
    LayerRayStats& s = stats.layers[static_cast<std::size_t>(l)];
    if (s.voxels == 0) {
      s.firstM = enter;
    }
    ++s.voxels;
    s.lengthM += exit - enter;
    s.points += countOf(static_cast<std::size_t>(l), brick, local);
    return true;
  };
  march(r, kAllLayers, visit);
  return stats;
}

RayStats VoxelRaycaster::castPlain(const Ray& ray) const {
  RayStats stats;
  const GridRay r(m_frame, ray);
  auto visit = [&](int l, std::uint32_t brick, unsigned local, const std::int32_t*, double enter, double exit) {
    LayerRayStats& s = stats.layers[static_cast<std::size_t>(l)];
    if (s.voxels == 0) {
      s.firstM = enter;
    }
    ++s.voxels;
    s.lengthM += exit - enter;
    s.points += countOf(static_cast<std::size_t>(l), brick, local);
    return true;
  };
  marchPlain(r, kAllLayers, visit);
  return stats;
}

FirstHit VoxelRaycaster::firstHit(const Ray& ray, LayerMask mask) const {
  FirstHit hit;
  const GridRay r(m_frame, ray);
  auto visit = [&](int l, std::uint32_t, unsigned, const std::int32_t* v, double enter, double) {
    hit.hit = true;
    hit.layer = static_cast<Layer>(l);
    hit.voxel = {v[0], v[1], v[2]};
    hit.distanceM = enter;
    return false;
  };
  march(r, mask, visit);
  return hit;
}

void VoxelRaycaster::list(const Ray& ray, std::vector<OccupiedCrossing>& out, LayerMask mask) const {
  const GridRay r(m_frame, ray);
  auto visit = [&](int l, std::uint32_t brick, unsigned local, const std::int32_t* v, double enter, double exit) {
    out.push_back(
        {{v[0], v[1], v[2]}, static_cast<Layer>(l), enter, exit, countOf(static_cast<std::size_t>(l), brick, local)});
    return true;
  };
  march(r, mask, visit);
}

namespace {

template <typename Body>
void runBatch(std::size_t n, unsigned threads, const Body& body) {
  constexpr std::size_t kGrain = 256;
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

} // namespace

void VoxelRaycaster::cast(std::span<const Ray> rays, std::span<RayStats> out, unsigned threads) const {
  if (out.size() != rays.size()) {
    throw ProcessingError("raycaster: " + std::to_string(rays.size()) + " rays but room for " +
                          std::to_string(out.size()) + " results");
  }
  runBatch(rays.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      out[n] = cast(rays[n]);
    }
  });
}

void VoxelRaycaster::firstHit(std::span<const Ray> rays, std::span<FirstHit> out, LayerMask mask,
                              unsigned threads) const {
  if (out.size() != rays.size()) {
    throw ProcessingError("raycaster: " + std::to_string(rays.size()) + " rays but room for " +
                          std::to_string(out.size()) + " results");
  }
  runBatch(rays.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      out[n] = firstHit(rays[n], mask);
    }
  });
}

} // namespace gnssray
