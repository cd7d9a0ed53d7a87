#include "gnssray/features/knn.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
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

// rank[i] = how many of dist[0..n) are below dist[i]. Counting, not sorting: no branch depends
// on the data, which for ~k values is faster than a selection and a sort. Eight ranks at a time
// (one vector register), so dist must hold +inf up to the next multiple of 8 (those ranks are
// written too; +inf is below nothing). Integer counts, so the AVX2 version (where the processor
// has it) gives the same ranks.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void countBelow(const float* dist, std::size_t n, std::uint32_t* rank) {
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

// The k first of dist[0..n) (n >= k) by (distance, id), in order, into out. Equal distances
// share a count; where two land in one place, the ids settle their order.
void rankFirst(const float* dist, const std::uint32_t* ids, std::size_t n, std::size_t k,
               std::vector<std::uint32_t>& rank, std::vector<Neighbour>& out) {
  rank.resize(std::max(rank.size(), n + 8));
  countBelow(dist, n, rank.data());
  out.assign(k, Neighbour{0, -1.0F});
  bool clash = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (rank[i] < k) {
      clash = clash || out[rank[i]].distSq >= 0.0F;
      out[rank[i]] = {ids[i], dist[i]};
    }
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
  const double f = std::floor((v - origin_[dim]) / cell_[dim]);
  return f <= 0.0 ? 0L : std::min(static_cast<long>(f), dims_[dim] - 1);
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
      if (scratch.all.size() < total + 8) {
        const std::size_t size = std::max(total + 8, 2 * scratch.all.size());
        scratch.all.resize(size);
        scratch.distances.resize(size);
        scratch.ids.resize(size);
      }
      // Every distance first (a loop the compiler vectorises, the same arithmetic per lane).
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
      // Then only those within a limit are kept (without branches): a point beyond it cannot be
      // among the k nearest when k lie within it, nor a point outside the gathered cells when
      // the k-th lies within the cover. The limit starts at r and grows in small steps up to the
      // cover while fewer than k are kept, since every kept point is ranked against every other.
      float* dist = scratch.distances.data();
      std::uint32_t* chosen = scratch.ids.data();
      const auto select = [&](double limit) {
        const float most = limit >= kInf ? kInfF : std::nextafter(static_cast<float>(limit * limit), kInfF);
        std::size_t n = 0, at = 0;
        for (const auto& [b, e] : ranges) {
          for (std::uint32_t m = b; m < e; ++m, ++at) {
            const float d = scratch.all[at];
            dist[n] = d;
            chosen[n] = ids_[m];
            n += d <= most ? 1 : 0;
          }
        }
        return n;
      };
      double limit = std::min(r, cover);
      std::size_t n = select(limit);
      while (n < k && limit < cover) {
        limit = std::min(cover, limit * 1.1);
        n = select(limit);
      }
      if (n >= k) {
        std::fill(dist + n, dist + n + 8, kInfF);
        rankFirst(dist, chosen, n, k, scratch.ranks, out);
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
