// Ear clipping with holes against closed forms: the triangles of a polygon cover exactly its
// area (outer minus holes, by the shoelace formula), none lies in a hole, and all keep the outer
// ring's orientation. A holed wall (a facade with two windows, a known failure of other
// CityJSON tools) is checked in 3-D, standing vertical and tilted.
#include <gnssray/mesh/mesh.hpp>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

using Ring = std::vector<Eigen::Vector3d>;

double ringArea(const Ring& r, const Eigen::Vector3d& n) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < r.size(); ++i)
    s += r[i].cross(r[(i + 1) % r.size()]);
  return 0.5 * std::abs(s.dot(n));
}

struct Check {
  double area = 0.0;
  bool oriented = true;
};

Check check(const Ring& outer, const std::vector<Ring>& holes, const std::vector<std::array<std::uint32_t, 3>>& tris,
            const Eigen::Vector3d& normal) {
  std::vector<Eigen::Vector3d> all = outer;
  for (const auto& h : holes)
    all.insert(all.end(), h.begin(), h.end());
  Check c;
  for (const auto& t : tris) {
    const Eigen::Vector3d cr = (all[t[1]] - all[t[0]]).cross(all[t[2]] - all[t[0]]);
    c.area += 0.5 * cr.norm();
    if (cr.dot(normal) < -1e-12) c.oriented = false;
  }
  return c;
}

/// Rectangle in the plane spanned by unit vectors u, v about `o`, counter-clockwise about u x v.
Ring rect(const Eigen::Vector3d& o, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double u0, double u1, double v0,
          double v1, bool reversed = false) {
  Ring r{o + u0 * u + v0 * v, o + u1 * u + v0 * v, o + u1 * u + v1 * v, o + u0 * u + v1 * v};
  if (reversed) std::reverse(r.begin(), r.end());
  return r;
}

} // namespace

TEST(Triangulate, ConcaveLShapeCoversItsArea) {
  const Ring l{{0, 0, 0}, {4, 0, 0}, {4, 1, 0}, {1, 1, 0}, {1, 3, 0}, {0, 3, 0}};
  const auto tris = triangulatePolygon(l, {});
  ASSERT_EQ(tris.size(), 4u); // n - 2 for a simple hexagon
  const Check c = check(l, {}, tris, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.area, 6.0, 1e-12); // 4 x 1 + 1 x 2
  EXPECT_TRUE(c.oriented);
}

TEST(Triangulate, SquareWithHoleExcludesTheHole) {
  const Ring outer = rect({0, 0, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0, 10, 0, 10);
  const Ring hole = rect({0, 0, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 3, 6, 4, 8);
  const auto tris = triangulatePolygon(outer, {hole});
  const Check c = check(outer, {hole}, tris, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.area, 100.0 - 12.0, 1e-9);
  EXPECT_TRUE(c.oriented);
  // No triangle's centroid falls inside the hole.
  std::vector<Eigen::Vector3d> all = outer;
  all.insert(all.end(), hole.begin(), hole.end());
  for (const auto& t : tris) {
    const Eigen::Vector3d g = (all[t[0]] + all[t[1]] + all[t[2]]) / 3.0;
    EXPECT_FALSE(g.x() > 3 && g.x() < 6 && g.y() > 4 && g.y() < 8);
  }
}

TEST(Triangulate, HoledWallWithTwoWindowsStandingAndTilted) {
  // A facade 12 m wide and 9 m high with two 2 x 1.5 m windows, given with the holes in either
  // orientation (CityJSON says inner rings run opposite to the outer one; files do not always).
  for (double tiltDeg : {0.0, 17.0}) {
    const double t = tiltDeg * M_PI / 180.0;
    const Eigen::Vector3d u(std::cos(0.3), std::sin(0.3), 0.0);
    const Eigen::Vector3d v = Eigen::AngleAxisd(t, u) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d o(85000.0, 446000.0, 2.0); // RD-like coordinates: large offsets
    const Ring outer = rect(o, u, v, 0, 12, 0, 9);
    for (bool reversed : {true, false}) {
      const std::vector<Ring> holes{rect(o, u, v, 2, 4, 3, 4.5, reversed), rect(o, u, v, 7, 9, 3, 4.5, reversed)};
      bool fan = true;
      const auto tris = triangulatePolygon(outer, holes, &fan);
      EXPECT_FALSE(fan);
      const Eigen::Vector3d n = u.cross(v);
      const Check c = check(outer, holes, tris, n);
      EXPECT_NEAR(c.area, 108.0 - 6.0, 1e-6) << "tilt " << tiltDeg << " reversed " << reversed;
      EXPECT_NEAR(c.area, ringArea(outer, n) - ringArea(holes[0], n) - ringArea(holes[1], n), 1e-6);
      EXPECT_TRUE(c.oriented);
    }
  }
}

TEST(Triangulate, CollinearAndDuplicateVerticesAreTolerated) {
  // A square with a midpoint on each side and one vertex repeated.
  const Ring r{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}, {0, 2, 0}, {0, 1, 0}};
  const auto tris = triangulatePolygon(r, {});
  const Check c = check(r, {}, tris, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.area, 4.0, 1e-12);
  EXPECT_TRUE(c.oriented);
}

TEST(Triangulate, ZeroAreaPolygonGivesNoTriangles) {
  const Ring line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_TRUE(triangulatePolygon(line, {}).empty());
}

TEST(Triangulate, ClockwiseOuterRingKeepsItsOrientation) {
  Ring r = rect({0, 0, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0, 3, 0, 2, true);
  const auto tris = triangulatePolygon(r, {});
  const Check c = check(r, {}, tris, -Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.area, 6.0, 1e-12);
  EXPECT_TRUE(c.oriented);
}
