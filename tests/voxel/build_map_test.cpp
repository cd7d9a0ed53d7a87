// buildMap against brute force: voxel indices by the floor rule, class routing, two-file mode,
// voxel sizes, threads, memory refusal and errors.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/build_map.hpp"
#include "voxel/synthetic_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

using namespace gnssray;
using gnssray::test::point;
using gnssray::test::vectorSource;

namespace {

// An anchor with few significant bits, so anchor + 0.5 etc. are exact in double precision.
const Eigen::Vector3d kAnchor(4283000.0, 647000.5, 4670000.0);

std::map<VoxelIndex, std::uint32_t> voxelsOf(const VoxelLayer& layer) {
  std::map<VoxelIndex, std::uint32_t> out;
  layer.forEach([&](const VoxelIndex& v, std::uint16_t c) { out[v] = c; });
  return out;
}

// Points in a local ENU box about a Zurich-like origin, with classes drawn from `classes`.
std::vector<LidarPoint> enuCloud(std::size_t n, double sizeM, const std::vector<std::uint8_t>& classes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, sizeM);
  std::uniform_int_distribution<std::size_t> pick(0, classes.size() - 1);
  std::vector<LidarPoint> pts;
  for (std::size_t k = 0; k < n; ++k) {
    pts.push_back(point(u(rng), u(rng), u(rng) * 0.3, classes[pick(rng)]));
  }
  return pts;
}

const EnuFrame kEnu(Geodetic{47.3769, 8.5417, 450.0});
Eigen::Vector3d enuToEcef(const LidarPoint& p) { return kEnu.toEcef({p.x, p.y, p.z}); }

BuildOptions noCheck() {
  BuildOptions o;
  o.maxMemoryBytes = std::uint64_t{1} << 40;
  return o;
}

} // namespace

TEST(BuildMap, FloorRuleOnAndBesideVoxelBoundaries) {
  // Voxel (i, j, k) is [i, i+1) * size from the anchor: a point exactly on a face belongs to the
  // voxel above it; a point a micrometre below belongs to the voxel below.
  const double s = 0.5;
  struct Case {
    Eigen::Vector3d offset;
    VoxelIndex want;
  };
  const std::vector<Case> cases{
      {{0.0, 0.0, 0.0}, {0, 0, 0}},        {{0.5, 0.0, 0.0}, {1, 0, 0}},
      {{0.5 - 1e-6, 0.0, 0.0}, {0, 0, 0}}, {{-1e-6, 0.0, 0.0}, {-1, 0, 0}},
      {{0.0, -0.5, 0.0}, {0, -1, 0}},      {{0.0, -0.5 - 1e-6, 0.0}, {0, -2, 0}},
      {{0.25, 0.25, 1.0}, {0, 0, 2}},      {{0.0, 0.0, 1.0 - 1e-6}, {0, 0, 1}},
      {{-4.0, 3.75, -0.25}, {-8, 7, -1}},  {{3.999999, -4.000001, 4.0}, {7, -9, 8}},
  };
  std::vector<LidarPoint> pts;
  std::map<VoxelIndex, std::uint32_t> want;
  for (const auto& c : cases) {
    const Eigen::Vector3d p = kAnchor + c.offset;
    pts.push_back(point(p.x(), p.y(), p.z(), 6));
    ++want[c.want];
  }
  BuildOptions o = noCheck();
  o.voxelSizeM = s;
  o.anchorEcef = kAnchor;
  const auto r = buildMap({vectorSource("boundaries", pts)}, o);
  EXPECT_EQ(r.map.frame.anchorEcef, kAnchor);
  EXPECT_EQ(voxelsOf(r.map.layer(Layer::Building)), want);
  EXPECT_TRUE(r.map.layer(Layer::Foliage).empty());
  // And GridFrame::indexOf gives the same voxel for each point.
  for (const auto& c : cases) {
    EXPECT_EQ(r.map.frame.indexOf(kAnchor + c.offset), c.want);
  }
}

