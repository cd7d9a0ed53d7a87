#include "gnssray/features/classify.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <unordered_map>

namespace gnssray {

namespace {

constexpr float kEmpty = std::numeric_limits<float>::infinity();

void checkOptions(const ClassifyOptions& o) {
  const auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw ConfigurationError(std::string("classify: ") + what + " must be > 0, got " + std::to_string(v));
    }
  };
  positive(o.groundToleranceM, "ground tolerance (m)");
  positive(o.gridCellM, "grid cell (m)");
  positive(o.maxWindowM, "largest window (m)");
  positive(o.initialHeightM, "initial height threshold (m)");
  positive(o.maxHeightM, "largest height threshold (m)");
  positive(o.buildingCellM, "building cell (m)");
  positive(o.roofMarginM, "roof margin (m)");
  if (!(o.slopeNormalMarginDeg >= 0.0 && o.slopeNormalMarginDeg <= 90.0)) {
    throw ConfigurationError("classify: slope normal margin must be 0 to 90 degrees");
  }
  if (!(o.groundNormalDeg >= 0.0 && o.groundNormalDeg <= 90.0)) {
    throw ConfigurationError("classify: ground normal angle must be 0 to 90 deg");
  }
  if (!(o.terrainSlope >= 0.0) || !std::isfinite(o.terrainSlope) || o.minBuildingCells < 1) {
    throw ConfigurationError("classify: terrain slope must be >= 0 and the smallest building >= 1 cell");
  }
}

// A 2-D raster over x-y in cells of `cell` metres; row-major from (x0, y0).
struct Grid {
  double x0 = 0.0, y0 = 0.0, cell = 1.0;
  long nx = 0, ny = 0;
  std::vector<float> v;
  float& at(long c, long r) { return v[static_cast<std::size_t>(r * nx + c)]; }
  float at(long c, long r) const { return v[static_cast<std::size_t>(r * nx + c)]; }
  long col(double x) const { return std::clamp(static_cast<long>(std::floor((x - x0) / cell)), 0L, nx - 1); }
  long row(double y) const { return std::clamp(static_cast<long>(std::floor((y - y0) / cell)), 0L, ny - 1); }
  /// Bilinear between cell centres, clamped at the borders.
  double sample(double x, double y) const {
    const double fx = std::clamp((x - x0) / cell - 0.5, 0.0, static_cast<double>(nx - 1));
    const double fy = std::clamp((y - y0) / cell - 0.5, 0.0, static_cast<double>(ny - 1));
    const long c = std::min(static_cast<long>(fx), nx - 1), r = std::min(static_cast<long>(fy), ny - 1);
    const long c1 = std::min(c + 1, nx - 1), r1 = std::min(r + 1, ny - 1);
    const double tx = fx - static_cast<double>(c), ty = fy - static_cast<double>(r);
    return (1 - ty) * ((1 - tx) * at(c, r) + tx * at(c1, r)) + ty * ((1 - tx) * at(c, r1) + tx * at(c1, r1));
  }
};

// Fills empty cells with the value of the nearest filled cell (4-connected breadth first).
void fillNearest(Grid& g) {
  std::deque<long> queue;
  for (long n = 0; n < g.nx * g.ny; ++n) {
    if (g.v[static_cast<std::size_t>(n)] != kEmpty) {
      queue.push_back(n);
    }
  }
  if (queue.empty()) {
    std::fill(g.v.begin(), g.v.end(), 0.0F);
    return;
  }
  while (!queue.empty()) {
    const long n = queue.front();
    queue.pop_front();
    const long c = n % g.nx, r = n / g.nx;
    const std::array<std::array<long, 2>, 4> next{{{c - 1, r}, {c + 1, r}, {c, r - 1}, {c, r + 1}}};
    for (const auto& [cc, rr] : next) {
      if (cc >= 0 && cc < g.nx && rr >= 0 && rr < g.ny && g.at(cc, rr) == kEmpty) {
        g.at(cc, rr) = g.v[static_cast<std::size_t>(n)];
        queue.push_back(rr * g.nx + cc);
      }
    }
  }
}

