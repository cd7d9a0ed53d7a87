// The classifier against the survey's own classes on real files (labels never seen by it).
// Thresholds sit a little under the figures measured when the defaults were set
// (docs/classify.md), so a change that loses accuracy fails here.
#include "gnssray/features/classify.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "support/sanitized.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

namespace gnssray {
namespace {

std::vector<std::uint8_t> truthOf(const ClassifiedFiles& f) {
  std::vector<std::uint8_t> truth;
  for (const auto& p : f.points) {
    truth.push_back(p.classification);
  }
  return truth;
}

VoxelAgreement agreementOf(const ClassifiedFiles& f) {
  const std::vector<std::uint8_t> truth = truthOf(f);
  // These surveys label no low or medium vegetation (their class 1 holds it): compare 3 and 4 as 1.
  std::vector<std::uint8_t> predicted = f.result.classes;
  std::replace_if(
      predicted.begin(), predicted.end(), [](std::uint8_t c) { return c == 3 || c == 4; }, std::uint8_t{1});
  return voxelAgreement(f.enu, truth, predicted, 0.5);
}

TEST(ClassifyRealFiles, HouseAgreesWithTheSurvey) {
  GNSSRAY_REQUIRE_SHARED("lidar/house.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "built without LAZ";
  }
  const ClassifiedFiles f = classifyFiles({test::sharedData() / "lidar/house.laz"}, {});
  const VoxelAgreement a = agreementOf(f);
  // Measured 0.933, 0.971, 0.989 (0.873, 0.827, 0.980 before the rules of 2026-12-15; ground
  // 0.896 without the second look near the ground found, 0.916 with a tolerance that did not
  // grow with the slope; building 0.976 before the roof rim).
  EXPECT_GT(a.ground.f1, 0.925);
  EXPECT_GT(a.building.f1, 0.96);
  EXPECT_GT(a.vegetation.f1, 0.98);
}

TEST(ClassifyRealFiles, ZurichAgreesWithTheSurvey) {
  // zurich.laz carries no CRS (Swiss LV03) and puts 172,798 of its 656,837 points in class 12
  // (overlap), which voxelAgreement leaves out. It labels classes 3 and 4 itself, so predictions
  // are compared as they are.
  GNSSRAY_REQUIRE_SHARED("lidar/zurich.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "built without LAZ";
  }
  if (test::kSanitized) {
    GTEST_SKIP() << "zurich's F1 is checked in the Release build (support/sanitized.hpp)";
  }
  CrsOptions crs;
  crs.crsOverride = "EPSG:21781";
  const ClassifiedFiles f = classifyFiles({test::sharedData() / "lidar/zurich.laz"}, crs);
  const VoxelAgreement a = voxelAgreement(f.enu, truthOf(f), f.result.classes, 0.5);
  // Measured 0.950, 0.927, 0.936 (0.951, 0.933 and 0.941 before the roof rim and the sloped
  // tolerance).
  EXPECT_GT(a.ground.f1, 0.945);
  EXPECT_GT(a.building.f1, 0.91);
  EXPECT_GT(a.vegetation.f1, 0.925);
}

TEST(ClassifyRealFiles, FusaAgreesWithTheSurvey) {
  GNSSRAY_REQUIRE_SHARED("lidar/fusa.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "built without LAZ";
  }
  if (test::kSanitized) {
    // The F1 figures are the Release build's to check; house.laz (below) takes the same code paths
    // under the sanitizers in a fifth of the time.
    GTEST_SKIP() << "fusa's F1 is checked in the Release build (support/sanitized.hpp)";
  }
  const ClassifiedFiles f = classifyFiles({test::sharedData() / "lidar/fusa.laz"}, {});
  const VoxelAgreement a = agreementOf(f);
  // Measured 0.979, 0.921, 0.927.
  EXPECT_GT(a.ground.f1, 0.97);
  EXPECT_GT(a.building.f1, 0.90);
  EXPECT_GT(a.vegetation.f1, 0.90);
  EXPECT_EQ(f.alreadyClassified, 260020U); // classes other than 0/1 in the file (not used)
}

TEST(ClassifyRealFiles, LasWithSeveralAgreesWithTheSurvey) {
  // 697,721 points at about 5 per m2, Lambert-93; only 328 building voxels, whose roof rims carry
  // most of the building score (docs/classify.md).
  GNSSRAY_REQUIRE_SHARED("lidar/las_with_several_extra_byte_bloc.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "built without LAZ";
  }
  if (test::kSanitized) {
    GTEST_SKIP() << "las_with_several's F1 is checked in the Release build (support/sanitized.hpp)";
  }
  const ClassifiedFiles f = classifyFiles({test::sharedData() / "lidar/las_with_several_extra_byte_bloc.laz"}, {});
  const VoxelAgreement a = voxelAgreement(f.enu, truthOf(f), f.result.classes, 0.5); // it labels 3 and 4 itself
  // Measured 0.998, 0.910, 0.948 (building 0.851 before the roof rim).
  EXPECT_GT(a.ground.f1, 0.99);
  EXPECT_GT(a.building.f1, 0.90);
  EXPECT_GT(a.vegetation.f1, 0.94);
}

} // namespace
} // namespace gnssray

namespace gnssray {
namespace {

// The grid search against the earlier nanoflann kd-tree search on real surveys: every feature
// bit-identical and every class the same (both are exact with one tie rule, knn.hpp).
void expectSearchesAgree(const char* file) {
  GNSSRAY_REQUIRE_SHARED(file);
  if (!lazSupported()) {
    GTEST_SKIP() << "built without LAZ";
  }
  ClassifyOptions grid, tree;
  grid.features.search = NeighbourSearch::Grid;
  tree.features.search = NeighbourSearch::KdTree;
  const ClassifiedFiles a = classifyFiles({test::sharedData() / file}, {}, grid);
  const Classification b = classifyCloud(a.enu, tree);
  const auto& fa = a.result.features.features;
  const auto& fb = b.features.features;
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t n = 0; n < fa.size(); ++n) {
    ASSERT_EQ(std::memcmp(&fa[n].l1, &fb[n].l1, sizeof(float) * 10), 0) << file << " point " << n;
    ASSERT_EQ(fa[n].normal, fb[n].normal) << file << " point " << n;
    ASSERT_EQ(fa[n].offsetM, fb[n].offsetM) << file << " point " << n;
    ASSERT_EQ(fa[n].valid, fb[n].valid) << file << " point " << n;
  }
  EXPECT_EQ(a.result.classes, b.classes);
}

TEST(ClassifyRealFiles, GridSearchEqualsKdTreeOnHouse) { expectSearchesAgree("lidar/house.laz"); }
TEST(ClassifyRealFiles, GridSearchEqualsKdTreeOnFusa) {
  if (test::kSanitized) {
    GTEST_SKIP() << "under the sanitizers house.laz takes the same paths; fusa.laz (277,573 points) runs in Release";
  }
  expectSearchesAgree("lidar/fusa.laz");
}

} // namespace
} // namespace gnssray
