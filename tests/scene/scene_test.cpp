// Synthetic scenes: each generator's points against a direct membership test of its solids, the
// parameter checks, determinism, and the voxelizer's class-to-layer mapping.
#include "gnssray/core/error.hpp"
#include "gnssray/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

using namespace gnssray;

namespace {

std::vector<ScenePoint> generate(const SceneRequest& r) {
  PointCollector c;
  generateScene(r, c);
  return c.points();
}

std::size_t countClass(const std::vector<ScenePoint>& pts, std::uint8_t cls) {
  return static_cast<std::size_t>(
      std::count_if(pts.begin(), pts.end(), [&](const ScenePoint& p) { return p.classification == cls; }));
}

// Distance from a point to a segment, computed directly.
double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + s * ab - p).norm();
}

} // namespace

TEST(Scene, WallIsExactlyTheLatticeInsideItsBox) {
  SceneRequest r{"wall", {{"height", 6.0}, {"distance", 10.0}, {"width", 8.0}, {"thickness", 1.0}}};
  const auto pts = generate(r);
  // The box x in [-4, 4], y in [10, 11], z in [0, 6] holds, on the 0.25 m lattice at
  // (n + 1/2) * 0.25, 32 x 4 x 24 points.
  EXPECT_EQ(countClass(pts, kClassBuilding), 32U * 4U * 24U);
  for (const auto& p : pts) {
    if (p.classification == kClassBuilding) {
      EXPECT_LE(std::abs(p.x), 4.0);
      EXPECT_GE(p.y, 10.0);
      EXPECT_LE(p.y, 11.0);
      EXPECT_GE(p.z, 0.0);
      EXPECT_LE(p.z, 6.0);
    } else {
      EXPECT_EQ(p.classification, kClassGround);
      EXPECT_EQ(p.z, 0.0);
    }
  }
  EXPECT_GT(countClass(pts, kClassGround), 1000U);
  // Turned to face east: the same number of points, now at x in [10, 11].
  r.params["azimuth"] = 90.0;
  r.ground = false;
  const auto east = generate(r);
  ASSERT_EQ(east.size(), 32U * 4U * 24U);
  for (const auto& p : east) {
    EXPECT_GE(p.x, 10.0 - 1e-9);
    EXPECT_LE(p.x, 11.0 + 1e-9);
    EXPECT_LE(std::abs(p.y), 4.0 + 1e-9);
  }
}

TEST(Scene, CanyonShellsHoldFacadesAndRoofs) {
  SceneRequest r{"canyon", {{"length", 20.0}}};
  r.ground = false;
  const auto pts = generate(r);
  ASSERT_FALSE(pts.empty());
  double maxEast = 0.0, maxWest = 0.0;
  for (const auto& p : pts) {
    ASSERT_EQ(p.classification, kClassBuilding);
    ASSERT_GE(std::abs(p.x), 10.0); // nothing in the 20 m street
    ASSERT_LE(std::abs(p.x), 25.0);
    ASSERT_LE(std::abs(p.y), 10.0);
    // A shell 2 m thick: walls within 2 m of a side face, or the top 2 m (roof).
    const double top = p.x > 0 ? 36.0 : 14.0;
    const double ax = std::abs(p.x);
    const bool wall = ax - 10.0 <= 2.0 || 25.0 - ax <= 2.0 || 10.0 - std::abs(p.y) <= 2.0;
    ASSERT_TRUE(wall || p.z >= top - 2.0) << p.x << " " << p.y << " " << p.z;
    (p.x > 0 ? maxEast : maxWest) = std::max(p.x > 0 ? maxEast : maxWest, p.z);
  }
  EXPECT_NEAR(maxEast, 36.0, 0.25);
  EXPECT_NEAR(maxWest, 14.0, 0.25);
}