// Min (erosion) or max (dilation) over a square window of `half` cells each side; separable,
// each pass's rows on the worker threads (every cell written once: the same result). Near the
// grid's edge the erosion's window shrinks symmetrically (to the cell's distance from the edge)
// and the dilation's is cut by the edge. With both windows cut, the opening of a hill that rises
// toward the edge stopped half a window short of the top, so the hill's upper cells stood above
// it and were flagged like a roof (house.laz: building F1 0.848, 0.976 with this); with both
// shrunk, the same happened at the foot. This way a ramp opens to itself at either edge.
void squareFilter(Grid& g, long half, bool takeMin) {
  std::vector<float> tmp(g.v.size());
  const auto pick = [takeMin](float a, float b) { return takeMin ? std::min(a, b) : std::max(a, b); };
  tbb::parallel_for(0L, g.ny, [&](long r) {
    for (long c = 0; c < g.nx; ++c) {
      float best = g.at(c, r);
      const long h = takeMin ? std::min({half, c, g.nx - 1 - c}) : half;
      for (long d = std::max(0L, c - h); d <= std::min(g.nx - 1, c + h); ++d) {
        best = pick(best, g.at(d, r));
      }
      tmp[static_cast<std::size_t>(r * g.nx + c)] = best;
    }
  });
  tbb::parallel_for(0L, g.ny, [&](long r) {
    for (long c = 0; c < g.nx; ++c) {
      float best = tmp[static_cast<std::size_t>(r * g.nx + c)];
      const long h = takeMin ? std::min({half, r, g.ny - 1 - r}) : half;
      for (long d = std::max(0L, r - h); d <= std::min(g.ny - 1, r + h); ++d) {
        best = pick(best, tmp[static_cast<std::size_t>(d * g.nx + c)]);
      }
      g.at(c, r) = best;
    }
  });
}