TEST(BuildMap, ClassesGoToTheirLayers) {
  std::vector<LidarPoint> pts;
  std::array<std::uint64_t, 256> perClass{};
  for (int c = 0; c < 20; ++c) {
    for (int k = 0; k <= c; ++k) { // class c has c + 1 points, at distinct places
      const Eigen::Vector3d p = kAnchor + Eigen::Vector3d(c * 2.0, k * 2.0, 0.1);
      pts.push_back(point(p.x(), p.y(), p.z(), static_cast<std::uint8_t>(c)));
      ++perClass[static_cast<std::size_t>(c)];
    }
  }
  BuildOptions o = noCheck();
  o.anchorEcef = kAnchor;
  const auto r = buildMap({vectorSource("classes", pts)}, o);
  const auto& s = r.summary;
  EXPECT_EQ(s.pointsRead, pts.size());
  EXPECT_EQ(s.pointsPerClass, perClass);
  EXPECT_EQ(s.pointsPerLayer[0], 7U);           // class 6
  EXPECT_EQ(s.pointsPerLayer[1], 4U + 5U + 6U); // classes 3, 4, 5
  EXPECT_EQ(s.groundPoints, 3U);                // class 2
  EXPECT_EQ(s.ignoredPoints, pts.size() - 7 - 15 - 3);
  // Voxel x index = 4 * class (2 m apart at 0.5 m): each layer holds only its classes.
  for (const auto& [v, n] : voxelsOf(r.map.layer(Layer::Building))) {
    EXPECT_EQ(v.i, 4 * 6);
  }
  for (const auto& [v, n] : voxelsOf(r.map.layer(Layer::Foliage))) {
    EXPECT_TRUE(v.i == 12 || v.i == 16 || v.i == 20) << v.i;
  }
  EXPECT_EQ(r.map.layer(Layer::Building).voxelCount(), 7U);
  EXPECT_EQ(r.map.layer(Layer::Foliage).voxelCount(), 15U);
  EXPECT_EQ(r.map.terrain.measuredCount(), 3U); // three ground points 2 m apart
  EXPECT_EQ(r.map.provenance.classMap, "building=6 foliage=3-5 ground=2");

  o.classMap = ClassMap::parse("building=6,17 foliage=3-5 ground=2");
  const auto r2 = buildMap({vectorSource("classes", pts)}, o);
  EXPECT_EQ(r2.summary.pointsPerLayer[0], 7U + 18U);
  EXPECT_EQ(r2.map.layer(Layer::Building).voxelCount(), 25U);
}

TEST(BuildMap, TwoFileModeIgnoresClassesExceptGround) {
  // A building file and a foliage file, as the NASA survey was delivered: every point goes to
  // its file's layer whatever its class, except ground-class points, which feed the terrain.
  std::vector<LidarPoint> building, foliage;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector3d p = kAnchor + Eigen::Vector3d(k, 0.2, 0.2);
    building.push_back(point(p.x(), p.y(), p.z(), static_cast<std::uint8_t>(k % 3 == 0 ? 1 : (k % 3 == 1 ? 5 : 2))));
    const Eigen::Vector3d q = kAnchor + Eigen::Vector3d(k, 10.2, 0.2);
    foliage.push_back(point(q.x(), q.y(), q.z(), static_cast<std::uint8_t>(k % 2 == 0 ? 6 : 0)));
  }
  BuildOptions o = noCheck();
  o.anchorEcef = kAnchor;
  const auto r = buildMap({vectorSource("b.las", building, test::identityEcef, SourceRole::Building),
                           vectorSource("f.las", foliage, test::identityEcef, SourceRole::Foliage)},
                          o);
  // k % 3 == 2 (k = 2, 5, 8) are class 2 in the building file.
  EXPECT_EQ(r.summary.groundPoints, 3U);
  EXPECT_EQ(r.summary.pointsPerLayer[0], 7U);
  EXPECT_EQ(r.summary.pointsPerLayer[1], 10U);
  for (const auto& [v, n] : voxelsOf(r.map.layer(Layer::Building))) {
    EXPECT_EQ(v.j, 0);
    EXPECT_NE((v.i / 2) % 3, 2); // point k is in voxel i = 2k
  }
  for (const auto& [v, n] : voxelsOf(r.map.layer(Layer::Foliage))) {
    EXPECT_EQ(v.j, 20);
  }
  ASSERT_EQ(r.map.provenance.sources.size(), 2U);
  EXPECT_EQ(r.map.provenance.sources[0].role, "building");
  EXPECT_EQ(r.map.provenance.sources[1].role, "foliage");
  EXPECT_EQ(r.map.provenance.sources[1].pointsRead, 10U);
}

