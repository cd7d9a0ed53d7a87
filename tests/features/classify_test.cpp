#include "gnssray/core/error.hpp"
#include "gnssray/features/classify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace gnssray {
namespace {

// A 60 m x 60 m field (z = 0) with a 20 m x 20 m flat-roofed building 8 m high in the middle
// and five round crowns (radius 2.5 m, centre 6 m up) away from it; `truth` holds the class of
// each point by construction.
struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint8_t> truth;
  void add(const Eigen::Vector3d& p, std::uint8_t c) {
    points.push_back(p);
    truth.push_back(c);
  }
};

Scene makeScene() {
  Scene s;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const auto inBuilding = [](double x, double y) { return x > 20 && x < 40 && y > 20 && y < 40; };
  for (int n = 0; n < 60 * 60 * 20; ++n) {
    const double x = 60 * uni(rng), y = 60 * uni(rng);
    if (!inBuilding(x, y)) {
      s.add({x, y, noise(rng)}, 2);
    }
  }
  for (int n = 0; n < 20 * 20 * 20; ++n) {
    s.add({20 + 20 * uni(rng), 20 + 20 * uni(rng), 8 + noise(rng)}, 6);
  }
  for (int n = 0; n < 4 * 20 * 8 * 20; ++n) { // four walls
    const double t = 20 * uni(rng), z = 8 * uni(rng);
    const int side = n % 4;
    const Eigen::Vector3d p = side == 0   ? Eigen::Vector3d(20 + t, 20, z)
                              : side == 1 ? Eigen::Vector3d(20 + t, 40, z)
                              : side == 2 ? Eigen::Vector3d(20, 20 + t, z)
                                          : Eigen::Vector3d(40, 20 + t, z);
    s.add(p + Eigen::Vector3d(noise(rng), noise(rng), 0), 6);
  }
  const Eigen::Vector3d crowns[] = {{8, 8, 6}, {8, 50, 6}, {50, 8, 6}, {50, 50, 6}, {10, 30, 6}};
  for (const auto& c : crowns) {
    int placed = 0;
    while (placed < 4000) {
      const Eigen::Vector3d d(5 * uni(rng) - 2.5, 5 * uni(rng) - 2.5, 5 * uni(rng) - 2.5);
      if (d.norm() <= 2.5) {
        s.add(c + d, 5);
        ++placed;
      }
    }
  }
  return s;
}

double share(const Scene& s, const std::vector<std::uint8_t>& got, std::uint8_t truth, std::uint8_t want) {
  std::size_t all = 0, hit = 0;
  for (std::size_t n = 0; n < got.size(); ++n) {
    if (s.truth[n] == truth) {
      ++all;
      hit += got[n] == want ? 1 : 0;
    }
  }
  return static_cast<double>(hit) / static_cast<double>(all);
}

TEST(Classify, GroundRoofWallsAndCrownsOfAKnownScene) {
  const Scene s = makeScene();
  const Classification c = classifyCloud(s.points);
  // Thresholds: the synthetic geometry is clean, so nearly every point must be right; edges
  // account for the few percent allowed: the wall foot within groundNearM (0.2 m of 8 m, 1.5 %
  // of the building points) is ground, the roof's rim and corners (u above buildingMaxU, ~3 %)
  // go with the crowns.
  EXPECT_GT(share(s, c.classes, 2, 2), 0.97);
  EXPECT_GT(share(s, c.classes, 6, 6), 0.93);
  EXPECT_GT(share(s, c.classes, 5, 5), 0.90);
  // The flat roof is not ground; only the wall foot within groundNearM is.
  EXPECT_LT(share(s, c.classes, 6, 2), 0.02);
  const VoxelAgreement a = voxelAgreement(s.points, s.truth, c.classes, 0.5);
  EXPECT_GT(a.ground.f1, 0.97);
  EXPECT_GT(a.building.f1, 0.95);
  EXPECT_GT(a.vegetation.f1, 0.90);
  // Heights above the terrain: the roof stands 8 m above it. The terrain under the building is
  // carried in from the cells along its walls, whose lowest points with features lie up to
  // ~0.2 m up the wall (the wall foot's points are outliers by d_nn): 0.3 m.
  std::size_t roof = 0;
  for (std::size_t n = 0; n < s.points.size(); ++n) {
    if (s.truth[n] == 6 && s.points[n].z() > 7.9) {
      EXPECT_NEAR(c.heightAboveGroundM[n], 8.0, 0.3);
      ++roof;
    }
  }
  EXPECT_GT(roof, 7000U);
}