// The terrain surface: a progressive morphological filter (growing windows, each opening the
// surface and flagging cells that stand above it by more than the window's height threshold)
// over the lowest valid point per cell; the unflagged cells keep their lowest point and the
// others take the nearest unflagged cell's.
// The lowest point per cell of the points `take` accepts (empty cells: kEmpty).
template <class Take>
Grid lowestGrid(const FeatureCloud& fc, double cell, Take take) {
  Grid g;
  g.cell = cell;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  g.x0 = g.y0 = std::numeric_limits<double>::infinity();
  for (const auto& p : fc.points) {
    g.x0 = std::min(g.x0, p.x());
    g.y0 = std::min(g.y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  g.nx = static_cast<long>(std::floor((x1 - g.x0) / g.cell)) + 1;
  g.ny = static_cast<long>(std::floor((y1 - g.y0) / g.cell)) + 1;
  g.v.assign(static_cast<std::size_t>(g.nx * g.ny), kEmpty);
  for (std::size_t n = 0; n < fc.points.size(); ++n) {
    if (take(n)) {
      float& z = g.at(g.col(fc.points[n].x()), g.row(fc.points[n].y()));
      z = std::min(z, static_cast<float>(fc.points[n].z()));
    }
  }
  return g;
}

// Inside a building's footprint: roof within this many columns on both sides of a point, along x
// or along y (a ridge or joint and the planes' points whose neighbourhoods it spoils are up to
// about 3 m wide).
constexpr int kRoofReach = 3;

constexpr double kDeg = 180.0 / 3.14159265358979323846; // degrees per radian

// Largest mean drop direction (length of the mean of the drops' unit vectors) of a raised region.
constexpr double kRaisedMaxOneSided = 0.55;

// The slope (rise over run) of `surface` at p, from the surface half a cell either side of it.
double slopeAt(const Grid& surface, const Eigen::Vector3d& p) {
  const double half = 0.5 * surface.cell;
  return std::hypot(surface.sample(p.x() + half, p.y()) - surface.sample(p.x() - half, p.y()),
                    surface.sample(p.x(), p.y() + half) - surface.sample(p.x(), p.y() - half)) /
         surface.cell;
}

// Ground on a hillside leans as far as the hill: a normal (its z, unit length) within
// terrainNormalDeg of vertical (cosTerrain), or within the local slope of `surface` (slopeAt)
// plus slopeNormalMarginDeg, at most 89 deg.
bool leansWithTheSurface(const Grid& surface, const Eigen::Vector3d& p, float normalZ, double cosTerrain,
                         const ClassifyOptions& o) {
  if (normalZ >= cosTerrain) {
    return true;
  }
  const double slope = slopeAt(surface, p);
  const double leanDeg = std::min(89.0, std::atan(slope) * kDeg + o.slopeNormalMarginDeg);
  return normalZ >= std::cos(leanDeg / kDeg);
}

// Splits the reached cells into regions connected through small steps and drops every region
// that stands raised: more of its border drops down (to a lower neighbour outside it) than rises
// up. Terrain is bounded by rises (walls, trees) or the survey's edge; a roof wider than the
// blocks that seeded it is bounded by drops.
void dropRaisedRegions(const Grid& g, const std::vector<float>& z, double maxStep, std::vector<bool>& reached) {
  std::vector<int> region(z.size(), -1);
  std::vector<long> stack, members;
  const auto stepOf = [&](long dr, long dc) {
    return maxStep * g.cell * ((dr != 0 && dc != 0) ? std::sqrt(2.0) : 1.0);
  };
  for (long start = 0; start < g.nx * g.ny; ++start) {
    if (!reached[static_cast<std::size_t>(start)] || region[static_cast<std::size_t>(start)] >= 0) {
      continue;
    }
    const int id = static_cast<int>(start);
    stack.assign(1, start);
    members.clear();
    region[static_cast<std::size_t>(start)] = id;
    std::size_t down = 0, up = 0;
    double towardX = 0.0, towardY = 0.0; // sum of the unit directions of the drops
    while (!stack.empty()) {
      const long n = stack.back();
      stack.pop_back();
      members.push_back(n);
      const long c = n % g.nx, r = n / g.nx;
      for (long dr = -1; dr <= 1; ++dr) {
        for (long dc = -1; dc <= 1; ++dc) {
          const long cc = c + dc, rr = r + dr;
          if ((dr == 0 && dc == 0) || cc < 0 || cc >= g.nx || rr < 0 || rr >= g.ny) {
            continue;
          }
          const auto m = static_cast<std::size_t>(rr * g.nx + cc);
          const double d = z[m] - z[static_cast<std::size_t>(n)];
          if (reached[m] && std::abs(d) <= stepOf(dr, dc)) {
            if (region[m] < 0) {
              region[m] = id;
              stack.push_back(static_cast<long>(m));
            }
          } else if (d < -stepOf(dr, dc)) {
            ++down;
            const double length = (dr != 0 && dc != 0) ? std::sqrt(2.0) : 1.0;
            towardX += static_cast<double>(dc) / length;
            towardY += static_cast<double>(dr) / length;
          } else if (d > stepOf(dr, dc)) {
            ++up;
          }
        }
      }
    }
    // A roof drops all round, so the directions of its drops cancel: their mean is 0 for a whole
    // roof and 0.5 for a rectangle the survey's edge cuts in half. A terrace above a river or a
    // cut drops toward one side (autzen_class.las: 0.62) and is terrain.
    const double oneSided = std::hypot(towardX, towardY) / static_cast<double>(std::max<std::size_t>(down, 1));
    if (down > up && oneSided < kRaisedMaxOneSided) {
      for (const long n : members) {
        reached[static_cast<std::size_t>(n)] = false;
      }
    }
  }
}

Grid terrainSurface(const FeatureCloud& fc, const ClassifyOptions& o) {
  // The grid holds the lowest point per cell of those the paper's rule calls ground-like (kept
  // by d_nn, delta < delta_ground, normal within eps of vertical): pitched roofs, walls and
  // crowns never enter it.
  const double cosEps = std::cos(std::max(o.groundNormalDeg, o.terrainNormalDeg) * std::acos(-1.0) / 180.0);
  Grid g = lowestGrid(fc, o.gridCellM, [&](std::size_t n) {
    const PointFeatures& f = fc.features[n];
    return f.valid && f.delta < o.groundDelta && f.normal.z() >= cosEps;
  });
  const std::vector<float> lowest = g.v;
  fillNearest(g);
  std::vector<bool> flagged(g.v.size(), false);
  long previous = 1;
  for (long half = 1;; half *= 2) {
    const long w = 2 * half + 1;
    if (static_cast<double>(w) * g.cell > o.maxWindowM && half > 1) {
      break;
    }
    Grid opened = g;
    squareFilter(opened, half, true);
    squareFilter(opened, half, false);
    const double dh =
        previous == 1
            ? o.initialHeightM
            : std::min(o.maxHeightM, o.initialHeightM + o.terrainSlope * static_cast<double>(w - previous) * g.cell);
    for (std::size_t n = 0; n < g.v.size(); ++n) {
      if (g.v[n] - opened.v[n] > dh) {
        flagged[n] = true;
      }
    }
    g.v = opened.v;
    previous = w;
  }
  // Lowest-surface region growing: from the lowest unflagged cells of each block (maxWindowM
  // square), across neighbours (8-connected) whose lowest points differ by at most
  // maxStepM per metre, never into flagged cells. A roof is cut off by the step at its eaves even
  // where the filter missed it (wider than the windows, or on a slope).
  const std::vector<float> filled = [&] {
    Grid f = g;
    f.v = lowest;
    fillNearest(f);
    return f.v;
  }();
  const long block = std::max(1L, static_cast<long>(std::ceil(o.maxWindowM / g.cell)));
  std::vector<bool> reached(g.v.size(), false);
  std::deque<long> queue;
  for (long br = 0; br < g.ny; br += block) {
    for (long bc = 0; bc < g.nx; bc += block) {
      float low = kEmpty;
      for (long r = br; r < std::min(g.ny, br + block); ++r) {
        for (long c = bc; c < std::min(g.nx, bc + block); ++c) {
          const auto n = static_cast<std::size_t>(r * g.nx + c);
          low = flagged[n] ? low : std::min(low, lowest[n]);
        }
      }
      for (long r = br; r < std::min(g.ny, br + block); ++r) {
        for (long c = bc; c < std::min(g.nx, bc + block); ++c) {
          const auto n = static_cast<std::size_t>(r * g.nx + c);
          if (!flagged[n] && lowest[n] != kEmpty && lowest[n] <= low + o.initialHeightM) {
            reached[n] = true;
            queue.push_back(static_cast<long>(n));
          }
        }
      }
    }
  }
  while (!queue.empty()) {
    const long n = queue.front();
    queue.pop_front();
    const long c = n % g.nx, r = n / g.nx;
    for (long dr = -1; dr <= 1; ++dr) {
      for (long dc = -1; dc <= 1; ++dc) {
        const long cc = c + dc, rr = r + dr;
        if (cc < 0 || cc >= g.nx || rr < 0 || rr >= g.ny) {
          continue;
        }
        const auto m = static_cast<std::size_t>(rr * g.nx + cc);
        const double step = o.maxStepM * g.cell * ((dr != 0 && dc != 0) ? std::sqrt(2.0) : 1.0);
        if (!reached[m] && !flagged[m] && std::abs(filled[m] - filled[static_cast<std::size_t>(n)]) <= step) {
          reached[m] = true;
          queue.push_back(static_cast<long>(m));
        }
      }
    }
  }
  dropRaisedRegions(g, filled, o.maxStepM, reached);
  for (std::size_t n = 0; n < g.v.size(); ++n) {
    g.v[n] = reached[n] ? lowest[n] : kEmpty;
  }
  fillNearest(g);
  return g;
}

struct CellKey {
  std::int64_t i, j, k;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  std::size_t operator()(const CellKey& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.i) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(c.j) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c.k) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
CellKey cellOf(const Eigen::Vector3d& p, double cell) {
  return {static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell)),
          static_cast<std::int64_t>(std::floor(p.z() / cell))};
}

