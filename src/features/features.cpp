#include "gnssray/features/features.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/features/knn.hpp"

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>

namespace gnssray {

namespace {

void checkOptions(const FeatureOptions& o) {
  if (!(o.voxelFilterM >= 0.0) || !std::isfinite(o.voxelFilterM)) {
    throw ConfigurationError("features: voxel filter cell (d_box) must be >= 0 m, got " +
                             std::to_string(o.voxelFilterM));
  }
  if (o.neighbours < 3 || o.neighbours > 10000) {
    throw ConfigurationError("features: neighbours (k_nn) must be 3 to 10000, got " + std::to_string(o.neighbours));
  }
  if (!(o.outlierOffsetM > 0.0)) {
    throw ConfigurationError("features: outlier offset (d_nn) must be > 0 m, got " + std::to_string(o.outlierOffsetM));
  }
  if (!(o.tileSizeM >= 0.0) || !std::isfinite(o.tileSizeM) || !(o.tileOverlapM > 0.0) ||
      !std::isfinite(o.tileOverlapM)) {
    throw ConfigurationError("features: tile size must be >= 0 m and tile overlap > 0 m");
  }
}

// f(n) for n in [0, count) on the worker threads (iterations touch only their own elements).
template <class F>
void forEachIndex(std::size_t count, const F& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8192), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n) {
      f(n);
    }
  });
}

// Voxel filter: the first point of each d_box cell, in input order.
void voxelFilter(std::span<const Eigen::Vector3d> points, double cell, FeatureCloud& out) {
  out.representative.resize(points.size());
  if (cell == 0.0) {
    out.points.assign(points.begin(), points.end());
    out.keptInput.resize(points.size());
    for (std::size_t n = 0; n < points.size(); ++n) {
      out.keptInput[n] = static_cast<std::uint32_t>(n);
      out.representative[n] = static_cast<std::uint32_t>(n);
    }
    return;
  }
  // Cell indices, the same floor(coordinate / cell) as ever; where every axis spans fewer
  // than 2^21 cells they pack into one 64-bit key for an open-addressing table, else a hash map
  // of the triples takes them. Either keeps the first point of each cell in input order.
  const std::size_t count = points.size();
  std::vector<std::array<std::int64_t, 3>> keys(count);
  forEachIndex(count, [&](std::size_t n) {
    const Eigen::Vector3d& p = points[n];
    keys[n] = {static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell)),
               static_cast<std::int64_t>(std::floor(p.z() / cell))};
  });
  std::array<std::int64_t, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<std::int64_t>::max());
  hi.fill(std::numeric_limits<std::int64_t>::min());
  for (const auto& key : keys) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], key[d]);
      hi[d] = std::max(hi[d], key[d]);
    }
  }
  const auto keep = [&](std::size_t n) {
    out.points.push_back(points[n]);
    out.keptInput.push_back(static_cast<std::uint32_t>(n));
    return static_cast<std::uint32_t>(out.points.size() - 1);
  };
  constexpr std::int64_t kSpan = std::int64_t{1} << 21;
  if (hi[0] - lo[0] < kSpan && hi[1] - lo[1] < kSpan && hi[2] - lo[2] < kSpan) {
    // On the worker threads: each point finds (or claims) its cell's slot and lowers the slot's
    // first point to its own index; then a point is kept when it is its cell's first, numbered
    // in input order. The same result as one pass in input order, whatever the threads.
    int bits = 4;
    while ((std::size_t{1} << bits) < 2 * count) {
      ++bits;
    }
    constexpr std::uint64_t kFree = ~std::uint64_t{0};
    std::vector<std::uint64_t> slotKey(std::size_t{1} << bits, kFree);
    std::vector<std::uint32_t> slotFirst(slotKey.size(), std::numeric_limits<std::uint32_t>::max());
    std::vector<std::uint32_t> slotOf(count);
    const std::size_t mask = slotKey.size() - 1;
    forEachIndex(count, [&](std::size_t n) {
      const auto packed = static_cast<std::uint64_t>(keys[n][0] - lo[0]) |
                          (static_cast<std::uint64_t>(keys[n][1] - lo[1]) << 21) |
                          (static_cast<std::uint64_t>(keys[n][2] - lo[2]) << 42);
      std::size_t at = static_cast<std::size_t>((packed * 0x9E3779B97F4A7C15ULL) >> (64 - bits));
      for (;;) {
        std::atomic_ref<std::uint64_t> key(slotKey[at]);
        std::uint64_t seen = key.load(std::memory_order_relaxed);
        if (seen == kFree && key.compare_exchange_strong(seen, packed, std::memory_order_relaxed)) {
          seen = packed;
        }
        if (seen == packed) {
          break;
        }
        at = (at + 1) & mask;
      }
      slotOf[n] = static_cast<std::uint32_t>(at);
      std::atomic_ref<std::uint32_t> first(slotFirst[at]);
      std::uint32_t now = first.load(std::memory_order_relaxed);
      while (static_cast<std::uint32_t>(n) < now &&
             !first.compare_exchange_weak(now, static_cast<std::uint32_t>(n), std::memory_order_relaxed)) {
      }
    });
    // The first points numbered in input order, then copied and their numbers given to their cells.
    std::vector<std::uint32_t> keptIndex(count);
    forEachIndex(count, [&](std::size_t n) { keptIndex[n] = slotFirst[slotOf[n]] == n ? 1U : 0U; });
    std::uint32_t kept = 0;
    for (auto& m : keptIndex) {
      m = m != 0 ? kept++ : std::numeric_limits<std::uint32_t>::max();
    }
    out.points.resize(kept);
    out.keptInput.resize(kept);
    std::vector<std::uint32_t> keptOfSlot(slotKey.size());
    forEachIndex(count, [&](std::size_t n) {
      const std::uint32_t m = keptIndex[n];
      if (m != std::numeric_limits<std::uint32_t>::max()) {
        out.points[m] = points[n];
        out.keptInput[m] = static_cast<std::uint32_t>(n);
        keptOfSlot[slotOf[n]] = m;
      }
    });
    forEachIndex(count, [&](std::size_t n) { out.representative[n] = keptOfSlot[slotOf[n]]; });
    return;
  }
  struct KeyHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
      std::uint64_t h = static_cast<std::uint64_t>(k[0]) * 0x9E3779B97F4A7C15ULL;
      h ^= static_cast<std::uint64_t>(k[1]) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
      h ^= static_cast<std::uint64_t>(k[2]) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::uint32_t, KeyHash> cells;
  cells.reserve(points.size());
  for (std::size_t n = 0; n < points.size(); ++n) {
    const auto [it, inserted] = cells.try_emplace(keys[n], 0);
    if (inserted) {
      it->second = keep(n);
    }
    out.representative[n] = it->second;
  }
}

