#include "mesh/footprint_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnssray {

double signedArea(const Ring2& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d& p = ring[i];
    const Eigen::Vector2d& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

namespace {

struct Edge {
  Eigen::Vector2d a, b;
  std::size_t ring, index; ///< ring and position of a in it
  double minX() const { return std::min(a.x(), b.x()); }
  double maxX() const { return std::max(a.x(), b.x()); }
};

double orient(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool onSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double eps) {
  return std::abs(orient(a, b, p)) <= eps && p.x() >= std::min(a.x(), b.x()) - 1e-12 &&
         p.x() <= std::max(a.x(), b.x()) + 1e-12 && p.y() >= std::min(a.y(), b.y()) - 1e-12 &&
         p.y() <= std::max(a.y(), b.y()) + 1e-12;
}

/// Whether two segments cross at a point inside both.
bool crosses(const Edge& e, const Edge& f, double eps) {
  const double d1 = orient(e.a, e.b, f.a), d2 = orient(e.a, e.b, f.b);
  const double d3 = orient(f.a, f.b, e.a), d4 = orient(f.a, f.b, e.b);
  return ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps));
}

/// Whether two segments share a point (eps: an area-like tolerance for the orientation tests).
bool segmentsMeet(const Edge& e, const Edge& f, double eps) {
  if (crosses(e, f, eps)) return true;
  return onSegment(f.a, e.a, e.b, eps) || onSegment(f.b, e.a, e.b, eps) || onSegment(e.a, f.a, f.b, eps) ||
         onSegment(e.b, f.a, f.b, eps);
}

bool adjacent(const Edge& e, const Edge& f, const std::vector<std::size_t>& ringSizes) {
  if (e.ring != f.ring) return false;
  const std::size_t n = ringSizes[e.ring];
  return (e.index + 1) % n == f.index || (f.index + 1) % n == e.index;
}

bool insideRing(const Ring2& ring, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

} // namespace

std::string polygonProblem(const std::vector<Ring2>& rings) {
  if (rings.empty() || rings.front().empty()) return "empty geometry (no outer ring)";
  double extent = 0.0;
  for (const auto& r : rings) {
    for (const auto& p : r)
      extent = std::max(extent, (p - rings.front().front()).cwiseAbs().maxCoeff());
  }
  constexpr double kMinAreaM2 = 1e-4; // below a square centimetre: no building
  std::vector<Edge> edges;
  std::vector<std::size_t> sizes;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const Ring2& ring = rings[r];
    const std::string name = r == 0 ? "the outer ring" : "hole " + std::to_string(r);
    if (ring.size() < 3) return name + " has fewer than 3 distinct vertices";
    if (std::abs(signedArea(ring)) < kMinAreaM2) return name + " has no area";
    sizes.push_back(ring.size());
    for (std::size_t i = 0; i < ring.size(); ++i)
      edges.push_back({ring[i], ring[(i + 1) % ring.size()], r, i});
  }
  const double eps = 1e-12 * std::max(extent * extent, 1e-6);
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) { return a.minX() < b.minX(); });
  for (std::size_t i = 0; i < edges.size(); ++i) {
    for (std::size_t j = i + 1; j < edges.size() && edges[j].minX() <= edges[i].maxX(); ++j) {
      const Edge& e = edges[i];
      const Edge& f = edges[j];
      if (std::max(e.a.y(), e.b.y()) < std::min(f.a.y(), f.b.y()) ||
          std::max(f.a.y(), f.b.y()) < std::min(e.a.y(), e.b.y()) || adjacent(e, f, sizes)) {
        continue;
      }
      if (!segmentsMeet(e, f, eps)) continue;
      // A hole may touch the outer ring or another hole at a shared vertex (OGC simple features).
      const bool sharedVertex = e.a == f.a || e.a == f.b || e.b == f.a || e.b == f.b;
      if (e.ring != f.ring && sharedVertex && !crosses(e, f, eps)) continue;
      if (e.ring == f.ring) {
        return (e.ring == 0 ? std::string("the outer ring") : "hole " + std::to_string(e.ring)) +
               " intersects itself (edges " + std::to_string(std::min(e.index, f.index)) + " and " +
               std::to_string(std::max(e.index, f.index)) + ")";
      }
      return "hole " + std::to_string(std::max(e.ring, f.ring)) + " meets " +
             (std::min(e.ring, f.ring) == 0 ? std::string("the outer ring")
                                            : "hole " + std::to_string(std::min(e.ring, f.ring)));
    }
  }
  for (std::size_t r = 1; r < rings.size(); ++r) {
    if (!insideRing(rings.front(), rings[r].front()))
      return "hole " + std::to_string(r) + " lies outside the outer ring";
  }
  return "";
}

