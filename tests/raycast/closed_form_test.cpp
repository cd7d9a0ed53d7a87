// Raycasting through synthetic scenes against closed forms, with rigorous quantisation bounds.
//
// Why the bounds hold: the generators sample every solid on a lattice of spacing a = 0.25 m,
// whose covering radius sqrt(3)/2 * a = 0.217 m is below the inradius 0.25 m of a 0.5 m voxel, so
// every voxel lying entirely inside a solid holds a point and is occupied. Conversely every
// occupied voxel holds a point of some solid. With delta = sqrt(3) * 0.5 m (a voxel's diameter):
// - a ray through the solid shrunk by delta is blocked (a point of it at depth > delta has its
//   whole voxel inside the solid), and
// - a ray missing the solid grown by delta crosses no occupied voxel of it.
// Rays in between (the quantisation band) are not asserted; the tests check that band is thin.
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/scene/scene.hpp"
#include "support/brute_force.hpp"
#include "support/sanitized.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

using namespace gnssray;

namespace {

constexpr double kVoxel = 0.5;
const double kDelta = std::sqrt(3.0) * kVoxel;
constexpr double kDeg = std::numbers::pi / 180.0;

// Does the ray o + t d (t > 0, ENU) pass through the open box (lo, hi)? A plain slab test,
// independent of the grid code.
bool rayHitsBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] <= lo[a] || o[a] >= hi[a]) {
        return false;
      }
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

struct Box {
  Eigen::Vector3d lo, hi;
  Box grown(double m) const { return {lo.array() - m, hi.array() + m}; }
};

struct Scene {
  SceneLayers s;
  VoxelRaycaster rc;
  explicit Scene(SceneLayers layers)
      : s(std::move(layers)), rc(s.frame, s.layer(Layer::Building), s.layer(Layer::Foliage)) {}
  Ray ray(const Eigen::Vector3d& enuOrigin, double azDeg, double elDeg) const {
    return {s.enu.toEcef(enuOrigin), s.enu.directionToEcef(enuUnitVector(azDeg, elDeg))};
  }
};

Scene makeScene(const std::string& kind, std::map<std::string, double> params) {
  SceneRequest r{kind, std::move(params)};
  return Scene(voxelizeScene(r, defaultSceneOrigin(), kVoxel));
}

} // namespace

// A wall 10 m high, 2 m thick, 20 m north, 40 m wide; the receiver 1.5 m above the ground. The
// top edge is at atan((10 - 1.5) / 20) = 23.03 deg: below it blocked, above it clear, within the
// band atan((h - delta - z0) / (d + delta)) .. atan((h + delta - z0) / (d - delta)), i.e.
// 20.5 .. 25.7 deg straight ahead.
TEST(ClosedForm, WallBlocksBelowItsTopEdge) {
  const Scene sc = makeScene("wall", {{"height", 10.0}, {"distance", 20.0}, {"width", 40.0}, {"thickness", 2.0}});
  const Box wall{{-20.0, 20.0, 0.0}, {20.0, 22.0, 10.0}};
  const Eigen::Vector3d rx(0.0, 0.0, 1.5);
  int blocked = 0, clear = 0, band = 0;
  for (double az = -30.0; az <= 30.0; az += 5.0) {
    double lastBlocked = -1.0;
    for (double el = 0.5; el <= 60.0; el += 0.25) {
      const Eigen::Vector3d d = enuUnitVector(az, el);
      const bool mustBlock = rayHitsBox(rx, d, wall.grown(-kDelta).lo, wall.grown(-kDelta).hi);
      const bool mustClear = !rayHitsBox(rx, d, wall.grown(kDelta).lo, wall.grown(kDelta).hi);
      const RayStats st = sc.rc.cast(sc.ray(rx, az, el));
      const bool hit = st[Layer::Building].voxels > 0;
      if (mustBlock) {
        EXPECT_TRUE(hit) << "az " << az << " el " << el;
        ++blocked;
      } else if (mustClear) {
        EXPECT_FALSE(hit) << "az " << az << " el " << el;
        ++clear;
      } else {
        ++band;
      }
      if (hit) {
        lastBlocked = el;
      }
    }
    if (az == 0.0) {
      // The highest blocked elevation brackets the top edge's elevation.
      EXPECT_GE(lastBlocked, std::atan((10.0 - kDelta - 1.5) / (20.0 + kDelta)) / kDeg - 0.25);
      EXPECT_LE(lastBlocked, std::atan((10.0 + kDelta - 1.5) / (20.0 - kDelta)) / kDeg);
      EXPECT_NEAR(lastBlocked, std::atan(8.5 / 20.0) / kDeg, 1.5);
    }
  }
  EXPECT_GT(blocked, 800);
  EXPECT_GT(clear, 1800);
  EXPECT_LT(band, (blocked + clear) / 5); // the quantisation band is narrow
}