TEST(Classify, RegionGrowingKeepsARoofWiderThanEveryWindowOffTheGround) {
  // With windows of 8 m the morphological filter flags only the 20 m roof's rim; the region grown
  // from the roof's own lowest cells is bounded by drops at the eaves and is dropped as raised.
  const Scene s = makeScene();
  ClassifyOptions o;
  o.maxWindowM = 8.0;
  const Classification c = classifyCloud(s.points, o);
  std::size_t roof = 0, roofGround = 0;
  for (std::size_t n = 0; n < s.points.size(); ++n) {
    if (s.truth[n] == 6 && s.points[n].z() > 7.9) {
      ++roof;
      roofGround += c.classes[n] == 2 ? 1 : 0;
    }
  }
  EXPECT_GT(roof, 7000U);
  EXPECT_EQ(roofGround, 0U);
}

TEST(Classify, ATerraceAboveARiverStaysGround) {
  // A 120 m x 100 m plateau at 5 m, a 45 deg bank (steeper than any ground normal) down to a
  // 30 m strip of flood plain at 0 m along its north side, and crowns on the plateau: like
  // autzen_class.las, whose terrace above the Willamette drops only toward the river. Every drop
  // of the plateau's region faces north, so it is terrain and not a raised roof: its points are
  // ground (all but the bank's rim, which the morphological filter may flag: 95 %).
  Scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int n = 0; n < 120 * 135 * 4; ++n) {
    const double x = 120 * uni(rng), y = 135 * uni(rng);
    const double z = y < 100 ? 5.0 : (y < 105 ? 5.0 - (y - 100) : 0.0);
    s.add({x, y, z + noise(rng)}, y < 100 ? 2 : (y < 105 ? 1 : 2));
  }
  for (const Eigen::Vector3d& c :
       {Eigen::Vector3d(20, 20, 12), Eigen::Vector3d(60, 50, 12), Eigen::Vector3d(95, 30, 12)}) {
    for (int placed = 0; placed < 3000;) {
      const Eigen::Vector3d d(6 * uni(rng) - 3, 6 * uni(rng) - 3, 6 * uni(rng) - 3);
      if (d.norm() <= 3) {
        s.add(c + d, 5);
        ++placed;
      }
    }
  }
  const Classification c = classifyCloud(s.points);
  std::size_t plateau = 0, ground = 0, building = 0;
  for (std::size_t n = 0; n < s.points.size(); ++n) {
    if (s.truth[n] == 2 && s.points[n].y() < 100) {
      ++plateau;
      ground += c.classes[n] == 2 ? 1 : 0;
      building += c.classes[n] == 6 ? 1 : 0;
    }
  }
  EXPECT_GT(plateau, 40000U);
  EXPECT_GT(static_cast<double>(ground), 0.95 * static_cast<double>(plateau));
  EXPECT_EQ(building, 0U);
  EXPECT_GT(share(s, c.classes, 5, 5), 0.90);
}

TEST(Classify, AStructureAlongTheRoofIsBuilding) {
  // The known scene with a rough strip 1 m wide and up to 0.5 m tall along the middle of the
  // roof (a ridge cap, a joint between roof sections): its points are as diffuse as a crown's
  // (u above buildingMaxU), but they lie inside the footprint and not above the roof round them
  // by more than roofMarginM, so they are building (house.laz has such strips). Crowns stay
  // vegetation.
  Scene s = makeScene();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::size_t first = s.points.size();
  for (int n = 0; n < 2000; ++n) {
    s.add({22 + 16 * uni(rng), 29.5 + uni(rng), 8 + 0.5 * uni(rng)}, 6);
  }
  const Classification c = classifyCloud(s.points);
  std::size_t strip = 0, diffuse = 0;
  for (std::size_t n = first; n < s.points.size(); ++n) {
    strip += c.classes[n] == 6 ? 1 : 0;
  }
  for (std::size_t n = first; n < s.points.size(); ++n) {
    diffuse += c.features.features[c.features.representative[n]].u > ClassifyOptions{}.buildingMaxU ? 1 : 0;
  }
  EXPECT_GT(diffuse, 1000U); // the case this is about: most of the strip is not planar
  EXPECT_GT(static_cast<double>(strip), 0.95 * 2000.0);
  EXPECT_GT(share(s, c.classes, 5, 5), 0.90);
}