TEST(Scene, GantryPointsAreTheLatticeWithinItsBeams) {
  SceneRequest r{"gantry",
                 {{"height", 20.0},
                  {"base-ns", 30.0},
                  {"base-ew", 40.0},
                  {"top-ns", 10.0},
                  {"top-ew", 20.0},
                  {"levels", 1.0},
                  {"top-spacing", 5.0}}};
  r.ground = false;
  r.spacingM = 0.5; // a coarser lattice keeps the brute force quick
  const auto pts = generate(r);
  // The beams, rebuilt here from the facility's description.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> beams;
  const auto corner = [](int sx, int sy, double z) {
    const double f = z / 20.0;
    return Eigen::Vector3d(sx * (20.0 - 10.0 * f), sy * (15.0 - 10.0 * f), z);
  };
  const int sxs[4] = {-1, 1, 1, -1}, sys[4] = {-1, -1, 1, 1};
  for (int c = 0; c < 4; ++c) {
    beams.push_back({corner(sxs[c], sys[c], 0), corner(sxs[c], sys[c], 20)});
    for (double z : {10.0, 20.0}) {
      beams.push_back({corner(sxs[c], sys[c], z), corner(sxs[(c + 1) % 4], sys[(c + 1) % 4], z)});
    }
  }
  for (int k = 1; k < 4; ++k) {
    beams.push_back({Eigen::Vector3d(-10.0 + 5.0 * k, -5.0, 20.0), Eigen::Vector3d(-10.0 + 5.0 * k, 5.0, 20.0)});
  }
  const auto inside = [&](const Eigen::Vector3d& p) {
    for (const auto& [a, b] : beams) {
      if (segmentDistance(p, a, b) <= 0.5) {
        return true;
      }
    }
    return false;
  };
  std::set<std::tuple<long, long, long>> emitted;
  for (const auto& p : pts) {
    ASSERT_TRUE(inside({p.x, p.y, p.z})) << p.x << " " << p.y << " " << p.z;
    emitted.insert({std::lround(p.x * 2 - 0.5), std::lround(p.y * 2 - 0.5), std::lround(p.z * 2 - 0.5)});
  }
  EXPECT_EQ(emitted.size(), pts.size()); // no duplicates where beams meet
  // Every lattice point within a beam was emitted (checked by brute force over the lattice).
  std::size_t expected = 0;
  for (long iz = -2; iz < 44; ++iz) {
    for (long iy = -32; iy < 32; ++iy) {
      for (long ix = -42; ix < 42; ++ix) {
        if (inside({(ix + 0.5) * 0.5, (iy + 0.5) * 0.5, (iz + 0.5) * 0.5})) {
          ++expected;
          EXPECT_TRUE(emitted.count({ix, iy, iz})) << ix << " " << iy << " " << iz;
        }
      }
    }
  }
  EXPECT_EQ(expected, pts.size());
}

TEST(Scene, CorridorKeepsItsClearingOpen) {
  SceneRequest r{"corridor", {{"extent", 80.0}}};
  r.ground = false;
  const auto pts = generate(r);
  ASSERT_GT(pts.size(), 10000U);
  std::size_t north = 0, south = 0;
  for (const auto& p : pts) {
    ASSERT_EQ(p.classification, kClassHighVegetation);
    ASSERT_FALSE(std::abs(p.x) < 37.5 && std::abs(p.y) < 6.5) << p.x << " " << p.y;
    ASSERT_LE(p.z, 20.0);
    (p.y > 0 ? north : south) += std::abs(p.x) < 30.0;
  }
  EXPECT_GT(north, 1000U); // trees line both sides of the clearing
  EXPECT_GT(south, 1000U);
  // Reproducible from its seed; another seed moves the trees.
  EXPECT_EQ(generate(r).size(), pts.size());
  r.seed = 2;
  EXPECT_NE(generate(r).size(), pts.size());
}

TEST(Scene, SlabFillThinsTheLattice) {
  SceneRequest full{"slab", {{"extent", 10.0}, {"thickness", 2.0}}};
  full.ground = false;
  const auto all = generate(full);
  EXPECT_EQ(all.size(), 40U * 40U * 8U);
  SceneRequest thin = full;
  thin.params["fill"] = 0.25;
  const double kept = static_cast<double>(generate(thin).size()) / static_cast<double>(all.size());
  EXPECT_NEAR(kept, 0.25, 0.02); // 12800 Bernoulli(0.25) draws: 5 sigma = 0.019
}

TEST(Scene, RejectsBadRequests) {
  PointCollector c;
  EXPECT_THROW(generateScene({"castle", {}}, c), ConfigurationError);
  EXPECT_THROW(generateScene({"wall", {{"colour", 1.0}}}, c), ConfigurationError);
  EXPECT_THROW(generateScene({"wall", {{"height", -1.0}}}, c), ConfigurationError);
  EXPECT_THROW(generateScene({"slab", {{"fill", 1.5}}}, c), ConfigurationError);
  EXPECT_THROW(generateScene({"corridor", {{"crown-base", 30.0}}}, c), ConfigurationError);
  try {
    generateScene({"wall", {{"colour", 1.0}}}, c);
  } catch (const ConfigurationError& e) {
    EXPECT_NE(std::string(e.what()).find("height"), std::string::npos); // lists what is expected
  }
}

