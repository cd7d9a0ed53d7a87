#include "gnssray/features/knn.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>

namespace gnssray {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();
// The next query's first cube: the last k-th distance times this (1.0 and 1.1 were slower on
// fusa.laz: more growing, or more points ranked).
constexpr double kHintFactor = 1.05;

// The distance of the header, in the same order of operations as nanoflann's L2 adaptor.
float distanceSq(const std::array<float, 3>& q, float x, float y, float z) {
  const float dx = q[0] - x, dy = q[1] - y, dz = q[2] - z;
  float d = dx * dx;
  d += dy * dy;
  d += dz * dz;
  return d;
}

// SIMD paths: x86-64 with GCC and no address sanitiser (function multi-versioning and
// intrinsics; every path does the same single-precision operations in the same order, so the
// results are identical whichever the processor runs).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define GNSSRAY_KNN_X86 1
#include <immintrin.h>
#endif

// Ranks are counted in blocks of this many, so distance arrays hold +inf up to the next multiple.
constexpr std::size_t kBlock = 16;

// rank[i] = how many of dist[0..n) are below dist[i]. Counting, not sorting: no branch depends
// on the data, which for ~k values is faster than a selection and a sort. kBlock ranks at a
// time, so dist must hold +inf up to the next multiple of kBlock (those ranks are written too;
// +inf is below nothing). Integer counts: every version gives the same ranks.
#ifdef GNSSRAY_KNN_X86
__attribute__((target_clones("avx2", "default")))
#endif
void countBelowPortable(const float* dist, std::size_t n, std::uint32_t* rank) {
  for (std::size_t i = 0; i < n; i += 8) {
    std::uint32_t below[8] = {};
    for (std::size_t j = 0; j < n; ++j) {
      const float dj = dist[j];
      for (std::size_t l = 0; l < 8; ++l) {
        below[l] += dj < dist[i + l] ? 1U : 0U;
      }
    }
    for (std::size_t l = 0; l < 8; ++l) {
      rank[i + l] = below[l];
    }
  }
}

#ifdef GNSSRAY_KNN_X86
// The same counts, sixteen ranks per AVX-512 register, two comparisons in flight.
__attribute__((target("avx512f"))) void countBelow512(const float* dist, std::size_t n, std::uint32_t* rank) {
  const __m512i one = _mm512_set1_epi32(1);
  for (std::size_t i = 0; i < n; i += 16) {
    const __m512 di = _mm512_loadu_ps(dist + i);
    __m512i a = _mm512_setzero_si512(), b = _mm512_setzero_si512();
    std::size_t j = 0;
    for (; j + 1 < n; j += 2) {
      a = _mm512_mask_add_epi32(a, _mm512_cmp_ps_mask(_mm512_set1_ps(dist[j]), di, _CMP_LT_OQ), a, one);
      b = _mm512_mask_add_epi32(b, _mm512_cmp_ps_mask(_mm512_set1_ps(dist[j + 1]), di, _CMP_LT_OQ), b, one);
    }
    if (j < n) {
      a = _mm512_mask_add_epi32(a, _mm512_cmp_ps_mask(_mm512_set1_ps(dist[j]), di, _CMP_LT_OQ), a, one);
    }
    _mm512_storeu_si512(rank + i, _mm512_add_epi32(a, b));
  }
}

// One run of the grid's points: every distance into all[0..count) (the arithmetic of
// distanceSq, lane by lane), and those <= most with their ids packed into dist and chosen.
// Returns how many were kept.
__attribute__((target("avx512f,popcnt"))) std::size_t gather512(const float* xs, const float* ys, const float* zs,
                                                                const std::uint32_t* ids, std::uint32_t count,
                                                                const std::array<float, 3>& q, float most, float* all,
                                                                float* dist, std::uint32_t* chosen) {
  const __m512 qx = _mm512_set1_ps(q[0]), qy = _mm512_set1_ps(q[1]), qz = _mm512_set1_ps(q[2]);
  const __m512 limit = _mm512_set1_ps(most);
  std::size_t n = 0;
  for (std::uint32_t m = 0; m < count; m += 16) {
    const auto live = static_cast<__mmask16>(count - m >= 16 ? 0xFFFFU : (1U << (count - m)) - 1U);
    const __m512 dx = _mm512_sub_ps(qx, _mm512_maskz_loadu_ps(live, xs + m));
    const __m512 dy = _mm512_sub_ps(qy, _mm512_maskz_loadu_ps(live, ys + m));
    const __m512 dz = _mm512_sub_ps(qz, _mm512_maskz_loadu_ps(live, zs + m));
    // Explicit rounding (the default, to nearest) keeps the compiler from fusing a multiply
    // and an add (AVX-512 has fused forms), which would change the bits. Lanes past the run
    // are zero.
    constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    const __m512 d = _mm512_maskz_add_round_ps(
        live,
        _mm512_maskz_add_round_ps(live, _mm512_maskz_mul_round_ps(live, dx, dx, kNearest),
                                  _mm512_maskz_mul_round_ps(live, dy, dy, kNearest), kNearest),
        _mm512_maskz_mul_round_ps(live, dz, dz, kNearest), kNearest);
    _mm512_mask_storeu_ps(all + m, live, d);
    const __mmask16 keep = _mm512_mask_cmp_ps_mask(live, d, limit, _CMP_LE_OQ);
    _mm512_mask_compressstoreu_ps(dist + n, keep, d);
    _mm512_mask_compressstoreu_epi32(chosen + n, keep, _mm512_maskz_loadu_epi32(live, ids + m));
    n += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return n;
}

// Those of all[0..count) <= most, with their ids, packed into dist and chosen.
__attribute__((target("avx512f,popcnt"))) std::size_t select512(const float* all, const std::uint32_t* ids,
                                                                std::uint32_t count, float most, float* dist,
                                                                std::uint32_t* chosen) {
  const __m512 limit = _mm512_set1_ps(most);
  std::size_t n = 0;
  for (std::uint32_t m = 0; m < count; m += 16) {
    const auto live = static_cast<__mmask16>(count - m >= 16 ? 0xFFFFU : (1U << (count - m)) - 1U);
    const __m512 d = _mm512_maskz_loadu_ps(live, all + m);
    const __mmask16 keep = _mm512_mask_cmp_ps_mask(live, d, limit, _CMP_LE_OQ);
    _mm512_mask_compressstoreu_ps(dist + n, keep, d);
    _mm512_mask_compressstoreu_epi32(chosen + n, keep, _mm512_maskz_loadu_epi32(live, ids + m));
    n += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return n;
}

bool cpuHasAvx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
}
#else
bool cpuHasAvx512() { return false; }
#endif

// 1: the AVX-512 paths where the processor has them; 0: the portable code (setNeighbourSimd).
std::atomic<int> simdWanted{1};
const bool kHasAvx512 = cpuHasAvx512();

bool useAvx512() { return kHasAvx512 && simdWanted.load(std::memory_order_relaxed) != 0; }

void countBelow(const float* dist, std::size_t n, std::uint32_t* rank, bool avx512) {
#ifdef GNSSRAY_KNN_X86
  if (avx512) {
    countBelow512(dist, n, rank);
    return;
  }
#endif
  (void)avx512;
  countBelowPortable(dist, n, rank);
}

// The k first of dist[0..n) (n >= k) by (distance, id), in order, into out. Equal distances
// share a count; where two land in one place, the ids settle their order.
void rankFirst(const float* dist, const std::uint32_t* ids, std::size_t n, std::size_t k,
               std::vector<std::uint32_t>& rank, std::vector<Neighbour>& out, bool avx512) {
  rank.resize(std::max(rank.size(), n + kBlock));
  countBelow(dist, n, rank.data(), avx512);
  // Without branches: ranks from k on land in a spare last place. The ranks below k are 0 to
  // k - 1 once each, so no two distances tie among them, exactly when k of them were written
  // and no place stayed empty (-1).
  out.assign(k + 1, Neighbour{0, -1.0F});
  std::size_t written = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool first = rank[i] < k;
    out[first ? rank[i] : k] = {ids[i], dist[i]};
    written += first ? 1 : 0;
  }
  out.pop_back();
  bool clash = written != k;
  for (std::size_t r = 0; r < k; ++r) {
    clash = clash || out[r].distSq < 0.0F;
  }
  if (!clash) {
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (rank[i] < k) {
      std::uint32_t r = rank[i];
      for (std::size_t j = 0; j < n; ++j) {
        r += (dist[j] == dist[i] && ids[j] < ids[i]) ? 1U : 0U;
      }
      if (r < k) {
        out[r] = {ids[i], dist[i]};
      }
    }
  }
}

// The next float above a non-negative f (+inf stays).
float nextUp(float f) { return f >= kInfF ? f : std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) + 1U); }

