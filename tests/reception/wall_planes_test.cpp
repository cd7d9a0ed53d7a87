// Wall planes fitted to building voxels against independent truths: the street canyon of
// src/scene (two blocks with known facades) voxelized at 0.5 m gives planes on the true facades,
// reflections off them match the mirror-image closed form, and the LOS / NLOS / reflected
// verdicts equal those of the same canyon given as an OBJ mesh wherever moving every face of the
// mesh by one voxel does not change the verdict (the margin near edges). A real classified lidar
// (autzen) gives near-vertical planes.
#include <gnssray/core/error.hpp>
#include <gnssray/mesh/mesh.hpp>
#include <gnssray/mesh/mesh_scene.hpp>
#include <gnssray/raycast/raycaster.hpp>
#include <gnssray/reception/mesh_rays.hpp>
#include <gnssray/reception/wall_planes.hpp>
#include <gnssray/scene/scene.hpp>
#include <gnssray/voxel/build_map.hpp>

#include "support/sanitized.hpp"
#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <tuple>

using namespace gnssray;

namespace {

// The canyon scene: street along north, facades at x = -10 m (west block, 14 m high) and
// x = +10 m (east block, 36 m high), blocks 15 m deep, 120 m long (y = -60 .. 60), 2 m shells.
// Under the sanitizers the canyon is 60 m long (y = -30 .. 30): the same facades and receivers,
// half the voxels to fit (support/sanitized.hpp).
constexpr double kVoxel = 0.5;
constexpr double kLength = test::unlessSanitized(120.0, 60.0);

struct Canyon {
  SceneLayers scene;
  VoxelMap map;
};

const Canyon& canyon() {
  static const Canyon c = [] {
    Canyon out;
    SceneRequest req{"canyon", {{"length", kLength}}};
    req.ground = false;
    out.scene = voxelizeScene(req, defaultSceneOrigin(), kVoxel);
    out.map.frame = out.scene.frame;
    out.map.layers = out.scene.layers;
    return out;
  }();
  return c;
}

/// The canyon's blocks as an OBJ (ENU about the scene origin), every face moved outward by `grow` (m).
std::string canyonObj(double grow) {
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  const std::vector<Box> boxes{{{10.0, -kLength / 2, 0.0}, {25.0, kLength / 2, 36.0}},
                               {{-25.0, -kLength / 2, 0.0}, {-10.0, kLength / 2, 14.0}}};
  std::ostringstream out;
  out.precision(10);
  int base = 0;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const Eigen::Vector3d lo = boxes[b].lo - Eigen::Vector3d(grow, grow, 0.0);
    const Eigen::Vector3d hi = boxes[b].hi + Eigen::Vector3d::Constant(grow);
    out << "g block" << b << "\n";
    for (int k = 0; k < 8; ++k)
      out << "v " << ((k & 1) ? hi.x() : lo.x()) << " " << ((k & 2) ? hi.y() : lo.y()) << " "
          << ((k & 4) ? hi.z() : lo.z()) << "\n";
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

/// A facet's plane and normal in the scene's ENU frame.
struct EnuPlane {
  Eigen::Vector3d normal, point;
};
EnuPlane toScene(const CityMesh& planes, const MeshFacet& f) {
  const EnuFrame& enu = canyon().scene.enu;
  return {enu.directionToEnu(planes.frame.directionToEcef(f.normal)), enu.toEnu(planes.toEcef(f.point))};
}

/// The facet whose normal is within 2 deg of `normal` (scene ENU) and whose plane passes nearest
/// `at`, or nullptr.
const MeshFacet* nearestFacing(const CityMesh& planes, const Eigen::Vector3d& normal, const Eigen::Vector3d& at) {
  const MeshFacet* best = nullptr;
  double bestDistance = 0.0;
  for (const auto& f : planes.facets) {
    const EnuPlane p = toScene(planes, f);
    if (p.normal.dot(normal) < std::cos(2.0 * M_PI / 180.0)) continue;
    const double d = std::abs(p.normal.dot(at - p.point));
    if (!best || d < bestDistance) {
      best = &f;
      bestDistance = d;
    }
  }
  return best;
}

} // namespace

// The faces of a voxelized facade are not on it: a voxel is occupied when it holds a sample
// inside the block, so the exposed faces lie between the facade and about one voxel outside it
// (a face of grid axis a sits at most size/2 * |n . a| off the plane through the faces' middle).
// The least-squares plane through the face centres averages that: it is within half a voxel of
// the true facade, and within 1 deg of its direction (the staircase of an ECEF-aligned grid is
// regular over a 120 m wall).
TEST(WallPlanes, CanyonFacadesMatchTheirTruePlanes) {
  const Canyon& c = canyon();
  WallPlaneStats stats;
  const CityMesh planes = fitWallPlanes(c.map, {}, &stats);
  EXPECT_EQ(planes.format, kWallPlaneFormat);
  EXPECT_GT(stats.exposedFaces, stats.wallFaces);
  EXPECT_GE(stats.planes, 4u);
  for (const auto& [x, normal, height] :
       {std::tuple{10.0, Eigen::Vector3d(-1, 0, 0), 36.0}, std::tuple{-10.0, Eigen::Vector3d(1, 0, 0), 14.0}}) {
    SCOPED_TRACE(x);
    const Eigen::Vector3d mid(x, 0.0, height / 2);
    const MeshFacet* f = nearestFacing(planes, normal, mid);
    ASSERT_NE(f, nullptr);
    const EnuPlane p = toScene(planes, *f);
    EXPECT_GT(p.normal.dot(normal), std::cos(1.0 * M_PI / 180.0)) << p.normal.transpose();
    // Offset of the plane from the facade at the middle of the wall (m), along the outward normal.
    const double offset = p.normal.dot(mid - p.point);
    EXPECT_LE(std::abs(offset), kVoxel / 2) << offset;
    // The facade's area: faces within the normal radius (2 voxels) of a roof or ground edge see
    // the other surface and may stay out; the polygon reaches at most a voxel past each edge.
    const double r = 2 * kVoxel;
    EXPECT_GE(f->areaM2, (kLength - 2 * r) * (height - 2 * r));
    EXPECT_LE(f->areaM2, (kLength + 2 * kVoxel) * (height + 2 * kVoxel));
    EXPECT_EQ(f->kind, SurfaceKind::Wall);
  }
}

TEST(WallPlanes, SameMapSamePlanesWhateverTheThreads) {
  const Canyon& c = canyon();
  const CityMesh many = fitWallPlanes(c.map);
  tbb::task_arena one(1);
  const CityMesh single = one.execute([&] { return fitWallPlanes(c.map); });
  ASSERT_EQ(many.facets.size(), single.facets.size());
  ASSERT_EQ(many.vertices.size(), single.vertices.size());
  for (std::size_t i = 0; i < many.facets.size(); ++i) {
    EXPECT_EQ(many.facets[i].normal, single.facets[i].normal);
    EXPECT_EQ(many.facets[i].point, single.facets[i].point);
    EXPECT_EQ(many.facets[i].firstTriangle, single.facets[i].firstTriangle);
  }
  EXPECT_EQ(many.vertices, single.vertices);
}

TEST(WallPlanes, BadOptionsAreRefused) {
  WallPlaneOptions o;
  o.toleranceVoxels = 0.0;
  EXPECT_THROW(fitWallPlanes(canyon().map, o), ConfigurationError);
  o = {};
  o.normalRadiusVoxels = 9;
  EXPECT_THROW(fitWallPlanes(canyon().map, o), ConfigurationError);
}

// Receiver at (3, 0, 1.5) in the street; satellites due west at elevation e reflect off the east
// facade. Closed form (mirror image across the plane n.x = c, receiver r at distance d = n.r - c... ):
// the point is r' + (d / (n.s)) s with r' = r - 2 d n, the extra path 2 d (n.s). With the true
// facade x = 10: point (10, 0, 1.5 + 7 tan e), extra 14 cos e. Against the fitted plane the same
// formula must hold to 1 mm; against the true facade to the plane's offset (<= half a voxel):
// the extra path to 2 * 0.25 * cos e, the point to 0.25 * (1 + tan e) in each coordinate.
TEST(WallPlanes, ReflectionsMatchTheMirrorImage) {
  const Canyon& c = canyon();
  const VoxelRaycaster caster(c.map);
  const WallPlaneReflections refl(c.map, caster);
  const CityMesh& planes = refl.planes();
  const EnuFrame& enu = c.scene.enu;
  const Eigen::Vector3d rxEnu(3.0, 0.0, 1.5);
  const Eigen::Vector3d rx = planes.toLocal(enu.toEcef(rxEnu));
  const auto cands = refl.finder().candidates(rx);
  int reflected = 0;
  for (double el : {30.0, 40.0, 50.0, 60.0, 70.0}) {
    SCOPED_TRACE(el);
    const double e = el * M_PI / 180.0;
    const Eigen::Vector3d sEnu(-std::cos(e), 0.0, std::sin(e));
    const Eigen::Vector3d s = planes.frame.directionToEnu(enu.directionToEcef(sEnu));
    const PathResult r = refl.finder().classify(cands, s);
    // West block 14 m high at x = -10: the direct path clears it above atan(12.5 / 13) = 43.9 deg.
    EXPECT_EQ(r.directBlocked, el < 43.9);
    ASSERT_TRUE(r.reflected);
    ++reflected;
    const MeshFacet& f = planes.facets[r.facet];
    Eigen::Vector3d n = f.normal;
    double d = n.dot(rx - f.point);
    if (d < 0) {
      n = -n;
      d = -d;
    }
    const Eigen::Vector3d mirror = rx - 2.0 * d * n;
    const Eigen::Vector3d point = mirror + (d / n.dot(s)) * s;
    EXPECT_LT((r.point - point).norm(), 1e-3);
    EXPECT_NEAR(r.extraPathM, 2.0 * d * n.dot(s), 1e-3);
    const Eigen::Vector3d p = enu.toEnu(planes.toEcef(r.point));
    const double tol = kVoxel / 2;
    EXPECT_NEAR(r.extraPathM, 14.0 * std::cos(e), 2.0 * tol * std::cos(e) + 1e-3);
    EXPECT_NEAR(p.x(), 10.0, tol + 1e-3);
    EXPECT_NEAR(p.y(), 0.0, tol * (1.0 + std::tan(e)));
    EXPECT_NEAR(p.z(), 1.5 + 7.0 * std::tan(e), tol * (1.0 + std::tan(e)));
  }
  EXPECT_EQ(reflected, 5);
}

// The verdict of every satellite direction on a 10 deg x 5 deg sky grid, from the voxel planes,
// against the OBJ of the same blocks. Near an edge the two may differ (the voxels stand up to a
// voxel off the facade, roof edges are stairs): a direction counts only where the mesh verdict is
// the same with every face moved one voxel outward and one voxel inward.
TEST(WallPlanes, VerdictsEqualThoseOfTheSameCanyonAsAMesh) {
  const Canyon& c = canyon();
  const VoxelRaycaster caster(c.map);
  const WallPlaneReflections refl(c.map, caster);
  const CityMesh& planes = refl.planes();
  const EnuFrame& enu = c.scene.enu;
  test::TempDir dir;
  MeshOptions opt;
  opt.crs.crsOverride = enuFrameString(c.scene.origin);
  const CityMesh nominal = loadMesh(dir.write("canyon.obj", canyonObj(0.0)), opt);
  const CityMesh grown = loadMesh(dir.write("grown.obj", canyonObj(kVoxel)), opt);
  const CityMesh shrunk = loadMesh(dir.write("shrunk.obj", canyonObj(-kVoxel)), opt);
  const MeshScene sn(nominal), sg(grown), ss(shrunk);
  const ReflectionFinder fn(sn), fg(sg), fs(ss);
  for (const Eigen::Vector3d& rxEnu : {Eigen::Vector3d(3.0, 0.0, 1.5), Eigen::Vector3d(-6.0, 20.0, 1.5)}) {
    SCOPED_TRACE(rxEnu.transpose());
    const Eigen::Vector3d rxEcef = enu.toEcef(rxEnu);
    const auto cv = refl.finder().candidates(planes.toLocal(rxEcef));
    const auto cn = fn.candidates(nominal.toLocal(rxEcef));
    const auto cg = fg.candidates(grown.toLocal(rxEcef));
    const auto cs = fs.candidates(shrunk.toLocal(rxEcef));
    int compared = 0;
    int total = 0;
    std::array<int, 4> seen{};
    for (int az = 0; az < 360; az += 10) {
      for (int el = 5; el < 90; el += 5) {
        ++total;
        const Eigen::Vector3d s = enu.directionToEcef(enuUnitVector(az, el));
        const auto local = [&](const CityMesh& m) { return m.frame.directionToEnu(s).normalized(); };
        const PathVerdict vn = fn.classify(cn, local(nominal)).verdict;
        if (fg.classify(cg, local(grown)).verdict != vn || fs.classify(cs, local(shrunk)).verdict != vn) continue;
        ++compared;
        ++seen[static_cast<std::size_t>(vn)];
        const PathVerdict vv = refl.finder().classify(cv, local(planes)).verdict;
        EXPECT_EQ(pathVerdictName(vv), std::string(pathVerdictName(vn))) << "az " << az << " el " << el;
      }
    }
    EXPECT_GE(compared, total * 3 / 4); // the margin leaves most of the sky
    for (std::size_t v = 0; v < 4; ++v)
      EXPECT_GT(seen[v], 0) << pathVerdictName(static_cast<PathVerdict>(v)) << " never compared";
  }
}

// applyReflections with integrity: the reflected satellites are excluded, the voxel-blocked ones
// stay blocked, and the facet is named as a voxel plane.
TEST(WallPlanes, IntegrityExcludesReflectedSatellites) {
  const Canyon& c = canyon();
  const VoxelRaycaster caster(c.map);
  const WallPlaneReflections refl(c.map, caster);
  const Eigen::Vector3d rx = c.scene.enu.toEcef({3.0, 0.0, 1.5});
  const EnuFrame rxFrame(ecefToGeodetic(rx));
  std::vector<SatelliteView> views;
  for (const auto& [az, el] : {std::pair{270.0, 20.0}, std::pair{270.0, 60.0}, std::pair{0.0, 80.0}}) {
    SatelliteView v;
    v.sat.system = 'G';
    v.sat.prn = static_cast<int>(views.size()) + 1;
    v.apparentEcef = rx + 2.0e7 * rxFrame.directionToEcef(enuUnitVector(az, el));
    v.ecefAtT = v.apparentEcef;
    v.look = lookAngles(rxFrame, v.apparentEcef);
    views.push_back(v);
  }
  const auto model = makeSignalModel("binary");
  auto rays = castSatelliteRays(caster, *model, rx, views);
  const auto sats = applyReflections(rays, refl.finder(), nullptr, rx, true, *model);
  ASSERT_EQ(sats.size(), 3u);
  EXPECT_EQ(blockedBy(rays[0], sats[0]), "building");
  EXPECT_EQ(sats[1].path.verdict, PathVerdict::LosMultipath);
  EXPECT_FALSE(rays[1].signal.usable);
  EXPECT_TRUE(sats[1].excluded);
  EXPECT_EQ(facetLabel(refl.planes(), sats[1].path.facet).rfind("plane:", 0), 0u);
  EXPECT_TRUE(rays[2].signal.usable);
  const std::string csv = formatMeshRaysCsv(rays, sats, *model, refl.planes(), ecefToGeodetic(rx));
  EXPECT_NE(csv.find(",LOS+multipath,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",plane:"), std::string::npos) << csv;
}

// Real data: autzen_class.las (Oregon; airborne, classified buildings) at 1 m. Airborne lidar
// samples roofs, hardly any wall: the building layer is a sheet whose edges give a few planes; filled
// to the ground (solidBuildings, --wall-fill) every roof edge is a wall and many more planes are
// found. Independent check of where they lie: at the middle of each plane's rectangles, the solid
// buildings have an occupied voxel within 1.5 voxels behind the plane (a slanted wall's staircase
// reaches that deep) and none 2 voxels in front, for most (>= 75 %) rectangles. Measured: 80 % of
// the rectangles of planes of at least 10 m^2 (the default minimum), 48 % of smaller ones (dormers,
// steps between roofs, trees classified as buildings), which is why the default minimum is 10 m^2.
TEST(WallPlanes, AutzenRoofEdgesBecomeWalls) {
  GNSSRAY_REQUIRE_SHARED("lidar/autzen_class.las");
  BuildOptions bo;
  bo.voxelSizeM = 1.0;
  bo.threads = 1;
  const auto built =
      buildMap({openLidarSource(test::sharedData() / "lidar/autzen_class.las", SourceRole::Classified, {})}, bo);
  WallPlaneStats sheet;
  const CityMesh roofsOnly = fitWallPlanes(built.map, {}, &sheet);
  const VoxelMap solid = solidBuildings(built.map);
  EXPECT_GT(solid.voxelCount(Layer::Building), 2 * built.map.voxelCount(Layer::Building));
  WallPlaneStats stats;
  const CityMesh planes = fitWallPlanes(solid, {}, &stats);
  std::cout << "autzen at 1 m: " << sheet.buildingVoxels << " building voxels give " << sheet.planes
            << " planes; filled to the ground " << stats.buildingVoxels << " voxels, " << stats.exposedFaces
            << " faces, " << stats.wallFaces << " wall faces, " << stats.planes << " planes\n";
  EXPECT_GE(planes.facets.size(), 50u);
  EXPECT_GT(planes.facets.size(), 4 * roofsOnly.facets.size());
  const VoxelLayer& layer = solid.layer(Layer::Building);
  const double s = solid.frame.voxelSizeM;
  std::size_t onBoundary = 0;
  std::size_t samples = 0;
  for (const auto& f : planes.facets) {
    const Eigen::Vector3d n = planes.frame.directionToEcef(f.normal);
    for (std::uint32_t t = f.firstTriangle; t < f.firstTriangle + f.triangleCount; t += 2) {
      const auto& tri = planes.triangles[t];
      const Eigen::Vector3d mid =
          planes.toEcef(0.5 * (planes.vertices[tri[0]].cast<double>() + planes.vertices[tri[2]].cast<double>()));
      bool behind = false;
      for (double d : {0.25, 0.5, 0.75, 1.0, 1.25, 1.5})
        behind = behind || layer.occupied(solid.frame.indexOf(mid - d * s * n));
      const bool front = layer.occupied(solid.frame.indexOf(mid + 2.0 * s * n));
      ++samples;
      onBoundary += behind && !front ? 1 : 0;
    }
  }
  EXPECT_GE(onBoundary * 4, samples * 3) << onBoundary << " of " << samples;
}
