// buildSurveyMap: a survey's files to a map ready for every model. The truth is closed form (the
// delta of points on a plane is -1, Dandurand et al.'s definition with l1 = 0 and l2 = l3) and
// buildMap itself on the same sources (the survey without reclassification is buildMap).
#include "gnssray/scene/las_writer.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/survey/survey.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace gnssray;

namespace {

// A 12 m x 12 m wall 10 m north, one or two sheets of points (10 cm thick), on flat ground, points every 0.1 m, as LAS
// in the scene's ENU frame.
std::filesystem::path writeWall(const std::filesystem::path& dir) {
  SceneRequest req;
  req.kind = "wall";
  req.params = {{"height", 12.0}, {"width", 12.0}, {"distance", 10.0}, {"thickness", 0.1}};
  req.spacingM = 0.1;
  LasWriterOptions lo;
  lo.enuOrigin = defaultSceneOrigin();
  const auto path = dir / "wall.las";
  LasWriter w(path, lo);
  generateScene(req, w);
  w.finish();
  return path;
}

SurveyOptions quiet() {
  SurveyOptions o;
  o.build.threads = 1;
  o.crs.crsOverride = enuFrameString(defaultSceneOrigin());
  return o;
}

} // namespace

TEST(Survey, WithoutReclassificationItIsBuildMap) {
  const test::TempDir tmp;
  const auto las = writeWall(tmp.path());
  SurveyOptions o = quiet();
  const SurveyMap s = buildSurveyMap({{las, SourceRole::Classified}}, o);
  const BuildResult b = buildMap({openLidarSource(las, SourceRole::Classified, o.crs)}, o.build);
  ASSERT_EQ(s.build.map.layers.size(), b.map.layers.size());
  for (std::size_t l = 0; l < b.map.layers.size(); ++l) {
    EXPECT_EQ(s.build.map.layers[l].voxels.voxelCount(), b.map.layers[l].voxels.voxelCount());
    EXPECT_TRUE(s.build.map.layers[l].channels.empty()); // no classification, no delta
  }
  EXPECT_TRUE(s.notes.empty());
}

TEST(Survey, ReclassifiedWallCarriesPlanarDeltas) {
  // The scene's points are classified already (wall 6, ground 2): Unlabelled keeps their classes,
  // so the wall stays in the building layer, and says so; the features are computed for every
  // point, and each voxel gets the median delta of its points.
  const test::TempDir tmp;
  const auto las = writeWall(tmp.path());
  SurveyOptions o = quiet();
  o.reclassify = Reclassify::Unlabelled;
  const SurveyMap s = buildSurveyMap({{las, SourceRole::Classified}}, o);
  ASSERT_EQ(s.notes.size(), 1U);
  EXPECT_NE(s.notes[0].find("already have classes other than 0/1; they are kept"), std::string::npos);
  const MapLayer* building = s.build.map.find("building");
  ASSERT_NE(building, nullptr);
  ASSERT_GT(building->voxels.voxelCount(), 100U);
  const VoxelChannel* delta = building->channel("delta");
  ASSERT_NE(delta, nullptr);
  const auto values = delta->values<float>();
  ASSERT_EQ(values.size(), building->voxels.voxelCount());
  std::vector<float> finite;
  for (const float v : values) {
    if (std::isfinite(v)) {
      EXPECT_GE(v, -1.0F - 1e-5F);
      EXPECT_LE(v, 1.0F + 1e-5F);
      finite.push_back(v);
    }
  }
  ASSERT_GT(finite.size(), values.size() / 2);
  std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
  // A plane: l1 = 0, l2 = l3 for a square neighbourhood, so delta = u - s = -1; the wall's
  // edges and the ground along its foot keep the median within 0.1 of it.
  EXPECT_LT(finite[finite.size() / 2], -0.9F);
  // Every layer has the channel, one value per voxel.
  for (const auto& layer : s.build.map.layers) {
    ASSERT_NE(layer.channel("delta"), nullptr) << layer.name;
    EXPECT_EQ(layer.channel("delta")->values<float>().size(), layer.voxels.voxelCount());
  }
}