// f(n) for n in [0, count) on the worker threads; for loops whose iterations touch only their
// own elements (the results do not depend on the order).
template <class F>
void forEachIndex(std::size_t count, const F& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8192), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n) {
      f(n);
    }
  });
}

int groupOf(std::uint8_t c) {
  switch (c) {
  case 2: return 0;
  case 6: return 1;
  case 3:
  case 4:
  case 5: return 2;
  default: return 3;
  }
}

struct ValidCloud {
  const FeatureCloud* fc = nullptr;
  std::vector<std::uint32_t> members;
  std::size_t kdtree_get_point_count() const { return members.size(); }
  double kdtree_get_pt(std::size_t n, std::size_t dim) const {
    return fc->points[members[n]][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

template <class Kind>
void adoptNearest(const FeatureCloud& fc, const std::vector<Kind>& kind, double radiusM,
                  std::vector<std::uint8_t>& cls) {
  ValidCloud valid{&fc, {}};
  for (std::size_t n = 0; n < fc.points.size(); ++n) {
    if (fc.features[n].shaped) {
      valid.members.push_back(static_cast<std::uint32_t>(n));
    }
  }
  // The tree only when some point needs it (most clouds have none: every point has a spread).
  const bool needed = [&] {
    for (std::size_t n = 0; n < fc.points.size(); ++n) {
      if (!fc.features[n].shaped && kind[n] == Kind{}) {
        return true;
      }
    }
    return false;
  }();
  if (!needed || valid.members.empty() || !(radiusM > 0.0)) {
    return;
  }
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, ValidCloud>, ValidCloud, 3,
                                                   std::uint32_t>;
  Tree tree(3, valid, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  for (std::size_t n = 0; n < fc.points.size(); ++n) {
    if (fc.features[n].shaped || kind[n] != Kind{}) {
      continue; // has features, or is ground already
    }
    std::uint32_t nearest = 0;
    double distSq = 0.0;
    tree.knnSearch(fc.points[n].data(), 1, &nearest, &distSq);
    if (distSq <= radiusM * radiusM) {
      cls[n] = cls[valid.members[nearest]];
    }
  }
}

// What a point's shape and height make it before the buildings are grown.
enum Kind : std::uint8_t { Other, Ground, Planar, Edge, Diffuse };

// Phase 1: each point's kind by its features and its height above the terrain surface (written
// to `height`).
std::vector<Kind> shapeKinds(const FeatureCloud& fc, const Grid& terrain, const ClassifyOptions& o,
                             std::vector<float>& height) {
  const std::size_t kept = fc.points.size();
  const double cosEps = std::cos(o.groundNormalDeg * std::acos(-1.0) / 180.0);
  const double cosTerrain = std::cos(o.terrainNormalDeg * std::acos(-1.0) / 180.0);
  std::vector<Kind> kind(kept, Other);
  height.resize(kept);
  forEachIndex(kept, [&](std::size_t n) {
    const auto& p = fc.points[n];
    const auto& f = fc.features[n];
    height[n] = static_cast<float>(p.z() - terrain.sample(p.x(), p.y()));
    const double h = height[n];
    const bool groundLike = f.shaped && f.delta < o.groundDelta;
    const bool paperGround = groundLike && f.normal.z() >= cosEps;
    // Sloped ground, near the terrain (evaluated only where it decides).
    const auto slopedGround = [&] {
      return groundLike && leansWithTheSurface(terrain, p, f.normal.z(), cosTerrain, o);
    };
    if (std::abs(h) <= o.groundNearM || (std::abs(h) <= o.groundToleranceM && (paperGround || slopedGround()))) {
      kind[n] = Ground;
    } else if (!f.shaped) {
      kind[n] = Other;
    } else if (f.delta < o.planarBelow && f.u < o.planarMaxU) {
      kind[n] = Planar;
    } else if (f.delta > o.diffuseAbove || f.u > o.diffuseMinU) {
      kind[n] = Diffuse;
    } else {
      kind[n] = Edge;
    }
  });
  return kind;
}

// Phase 2: heights above the ground found (the lowest ground point per cell, carried into cells
// without ground from the nearest cell with it), after one more look near that ground, which
// (unlike the terrain grid) holds steep ground: a ground-like point within groundToleranceM of it
// that leans with it is ground too. Updates `kind` and `height`; returns the ground grid.
Grid groundFound(const FeatureCloud& fc, const ClassifyOptions& o, std::vector<Kind>& kind,
                 std::vector<float>& height) {
  const std::size_t kept = fc.points.size();
  const double cosTerrain = std::cos(o.terrainNormalDeg * std::acos(-1.0) / 180.0);
  Grid ground = lowestGrid(fc, o.gridCellM, [&](std::size_t n) { return kind[n] == Ground; });
  fillNearest(ground);
  std::vector<Kind> second = kind;
  forEachIndex(kept, [&](std::size_t n) {
    const auto& p = fc.points[n];
    const auto& f = fc.features[n];
    if (kind[n] == Ground || kind[n] == Other || !(f.shaped && f.delta < o.groundDelta)) {
      return;
    }
    // The surface is the lowest ground point of each cell, which on a slope s lies up to s times
    // half a cell below the ground elsewhere in the cell: the tolerance grows by that much.
    // At most 2 m per metre (63 deg, 1 m more): where fillNearest's fronts meet, the surface can
    // step by metres.
    const double tolerance = o.groundToleranceM + std::min(2.0, slopeAt(ground, p)) * 0.5 * ground.cell;
    if (!(std::abs(p.z() - ground.sample(p.x(), p.y())) <= tolerance)) {
      return;
    }
    if (leansWithTheSurface(ground, p, f.normal.z(), cosTerrain, o)) {
      second[n] = Ground;
    }
  });
  kind.swap(second);
  ground = lowestGrid(fc, o.gridCellM, [&](std::size_t n) { return kind[n] == Ground; });
  fillNearest(ground);
  forEachIndex(kept, [&](std::size_t n) {
    height[n] = static_cast<float>(fc.points[n].z() - ground.sample(fc.points[n].x(), fc.points[n].y()));
  });
  return ground;
}

// A cell of the building grid and the planar and diffuse points above the vegetation floor in it.
struct BuildingCell {
  int planar = 0, diffuse = 0;
  float top = -std::numeric_limits<float>::infinity();
  int component = -1;
  float planarLow = std::numeric_limits<float>::infinity(); ///< z of its lowest planar point
  float planarHigh = -std::numeric_limits<float>::infinity();
};

// The cells and which of their 26-connected components are buildings.
struct BuildingRegions {
  std::unordered_map<CellKey, BuildingCell, CellHash> cells;
  std::vector<bool> componentIsBuilding;
  bool isBuilding(const BuildingCell& c) const {
    return c.component >= 0 && componentIsBuilding[static_cast<std::size_t>(c.component)];
  }
};

// Phase 3: building region growing: cells where planar points outnumber diffuse ones,
// 26-connected; a component is a building with at least minBuildingCells cells reaching
// minBuildingHeightM.
BuildingRegions growBuildings(const FeatureCloud& fc, const std::vector<Kind>& kind, const std::vector<float>& height,
                              const ClassifyOptions& o) {
  const std::size_t kept = fc.points.size();
  BuildingRegions r;
  auto& cells = r.cells;
  cells.reserve(kept / 4);
  for (std::size_t n = 0; n < kept; ++n) {
    if ((kind[n] == Planar || kind[n] == Diffuse) && height[n] >= o.minVegetationM) {
      BuildingCell& c = cells[cellOf(fc.points[n], o.buildingCellM)];
      (kind[n] == Planar ? c.planar : c.diffuse) += 1;
      c.top = std::max(c.top, height[n]);
      if (kind[n] == Planar) {
        c.planarLow = std::min(c.planarLow, static_cast<float>(fc.points[n].z()));
        c.planarHigh = std::max(c.planarHigh, static_cast<float>(fc.points[n].z()));
      }
    }
  }
  for (auto& [key, cell] : cells) {
    if (cell.component >= 0 || cell.planar <= cell.diffuse) {
      continue;
    }
    const int id = static_cast<int>(r.componentIsBuilding.size());
    std::vector<CellKey> stack{key}, members;
    cell.component = id;
    float top = -std::numeric_limits<float>::infinity();
    while (!stack.empty()) {
      const CellKey c = stack.back();
      stack.pop_back();
      members.push_back(c);
      top = std::max(top, cells[c].top);
      for (int di = -1; di <= 1; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          for (int dk = -1; dk <= 1; ++dk) {
            const auto it = cells.find({c.i + di, c.j + dj, c.k + dk});
            if (it != cells.end() && it->second.component < 0 && it->second.planar > it->second.diffuse) {
              it->second.component = id;
              stack.push_back(it->first);
            }
          }
        }
      }
    }
    r.componentIsBuilding.push_back(static_cast<int>(members.size()) >= o.minBuildingCells &&
                                    top >= o.minBuildingHeightM);
  }
  return r;
}

// Phase 4: where the buildings are. A building's cells and their 26 neighbours: the edges between
// its planes (walls meeting the roof, ridges) fall in cells of their own where planes need not
// outnumber crowns. The roof of each building column (x-y cell of the building cells): the lowest
// and highest planar point of the building's own cells in it. A ridge or a joint between roof
// planes mixes both planes in its neighbourhood, so its u is as high as a crown's (house.laz:
// median 0.25); where it lies inside the footprint (roof columns on both sides of it, kRoofReach)
// and within roofMarginM of the roof round it, it is roof.
class BuildingVolumes {
public:
  BuildingVolumes(const BuildingRegions& r, const ClassifyOptions& o) : m_o(o) {
    m_building.reserve(4 * r.cells.size());
    for (const auto& [key, cell] : r.cells) {
      if (r.isBuilding(cell)) {
        for (int di = -1; di <= 1; ++di) {
          for (int dj = -1; dj <= 1; ++dj) {
            for (int dk = -1; dk <= 1; ++dk) {
              m_building[{key.i + di, key.j + dj, key.k + dk}] = true;
            }
          }
        }
      }
    }
    for (const auto& [key, cell] : r.cells) {
      if (cell.planar > 0 && r.isBuilding(cell)) {
        Span& s = m_roof[{key.i, key.j, 0}];
        s.low = std::min(s.low, cell.planarLow);
        s.high = std::max(s.high, cell.planarHigh);
      }
    }
  }
  bool inBuilding(const Eigen::Vector3d& p) const { return m_building.count(cellOf(p, m_o.buildingCellM)) != 0; }
  bool underRoof(const Eigen::Vector3d& p) const {
    const CellKey c = cellOf(p, m_o.buildingCellM);
    Span around;
    const auto take = [&](std::int64_t i, std::int64_t j) {
      const auto it = m_roof.find({i, j, 0});
      if (it == m_roof.end()) {
        return false;
      }
      around.low = std::min(around.low, it->second.low);
      around.high = std::max(around.high, it->second.high);
      return true;
    };
    // The nearest roof column within kRoofReach columns toward -x, +x, -y, +y.
    std::array<bool, 4> found{};
    const std::array<std::array<int, 2>, 4> toward{{{-1, 0}, {1, 0}, {0, -1}, {0, 1}}};
    for (std::size_t d = 0; d < 4; ++d) {
      for (int step = 1; step <= kRoofReach && !found[d]; ++step) {
        found[d] = take(c.i + toward[d][0] * step, c.j + toward[d][1] * step);
      }
    }
    take(c.i, c.j);
    return ((found[0] && found[1]) || (found[2] && found[3])) && p.z() >= around.low - m_o.roofMarginM &&
           p.z() <= around.high + m_o.roofMarginM;
  }
  // The rim of a roof: at a few points per square metre the neighbourhoods of its points reach
  // down to the ground beside the walls, so their u is a crown's. A point whose own column or one
  // next to it holds roof, within roofMarginM of that roof's span, is roof.
  bool atRoofRim(const Eigen::Vector3d& p) const {
    const CellKey c = cellOf(p, m_o.buildingCellM);
    for (std::int64_t di = -1; di <= 1; ++di) {
      for (std::int64_t dj = -1; dj <= 1; ++dj) {
        const auto it = m_roof.find({c.i + di, c.j + dj, 0});
        if (it != m_roof.end() && p.z() >= it->second.low - m_o.roofMarginM &&
            p.z() <= it->second.high + m_o.roofMarginM) {
          return true;
        }
      }
    }
    return false;
  }

private:
  struct Span {
    float low = std::numeric_limits<float>::infinity();
    float high = -std::numeric_limits<float>::infinity();
  };
  const ClassifyOptions& m_o;
  std::unordered_map<CellKey, bool, CellHash> m_building;
  std::unordered_map<CellKey, Span, CellHash> m_roof;
};

} // namespace

std::string classGroupName(std::uint8_t asprsClass) {
  static const char* names[] = {"ground", "building", "vegetation", "other"};
  return names[groupOf(asprsClass)];
}

Classification classifyCloud(std::span<const Eigen::Vector3d> points, const ClassifyOptions& o) {
  checkOptions(o);
  Classification out;
  std::optional<tbb::global_control> limit;
  if (o.features.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism, o.features.threads);
  }
  out.features = computeFeatures(points, o.features);
  const FeatureCloud& fc = out.features;
  const Grid terrain = terrainSurface(fc, o);
  const std::size_t kept = fc.points.size();
  std::vector<float> height;
  std::vector<Kind> kind = shapeKinds(fc, terrain, o, height);
  const Grid ground = groundFound(fc, o, kind, height);
  const BuildingVolumes buildings(growBuildings(fc, kind, height, o), o);

  std::vector<std::uint8_t> keptClass(kept, 1);
  forEachIndex(kept, [&](std::size_t n) { // `buildings` is only read here
    const double h = height[n];
    if (kind[n] == Ground) {
      keptClass[n] = 2;
      return;
    }
    if (kind[n] == Other || h < o.minVegetationM) {
      return;
    }
    if (buildings.inBuilding(fc.points[n]) &&
        (fc.features[n].u < o.buildingMaxU || buildings.underRoof(fc.points[n]) || buildings.atRoofRim(fc.points[n]))) {
      keptClass[n] = 6;
    } else if (kind[n] != Planar) {
      keptClass[n] = h < o.lowVegetationM ? 3 : (h < o.highVegetationM ? 4 : 5);
    }
  });

  // Points without a shape (all neighbours at one spot) take the class of the nearest point with
  // features, when one lies within outlierAdoptM; else they stay 1. Outliers by d_nn are
  // classified from their own features: they are left out of the terrain only.
  adoptNearest(fc, kind, o.outlierAdoptM, keptClass);

  out.classes.resize(points.size());
  out.heightAboveGroundM.resize(points.size());
  forEachIndex(points.size(), [&](std::size_t n) {
    out.classes[n] = keptClass[fc.representative[n]];
    out.heightAboveGroundM[n] = static_cast<float>(points[n].z() - ground.sample(points[n].x(), points[n].y()));
  });
  for (const std::uint8_t c : out.classes) {
    out.counts[groupOf(c)] += 1;
  }
  return out;
}

ClassifiedFiles classifyFiles(const std::vector<std::filesystem::path>& paths, const CrsOptions& crs,
                              const ClassifyOptions& options) {
  std::optional<tbb::global_control> limit; // the conversions below run on the workers too
  if (options.features.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism, options.features.threads);
  }
  ClassifiedFiles out;
  std::vector<Eigen::Vector3d> ecef;
  for (const auto& path : paths) {
    auto reader = openPointCloud(path);
    out.infos.push_back(reader->info());
    out.firstPoint.push_back(out.points.size());
    std::vector<LidarPoint> pts = readAllPoints(*reader);
    const CrsTransformer transformer(reader->info(), crs);
    const std::size_t first = ecef.size();
    ecef.resize(first + pts.size());
    transformer.toEcef(pts, std::span(ecef).subspan(first));
    if (out.points.empty()) {
      out.points = std::move(pts); // one file: no copy
    } else {
      out.points.insert(out.points.end(), pts.begin(), pts.end());
    }
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : ecef) {
    centre += p / static_cast<double>(ecef.size());
  }
  out.frame = EnuFrame(ecefToGeodetic(centre));
  out.enu.resize(ecef.size());
  forEachIndex(ecef.size(), [&](std::size_t n) { out.enu[n] = out.frame.toEnu(ecef[n]); });
  for (const auto& p : out.points) {
    out.alreadyClassified += p.classification > 1 ? 1 : 0;
  }
  out.result = classifyCloud(out.enu, options);
  return out;
}

