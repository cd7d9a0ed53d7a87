// Polygons with holes to triangles: ear clipping in the polygon's best-fit plane, holes bridged
// to the outer ring first (the hole's right-most vertex joined to a vertex of the outer ring it
// can see, found by casting a ray toward +x, as in D. Eberly, "Triangulation by Ear Clipping").
#include "gnssray/mesh/mesh.hpp"

#include "mesh/polygon.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnssray {

Eigen::Vector3d newellNormal(const std::vector<Eigen::Vector3d>& ring) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const std::size_t count = ring.size();
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d& a = ring[i];
    const Eigen::Vector3d& b = ring[(i + 1) % count];
    n.x() += (a.y() - b.y()) * (a.z() + b.z());
    n.y() += (a.z() - b.z()) * (a.x() + b.x());
    n.z() += (a.x() - b.x()) * (a.y() + b.y());
  }
  return n; // length = twice the projected area
}

namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double signedArea(const std::vector<Vec2>& pts, const std::vector<std::uint32_t>& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Vec2& p = pts[ring[i]];
    const Vec2& q = pts[ring[(i + 1) % ring.size()]];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

/// Inside or on the boundary of the counter-clockwise triangle abc.
bool inTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double eps) {
  return cross(a, b, p) >= -eps && cross(b, c, p) >= -eps && cross(c, a, p) >= -eps;
}

/// Drops consecutive vertices that coincide (within eps) with the one before.
std::vector<std::uint32_t> cleanRing(const std::vector<Vec2>& pts, std::vector<std::uint32_t> ring, double eps2) {
  std::vector<std::uint32_t> out;
  for (auto idx : ring) {
    if (out.empty() || (pts[idx] - pts[out.back()]).squaredNorm() > eps2) out.push_back(idx);
  }
  while (out.size() > 1 && (pts[out.front()] - pts[out.back()]).squaredNorm() <= eps2)
    out.pop_back();
  return out;
}

/// Splices `hole` (clockwise) into `poly` (counter-clockwise) through a mutually visible pair.
void bridgeHole(const std::vector<Vec2>& pts, std::vector<std::uint32_t>& poly, const std::vector<std::uint32_t>& hole,
                double eps) {
  std::size_t mi = 0;
  for (std::size_t i = 1; i < hole.size(); ++i) {
    if (pts[hole[i]].x() > pts[hole[mi]].x()) mi = i;
  }
  const Vec2 m = pts[hole[mi]];
  // Nearest crossing of the ray m + t (1, 0), t >= 0, with an edge of the polygon.
  double bestT = std::numeric_limits<double>::infinity();
  std::size_t bestEdge = poly.size();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = pts[poly[i]];
    const Vec2& b = pts[poly[(i + 1) % poly.size()]];
    if ((a.y() > m.y() + eps && b.y() > m.y() + eps) || (a.y() < m.y() - eps && b.y() < m.y() - eps)) continue;
    double x;
    if (std::abs(b.y() - a.y()) <= eps) {
      x = std::max(a.x(), b.x());
    } else {
      x = a.x() + (m.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
    }
    const double t = x - m.x();
    if (t >= -eps && t < bestT) {
      bestT = t;
      bestEdge = i;
    }
  }
  std::size_t pick = 0;
  if (bestEdge == poly.size()) {
    // No crossing (the hole lies outside the ring): join to the nearest ring vertex.
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const double d = (pts[poly[i]] - m).squaredNorm();
      if (d < best) {
        best = d;
        pick = i;
      }
    }
  } else {
    const Vec2 hit(m.x() + bestT, m.y());
    const std::size_t ia = bestEdge;
    const std::size_t ib = (bestEdge + 1) % poly.size();
    pick = pts[poly[ia]].x() > pts[poly[ib]].x() ? ia : ib;
    const Vec2 p = pts[poly[pick]];
    // Reflex vertices inside triangle (m, hit, p) hide p; take the one closest in angle to +x.
    double bestAngle = std::numeric_limits<double>::infinity();
    double bestDist = std::numeric_limits<double>::infinity();
    const bool ccw = cross(m, hit, p) >= 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2& q = pts[poly[i]];
      if (i == pick || q.x() < m.x() - eps) continue;
      const Vec2& prev = pts[poly[(i + poly.size() - 1) % poly.size()]];
      const Vec2& next = pts[poly[(i + 1) % poly.size()]];
      if (cross(prev, q, next) > eps) continue; // convex
      const bool inside = ccw ? inTriangle(q, m, hit, p, eps) : inTriangle(q, m, p, hit, eps);
      if (!inside) continue;
      const Vec2 d = q - m;
      const double angle = std::abs(std::atan2(d.y(), d.x()));
      const double dist = d.squaredNorm();
      if (angle < bestAngle - 1e-12 || (angle <= bestAngle + 1e-12 && dist < bestDist)) {
        bestAngle = angle;
        bestDist = dist;
        pick = i;
      }
    }
  }
  std::vector<std::uint32_t> merged;
  merged.reserve(poly.size() + hole.size() + 2);
  merged.insert(merged.end(), poly.begin(), poly.begin() + static_cast<std::ptrdiff_t>(pick) + 1);
  for (std::size_t k = 0; k <= hole.size(); ++k)
    merged.push_back(hole[(mi + k) % hole.size()]);
  merged.push_back(poly[pick]);
  merged.insert(merged.end(), poly.begin() + static_cast<std::ptrdiff_t>(pick) + 1, poly.end());
  poly = std::move(merged);
}

} // namespace

