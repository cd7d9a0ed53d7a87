// The Embree scene and the reflection search against independent truths: a street canyon with
// hand-computed verdicts, reflection points and extra path lengths (1 mm), and the voxel ray
// caster on the same buildings voxelized at 0.25 m (agreement on blocked / not blocked).
#include <gnssray/mesh/mesh.hpp>
#include <gnssray/mesh/mesh_scene.hpp>
#include <gnssray/raycast/raycaster.hpp>
#include <gnssray/scene/scene.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

using namespace gnssray;
using gnssray::test::TempDir;

namespace {

const Geodetic kOrigin{52.0, 4.36, 0.0}; // Delft

struct Box {
  Eigen::Vector3d lo, hi;
};

/// An OBJ of named axis-aligned boxes (ENU about kOrigin), faces outward.
std::string boxesObj(const std::vector<Box>& boxes) {
  std::ostringstream out;
  int base = 0;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const auto& lo = boxes[b].lo;
    const auto& hi = boxes[b].hi;
    out << "g box" << b << "\n";
    for (int k = 0; k < 8; ++k) {
      out << "v " << ((k & 1) ? hi.x() : lo.x()) << " " << ((k & 2) ? hi.y() : lo.y()) << " "
          << ((k & 4) ? hi.z() : lo.z()) << "\n";
    }
    const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : f) {
      out << "f";
      for (int k : q)
        out << " " << base + k + 1;
      out << "\n";
    }
    base += 8;
  }
  return out.str();
}

MeshOptions originOptions() {
  MeshOptions o;
  o.crs.crsOverride = enuFrameString(kOrigin);
  return o;
}

/// Point (ENU about kOrigin) to the mesh's local frame and back; directions likewise.
struct Frames {
  const CityMesh& mesh;
  EnuFrame enu{kOrigin};
  Eigen::Vector3d toMesh(const Eigen::Vector3d& p) const { return mesh.toLocal(enu.toEcef(p)); }
  Eigen::Vector3d fromMesh(const Eigen::Vector3d& p) const { return enu.toEnu(mesh.toEcef(p)); }
  Eigen::Vector3d dirToMesh(const Eigen::Vector3d& d) const {
    return mesh.frame.directionToEnu(enu.directionToEcef(d)).normalized();
  }
};

/// Distance between segments [p1, q1] and [p2, q2]: the unconstrained closest pair, then each
/// parameter clamped and the other re-solved (exact for segments of non-zero length).
double segmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                       const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1;
  const Eigen::Vector3d d2 = q2 - p2;
  const Eigen::Vector3d r = p1 - p2;
  const double a = d1.dot(d1);
  const double e = d2.dot(d2);
  const double f = d2.dot(r);
  const double c = d1.dot(r);
  const double b = d1.dot(d2);
  const double den = a * e - b * b;
  double s = den > 1e-12 * a * e ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return (p1 + s * d1 - (p2 + t * d2)).norm();
}

} // namespace