// A foliage slab 4 m thick from 6 m to 10 m: the foliage depth along a ray is T / sin(el).
// Rigorous bound: the occupied voxels are those holding a lattice point of the slab, so along the
// vertical each face is blurred by at most H = 0.5 m * (|ux| + |uy| + |uz|), the extent along the
// local vertical u of an ECEF-aligned voxel (0.78 m here); the depth is T / sin(el) within
// 2 H / sin(el). A voxel straddling a face is occupied as soon as one lattice point of it is
// inside, so the voxelized slab is thicker on average: the error, converted to a vertical
// thickness, has a mean in (0, H).
TEST(ClosedForm, SlabDepthIsThicknessOverSinElevation) {
  const Scene sc = makeScene("slab", {{"thickness", 4.0}, {"base", 6.0}, {"extent", 120.0}});
  const Eigen::Vector3d up = sc.s.enu.directionToEcef(Eigen::Vector3d::UnitZ());
  const double h = kVoxel * up.cwiseAbs().sum();
  const Eigen::Vector3d rx(0.3, -0.7, 1.5);
  double worst = 0.0, sum = 0.0;
  int n = 0;
  for (double az = 0.0; az < 360.0; az += 15.0) {
    for (double el = 15.0; el <= 90.0; el += 2.5) {
      const double sinEl = std::sin(el * kDeg);
      const RayStats st = sc.rc.cast(sc.ray(rx, az, el));
      const double err = st[Layer::Foliage].lengthM - 4.0 / sinEl;
      EXPECT_LE(std::abs(err), 2.0 * h / sinEl) << "az " << az << " el " << el;
      // The first foliage voxel is entered within one blur of the slab's underside.
      EXPECT_NEAR(st[Layer::Foliage].firstM, 4.5 / sinEl, h / sinEl) << "az " << az << " el " << el;
      EXPECT_EQ(st[Layer::Building].voxels, 0U);
      worst = std::max(worst, std::abs(err) * sinEl);
      sum += err * sinEl;
      ++n;
    }
  }
  const double bias = sum / n;
  EXPECT_GT(bias, 0.0);
  EXPECT_LT(bias, h);
  RecordProperty("mean_vertical_error_m", std::to_string(bias));
  RecordProperty("worst_vertical_error_m", std::to_string(worst));
}

// The street canyon: 36 m east, 14 m west, 20 m wide, 200 m long; the receiver in the middle of
// the street, 1.5 m up. East blocked below atan(34.5 / 10) = 73.8 deg, west below
// atan(12.5 / 10) = 51.3 deg, along the street (north, south) clear down to the mask.
TEST(ClosedForm, CanyonVisibilityByAzimuth) {
  const Scene sc = makeScene("canyon", {});
  const Box east{{10.0, -100.0, 0.0}, {25.0, 100.0, 36.0}};
  const Box west{{-25.0, -100.0, 0.0}, {-10.0, 100.0, 14.0}};
  const Eigen::Vector3d rx(0.0, 0.0, 1.5);
  int asserted = 0, band = 0;
  for (double az = 0.0; az < 360.0; az += 5.0) {
    for (double el = 5.0; el <= 85.0; el += 2.5) {
      const Eigen::Vector3d d = enuUnitVector(az, el);
      const bool mustBlock = rayHitsBox(rx, d, east.grown(-kDelta).lo, east.grown(-kDelta).hi) ||
                             rayHitsBox(rx, d, west.grown(-kDelta).lo, west.grown(-kDelta).hi);
      const bool mustClear = !rayHitsBox(rx, d, east.grown(kDelta).lo, east.grown(kDelta).hi) &&
                             !rayHitsBox(rx, d, west.grown(kDelta).lo, west.grown(kDelta).hi);
      const bool hit = sc.rc.firstHit(sc.ray(rx, az, el)).hit;
      if (mustBlock) {
        EXPECT_TRUE(hit) << "az " << az << " el " << el;
      } else if (mustClear) {
        EXPECT_FALSE(hit) << "az " << az << " el " << el;
      } else {
        ++band;
        continue;
      }
      ++asserted;
    }
  }
  EXPECT_GT(asserted, 10 * band);
  // The closed forms by azimuth, outside the band.
  const auto blocked = [&](double az, double el) { return sc.rc.firstHit(sc.ray(rx, az, el)).hit; };
  EXPECT_TRUE(blocked(90.0, std::atan((36.0 - kDelta - 1.5) / (10.0 + kDelta)) / kDeg - 0.1));
  EXPECT_FALSE(blocked(90.0, std::atan((36.0 + kDelta - 1.5) / (10.0 - kDelta)) / kDeg + 0.1));
  EXPECT_TRUE(blocked(270.0, std::atan((14.0 - kDelta - 1.5) / (10.0 + kDelta)) / kDeg - 0.1));
  EXPECT_FALSE(blocked(270.0, std::atan((14.0 + kDelta - 1.5) / (10.0 - kDelta)) / kDeg + 0.1));
  for (double el = 5.0; el < 90.0; el += 5.0) {
    EXPECT_FALSE(blocked(0.0, el)) << el;
    EXPECT_FALSE(blocked(180.0, el)) << el;
  }
}