std::vector<std::array<std::uint32_t, 3>> triangulatePolygon(const std::vector<Eigen::Vector3d>& outer,
                                                             const std::vector<std::vector<Eigen::Vector3d>>& holes,
                                                             bool* fanFallback) {
  if (fanFallback) *fanFallback = false;
  std::vector<std::array<std::uint32_t, 3>> tris;
  if (outer.size() < 3) return tris;
  Eigen::Vector3d n = newellNormal(outer);
  if (n.norm() == 0.0) return tris; // zero area: nothing to draw
  n.normalize();
  // A right-handed basis of the plane: outer ring counter-clockwise in (u, v).
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(helper).normalized();
  const Eigen::Vector3d v = n.cross(u);
  const Eigen::Vector3d origin = outer.front();
  std::vector<Vec2> pts;
  std::vector<std::vector<std::uint32_t>> rings;
  auto addRing = [&](const std::vector<Eigen::Vector3d>& ring) {
    std::vector<std::uint32_t> idx;
    for (const auto& p : ring) {
      const Eigen::Vector3d d = p - origin;
      idx.push_back(static_cast<std::uint32_t>(pts.size()));
      pts.emplace_back(d.dot(u), d.dot(v));
    }
    rings.push_back(std::move(idx));
  };
  addRing(outer);
  for (const auto& h : holes)
    addRing(h);
  double extent = 0.0;
  for (const auto& p : pts)
    extent = std::max(extent, p.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(extent * extent, 1e-12); // area-like tolerance for cross products
  const double eps2 = std::pow(1e-9 * std::max(extent, 1e-6), 2);

  std::vector<std::uint32_t> poly = cleanRing(pts, rings[0], eps2);
  if (poly.size() < 3) return tris;
  if (signedArea(pts, poly) < 0.0) std::reverse(poly.begin(), poly.end());
  std::vector<std::vector<std::uint32_t>> holeRings;
  for (std::size_t h = 1; h < rings.size(); ++h) {
    auto ring = cleanRing(pts, rings[h], eps2);
    if (ring.size() < 3 || std::abs(signedArea(pts, ring)) <= eps) continue;
    if (signedArea(pts, ring) > 0.0) std::reverse(ring.begin(), ring.end());
    holeRings.push_back(std::move(ring));
  }
  std::sort(holeRings.begin(), holeRings.end(), [&](const auto& a, const auto& b) {
    auto maxX = [&](const auto& r) {
      double x = -std::numeric_limits<double>::infinity();
      for (auto i : r)
        x = std::max(x, pts[i].x());
      return x;
    };
    return maxX(a) > maxX(b);
  });
  for (const auto& h : holeRings)
    bridgeHole(pts, poly, h, eps);

  // Ear clipping on a circular index list.
  std::vector<std::uint32_t> ring = poly;
  std::size_t guard = 0;
  std::size_t i = 0;
  while (ring.size() > 3) {
    const std::size_t count = ring.size();
    const std::size_t ip = (i + count - 1) % count;
    const std::size_t in = (i + 1) % count;
    const Vec2& a = pts[ring[ip]];
    const Vec2& b = pts[ring[i]];
    const Vec2& c = pts[ring[in]];
    const double turn = cross(a, b, c);
    bool ear = turn > eps;
    if (ear) {
      for (std::size_t k = 0; k < count && ear; ++k) {
        if (k == ip || k == i || k == in) continue;
        const Vec2& q = pts[ring[k]];
        if ((q - a).squaredNorm() <= eps2 || (q - b).squaredNorm() <= eps2 || (q - c).squaredNorm() <= eps2) continue;
        if (inTriangle(q, a, b, c, eps)) ear = false;
      }
    }
    if (ear) {
      tris.push_back({ring[ip], ring[i], ring[in]});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      guard = 0;
      if (i >= ring.size()) i = 0;
      continue;
    }
    if (std::abs(turn) <= eps && (b - a).dot(c - b) >= 0.0) {
      // A straight-through collinear vertex: dropping it loses no area.
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      guard = 0;
      if (i >= ring.size()) i = 0;
      continue;
    }
    i = (i + 1) % ring.size();
    if (++guard > ring.size()) {
      // No ear in a full pass: a self-intersecting or badly degenerate polygon. Fan the rest.
      if (fanFallback) *fanFallback = true;
      for (std::size_t k = 1; k + 1 < ring.size(); ++k)
        tris.push_back({ring[0], ring[k], ring[k + 1]});
      ring.clear();
      break;
    }
  }
  if (ring.size() == 3 && std::abs(cross(pts[ring[0]], pts[ring[1]], pts[ring[2]])) > eps) {
    tris.push_back({ring[0], ring[1], ring[2]});
  }
  return tris;
}

} // namespace gnssray