TEST(BuildMap, VoxelSizesMatchBruteForce) {
  const auto pts = enuCloud(20000, 30.0, {3, 4, 5, 6, 6, 2, 1}, 11);
  for (const double s : {0.1, 0.25, 0.5, 1.0, 2.0}) {
    BuildOptions o = noCheck();
    o.voxelSizeM = s;
    o.chunkPoints = 997; // many chunks across threads
    o.stagingKeys = 501; // many flushes
    o.threads = 2;
    const auto r = buildMap({vectorSource("cloud", pts, enuToEcef, SourceRole::Classified, true)}, o);
    const Eigen::Vector3d a = r.map.frame.anchorEcef;
    // The anchor is snapped to multiples of the voxel size on each ECEF axis.
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_NEAR(a[ax] / s, std::round(a[ax] / s), 1e-6) << s;
    }
    std::array<std::map<VoxelIndex, std::uint32_t>, 2> truth;
    for (const auto& p : pts) {
      const ClassTarget t = ClassMap::asprsDefault().target(p.classification);
      if (t != ClassTarget::Building && t != ClassTarget::Foliage) {
        continue;
      }
      const Eigen::Vector3d g = (enuToEcef(p) - a) / s;
      const VoxelIndex v{static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())),
                         static_cast<int>(std::floor(g.z()))};
      ++truth[t == ClassTarget::Building ? 0 : 1][v];
    }
    EXPECT_EQ(voxelsOf(r.map.layer(Layer::Building)), truth[0]) << s;
    EXPECT_EQ(voxelsOf(r.map.layer(Layer::Foliage)), truth[1]) << s;
    EXPECT_EQ(r.summary.voxelsPerLayer[0], truth[0].size());
    // The anchor is the lower centre: within a voxel of the box's lowest corner height, and
    // within a voxel horizontally of the box centre.
    const Geodetic ag = ecefToGeodetic(a);
    const Eigen::Vector3d ae = kEnu.toEnu(a);
    EXPECT_NEAR(ae.x(), 15.0, 1.0 + s) << s;
    EXPECT_NEAR(ae.y(), 15.0, 1.0 + s) << s;
    EXPECT_LT(ag.heightM, kEnu.originGeodetic().heightM + s);
    EXPECT_GT(ag.heightM, kEnu.originGeodetic().heightM - s - 0.1);
  }
}

TEST(BuildMap, ResultDoesNotDependOnThreadsOrChunks) {
  const auto pts = enuCloud(30000, 40.0, {2, 3, 5, 6}, 5);
  std::vector<BuildResult> runs;
  for (const auto& [threads, chunk] : std::vector<std::pair<unsigned, std::size_t>>{{1, 1 << 16}, {2, 333}, {4, 1}}) {
    BuildOptions o = noCheck();
    o.threads = threads;
    o.chunkPoints = chunk;
    o.stagingKeys = 1000;
    runs.push_back(buildMap({vectorSource("cloud", pts, enuToEcef, SourceRole::Classified, true)}, o));
  }
  for (std::size_t n = 1; n < runs.size(); ++n) {
    ASSERT_EQ(runs[0].map.layers.size(), runs[n].map.layers.size());
    for (std::size_t l = 0; l < runs[0].map.layers.size(); ++l) {
      const auto& a = runs[0].map.layers[l].voxels;
      const auto& b = runs[n].map.layers[l].voxels;
      ASSERT_EQ(a.bricks().size(), b.bricks().size());
      EXPECT_EQ(0, std::memcmp(a.bricks().data(), b.bricks().data(), a.bricks().size_bytes()));
      EXPECT_TRUE(std::equal(a.counts().begin(), a.counts().end(), b.counts().begin(), b.counts().end()));
    }
    const auto& ta = runs[0].map.terrain;
    const auto& tb = runs[n].map.terrain;
    ASSERT_EQ(ta.cellCount(), tb.cellCount());
    for (std::uint32_t r = 0; r < ta.rows(); ++r) {
      for (std::uint32_t c = 0; c < ta.columns(); ++c) {
        EXPECT_EQ(ta.cellHeight(c, r), tb.cellHeight(c, r));
      }
    }
    EXPECT_EQ(runs[0].summary.pointsPerClass, runs[n].summary.pointsPerClass);
  }
}

TEST(BuildMap, SummaryExtentAndProgress) {
  const auto pts = enuCloud(5000, 20.0, {2, 4, 6, 7}, 9);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> calls;
  BuildOptions o = noCheck();
  o.chunkPoints = 1000;
  o.progress = [&](std::uint64_t done, std::uint64_t total) { calls.emplace_back(done, total); };
  const auto r = buildMap({vectorSource("cloud", pts, enuToEcef)}, o);
  // Brute force extent of the kept points (class 7 noise is not kept).
  GeodeticBox truth{90, 180, 1e9, -90, -180, -1e9};
  for (const auto& p : pts) {
    if (p.classification == 7) {
      continue;
    }
    const Geodetic g = ecefToGeodetic(enuToEcef(p));
    truth.minLatDeg = std::min(truth.minLatDeg, g.latDeg);
    truth.maxLatDeg = std::max(truth.maxLatDeg, g.latDeg);
    truth.minLonDeg = std::min(truth.minLonDeg, g.lonDeg);
    truth.maxLonDeg = std::max(truth.maxLonDeg, g.lonDeg);
    truth.minHeightM = std::min(truth.minHeightM, g.heightM);
    truth.maxHeightM = std::max(truth.maxHeightM, g.heightM);
  }
  ASSERT_TRUE(r.summary.pointExtent);
  EXPECT_EQ(r.summary.pointExtent->minLatDeg, truth.minLatDeg);
  EXPECT_EQ(r.summary.pointExtent->maxLonDeg, truth.maxLonDeg);
  EXPECT_EQ(r.summary.pointExtent->minHeightM, truth.minHeightM);
  // No header corners: the anchor came from the first chunk; still the lower centre of it.
  EXPECT_LT(ecefToGeodetic(r.map.frame.anchorEcef).heightM, truth.minHeightM + 0.5);
  ASSERT_GE(calls.size(), 5U);
  for (std::size_t n = 1; n < calls.size(); ++n) {
    EXPECT_GE(calls[n].first, calls[n - 1].first);
  }
  EXPECT_EQ(calls.back(), std::make_pair(std::uint64_t{5000}, std::uint64_t{5000}));
  EXPECT_GT(r.summary.peakRssBytes, 0U);
  EXPECT_EQ(r.map.provenance.sources.at(0).pointsRead, 5000U);
  EXPECT_FALSE(r.map.provenance.createdUtc.empty());
  // The map's own geodetic box holds the point extent (voxels are bigger than points).
  const auto box = r.map.geodeticBounds();
  ASSERT_TRUE(box);
  EXPECT_LE(box->minLatDeg, truth.minLatDeg);
  EXPECT_GE(box->maxLatDeg, truth.maxLatDeg);
  EXPECT_LE(box->minLonDeg, truth.minLonDeg);
  EXPECT_GE(box->maxLonDeg, truth.maxLonDeg);
  EXPECT_LE(box->minHeightM, truth.minHeightM);
}