// Under the gantry, the zenith is blocked exactly below a top beam (x = 0 is one of the
// north-south beams 10 m apart) and clear between two of them; the beam is 1 m thick, so
// 5 m off the beam is far outside its delta-grown shape.
TEST(ClosedForm, GantryBeamsShadowTheZenith) {
  const Scene sc = makeScene("gantry", {});
  const FirstHit under = sc.rc.firstHit(sc.ray({0.0, 3.0, 1.5}, 0.0, 90.0));
  ASSERT_TRUE(under.hit);
  EXPECT_EQ(under.layer, Layer::Building);
  EXPECT_NEAR(under.distanceM, 70.0 - 0.5 - 1.5, kDelta); // the beam's underside
  EXPECT_FALSE(sc.rc.firstHit(sc.ray({5.0, 3.0, 1.5}, 0.0, 90.0)).hit);
  EXPECT_FALSE(sc.rc.firstHit(sc.ray({-5.0, -3.0, 1.5}, 0.0, 90.0)).hit);
}

// Identical results from the plain and the accelerated traversal, and agreement with the brute
// force, over rays from inside the synthetic scenes toward the sky.
TEST(ClosedForm, SceneRaysMatchPlainAndBruteForce) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& [kind, params] : std::vector<std::pair<std::string, std::map<std::string, double>>>{
           {"corridor", {{"extent", 80.0}}},
           {"gantry", {{"height", 30.0}, {"base-ew", 80.0}, {"top-ew", 50.0}}},
           {"canyon", {{"length", 60.0}}}}) {
    const Scene sc = makeScene(kind, params);
    const Eigen::Vector3d lo = sc.s.summary.minEnu, hi = sc.s.summary.maxEnu;
    std::vector<Ray> rays;
    for (int n = 0; n < test::unlessSanitized(2000, 600); ++n) { // support/sanitized.hpp
      const Eigen::Vector3d o(lo.x() + (hi.x() - lo.x()) * u(rng), lo.y() + (hi.y() - lo.y()) * u(rng), 40.0 * u(rng));
      rays.push_back(
          sc.ray(o, 360.0 * u(rng), std::asin(std::sin(5.0 * kDeg) + (1 - std::sin(5.0 * kDeg)) * u(rng)) / kDeg));
    }
    std::vector<RayStats> one(rays.size()), two(rays.size());
    sc.rc.cast(rays, one, 1);
    sc.rc.cast(rays, two, 2);
    std::size_t hit = 0;
    for (std::size_t n = 0; n < rays.size(); ++n) {
      ASSERT_TRUE(one[n] == two[n]) << kind << " ray " << n;
      ASSERT_TRUE(one[n] == sc.rc.castPlain(rays[n])) << kind << " ray " << n;
      hit += one[n][Layer::Building].voxels + one[n][Layer::Foliage].voxels > 0;
      if (n < 150) {
        std::vector<OccupiedCrossing> listed;
        sc.rc.list(rays[n], listed);
        const auto truth =
            test::bruteForceOccupied(sc.s.frame, sc.s.layer(Layer::Building), sc.s.layer(Layer::Foliage), rays[n]);
        ASSERT_EQ(listed.size(), truth.size()) << kind << " ray " << n;
        for (std::size_t c = 0; c < truth.size(); ++c) {
          ASSERT_EQ(listed[c], truth[c]) << kind << " ray " << n << " crossing " << c;
        }
      }
    }
    EXPECT_GT(hit, rays.size() / 10) << kind;
  }
}
