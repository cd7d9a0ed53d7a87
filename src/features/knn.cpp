#include "gnssray/features/knn.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace gnssray {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The search key: the distance's bits (a non-negative float orders as its bits) above the id,
// so keys are unique and order by (distance, id).
std::uint64_t keyOf(float distSq, std::uint32_t id) {
  return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(distSq)) << 32) | id;
}

Neighbour neighbourOf(std::uint64_t key) {
  return {static_cast<std::uint32_t>(key & 0xFFFFFFFFULL), std::bit_cast<float>(static_cast<std::uint32_t>(key >> 32))};
}

// The distance of the header, in the same order of operations as nanoflann's L2 adaptor.
float distanceSq(const std::array<float, 3>& q, float x, float y, float z) {
  const float dx = q[0] - x, dy = q[1] - y, dz = q[2] - z;
  float d = dx * dx;
  d += dy * dy;
  d += dz * dz;
  return d;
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
  // Half the radius holding typicalK points at the mean x-y density (the cloud as a surface);
  // a volume or a line is caught by the cell limit below or by the growing search.
  const double area = extent[0] * extent[1];
  const double k = static_cast<double>(std::max<std::size_t>(typicalK, 1));
  double cell = area > 0.0 && n > 0 ? 0.5 * std::sqrt(k * area / (std::acos(-1.0) * static_cast<double>(n)))
                                    : widest * k / static_cast<double>(std::max<std::size_t>(n, 1));
  if (!(cell > 0.0) || !std::isfinite(cell)) {
    cell = std::max(widest, 1e-3);
  }
  const double maxCells = 4.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    double cells = 1.0;
    for (int d = 0; d < 3; ++d) {
      cells *= std::floor(extent[d] / cell) + 1.0;
    }
    if (cells <= maxCells) {
      break;
    }
    cell *= 1.25;
  }
  cell_ = cell;
  firstRadius_ = 2.0 * cell;
  for (int d = 0; d < 3; ++d) {
    dims_[d] = static_cast<long>(std::floor(extent[d] / cell)) + 1;
  }
  const auto cellCount = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  // Counting sort of the points by cell.
  std::vector<std::uint32_t> cellOfPoint(n);
  start_.assign(cellCount + 1, 0);
  for (std::size_t m = 0; m < n; ++m) {
    const long c =
        (cellIndex(xyz[m][2], 2) * dims_[1] + cellIndex(xyz[m][1], 1)) * dims_[0] + cellIndex(xyz[m][0], 0);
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
  const double f = std::floor((v - origin_[dim]) / cell_);
  return f <= 0.0 ? 0L : std::min(static_cast<long>(f), dims_[dim] - 1);
}

bool NeighbourGrid::nearest(const std::array<float, 3>& query, std::size_t k, std::vector<Neighbour>& out,
                            NeighbourScratch& scratch) const {
  out.clear();
  if (k == 0 || ids_.size() < k) {
    return false;
  }
  auto& keys = scratch.keys;
  double r = scratch.radiusHint > 0.0 ? scratch.radiusHint : firstRadius_;
  for (;;) {
    std::array<long, 3> i0{}, i1{};
    double cover = kInf; // distance from the query to the nearest side with cells beyond it
    bool whole = true;
    for (int d = 0; d < 3; ++d) {
      const double q = query[static_cast<std::size_t>(d)];
      i0[d] = cellIndex(q - r, d);
      i1[d] = cellIndex(q + r, d);
      if (i0[d] > 0) {
        cover = std::min(cover, q - (origin_[d] + static_cast<double>(i0[d]) * cell_));
        whole = false;
      }
      if (i1[d] < dims_[d] - 1) {
        cover = std::min(cover, origin_[d] + static_cast<double>(i1[d] + 1) * cell_ - q);
        whole = false;
      }
    }
    keys.clear();
    for (long z = i0[2]; z <= i1[2]; ++z) {
      for (long y = i0[1]; y <= i1[1]; ++y) {
        const long row = (z * dims_[1] + y) * dims_[0];
        const std::uint32_t b = start_[static_cast<std::size_t>(row + i0[0])];
        const std::uint32_t e = start_[static_cast<std::size_t>(row + i1[0]) + 1];
        for (std::uint32_t m = b; m < e; ++m) {
          keys.push_back(keyOf(distanceSq(query, x_[m], y_[m], z_[m]), ids_[m]));
        }
      }
    }
    if (keys.size() >= k) {
      std::nth_element(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(k - 1), keys.end());
      const double reach = reachOf(neighbourOf(keys[k - 1]).distSq);
      if (whole || reach < cover) {
        // The k-th is in place and no smaller than those before it: sort the k - 1 before it.
        std::sort(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(k - 1));
        out.resize(k);
        for (std::size_t m = 0; m < k; ++m) {
          out[m] = neighbourOf(keys[m]);
        }
        // The next query (usually close by, in a similar density) starts a little wider.
        scratch.radiusHint = std::max(reach * 1.15, 0.5 * cell_);
        return true;
      }
      r = std::max(r * 1.5, reach * 1.1);
    } else {
      r *= 2.0;
    }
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
