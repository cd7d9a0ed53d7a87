#include "gnssray/scene/scene.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

namespace gnssray {

namespace {

struct Interval {
  double lo;
  double hi;
};

// A solid seen column by column: the vertical line through (x, y) meets it in one interval
// (every solid here is convex, or a box shell, which a vertical line also meets in one interval).
class Solid {
public:
  Solid(std::uint8_t cls, double fill) : m_class(cls), m_fill(fill) {}
  virtual ~Solid() = default;
  virtual bool column(double x, double y, Interval& out) const = 0;
  /// Footprint bounds: min x, min y, max x, max y (m).
  virtual std::array<double, 4> footprint() const = 0;
  std::uint8_t cls() const { return m_class; }
  double fill() const { return m_fill; }

private:
  std::uint8_t m_class;
  double m_fill;
};

// A box rotated about the vertical; with shell > 0 only its walls and roof of that thickness.
class Prism final : public Solid {
public:
  Prism(std::uint8_t cls, double fill, Eigen::Vector2d centre, double halfU, double halfV, double angleRad, double z0,
        double z1, double shell)
      : Solid(cls, fill), m_c(centre), m_hu(halfU), m_hv(halfV), m_cos(std::cos(angleRad)), m_sin(std::sin(angleRad)),
        m_z0(z0), m_z1(z1), m_shell(shell) {}
  bool column(double x, double y, Interval& out) const override {
    const double dx = x - m_c.x(), dy = y - m_c.y();
    const double u = std::abs(m_cos * dx + m_sin * dy);
    const double v = std::abs(-m_sin * dx + m_cos * dy);
    if (u > m_hu || v > m_hv) {
      return false;
    }
    const bool inner = m_shell > 0.0 && u < m_hu - m_shell && v < m_hv - m_shell;
    out = {inner ? std::max(m_z0, m_z1 - m_shell) : m_z0, m_z1};
    return true;
  }
  std::array<double, 4> footprint() const override {
    const double ex = std::abs(m_cos) * m_hu + std::abs(m_sin) * m_hv;
    const double ey = std::abs(m_sin) * m_hu + std::abs(m_cos) * m_hv;
    return {m_c.x() - ex, m_c.y() - ey, m_c.x() + ex, m_c.y() + ey};
  }

private:
  Eigen::Vector2d m_c;
  double m_hu, m_hv, m_cos, m_sin, m_z0, m_z1, m_shell;
};

// An ellipsoid with a vertical axis (a tree crown).
class Ellipsoid final : public Solid {
public:
  Ellipsoid(std::uint8_t cls, double fill, Eigen::Vector3d centre, double radius, double halfHeight)
      : Solid(cls, fill), m_c(centre), m_r(radius), m_h(halfHeight) {}
  bool column(double x, double y, Interval& out) const override {
    const double q = 1.0 - ((x - m_c.x()) * (x - m_c.x()) + (y - m_c.y()) * (y - m_c.y())) / (m_r * m_r);
    if (q < 0.0) {
      return false;
    }
    const double dz = m_h * std::sqrt(q);
    out = {m_c.z() - dz, m_c.z() + dz};
    return true;
  }
  std::array<double, 4> footprint() const override {
    return {m_c.x() - m_r, m_c.y() - m_r, m_c.x() + m_r, m_c.y() + m_r};
  }

private:
  Eigen::Vector3d m_c;
  double m_r, m_h;
};

// A vertical cylinder (a trunk).
class Cylinder final : public Solid {
public:
  Cylinder(std::uint8_t cls, double fill, Eigen::Vector2d centre, double radius, double z0, double z1)
      : Solid(cls, fill), m_c(centre), m_r(radius), m_z0(z0), m_z1(z1) {}
  bool column(double x, double y, Interval& out) const override {
    if ((Eigen::Vector2d(x, y) - m_c).squaredNorm() > m_r * m_r) {
      return false;
    }
    out = {m_z0, m_z1};
    return true;
  }
  std::array<double, 4> footprint() const override {
    return {m_c.x() - m_r, m_c.y() - m_r, m_c.x() + m_r, m_c.y() + m_r};
  }

private:
  Eigen::Vector2d m_c;
  double m_r, m_z0, m_z1;
};

// All points within `radius` of a segment (a beam).
class Capsule final : public Solid {
public:
  Capsule(std::uint8_t cls, double fill, Eigen::Vector3d a, Eigen::Vector3d b, double radius)
      : Solid(cls, fill), m_a(a), m_b(b), m_r(radius) {}
  bool column(double x, double y, Interval& out) const override {
    double lo = kInf, hi = -kInf;
    const auto sphere = [&](const Eigen::Vector3d& c) {
      const double q = m_r * m_r - (x - c.x()) * (x - c.x()) - (y - c.y()) * (y - c.y());
      if (q >= 0.0) {
        lo = std::min(lo, c.z() - std::sqrt(q));
        hi = std::max(hi, c.z() + std::sqrt(q));
      }
    };
    sphere(m_a);
    sphere(m_b);
    // The body: distance to the axis line <= r with the projection inside the segment, as a
    // quadratic in q = z - a.z.
    const Eigen::Vector3d ab = m_b - m_a;
    const double len2 = ab.squaredNorm();
    const Eigen::Vector3d w0(x - m_a.x(), y - m_a.y(), 0.0);
    const double p0 = w0.dot(ab);
    const double c = ab.z();
    const double qa = 1.0 - c * c / len2;
    const double qb = -2.0 * p0 * c / len2;
    const double qc = w0.squaredNorm() - p0 * p0 / len2 - m_r * m_r;
    double q0 = -kInf, q1 = kInf;
    bool body = true;
    if (qa < 1e-12) {
      body = qc <= 0.0;
    } else {
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc < 0.0) {
        body = false;
      } else {
        q0 = (-qb - std::sqrt(disc)) / (2.0 * qa);
        q1 = (-qb + std::sqrt(disc)) / (2.0 * qa);
      }
    }
    if (body) {
      if (c != 0.0) {
        double s0 = -p0 / c, s1 = (len2 - p0) / c;
        if (s0 > s1) {
          std::swap(s0, s1);
        }
        q0 = std::max(q0, s0);
        q1 = std::min(q1, s1);
      } else if (p0 < 0.0 || p0 > len2) {
        body = false;
      }
      if (body && q0 <= q1) {
        lo = std::min(lo, m_a.z() + q0);
        hi = std::max(hi, m_a.z() + q1);
      }
    }
    if (lo > hi) {
      return false;
    }
    out = {lo, hi};
    return true;
  }
  std::array<double, 4> footprint() const override {
    return {std::min(m_a.x(), m_b.x()) - m_r, std::min(m_a.y(), m_b.y()) - m_r, std::max(m_a.x(), m_b.x()) + m_r,
            std::max(m_a.y(), m_b.y()) + m_r};
  }

private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d m_a, m_b;
  double m_r;
};

// splitmix64: a small, well-mixed, platform-independent generator, so a seed gives the same
// scene everywhere.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

class Rng {
public:
  explicit Rng(std::uint64_t seed) : m_state(seed) {}
  double uniform() { return static_cast<double>(mix(m_state++) >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

private:
  std::uint64_t m_state;
};

double latticeHash(std::int64_t ix, std::int64_t iy, std::int64_t iz, std::uint64_t seed) {
  const std::uint64_t k = mix(mix(mix(seed ^ static_cast<std::uint64_t>(ix)) ^ static_cast<std::uint64_t>(iy)) ^
                              static_cast<std::uint64_t>(iz));
  return static_cast<double>(k >> 11) * 0x1.0p-53;
}

// A scene under construction: its solids.
struct Build {
  std::vector<std::unique_ptr<Solid>> solids;
  template <typename T, typename... A>
  void add(A&&... args) {
    solids.push_back(std::make_unique<T>(std::forward<A>(args)...));
  }
};

// Parameters of one request: defaults of the kind, overridden, each read once.
class Params {
public:
  Params(const SceneKind& kind, const std::map<std::string, double>& given) : m_kind(kind) {
    for (const auto& p : kind.params) {
      m_values[p.name] = p.value;
    }
    for (const auto& [name, value] : given) {
      if (!m_values.count(name)) {
        throw ConfigurationError("scene " + kind.name + ": unknown parameter '" + name +
                                 "' (expected one of: " + join(kind.params, ", ", &SceneParam::name) + ")");
      }
      if (!std::isfinite(value)) {
        throw ConfigurationError("scene " + kind.name + ": parameter " + name + " must be a finite number");
      }
      m_values[name] = value;
    }
  }
  double get(const std::string& name) const { return m_values.at(name); }
  double positive(const std::string& name) const {
    const double v = get(name);
    if (!(v > 0.0)) {
      throw ConfigurationError("scene " + m_kind.name + ": " + name + " must be > 0, got " + formatFixed(v, 3));
    }
    return v;
  }
  double nonNegative(const std::string& name) const {
    const double v = get(name);
    if (v < 0.0) {
      throw ConfigurationError("scene " + m_kind.name + ": " + name + " must be >= 0, got " + formatFixed(v, 3));
    }
    return v;
  }
  double fraction(const std::string& name) const {
    const double v = get(name);
    if (!(v > 0.0 && v <= 1.0)) {
      throw ConfigurationError("scene " + m_kind.name + ": " + name + " must be in (0, 1], got " + formatFixed(v, 3));
    }
    return v;
  }

private:
  const SceneKind& m_kind;
  std::map<std::string, double> m_values;
};

void buildWall(const Params& p, Build& b) {
  const double h = p.positive("height"), d = p.nonNegative("distance"), w = p.positive("width");
  const double t = p.positive("thickness"), az = p.get("azimuth") * kRadPerDeg;
  const Eigen::Vector2d dir(std::sin(az), std::cos(az));
  // u along the wall's width, v toward the receiver's side: angle of u from east is -azimuth.
  b.add<Prism>(kClassBuilding, 1.0, (d + t / 2) * dir, w / 2, t / 2, -az, 0.0, h, 0.0);
}

void buildCanyon(const Params& p, Build& b) {
  const double he = p.positive("east-height"), hw = p.positive("west-height");
  const double sw = p.positive("street-width"), len = p.positive("length"), dep = p.positive("depth");
  const double shell = p.nonNegative("shell");
  b.add<Prism>(kClassBuilding, 1.0, Eigen::Vector2d(sw / 2 + dep / 2, 0.0), dep / 2, len / 2, 0.0, 0.0, he, shell);
  b.add<Prism>(kClassBuilding, 1.0, Eigen::Vector2d(-sw / 2 - dep / 2, 0.0), dep / 2, len / 2, 0.0, 0.0, hw, shell);
}

void buildSlab(const Params& p, Build& b) {
  const double t = p.positive("thickness"), base = p.nonNegative("base"), e = p.positive("extent");
  b.add<Prism>(kClassHighVegetation, p.fraction("fill"), Eigen::Vector2d::Zero(), e / 2, e / 2, 0.0, base, base + t,
               0.0);
}

void buildGantry(const Params& p, Build& b) {
  const double h = p.positive("height");
  const double bns = p.positive("base-ns") / 2, bew = p.positive("base-ew") / 2;
  const double tns = p.positive("top-ns") / 2, tew = p.positive("top-ew") / 2;
  const double r = p.positive("beam") / 2, spacing = p.positive("top-spacing");
  const int levels = static_cast<int>(p.nonNegative("levels"));
  // The frame at height z: corners interpolated between the base and the top.
  const auto corner = [&](int sx, int sy, double z) {
    const double f = z / h;
    return Eigen::Vector3d(sx * (bew + (tew - bew) * f), sy * (bns + (tns - bns) * f), z);
  };
  const int sxs[4] = {-1, 1, 1, -1};
  const int sys[4] = {-1, -1, 1, 1};
  for (int c = 0; c < 4; ++c) {
    b.add<Capsule>(kClassBuilding, 1.0, corner(sxs[c], sys[c], 0.0), corner(sxs[c], sys[c], h), r);
  }
  for (int l = 1; l <= levels + 1; ++l) {
    const double z = h * l / (levels + 1);
    for (int c = 0; c < 4; ++c) {
      b.add<Capsule>(kClassBuilding, 1.0, corner(sxs[c], sys[c], z), corner(sxs[(c + 1) % 4], sys[(c + 1) % 4], z), r);
    }
  }
  // North-south cross beams on top.
  const int n = static_cast<int>(std::floor(2 * tew / spacing));
  for (int k = 1; k < n; ++k) {
    const double x = -tew + k * spacing;
    b.add<Capsule>(kClassBuilding, 1.0, Eigen::Vector3d(x, -tns, h), Eigen::Vector3d(x, tns, h), r);
  }
}

// Trees on a jittered grid over a square, skipping those whose crown would reach into one of
// the keep-out rectangles (a clearing, a building).
void plantForest(const Params& p, Build& b, double extent, const std::vector<std::array<double, 4>>& keepOut,
                 std::uint64_t seed) {
  const double h = p.positive("tree-height"), base = p.nonNegative("crown-base"), r = p.positive("crown-radius");
  const double spacing = p.positive("tree-spacing"), fill = p.fraction("fill"), trunk = p.nonNegative("trunk-radius");
  const double jitter = p.nonNegative("height-jitter");
  if (base >= h) {
    throw ConfigurationError("scene: crown-base must be below tree-height");
  }
  Rng rng(seed);
  const int n = static_cast<int>(std::floor(extent / spacing));
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const double x = -extent / 2 + (ix + 0.5) * spacing + rng.uniform(-0.3, 0.3) * spacing;
      const double y = -extent / 2 + (iy + 0.5) * spacing + rng.uniform(-0.3, 0.3) * spacing;
      const double top = h * (1.0 - jitter * rng.uniform());
      bool blocked = false;
      for (const auto& k : keepOut) {
        const double dx = std::max({k[0] - x, 0.0, x - k[2]});
        const double dy = std::max({k[1] - y, 0.0, y - k[3]});
        blocked |= dx * dx + dy * dy < r * r;
      }
      if (blocked) {
        continue;
      }
      const double crownBase = std::min(base, 0.5 * top);
      b.add<Ellipsoid>(kClassHighVegetation, fill, Eigen::Vector3d(x, y, 0.5 * (crownBase + top)), r,
                       0.5 * (top - crownBase));
      if (trunk > 0.0) {
        b.add<Cylinder>(kClassHighVegetation, fill, Eigen::Vector2d(x, y), trunk, 0.0, crownBase + 0.5);
      }
    }
  }
}

void buildCorridor(const Params& p, Build& b, std::uint64_t seed) {
  const double w = p.positive("clearing-width"), len = p.positive("clearing-length"), e = p.positive("extent");
  plantForest(p, b, e, {{-len / 2, -w / 2, len / 2, w / 2}}, seed);
}

void buildLarge(const Params& p, Build& b, std::uint64_t seed) {
  const double e = p.positive("extent");
  const double w = p.positive("clearing-width"), len = p.positive("clearing-length");
  const int buildings = static_cast<int>(p.nonNegative("buildings"));
  const double bh = p.positive("building-height");
  std::vector<std::array<double, 4>> keepOut{{-len / 2, -w / 2, len / 2, w / 2}};
  Rng rng(seed ^ 0xB0B0B0B0ULL);
  for (int k = 0; k < buildings; ++k) {
    // Blocks of 20 m x 30 m with flat roofs, away from the clearing.
    const double cx = rng.uniform(-0.4, 0.4) * e;
    const double cy = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(0.15, 0.4) * e;
    const double height = bh * rng.uniform(0.4, 1.0);
    b.add<Prism>(kClassBuilding, 1.0, Eigen::Vector2d(cx, cy), 10.0, 15.0, 0.0, 0.0, height, 1.0);
    keepOut.push_back({cx - 10.0, cy - 15.0, cx + 10.0, cy + 15.0});
  }
  plantForest(p, b, e, keepOut, seed);
}

std::vector<SceneParam> treeParams(double height, double spacing, double radius, double base, double fill,
                                   double jitter) {
  return {{"tree-height", height, "height of the tree tops (m)"},
          {"crown-base", base, "height of the crowns' lowest point (m)"},
          {"crown-radius", radius, "horizontal radius of a crown (m); crowns are ellipsoids"},
          {"tree-spacing", spacing, "spacing of the jittered grid of trees (m)"},
          {"trunk-radius", 0.2, "trunk radius (m); 0 for none"},
          {"height-jitter", jitter, "trees are up to this fraction shorter than tree-height"},
          {"fill", fill, "fraction of the crowns' lattice points kept (foliage density), (0, 1]"}};
}

} // namespace