bool withheldClass(std::uint8_t asprsClass) { return asprsClass == 7 || asprsClass == 12 || asprsClass == 18; }

VoxelAgreement voxelAgreement(std::span<const Eigen::Vector3d> points, std::span<const std::uint8_t> truth,
                              std::span<const std::uint8_t> predicted, double voxelM) {
  if (truth.size() != points.size() || predicted.size() != points.size()) {
    throw ConfigurationError("voxelAgreement: one class per point in each labelling");
  }
  if (!(voxelM > 0.0)) {
    throw ConfigurationError("voxelAgreement: voxel edge must be > 0 m");
  }
  std::unordered_map<CellKey, std::array<std::uint32_t, 8>, CellHash> votes;
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (withheldClass(truth[n])) {
      continue; // the survey does not say what this point is
    }
    auto& v = votes[cellOf(points[n], voxelM)];
    v[static_cast<std::size_t>(groupOf(truth[n]))] += 1;
    v[4 + static_cast<std::size_t>(groupOf(predicted[n]))] += 1;
  }
  VoxelAgreement a;
  a.voxels = votes.size();
  GroupAgreement* groups[3] = {&a.ground, &a.building, &a.vegetation};
  for (const auto& [key, v] : votes) {
    const auto t = std::max_element(v.begin(), v.begin() + 4) - v.begin();
    const auto p = std::max_element(v.begin() + 4, v.end()) - (v.begin() + 4);
    for (long g = 0; g < 3; ++g) {
      groups[g]->truthVoxels += t == g ? 1 : 0;
      groups[g]->predictedVoxels += p == g ? 1 : 0;
      groups[g]->bothVoxels += (t == g && p == g) ? 1 : 0;
    }
  }
  for (auto* g : groups) {
    const double tp = static_cast<double>(g->bothVoxels);
    g->precision = g->predictedVoxels ? tp / static_cast<double>(g->predictedVoxels) : 0.0;
    g->recall = g->truthVoxels ? tp / static_cast<double>(g->truthVoxels) : 0.0;
    const double denom = static_cast<double>(g->truthVoxels + g->predictedVoxels);
    g->f1 = denom > 0.0 ? 2.0 * tp / denom : 0.0;
  }
  return a;
}

} // namespace gnssray