TEST(Classify, GroundOnAHillsideMayLeanWithTheHill) {
  // A 40 m x 40 m hillside rising 20 deg toward +x, rippled (0.1 m, 2.5 m wavelength) so that
  // its local normals lean 20 +/- ~14 deg. Near the terrain, ground normals may lean the
  // terrain's slope plus slopeNormalMarginDeg (15 deg); with a margin of 0 only the 25 deg
  // terrain-normal cut applies, as before. Every point is ground by construction.
  Scene s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double rise = std::tan(20.0 * std::acos(-1.0) / 180.0);
  for (int n = 0; n < 40 * 40 * 10; ++n) {
    const double x = 40 * uni(rng), y = 40 * uni(rng);
    s.add({x, y, rise * x + 0.1 * std::sin(2 * std::acos(-1.0) * x / 2.5)}, 2);
  }
  // Windows of at most 8 m: the morphological filter's 2.5 m cap then stays above what the
  // rippled slope rises across a window, so the terrain follows the hill and only the lean rule
  // is tested.
  ClassifyOptions o;
  o.maxWindowM = 8.0;
  ClassifyOptions strict = o;
  strict.slopeNormalMarginDeg = 0.0;
  const double before = share(s, classifyCloud(s.points, strict).classes, 2, 2);
  const double now = share(s, classifyCloud(s.points, o).classes, 2, 2);
  // Measured (fixed seed): 0.931 with a margin of 0, 0.953 with 15 deg.
  EXPECT_GT(now - before, 0.015);
  EXPECT_GT(now, 0.945);
}

TEST(Classify, AHillRisingToTheSurveysEdgeIsGround) {
  // A plain 20 deg hillside, 40 m x 40 m, rising toward the grid's edge, with the default 40 m
  // windows. Erosion and dilation windows both cut by the edge opened the hill to the height half
  // a window inside, so its upper part stood metres above the opening and came out as building;
  // an erosion window that shrinks symmetrically at the edge opens a ramp to itself.
  Scene s;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double rise = std::tan(20.0 * std::acos(-1.0) / 180.0);
  for (int n = 0; n < 40 * 40 * 10; ++n) {
    const double x = 40 * uni(rng), y = 40 * uni(rng);
    s.add({x, y, rise * x + noise(rng)}, 2);
  }
  const Classification c = classifyCloud(s.points);
  // Measured: 0.974 ground, no building (the hill's points away from the ground are the
  // outliers by d_nn at the grid's edge, left 1); with both windows cut, 80 % building.
  EXPECT_GT(share(s, c.classes, 2, 2), 0.96);
  EXPECT_EQ(share(s, c.classes, 2, 6), 0.0);
}

TEST(VoxelAgreement, LeavesOutPointsTheSurveyWithholds) {
  // Overlap (12) and noise (7, 18) points say nothing of what a point is: a voxel holding only
  // them is not compared, and in a mixed voxel they do not vote on either side.
  const std::vector<Eigen::Vector3d> pts{
      {0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, {1.6, 0.5, 0.5}, {1.7, 0.5, 0.5}, {2.5, 0.5, 0.5}};
  const std::vector<std::uint8_t> truth{12, 6, 12, 12, 18};
  const std::vector<std::uint8_t> pred{2, 6, 2, 2, 6};
  const VoxelAgreement a = voxelAgreement(pts, truth, pred, 1.0);
  EXPECT_EQ(a.voxels, 1U);
  EXPECT_EQ(a.ground.predictedVoxels, 0U);
  EXPECT_DOUBLE_EQ(a.building.f1, 1.0);
  EXPECT_TRUE(withheldClass(7) && withheldClass(12) && withheldClass(18));
  EXPECT_FALSE(withheldClass(1) || withheldClass(2) || withheldClass(17));
}

TEST(VoxelAgreement, CountsVoxelsByMajority) {
  // Three voxels of 1 m: truth ground/building/vegetation; prediction ground/ground/vegetation.
  const std::vector<Eigen::Vector3d> pts{{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, {1.6, 0.5, 0.5}, {2.5, 0.5, 0.5}};
  const std::vector<std::uint8_t> truth{2, 6, 6, 4};
  const std::vector<std::uint8_t> pred{2, 2, 6, 5}; // voxel 2: a tie, resolved to the lower group (ground)
  const VoxelAgreement a = voxelAgreement(pts, truth, pred, 1.0);
  EXPECT_EQ(a.voxels, 3U);
  EXPECT_EQ(a.ground.truthVoxels, 1U);
  EXPECT_EQ(a.ground.predictedVoxels, 2U);
  EXPECT_DOUBLE_EQ(a.ground.f1, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.building.f1, 0.0);
  EXPECT_DOUBLE_EQ(a.vegetation.f1, 1.0);
  EXPECT_THROW(voxelAgreement(pts, truth, std::vector<std::uint8_t>{2}, 1.0), ConfigurationError);
}

} // namespace
} // namespace gnssray