const std::vector<SceneKind>& sceneKinds() {
  static const std::vector<SceneKind> kinds = [] {
    std::vector<SceneKind> k;
    k.push_back({"wall",
                 "a straight wall facing the origin",
                 {{"height", 10.0, "wall height (m)"},
                  {"distance", 20.0, "horizontal distance from the origin to the wall's near face (m)"},
                  {"width", 40.0, "wall length (m), centred on the azimuth line"},
                  {"thickness", 2.0, "wall thickness (m)"},
                  {"azimuth", 0.0, "direction from the origin to the wall (deg clockwise from north)"}}});
    k.push_back({"canyon",
                 "a street canyon running north-south, the origin in the middle of the street",
                 {{"east-height", 36.0, "height of the buildings east of the street (m)"},
                  {"west-height", 14.0, "height of the buildings west of the street (m)"},
                  {"street-width", 20.0, "facade-to-facade width (m)"},
                  {"length", 200.0, "length of the street (m)"},
                  {"depth", 15.0, "depth of the building blocks (m)"},
                  {"shell", 2.0, "thickness of the sampled facades and roofs (m); 0 for solid blocks"}}});
    k.push_back({"slab",
                 "a horizontal slab of foliage above the origin",
                 {{"thickness", 5.0, "slab thickness (m)"},
                  {"base", 5.0, "height of the slab's underside (m)"},
                  {"extent", 100.0, "side of the square slab, centred on the origin (m)"},
                  {"fill", 1.0, "fraction of lattice points kept (foliage density), (0, 1]"}}});
    k.push_back({"gantry",
                 "a steel frame over the origin, shaped like the NASA Langley Lunar Lander Research Facility",
                 {{"height", 70.0, "height of the top frame (m)"},
                  {"base-ns", 92.0, "north-south size at the base (m)"},
                  {"base-ew", 195.0, "east-west size at the base (m)"},
                  {"top-ns", 32.0, "north-south size at the top (m)"},
                  {"top-ew", 120.0, "east-west size at the top (m)"},
                  {"beam", 1.0, "beam thickness (m)"},
                  {"levels", 3.0, "horizontal frames between the base and the top"},
                  {"top-spacing", 10.0, "spacing of the north-south beams across the top (m)"}}});
    auto corridor = treeParams(20.0, 5.0, 3.0, 8.0, 0.3, 0.0);
    corridor.insert(corridor.begin(), {{"clearing-width", 13.0, "north-south width of the clearing (m)"},
                                       {"clearing-length", 75.0, "east-west length of the clearing (m)"},
                                       {"extent", 150.0, "side of the square forest, centred on the origin (m)"}});
    k.push_back({"corridor", "a forest with a clearing, like the NASA Langley pipeline corridor", corridor});
    auto large = treeParams(20.0, 5.0, 3.5, 4.0, 0.23, 0.25);
    large.insert(large.begin(), {{"extent", 400.0, "side of the square scene (m)"},
                                 {"clearing-width", 13.0, "north-south width of the central clearing (m)"},
                                 {"clearing-length", 75.0, "east-west length of the central clearing (m)"},
                                 {"buildings", 8.0, "number of 20 m x 30 m building blocks"},
                                 {"building-height", 30.0, "tallest building (m)"}});
    k.push_back({"large", "a forest at the NASA forecast scale (over 11 million occupied 0.5 m voxels)", large});
    return k;
  }();
  return kinds;
}