// The k-th distance with the rounding margin: no point beyond this length can be nearer.
double reachOf(float kthSq) { return std::sqrt(static_cast<double>(kthSq)) * (1.0 + 1e-4) + 1e-6; }

} // namespace

NeighbourGrid::NeighbourGrid(std::span<const std::array<float, 3>> xyz, std::span<const std::uint32_t> ids,
                             std::size_t typicalK) {
  if (xyz.size() != ids.size()) {
    throw ConfigurationError("NeighbourGrid: one id per point");
  }
  if (xyz.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw ConfigurationError("NeighbourGrid: at most 4294967294 points");
  }
  const std::size_t n = xyz.size();
  std::array<double, 3> lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  for (const auto& p : xyz) {
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(p[static_cast<std::size_t>(d)])) {
        throw ConfigurationError("NeighbourGrid: non-finite coordinate");
      }
      lo[d] = std::min(lo[d], static_cast<double>(p[static_cast<std::size_t>(d)]));
      hi[d] = std::max(hi[d], static_cast<double>(p[static_cast<std::size_t>(d)]));
    }
  }
  if (n == 0) {
    lo = hi = {0.0, 0.0, 0.0};
  }
  origin_ = lo;
  const std::array<double, 3> extent{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  const double widest = std::max({extent[0], extent[1], extent[2]});
  // Columns in x-y of 0.4 times the radius holding typicalK points at the mean x-y density (the
  // cloud as a surface, as airborne surveys are), at most 2 columns per point; cells in z as
  // fine as that but at most 4 cells per point (a volume, or a surface with a large relief,
  // gets taller cells). Any size gives the same result; these make the gathered cells hold a
  // few times k points.
  const double area = extent[0] * extent[1];
  const double k = static_cast<double>(std::max<std::size_t>(typicalK, 1));
  const double count = static_cast<double>(std::max<std::size_t>(n, 1));
  double cell = area > 0.0 ? 0.4 * std::sqrt(k * area / (std::acos(-1.0) * count)) : 0.4 * widest * k / count;
  if (!(cell > 0.0) || !std::isfinite(cell)) {
    cell = std::max(widest, 1e-3);
  }
  const auto cellsAlong = [&](int d, double size) { return std::floor(extent[d] / size) + 1.0; };
  while (cellsAlong(0, cell) * cellsAlong(1, cell) > 2.0 * count + 64.0) {
    cell *= 1.25;
  }
  double cellZ = cell;
  while (cellsAlong(0, cell) * cellsAlong(1, cell) * cellsAlong(2, cellZ) > 4.0 * count + 64.0) {
    cellZ *= 1.25;
  }
  cell_ = {cell, cell, cellZ};
  firstRadius_ = 2.5 * cell;
  for (int d = 0; d < 3; ++d) {
    dims_[d] = static_cast<long>(cellsAlong(d, cell_[d]));
    inverseCell_[d] = 1.0 / cell_[d];
  }
  const auto cellCount = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  // Counting sort of the points by cell.
  std::vector<std::uint32_t> cellOfPoint(n);
  start_.assign(cellCount + 1, 0);
  for (std::size_t m = 0; m < n; ++m) {
    const long c = (cellIndex(xyz[m][2], 2) * dims_[1] + cellIndex(xyz[m][1], 1)) * dims_[0] + cellIndex(xyz[m][0], 0);
    cellOfPoint[m] = static_cast<std::uint32_t>(c);
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < cellCount; ++c) {
    start_[c + 1] += start_[c];
  }
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  ids_.resize(n);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t m = 0; m < n; ++m) {
    const std::uint32_t at = fill[cellOfPoint[m]]++;
    x_[at] = xyz[m][0];
    y_[at] = xyz[m][1];
    z_[at] = xyz[m][2];
    ids_[at] = ids[m];
  }
}