PlanarFootprint::PlanarFootprint(std::vector<std::vector<Ring2>> polygons) : m_polygons(std::move(polygons)) {
  m_min = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  m_max = -m_min;
  for (const auto& poly : m_polygons) {
    for (const auto& ring : poly) {
      for (const auto& p : ring) {
        m_min = m_min.cwiseMin(p);
        m_max = m_max.cwiseMax(p);
      }
    }
  }
}

bool PlanarFootprint::contains(const Eigen::Vector2d& p) const {
  if ((p.array() < m_min.array()).any() || (p.array() > m_max.array()).any()) return false;
  bool in = false;
  for (const auto& poly : m_polygons) {
    for (const auto& ring : poly) {
      if (insideRing(ring, p)) in = !in;
    }
  }
  return in;
}

double PlanarFootprint::distanceToOutline(const Eigen::Vector2d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& poly : m_polygons) {
    for (const auto& ring : poly) {
      for (std::size_t i = 0; i < ring.size(); ++i)
        best = std::min(best, segmentDistance(p, ring[i], ring[(i + 1) % ring.size()]));
    }
  }
  return best;
}

Eigen::Vector2d PlanarFootprint::centroid() const {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double area = 0.0;
  for (const auto& poly : m_polygons) {
    for (std::size_t r = 0; r < poly.size(); ++r) {
      const Ring2& ring = poly[r];
      // Relative to the first vertex, so that large coordinates lose no precision.
      const Eigen::Vector2d o = ring.front();
      double a = 0.0;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Eigen::Vector2d p = ring[i] - o, q = ring[(i + 1) % ring.size()] - o;
        const double w = p.x() * q.y() - q.x() * p.y();
        a += w;
        c += w * (p + q);
      }
      const double sign = (r == 0) == (a > 0.0) ? 1.0 : -1.0; // holes subtract whatever their orientation
      const double absA = std::abs(a) * 0.5;
      if (absA > 0.0) {
        sum += sign * absA * (o + c / (3.0 * a));
        area += sign * absA;
      }
    }
  }
  return area > 0.0 ? Eigen::Vector2d(sum / area) : Eigen::Vector2d(0.5 * (m_min + m_max));
}

void HeightAccumulator::add(double heightM) {
  m_pending.push_back(static_cast<std::int32_t>(std::lround(heightM * kPerM)));
  ++m_count;
  constexpr std::size_t kPendingLimit = 256;
  if (m_pending.size() >= kPendingLimit) compact();
}

void HeightAccumulator::compact() {
  if (m_pending.empty()) return;
  std::sort(m_pending.begin(), m_pending.end());
  std::vector<std::pair<std::int32_t, std::uint32_t>> merged;
  merged.reserve(m_counts.size() + m_pending.size());
  std::size_t i = 0;
  std::size_t k = 0;
  while (i < m_counts.size() || k < m_pending.size()) {
    std::int32_t v;
    std::uint32_t n;
    if (k >= m_pending.size() || (i < m_counts.size() && m_counts[i].first <= m_pending[k])) {
      v = m_counts[i].first;
      n = m_counts[i++].second;
    } else {
      v = m_pending[k++];
      n = 1;
    }
    if (!merged.empty() && merged.back().first == v) {
      merged.back().second += n;
    } else {
      merged.emplace_back(v, n);
    }
  }
  m_counts = std::move(merged);
  m_pending.clear();
}

double HeightAccumulator::percentile(double p) {
  compact();
  if (m_count == 0) return std::numeric_limits<double>::quiet_NaN();
  // numpy's linear method: the value at rank p/100 (n - 1) of the sorted values, interpolated.
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(m_count - 1);
  const auto lo = static_cast<std::uint64_t>(std::floor(rank));
  const double frac = rank - static_cast<double>(lo);
  const auto valueAt = [&](std::uint64_t index) {
    std::uint64_t seen = 0;
    for (const auto& [v, n] : m_counts) {
      seen += n;
      if (index < seen) return static_cast<double>(v) / kPerM;
    }
    return static_cast<double>(m_counts.back().first) / kPerM;
  };
  const double a = valueAt(lo);
  const double b = frac > 0.0 ? valueAt(std::min(lo + 1, m_count - 1)) : a;
  return a + frac * (b - a);
}

} // namespace gnssray