const SceneKind& sceneKind(std::string_view name) {
  const auto& kinds = sceneKinds();
  const auto kind = std::find_if(kinds.begin(), kinds.end(), [&](const SceneKind& k) { return k.name == name; });
  if (kind == kinds.end()) {
    throw ConfigurationError("unknown scene kind '" + std::string(name) +
                             "' (expected one of: " + join(kinds, ", ", &SceneKind::name) + ")");
  }
  return *kind;
}

Geodetic defaultSceneOrigin() { return {37.0861, -76.3799, 0.0}; }

namespace {

// The builder of each kind in sceneKinds(), by name. A kind without one is refused, never
// replaced by another scene.
using SceneBuilder = void (*)(const Params& p, Build& b, std::uint64_t seed);

const std::map<std::string, SceneBuilder, std::less<>>& sceneBuilders() {
  static const std::map<std::string, SceneBuilder, std::less<>> builders = {
      {"wall", [](const Params& p, Build& b, std::uint64_t) { buildWall(p, b); }},
      {"canyon", [](const Params& p, Build& b, std::uint64_t) { buildCanyon(p, b); }},
      {"slab", [](const Params& p, Build& b, std::uint64_t) { buildSlab(p, b); }},
      {"gantry", [](const Params& p, Build& b, std::uint64_t) { buildGantry(p, b); }},
      {"corridor", &buildCorridor},
      {"large", &buildLarge},
  };
  return builders;
}

// Footprint of every solid (m: min x, min y, max x, max y), at least the 10 m square about the origin.
std::array<double, 4> sceneFootprint(const Build& b) {
  std::array<double, 4> box{-5.0, -5.0, 5.0, 5.0};
  for (const auto& s : b.solids) {
    const auto f = s->footprint();
    box = {std::min(box[0], f[0]), std::min(box[1], f[1]), std::max(box[2], f[2]), std::max(box[3], f[3])};
  }
  return box;
}

// Solids bucketed on a horizontal grid of kBucketM cells, so a column only tests its neighbours.
class SolidBuckets {
public:
  static constexpr double kBucketM = 8.0;