long NeighbourGrid::cellIndex(double v, int dim) const {
  // Points and queries go through this same function, so its rounding (a product with the
  // inverse edge, not a division) only moves points between neighbouring cells consistently.
  const double t = (v - origin_[dim]) * inverseCell_[dim];
  if (!(t > 0.0)) {
    return 0;
  }
  return t >= static_cast<double>(dims_[dim] - 1) ? dims_[dim] - 1 : static_cast<long>(t);
}

std::uint64_t NeighbourGrid::localityKey(const std::array<float, 3>& p) const {
  // 21 bits of each cell index, interleaved (x lowest); larger grids wrap, which costs only
  // locality.
  const auto spread = [](std::uint64_t v) {
    v &= 0x1FFFFF;
    v = (v | (v << 32)) & 0x1F00000000FFFFULL;
    v = (v | (v << 16)) & 0x1F0000FF0000FFULL;
    v = (v | (v << 8)) & 0x100F00F00F00F00FULL;
    v = (v | (v << 4)) & 0x10C30C30C30C30C3ULL;
    v = (v | (v << 2)) & 0x1249249249249249ULL;
    return v;
  };
  return spread(static_cast<std::uint64_t>(cellIndex(p[0], 0))) |
         (spread(static_cast<std::uint64_t>(cellIndex(p[1], 1))) << 1) |
         (spread(static_cast<std::uint64_t>(cellIndex(p[2], 2))) << 2);
}