TEST(Scene, EnuFrameStrings) {
  EXPECT_EQ(enuFrameString({37.0861, -76.3799, 0.0}), "enu:37.0861,-76.3799,0");
  EXPECT_EQ(enuFrameString({-45.5, 170.25, 12.125}), "enu:-45.5,170.25,12.125");
  const Geodetic g = parseEnuFrameString("enu:37.0861,-76.3799,-33.5");
  EXPECT_DOUBLE_EQ(g.latDeg, 37.0861);
  EXPECT_DOUBLE_EQ(g.lonDeg, -76.3799);
  EXPECT_DOUBLE_EQ(g.heightM, -33.5);
  EXPECT_THROW(parseEnuFrameString("enu:95,0,0"), ConfigurationError);
  EXPECT_THROW(parseEnuFrameString("enu:1,2"), ConfigurationError);
}

TEST(Scene, VoxelizerMapsClassesToLayers) {
  const Geodetic origin = defaultSceneOrigin();
  const GridFrame frame = sceneGrid(origin, 0.5);
  SceneVoxelizer v(origin, frame);
  const std::vector<ScenePoint> pts = {{1.0, 2.0, 3.0, kClassBuilding},        {1.0, 2.0, 3.0, kClassBuilding},
                                       {-4.0, 5.0, 6.0, kClassHighVegetation}, {-4.0, 5.0, 6.0, 4},
                                       {0.0, 0.0, 0.0, kClassGround},          {7.0, 7.0, 7.0, 1}};
  v.add(pts);
  VoxelMap m;
  m.layers = v.build();
  const VoxelLayer& building = m.layer(Layer::Building);
  const VoxelLayer& foliage = m.layer(Layer::Foliage);
  EXPECT_EQ(building.voxelCount(), 1U);
  EXPECT_EQ(foliage.voxelCount(), 1U);
  // The voxel of an ENU point: its ECEF position (through the geodesy module) over the grid.
  const EnuFrame enu(origin);
  EXPECT_EQ(building.count(frame.indexOf(enu.toEcef({1.0, 2.0, 3.0}))), 2);
  EXPECT_EQ(foliage.count(frame.indexOf(enu.toEcef({-4.0, 5.0, 6.0}))), 2);
  EXPECT_EQ(frame.anchorEcef, geodeticToEcef(origin));
}

// Every listed kind has a builder and builds its own solids: the classes it emits (ground off)
// are those its summary promises, so no kind silently builds another scene.
TEST(Scene, EveryListedKindBuildsItsOwnScene) {
  const std::map<std::string, std::set<std::uint8_t>> expected = {
      {"wall", {kClassBuilding}},           {"canyon", {kClassBuilding}},
      {"slab", {kClassHighVegetation}},     {"gantry", {kClassBuilding}},
      {"corridor", {kClassHighVegetation}}, {"large", {kClassBuilding, kClassHighVegetation}}};
  std::set<std::string> listed;
  for (const SceneKind& kind : sceneKinds()) {
    listed.insert(kind.name);
    SceneRequest r{kind.name, {}};
    r.spacingM = 2.0; // coarse: this checks which solids are built, not their sampling
    r.ground = false;
    PointCollector c;
    const SceneSummary s = generateScene(r, c);
    ASSERT_GT(s.points, 0U) << kind.name;
    EXPECT_EQ(s.points, c.points().size()) << kind.name;
    std::set<std::uint8_t> classes;
    for (const auto& [cls, n] : s.perClass) {
      classes.insert(cls);
    }
    ASSERT_TRUE(expected.count(kind.name)) << "a new scene kind needs an expectation here: " << kind.name;
    EXPECT_EQ(classes, expected.at(kind.name)) << kind.name;
  }
  EXPECT_EQ(listed.size(), expected.size());
}

TEST(Scene, UnknownKindIsRefusedWithTheList) {
  SceneRequest r{"forest", {}};
  PointCollector c;
  try {
    generateScene(r, c);
    FAIL() << "an unknown scene kind was built";
  } catch (const ConfigurationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown scene kind 'forest'"), std::string::npos) << m;
    EXPECT_NE(m.find("wall, canyon, slab, gantry, corridor, large"), std::string::npos) << m;
  }
  EXPECT_TRUE(c.points().empty());
}