  SolidBuckets(const Build& b, const std::array<double, 4>& box)
      : m_bx0(std::floor(box[0] / kBucketM)), m_by0(std::floor(box[1] / kBucketM)),
        m_nbx(static_cast<std::size_t>(std::floor(box[2] / kBucketM) - m_bx0 + 1)),
        m_cells(m_nbx * static_cast<std::size_t>(std::floor(box[3] / kBucketM) - m_by0 + 1)) {
    for (std::size_t n = 0; n < b.solids.size(); ++n) {
      const auto f = b.solids[n]->footprint();
      for (auto y = row(f[1]); y <= row(f[3]); ++y) {
        for (auto x = col(f[0]); x <= col(f[2]); ++x) {
          m_cells[y * m_nbx + x].push_back(static_cast<std::uint32_t>(n));
        }
      }
    }
  }
  std::size_t col(double x) const { return static_cast<std::size_t>(std::floor(x / kBucketM) - m_bx0); }
  std::size_t row(double y) const { return static_cast<std::size_t>(std::floor(y / kBucketM) - m_by0); }
  /// The solids whose footprint may contain the column (x, y) (m).
  const std::vector<std::uint32_t>& at(std::size_t row, std::size_t col) const { return m_cells[row * m_nbx + col]; }

private:
  double m_bx0;
  double m_by0;
  std::size_t m_nbx;
  std::vector<std::vector<std::uint32_t>> m_cells;
};

// Hands points to the sink in batches and keeps the summary.
class PointEmitter {
public:
  explicit PointEmitter(PointSink& sink) : m_sink(sink) {
    m_summary.minEnu = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    m_summary.maxEnu = -m_summary.minEnu;
    m_batch.reserve(1 << 16);
  }
  void emit(double x, double y, double z, std::uint8_t cls) {
    m_batch.push_back({x, y, z, cls});
    ++m_summary.points;
    ++m_summary.perClass[cls];
    m_summary.minEnu = m_summary.minEnu.cwiseMin(Eigen::Vector3d(x, y, z));
    m_summary.maxEnu = m_summary.maxEnu.cwiseMax(Eigen::Vector3d(x, y, z));
    if (m_batch.size() == m_batch.capacity()) {
      m_sink.add(m_batch);
      m_batch.clear();
    }
  }
  /// Flushes the last batch; bounds are zero when nothing was emitted.
  SceneSummary finish() {
    if (!m_batch.empty()) {
      m_sink.add(m_batch);
    }
    if (m_summary.points == 0) {
      m_summary.minEnu = m_summary.maxEnu = Eigen::Vector3d::Zero();
    }
    return m_summary;
  }

private:
  PointSink& m_sink;
  SceneSummary m_summary;
  std::vector<ScenePoint> m_batch;
};

// Part of one column inside solids of one class and density.
struct Run {
  std::uint8_t cls;
  double fill;
  Interval iv;
};

// The lattice points of column (ix, iy) (spacing a, m) inside the runs: the union of the runs of
// one class and density, so overlapping solids emit a point once. Sorts `runs`.
void emitColumn(std::vector<Run>& runs, std::int64_t ix, std::int64_t iy, double a, std::uint64_t seed,
                PointEmitter& out) {
  const double x = (static_cast<double>(ix) + 0.5) * a;
  const double y = (static_cast<double>(iy) + 0.5) * a;
  std::sort(runs.begin(), runs.end(), [](const Run& l, const Run& r) {
    return std::tie(l.cls, l.fill, l.iv.lo) < std::tie(r.cls, r.fill, r.iv.lo);
  });
  std::size_t n = 0;
  while (n < runs.size()) {
    Run cur = runs[n++];
    while (n < runs.size() && runs[n].cls == cur.cls && runs[n].fill == cur.fill && runs[n].iv.lo <= cur.iv.hi) {
      cur.iv.hi = std::max(cur.iv.hi, runs[n++].iv.hi);
    }
    const auto iz0 = static_cast<std::int64_t>(std::ceil(cur.iv.lo / a - 0.5));
    const auto iz1 = static_cast<std::int64_t>(std::floor(cur.iv.hi / a - 0.5));
    for (std::int64_t iz = iz0; iz <= iz1; ++iz) {
      if (cur.fill >= 1.0 || latticeHash(ix, iy, iz, seed) < cur.fill) {
        out.emit(x, y, (static_cast<double>(iz) + 0.5) * a, cur.cls);
      }
    }
  }
}

// Every solid sampled on the lattice of spacing a (m), column by column over the footprint.
void emitSolids(const Build& b, const std::array<double, 4>& box, double a, std::uint64_t seed, PointEmitter& out) {
  const SolidBuckets buckets(b, box);
  std::vector<Run> runs;
  const auto ix0 = static_cast<std::int64_t>(std::ceil(box[0] / a - 0.5));
  const auto ix1 = static_cast<std::int64_t>(std::floor(box[2] / a - 0.5));
  const auto iy0 = static_cast<std::int64_t>(std::ceil(box[1] / a - 0.5));
  const auto iy1 = static_cast<std::int64_t>(std::floor(box[3] / a - 0.5));
  for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
    const double y = (static_cast<double>(iy) + 0.5) * a;
    const std::size_t by = buckets.row(y);
    for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
      const double x = (static_cast<double>(ix) + 0.5) * a;
      runs.clear();
      for (const std::uint32_t n : buckets.at(by, buckets.col(x))) {
        Interval iv;
        if (b.solids[n]->column(x, y, iv)) {
          runs.push_back({b.solids[n]->cls(), b.solids[n]->fill(), iv});
        }
      }
      if (!runs.empty()) {
        emitColumn(runs, ix, iy, a, seed, out);
      }
    }
  }
}