TEST(Reflection, StreetCanyonMatchesHandComputation) {
  // Walls along north at x = -10 m (15 m high) and x = +10 m (40 m high), 200 m long; receiver at
  // (3, 0, 1.5). A satellite due west at elevation e: direct path meets the west wall at height
  // 1.5 + 13 tan e (blocked below 15 m, e < 46.08 deg); the reflection off the east wall (7 m
  // away) is at height 1.5 + 7 tan e (inside below 40 m, e < 79.7 deg) and its outgoing leg
  // crosses x = -10 at 1.5 + 27 tan e (clear above 15 m, e > 26.57 deg); extra path 2 * 7 cos e.
  const std::string obj = "g west_wall\nv -10 -100 0\nv -10 100 0\nv -10 100 15\nv -10 -100 15\nf 1 2 3 4\n"
                          "g east_wall\nv 10 -100 0\nv 10 100 0\nv 10 100 40\nv 10 -100 40\nf 5 8 7 6\n";
  TempDir dir;
  const CityMesh mesh = loadMesh(dir.write("canyon.obj", obj), originOptions());
  const MeshScene scene(mesh);
  const ReflectionFinder finder(scene);
  const Frames fr{mesh};
  const Eigen::Vector3d rx(3.0, 0.0, 1.5);
  const auto receiver = fr.toMesh(rx);
  const auto cands = finder.candidates(receiver);
  EXPECT_EQ(cands.size(), 2u);
  struct Case {
    double elevationDeg;
    PathVerdict verdict;
  };
  for (const Case c : {Case{20.0, PathVerdict::Nlos}, Case{35.0, PathVerdict::NlosReflected},
                       Case{60.0, PathVerdict::LosMultipath}, Case{85.0, PathVerdict::Los}}) {
    SCOPED_TRACE(c.elevationDeg);
    const double e = c.elevationDeg * M_PI / 180.0;
    const Eigen::Vector3d s(-std::cos(e), 0.0, std::sin(e));
    const PathResult r = finder.classify(cands, fr.dirToMesh(s));
    EXPECT_EQ(r.verdict, c.verdict) << pathVerdictName(r.verdict);
    if (!r.reflected) continue;
    EXPECT_EQ(mesh.objects[mesh.facets[r.facet].object], "east_wall");
    EXPECT_EQ(r.reflections, 1);
    const Eigen::Vector3d p = fr.fromMesh(r.point);
    EXPECT_NEAR(p.x(), 10.0, 1e-3);
    EXPECT_NEAR(p.y(), 0.0, 1e-3);
    EXPECT_NEAR(p.z(), 1.5 + 7.0 * std::tan(e), 1e-3);
    EXPECT_NEAR(r.extraPathM, 14.0 * std::cos(e), 1e-3);
  }
  // The exclusion search: no reflection search behind a blocked direct path, the first one otherwise.
  for (double el : {35.0, 60.0}) {
    const double e = el * M_PI / 180.0;
    const auto r =
        finder.classify(cands, fr.dirToMesh({-std::cos(e), 0.0, std::sin(e)}), ReflectionFinder::Search::Exclusion);
    EXPECT_EQ(r.verdict, el < 40 ? PathVerdict::Nlos : PathVerdict::LosMultipath);
    EXPECT_EQ(r.reflected, el > 40);
  }
  // Along the street (due north, 10 deg): no wall faces the satellite, the ends are open.
  const PathResult north = finder.classify(cands, fr.dirToMesh({0.0, std::cos(0.17), std::sin(0.17)}));
  EXPECT_EQ(north.verdict, PathVerdict::Los);
  // North-west at 40 deg: reflection off the east wall at y = 7 * tan(az - 270) ... unfolded.
  const double az = 300.0 * M_PI / 180.0;
  const double e = 40.0 * M_PI / 180.0;
  const Eigen::Vector3d s(std::sin(az) * std::cos(e), std::cos(az) * std::cos(e), std::sin(e));
  const PathResult nw = finder.classify(cands, fr.dirToMesh(s));
  ASSERT_TRUE(nw.reflected);
  // The image receiver (17, 0, 1.5) sees the satellite through the wall at x = 10: 7 m of
  // x-travel, i.e. a ray parameter 7 / (-s.x).
  const double t = 7.0 / -s.x();
  const Eigen::Vector3d p = fr.fromMesh(nw.point);
  EXPECT_NEAR(p.x(), 10.0, 1e-3);
  EXPECT_NEAR(p.y(), t * s.y(), 1e-3);
  EXPECT_NEAR(p.z(), 1.5 + t * s.z(), 1e-3);
  EXPECT_NEAR(nw.extraPathM, 2.0 * 7.0 * -s.x(), 1e-3);
}

TEST(MeshScene, FirstHitDistanceAndFacet) {
  TempDir dir;
  const CityMesh mesh = loadMesh(dir.write("b.obj", boxesObj({{{5, -5, 0}, {15, 5, 12}}})), originOptions());
  const MeshScene scene(mesh);
  const Frames fr{mesh};
  const auto hit = scene.firstHit(fr.toMesh({0, 0, 2}), fr.dirToMesh({1, 0, 0}));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distanceM, 5.0, 1e-4);
  EXPECT_LT(mesh.facets[hit->facet].normal.dot(fr.dirToMesh({1, 0, 0})), -0.999); // the west face
  EXPECT_FALSE(scene.occluded(fr.toMesh({0, 0, 2}), fr.dirToMesh({-1, 0, 0})));
  // Over the roof: 12 m at 10 m east would need elevation above atan(10 / 5) from the ground at 2 m.
  EXPECT_TRUE(scene.occluded(fr.toMesh({0, 0, 2}), fr.dirToMesh(Eigen::Vector3d(1, 0, 1.9).normalized())));
  EXPECT_FALSE(scene.occluded(fr.toMesh({0, 0, 2}), fr.dirToMesh(Eigen::Vector3d(1, 0, 2.1).normalized())));
}