TEST(BuildMap, RefusesWorkThatWouldNotFit) {
  // 50 million points announced in the header over a 2 km box: the upper bound is one voxel
  // per point (the box holds far more cells), about 20 bytes each: ~1 GB, over a 100 MB budget.
  auto src = vectorSource("big.las", enuCloud(10, 2000.0, {6}, 1), enuToEcef, SourceRole::Classified, true);
  src.pointCount = 50'000'000;
  BuildOptions o;
  o.threads = 2;
  o.maxMemoryBytes = 100ULL << 20;
  const auto est = estimateBuildMemory({src}, o, 2);
  EXPECT_EQ(est.points, 50'000'000U);
  EXPECT_EQ(est.voxelBound, 50'000'000U);
  EXPECT_GT(est.bytes, 50'000'000ULL * 20);
  try {
    buildMap({src}, o);
    FAIL() << "expected a refusal";
  } catch (const ProcessingError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("50000000 points"), std::string::npos) << msg;
    EXPECT_NE(msg.find("100.0 MiB"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--max-memory"), std::string::npos) << msg;
  }
  // A tiny box caps the bound at its cells: 10 m cube at 1 m voxels, 2 layers, 2 threads.
  auto small =
      vectorSource("small.las", {point(0, 0, 0, 6), point(10, 10, 10, 6)}, enuToEcef, SourceRole::Classified, true);
  small.pointCount = 50'000'000;
  o.voxelSizeM = 1.0;
  const auto est2 = estimateBuildMemory({small}, o, 2);
  // Box edge 10 m + a voxel diagonal (1.73 m): at most 13 cells per axis plus one.
  EXPECT_LE(est2.boxCells, 14U * 14U * 14U);
  EXPECT_GE(est2.boxCells, 11U * 11U * 11U);
  EXPECT_EQ(est2.voxelBound, 2U * 2U * est2.boxCells);
  EXPECT_NO_THROW(buildMap({small}, o));
}

TEST(BuildMap, ErrorsNameTheFileAndPoint) {
  std::vector<LidarPoint> pts{point(kAnchor.x(), kAnchor.y(), kAnchor.z(), 6),
                              point(std::nan(""), kAnchor.y(), kAnchor.z(), 6)};
  BuildOptions o = noCheck();
  o.anchorEcef = kAnchor;
  try {
    buildMap({vectorSource("nan.las", pts)}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "nan.las");
    EXPECT_EQ(e.line(), 2U);
  }
  // A point 1000 km away at 0.5 m voxels is beyond the 2^20-voxel index range.
  pts[1] = point(kAnchor.x() + 1e6, kAnchor.y(), kAnchor.z(), 6);
  try {
    buildMap({vectorSource("far.las", pts)}, o);
    FAIL();
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("far.las: point 2"), std::string::npos) << e.what();
  }
  o.voxelSizeM = 0.01;
  EXPECT_THROW(buildMap({vectorSource("x", pts)}, o), ConfigurationError);
  o.voxelSizeM = 0.5;
  o.terrainCellM = 0.0;
  EXPECT_THROW(buildMap({vectorSource("x", pts)}, o), ConfigurationError);
  o.terrainCellM = 1.0;
  EXPECT_THROW(buildMap({}, o), ConfigurationError);
  BuildOptions o2 = noCheck();
  EXPECT_THROW(buildMap({vectorSource("empty", {})}, o2), ProcessingError);
}