// Ground points (class 2, z = 0) every g metres over the footprint grown by 5 m.
void emitGround(const std::array<double, 4>& box, double g, PointEmitter& out) {
  const double gx0 = box[0] - 5.0, gy0 = box[1] - 5.0;
  const auto nx = static_cast<std::int64_t>(std::floor((box[2] - box[0] + 10.0) / g));
  const auto ny = static_cast<std::int64_t>(std::floor((box[3] - box[1] + 10.0) / g));
  for (std::int64_t iy = 0; iy <= ny; ++iy) {
    for (std::int64_t ix = 0; ix <= nx; ++ix) {
      out.emit(gx0 + static_cast<double>(ix) * g, gy0 + static_cast<double>(iy) * g, 0.0, kClassGround);
    }
  }
}

} // namespace

SceneSummary generateScene(const SceneRequest& request, PointSink& sink) {
  const SceneKind& kind = sceneKind(request.kind);
  const auto builder = sceneBuilders().find(kind.name);
  if (builder == sceneBuilders().end()) {
    throw ConfigurationError("scene kind '" + kind.name + "' is listed but has no builder (known builders: " +
                             join(sceneBuilders(), ", ", [](const auto& e) { return e.first; }) + ")");
  }
  if (!(request.spacingM > 0.0) || !(request.groundSpacingM > 0.0)) {
    throw ConfigurationError("scene: sample spacing must be > 0 m");
  }
  const Params p(kind, request.params);
  Build b;
  builder->second(p, b, request.seed);
  const std::array<double, 4> box = sceneFootprint(b);
  PointEmitter out(sink);
  emitSolids(b, box, request.spacingM, request.seed, out);
  if (request.ground) {
    emitGround(box, request.groundSpacingM, out);
  }
  return out.finish();
}