TEST(MeshScene, AgreesWithTheSameBuildingsVoxelized) {
  // Five boxes; the voxel map holds lattice points (spacing 0.125 m, half a voxel) inside them.
  const std::vector<Box> boxes{{{0, 0, 0}, {12, 8, 9}},
                               {{20, -3, 0}, {26, 9, 17}},
                               {{-14, 12, 0}, {-2, 18, 6}},
                               {{4, 20, 0}, {14, 27, 22}},
                               {{-15, -12, 0}, {-6, -4, 13}}};
  TempDir dir;
  const CityMesh mesh = loadMesh(dir.write("boxes.obj", boxesObj(boxes)), originOptions());
  const MeshScene scene(mesh);
  const Frames fr{mesh};
  constexpr double kVoxel = 0.25;
  const GridFrame grid = sceneGrid(kOrigin, kVoxel);
  SceneVoxelizer voxelizer(kOrigin, grid);
  std::vector<ScenePoint> batch;
  for (const auto& b : boxes) {
    for (double x = b.lo.x() + 0.0625; x < b.hi.x(); x += 0.125) {
      for (double y = b.lo.y() + 0.0625; y < b.hi.y(); y += 0.125) {
        for (double z = b.lo.z() + 0.0625; z < b.hi.z(); z += 0.125)
          batch.push_back({x, y, z, kClassBuilding});
      }
      voxelizer.add(batch);
      batch.clear();
    }
  }
  const auto layers = voxelizer.build();
  const VoxelLayer empty;
  const VoxelRaycaster caster(grid, layers[0].voxels, empty);
  const EnuFrame enu(kOrigin);

  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-25.0, 35.0), uy(-20.0, 35.0), uz(0.5, 3.0), uaz(0.0, 2 * M_PI),
      usin(0.03, 0.99);
  const double margin = kVoxel * std::sqrt(3.0); // a voxel's diagonal: stricter than one voxel
  int kept = 0;
  int agree = 0;
  int blockedCount = 0;
  while (kept < 1500) {
    const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
    bool inside = false;
    for (const auto& b : boxes) {
      inside = inside || ((o.array() > b.lo.array() - 1.0).all() && (o.array() < b.hi.array() + 1.0).all());
    }
    if (inside) continue;
    const double sinEl = usin(rng);
    const double az = uaz(rng);
    const double cosEl = std::sqrt(1 - sinEl * sinEl);
    const Eigen::Vector3d d(std::sin(az) * cosEl, std::cos(az) * cosEl, sinEl);
    const Eigen::Vector3d far = o + 150.0 * d; // beyond every box
    bool nearEdge = false;
    for (const auto& b : boxes) {
      for (int e = 0; e < 12 && !nearEdge; ++e) {
        const int axis = e / 4;
        Eigen::Vector3d p = b.lo;
        Eigen::Vector3d q = b.lo;
        const int a1 = (axis + 1) % 3;
        const int a2 = (axis + 2) % 3;
        p[a1] = q[a1] = (e & 1) ? b.hi[a1] : b.lo[a1];
        p[a2] = q[a2] = (e & 2) ? b.hi[a2] : b.lo[a2];
        q[axis] = b.hi[axis];
        nearEdge = segmentDistance(o, far, p, q) <= margin;
      }
    }
    if (nearEdge) continue;
    ++kept;
    const bool meshBlocked = scene.occluded(fr.toMesh(o), fr.dirToMesh(d));
    const RayStats st = caster.cast(Ray{enu.toEcef(o), enu.directionToEcef(d), kInfiniteRange});
    const bool voxelBlocked = st[Layer::Building].voxels > 0;
    agree += meshBlocked == voxelBlocked ? 1 : 0;
    blockedCount += meshBlocked ? 1 : 0;
  }
  const double share = static_cast<double>(agree) / kept;
  EXPECT_GE(share, 0.99) << agree << " of " << kept;
  // Both outcomes are well represented, so the agreement says something.
  EXPECT_GT(blockedCount, kept / 10);
  EXPECT_LT(blockedCount, kept * 9 / 10);
  std::cout << "[ mesh vs voxels ] agree " << agree << " of " << kept << " rays (" << blockedCount << " blocked)\n";
}