bool NeighbourGrid::nearest(const std::array<float, 3>& query, std::size_t k, std::vector<Neighbour>& out,
                            NeighbourScratch& scratch) const {
  out.clear();
  if (k == 0 || ids_.size() < k) {
    return false;
  }
  auto& ranges = scratch.ranges;
  double r = scratch.radiusHint > 0.0 ? scratch.radiusHint : firstRadius_;
  for (;;) {
    std::array<long, 3> i0{}, i1{};
    double cover = kInf; // distance from the query to the nearest side with cells beyond it
    for (int d = 0; d < 3; ++d) {
      const double q = query[static_cast<std::size_t>(d)];
      i0[d] = cellIndex(q - r, d);
      i1[d] = cellIndex(q + r, d);
      if (i0[d] > 0) {
        cover = std::min(cover, q - (origin_[d] + static_cast<double>(i0[d]) * cell_[d]));
      }
      if (i1[d] < dims_[d] - 1) {
        cover = std::min(cover, origin_[d] + static_cast<double>(i1[d] + 1) * cell_[d] - q);
      }
    }
    // Every point of the gathered cells: one run of the sorted points per (y, z) row.
    ranges.clear();
    std::size_t total = 0;
    for (long z = i0[2]; z <= i1[2]; ++z) {
      for (long y = i0[1]; y <= i1[1]; ++y) {
        const long row = (z * dims_[1] + y) * dims_[0];
        const std::uint32_t b = start_[static_cast<std::size_t>(row + i0[0])];
        const std::uint32_t e = start_[static_cast<std::size_t>(row + i1[0]) + 1];
        if (e > b) {
          ranges.push_back({b, e});
          total += e - b;
        }
      }
    }
    if (total >= k) {
      if (scratch.all.size() < total + kBlock) {
        const std::size_t size = std::max(total + kBlock, 2 * scratch.all.size());
        scratch.all.resize(size);
        scratch.distances.resize(size);
        scratch.ids.resize(size);
      }
      // Every distance, and only those within a limit kept (without branches): a point beyond
      // it cannot be among the k nearest when k lie within it, nor a point outside the gathered
      // cells when the k-th lies within the cover. The limit starts at r and grows in small steps
      // up to the cover while fewer than k are kept, since every kept point is ranked against
      // every other.
      float* dist = scratch.distances.data();
      std::uint32_t* chosen = scratch.ids.data();
      const auto squared = [](double limit) {
        // The next float up (limit^2 rounded may fall short of a distance within the limit).
        return limit >= kInf ? kInfF : nextUp(static_cast<float>(limit * limit));
      };
      double limit = std::min(r, cover);
      std::size_t n = 0;
      const bool avx512 = useAvx512();
#ifdef GNSSRAY_KNN_X86
      if (avx512) {
        std::size_t at = 0;
        for (const auto& [b, e] : ranges) {
          n += gather512(x_.data() + b, y_.data() + b, z_.data() + b, ids_.data() + b, e - b, query, squared(limit),
                         scratch.all.data() + at, dist + n, chosen + n);
          at += e - b;
        }
      }
#endif
      if (!avx512) {
        // The distances first (a loop the compiler vectorises, the same arithmetic per lane).
        float* all = scratch.all.data();
        for (const auto& [b, e] : ranges) {
          const float* xs = x_.data() + b;
          const float* ys = y_.data() + b;
          const float* zs = z_.data() + b;
          for (std::uint32_t m = 0; m < e - b; ++m) {
            all[m] = distanceSq(query, xs[m], ys[m], zs[m]);
          }
          all += e - b;
        }
      }
      const auto select = [&](double within) {
        const float most = squared(within);
        std::size_t kept = 0, at = 0;
        for (const auto& [b, e] : ranges) {
#ifdef GNSSRAY_KNN_X86
          if (avx512) {
            kept += select512(scratch.all.data() + at, ids_.data() + b, e - b, most, dist + kept, chosen + kept);
            at += e - b;
            continue;
          }
#endif
          for (std::uint32_t m = b; m < e; ++m, ++at) {
            const float d = scratch.all[at];
            dist[kept] = d;
            chosen[kept] = ids_[m];
            kept += d <= most ? 1 : 0;
          }
        }
        return kept;
      };
      if (!avx512) {
        n = select(limit);
      }
      while (n < k && limit < cover) {
        limit = std::min(cover, limit * 1.1);
        n = select(limit);
      }
      if (n >= k) {
        std::fill(dist + n, dist + n + kBlock, kInfF);
        rankFirst(dist, chosen, n, k, scratch.ranks, out, avx512);
        const double reach = reachOf(out[k - 1].distSq);
        if (reach < cover) {
          // The next query (usually close by, in a similar density) starts a little wider.
          scratch.radiusHint = std::max(reach * kHintFactor, 0.5 * cell_[0]);
          return true;
        }
        r = std::max(r * 1.5, reach * 1.1);
        continue;
      }
    }
    r *= 1.5;
  }
}

void setNeighbourSimd(bool enabled) { simdWanted.store(enabled ? 1 : 0); }

std::vector<Neighbour> bruteForceNearest(std::span<const std::array<float, 3>> xyz, std::span<const std::uint32_t> ids,
                                         const std::array<float, 3>& query, std::size_t k) {
  std::vector<Neighbour> all;
  all.reserve(xyz.size());
  for (std::size_t m = 0; m < xyz.size(); ++m) {
    all.push_back({ids[m], distanceSq(query, xyz[m][0], xyz[m][1], xyz[m][2])});
  }
  std::sort(all.begin(), all.end(), [](const Neighbour& a, const Neighbour& b) {
    return a.distSq != b.distSq ? a.distSq < b.distSq : a.index < b.index;
  });
  all.resize(std::min(k, all.size()));
  return all;
}

} // namespace gnssray