namespace {

std::string trimZeros(std::string s) {
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') {
      s.pop_back();
    }
    if (s.back() == '.') {
      s.pop_back();
    }
  }
  return s == "-0" ? "0" : s;
}

} // namespace

std::string enuFrameString(const Geodetic& origin) {
  return "enu:" + trimZeros(formatFixed(origin.latDeg, 9)) + "," + trimZeros(formatFixed(origin.lonDeg, 9)) + "," +
         trimZeros(formatFixed(origin.heightM, 4));
}

Geodetic parseEnuFrameString(const std::string& text) {
  std::string_view body = trim(text);
  if (body.rfind("enu:", 0) == 0) {
    body.remove_prefix(4);
  }
  const auto parts = split(body, ',');
  const auto bad = [&] {
    return ConfigurationError(
        "expected an ENU frame 'enu:LAT,LON,H' (degrees, degrees, metres above the WGS84 ellipsoid), got '" + text +
        "'");
  };
  if (parts.size() != 3) {
    throw bad();
  }
  const auto lat = parseDouble(parts[0]), lon = parseDouble(parts[1]), h = parseDouble(parts[2]);
  if (!lat || !lon || !h || *lat < -90.0 || *lat > 90.0 || *lon < -180.0 || *lon > 360.0 || !std::isfinite(*h)) {
    throw bad();
  }
  return {*lat, *lon, *h};
}