// A tile's points for nanoflann: a contiguous single-precision copy (the same conversion for
// every tile, so distances are bit-identical whichever tile computes them) and their indices
// into the kept points.
struct TileCloud {
  std::vector<std::array<float, 3>> xyz;
  std::vector<std::uint32_t> members;
  std::size_t kdtree_get_point_count() const { return members.size(); }
  float kdtree_get_pt(std::size_t n, std::size_t dim) const { return xyz[n][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, TileCloud>, TileCloud, 3, std::uint32_t>;

std::array<float, 3> single(const Eigen::Vector3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

// Moments of a neighbourhood about its query point (small numbers, whatever the frame's origin):
// the sums of the offsets d and of their products d_i d_j, each added in neighbour order, the
// same operations as the Eigen outer product d d^T they replace (d_i d_j = d_j d_i exactly).
struct Moments {
  double x = 0.0, y = 0.0, z = 0.0;
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  void add(const Eigen::Vector3d& d) {
    x += d.x();
    y += d.y();
    z += d.z();
    xx += d.x() * d.x();
    xy += d.x() * d.y();
    xz += d.x() * d.z();
    yy += d.y() * d.y();
    yz += d.y() * d.z();
    zz += d.z() * d.z();
  }
};

// The features of a neighbourhood of `neighbours` points from its moments.
PointFeatures featuresOfMoments(const Moments& m, std::size_t neighbours);

struct Box2 {
  double x0, y0, x1, y1;
};

// The square x-y tiles over the kept points, each with the (sorted) indices of its points.
struct Tiling {
  Box2 bounds{};
  double size = 0.0;
  long nx = 1;
  long ny = 1;
  std::vector<std::vector<std::uint32_t>> members;

  Tiling(const std::vector<Eigen::Vector3d>& pts, double tileSize) {
    bounds = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
              -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const auto& p : pts) {
      bounds.x0 = std::min(bounds.x0, p.x());
      bounds.y0 = std::min(bounds.y0, p.y());
      bounds.x1 = std::max(bounds.x1, p.x());
      bounds.y1 = std::max(bounds.y1, p.y());
    }
    const double extent = std::max(bounds.x1 - bounds.x0, bounds.y1 - bounds.y0);
    size = tileSize > 0.0 ? tileSize : std::max(extent, 1.0) * 2.0;
    nx = static_cast<long>(std::floor((bounds.x1 - bounds.x0) / size)) + 1;
    ny = static_cast<long>(std::floor((bounds.y1 - bounds.y0) / size)) + 1;
    members.resize(static_cast<std::size_t>(nx * ny));
    for (std::size_t n = 0; n < pts.size(); ++n) {
      members[static_cast<std::size_t>(index(pts[n].x(), pts[n].y()))].push_back(static_cast<std::uint32_t>(n));
    }
  }
  long column(double x) const { return std::clamp(static_cast<long>(std::floor((x - bounds.x0) / size)), 0L, nx - 1); }
  long row(double y) const { return std::clamp(static_cast<long>(std::floor((y - bounds.y0) / size)), 0L, ny - 1); }
  long index(double x, double y) const { return row(y) * nx + column(x); }
  Box2 box(long t) const {
    const double x0 = bounds.x0 + static_cast<double>(t % nx) * size;
    const double y0 = bounds.y0 + static_cast<double>(t / nx) * size;
    return {x0, y0, x0 + size, y0 + size};
  }
};

// Searches the k nearest kept points of each query within a tile grown by `margin`; writes the
// features of those whose neighbourhood provably lies inside the gathered box and returns the
// others.
std::vector<std::uint32_t> searchTile(const std::vector<Eigen::Vector3d>& pts, const Tiling& tiling, long tile,
                                      std::span<const std::uint32_t> queries, double margin, const FeatureOptions& o,
                                      std::vector<PointFeatures>& features) {
  const Box2 core = tiling.box(tile);
  const Box2 g{core.x0 - margin, core.y0 - margin, core.x1 + margin, core.y1 + margin};
  TileCloud cloud;
  const long c0 = tiling.column(g.x0), c1 = tiling.column(g.x1), r0 = tiling.row(g.y0), r1 = tiling.row(g.y1);
  for (long r = r0; r <= r1; ++r) {
    for (long c = c0; c <= c1; ++c) {
      for (const std::uint32_t n : tiling.members[static_cast<std::size_t>(r * tiling.nx + c)]) {
        const Eigen::Vector3d& p = pts[n];
        if (p.x() >= g.x0 && p.x() <= g.x1 && p.y() >= g.y0 && p.y() <= g.y1) {
          cloud.members.push_back(n);
          cloud.xyz.push_back(single(p));
        }
      }
    }
  }
  // A side of the gathered box beyond the cloud's bounds hides no point.
  const double inf = std::numeric_limits<double>::infinity();
  const Box2& b = tiling.bounds;
  const bool openX0 = g.x0 <= b.x0, openX1 = g.x1 >= b.x1, openY0 = g.y0 <= b.y0, openY1 = g.y1 >= b.y1;

  std::vector<std::uint32_t> again;
  if (cloud.members.size() < static_cast<std::size_t>(o.neighbours)) {
    again.assign(queries.begin(), queries.end());
    return again;
  }
  const std::size_t k = static_cast<std::size_t>(o.neighbours);
  std::vector<Neighbour> hood;
  // Either search leaves in `hood` the k nearest by (distance, kept index) or more with the
  // same k-th distance, and returns the k-th squared distance.
  std::optional<Tree> tree;
  std::optional<NeighbourGrid> grid;
  NeighbourScratch scratch;
  std::vector<std::uint32_t> idx;
  std::vector<float> dist;
  std::vector<std::pair<std::uint32_t, float>> radius;
  if (o.search == NeighbourSearch::KdTree) {
    tree.emplace(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree->buildIndex();
    idx.resize(std::min<std::size_t>(k + 1, cloud.members.size()));
    dist.resize(idx.size());
  } else {
    grid.emplace(cloud.xyz, cloud.members, k);
  }
  const auto search = [&](const std::array<float, 3>& pf) {
    if (grid) {
      grid->nearest(pf, k, hood, scratch);
      return hood[k - 1].distSq;
    }
    const std::size_t found = tree->knnSearch(pf.data(), idx.size(), idx.data(), dist.data());
    hood.clear();
    const float kth = dist[k - 1];
    if (found > k && dist[found - 1] == kth) {
      // The (k+1)-th ties with the k-th: take every point at the k-th distance.
      radius.clear();
      tree->radiusSearch(pf.data(), std::nextafter(kth, std::numeric_limits<float>::infinity()), radius,
                         nanoflann::SearchParams(32, 0.0F, false));
      for (const auto& [m, d] : radius) {
        if (d <= kth) {
          hood.push_back({cloud.members[m], d});
        }
      }
    } else {
      for (std::size_t n = 0; n < found; ++n) {
        hood.push_back({cloud.members[idx[n]], dist[n]});
      }
    }
    std::sort(hood.begin(), hood.end(), [](const Neighbour& a, const Neighbour& c) {
      return a.distSq != c.distSq ? a.distSq < c.distSq : a.index < c.index;
    });
    return kth;
  };
  // The grid searches its queries along its own Z-order curve, so each starts near the last (the
  // kd-tree's come in 1 m rows from computeFeatures). The order does not change any result.
  std::vector<std::uint32_t> ordered;
  if (grid) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
    keyed.reserve(queries.size());
    for (const std::uint32_t q : queries) {
      keyed.emplace_back(grid->localityKey(single(pts[q])), q);
    }
    std::sort(keyed.begin(), keyed.end());
    ordered.reserve(keyed.size());
    for (const auto& kq : keyed) {
      ordered.push_back(kq.second);
    }
    queries = ordered;
  }
  for (const std::uint32_t q : queries) {
    const Eigen::Vector3d& p = pts[q];
    const float kth = search(single(p));
    // Single-precision distances err by far less than 1e-4 relative; the margin covers it.
    const double reach = std::sqrt(static_cast<double>(kth)) * (1.0 + 1e-4) + 1e-6;
    const double room = std::min({openX0 ? inf : p.x() - g.x0, openX1 ? inf : g.x1 - p.x(), openY0 ? inf : p.y() - g.y0,
                                  openY1 ? inf : g.y1 - p.y()});
    if (!(reach < room)) {
      again.push_back(q);
      continue;
    }
    Moments m;
    for (std::size_t n = 0; n < k; ++n) {
      m.add(pts[hood[n].index] - p);
    }
    PointFeatures f = featuresOfMoments(m, k);
    f.valid = f.valid && f.offsetM <= o.outlierOffsetM;
    features[q] = f;
  }
  return again;
}

} // namespace

PointFeatures neighbourhoodFeatures(const Eigen::Vector3d& query, std::span<const Eigen::Vector3d> neighbours) {
  if (neighbours.size() < 3) {
    return {};
  }
  Moments m;
  for (const auto& n : neighbours) {
    m.add(n - query);
  }
  return featuresOfMoments(m, neighbours.size());
}

namespace {

PointFeatures featuresOfMoments(const Moments& m, std::size_t neighbours) {
  PointFeatures f;
  Eigen::Matrix3d outer;
  outer << m.xx, m.xy, m.xz, m.xy, m.yy, m.yz, m.xz, m.yz, m.zz;
  const Eigen::Vector3d sum(m.x, m.y, m.z);
  const double count = static_cast<double>(neighbours);
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
  f.offsetM = static_cast<float>(mean.norm());
  // Eigen's closed form for 3 x 3 (the roots of the characteristic cubic, then cross products
  // for the vectors): about 10 % of the features' CPU less than its iterative QR solver, and on
  // house.laz, fusa.laz and autzen_class.las the same classes (docs/benchmarks.md).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d ev = solver.eigenvalues().cwiseMax(0.0); // ascending
  const double l1 = ev[0], l2 = ev[1], l3 = ev[2];
  f.l1 = static_cast<float>(l1);
  f.l2 = static_cast<float>(l2);
  f.l3 = static_cast<float>(l3);
  if (!(l3 > 0.0)) {
    return f; // every neighbour at one spot: no shape
  }
  const double u = l1 / l3;
  const double norm12 = std::sqrt(l2 * l2 + l1 * l1);
  const double s = norm12 > 0.0 ? (l2 / l3) * (l2 - l1) / norm12 : 0.0;
  f.u = static_cast<float>(u);
  f.s = static_cast<float>(s);
  f.delta = static_cast<float>(u - s);
  f.linearity = static_cast<float>((l3 - l2) / l3);
  f.planarity = static_cast<float>((l2 - l1) / l3);
  f.scattering = static_cast<float>(l1 / l3);
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  if (normal.z() < 0.0) {
    normal = -normal;
  }
  f.normal = normal.cast<float>();
  f.verticality = static_cast<float>(1.0 - std::abs(normal.z()));
  f.shaped = true;
  f.valid = true;
  return f;
}

} // namespace

FeatureCloud computeFeatures(std::span<const Eigen::Vector3d> points, const FeatureOptions& options) {
  checkOptions(options);
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (!points[n].allFinite()) {
      throw InputError("features: point " + std::to_string(n) + " has a non-finite coordinate");
    }
  }
  if (points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InputError("features: at most 4294967295 points per call, got " + std::to_string(points.size()));
  }
  std::optional<tbb::global_control> limit;
  if (options.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism, options.threads);
  }
  FeatureCloud out;
  voxelFilter(points, options.voxelFilterM, out);
  const std::size_t k = static_cast<std::size_t>(options.neighbours);
  if (out.points.size() < k) {
    throw InputError("features: the cloud has " + std::to_string(out.points.size()) + " points after the " +
                     std::to_string(options.voxelFilterM) + " m voxel filter, fewer than the " + std::to_string(k) +
                     " neighbours each point needs (lower --knn or --voxel-filter)");
  }
  out.features.assign(out.points.size(), PointFeatures{});
  const Tiling tiling(out.points, options.tileSizeM);
  const long tileCount = tiling.nx * tiling.ny;
  std::vector<std::size_t> researched(static_cast<std::size_t>(tileCount), 0);
  std::atomic<std::size_t> tilesSearched{0};
  tbb::parallel_for(0L, tileCount, [&](long t) {
    const auto& own = tiling.members[static_cast<std::size_t>(t)];
    if (own.empty()) {
      return;
    }
    tilesSearched.fetch_add(1);
    // Kd-tree queries in 1 m row-major cells, so consecutive searches visit the same branches
    // (the grid orders its own, searchTile).
    std::vector<std::uint32_t> pending(own.begin(), own.end());
    if (options.search == NeighbourSearch::KdTree) {
      const Box2 box = tiling.box(t);
      std::vector<std::pair<std::int64_t, std::uint32_t>> order;
      order.reserve(pending.size());
      for (const std::uint32_t n : pending) {
        const auto cx = static_cast<std::int64_t>(out.points[n].x() - box.x0);
        const auto cy = static_cast<std::int64_t>(out.points[n].y() - box.y0);
        order.emplace_back(cy * 1000000 + cx, n);
      }
      std::sort(order.begin(), order.end());
      for (std::size_t n = 0; n < order.size(); ++n) {
        pending[n] = order[n].second;
      }
    }
    // First margin: the option, or 1.5 times the radius that holds k points at the tile's mean
    // areal density, whichever is larger (sparse airborne clouds need metres).
    const double area = tiling.size * tiling.size;
    double margin =
        std::max(options.tileOverlapM,
                 1.5 * std::sqrt(static_cast<double>(k) * area / (std::acos(-1.0) * static_cast<double>(own.size()))));
    const double whole = std::max(tiling.bounds.x1 - tiling.bounds.x0, tiling.bounds.y1 - tiling.bounds.y0) + 1.0;
    while (!pending.empty()) {
      pending = searchTile(out.points, tiling, t, pending, margin, options, out.features);
      if (!pending.empty()) {
        researched[static_cast<std::size_t>(t)] += pending.size();
        if (margin > whole + tiling.size) {
          // The whole cloud is gathered: every side is open, so this cannot happen.
          throw ProcessingError("features: neighbour search did not converge");
        }
        margin *= 2.0;
      }
    }
  });
  out.tiles = tilesSearched.load();
  for (const auto r : researched) {
    out.researched += r;
  }
  for (const auto& f : out.features) {
    out.outliers += f.valid ? 0 : 1;
  }
  return out;
}

} // namespace gnssray