std::optional<Layer> sceneLayerOfClass(std::uint8_t classification) {
  switch (classification) {
  case kClassBuilding: return Layer::Building;
  case 3:
  case 4:
  case kClassHighVegetation: return Layer::Foliage;
  default: return std::nullopt;
  }
}

GridFrame sceneGrid(const Geodetic& origin, double voxelSizeM) {
  if (!(voxelSizeM > 0.0)) {
    throw ConfigurationError("voxel size must be > 0 m");
  }
  return {geodeticToEcef(origin), voxelSizeM};
}

SceneVoxelizer::SceneVoxelizer(const Geodetic& origin, const GridFrame& frame) : m_enu(origin), m_frame(frame) {}

void SceneVoxelizer::add(std::span<const ScenePoint> points) {
  for (const auto& p : points) {
    const auto layer = sceneLayerOfClass(p.classification);
    if (!layer) {
      continue;
    }
    m_builders[static_cast<std::size_t>(*layer)].add(m_frame.indexOf(m_enu.toEcef({p.x, p.y, p.z})));
  }
}

std::vector<MapLayer> SceneVoxelizer::build() {
  return VoxelMap::standardLayers(m_builders[static_cast<std::size_t>(Layer::Building)].build(),
                                  m_builders[static_cast<std::size_t>(Layer::Foliage)].build());
}

const VoxelLayer& SceneLayers::layer(Layer role) const {
  for (const auto& l : layers) {
    if (l.role == role) {
      return l.voxels;
    }
  }
  throw ProcessingError("scene: no " + std::string(layerName(role)) + " layer");
}

SceneLayers voxelizeScene(const SceneRequest& request, const Geodetic& origin, double voxelSizeM) {
  const GridFrame frame = sceneGrid(origin, voxelSizeM);
  SceneVoxelizer v(origin, frame);
  SceneRequest noGround = request;
  noGround.ground = false; // ground points are not in any layer
  SceneLayers out{origin, EnuFrame(origin), frame, {}, generateScene(noGround, v)};
  out.layers = v.build();
  return out;
}

} // namespace gnssray
