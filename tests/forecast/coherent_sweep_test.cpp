// The coherent sweep against the per-ray sweep (the reference): every field of every estimate
// equal, bit for bit, on synthetic scenes (a street canyon, a forest with buildings, a wall) and
// on the shared real survey (autzen_class.las with its terrain and real orbits); and the shadow's
// "clear" certificate against the brute-force slab test of every occupied voxel.
#include "gnssray/forecast/coherent_sweep.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/build_map.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/brute_force.hpp"
#include "support/sanitized.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

using namespace gnssray;

namespace {

VoxelMap sceneMap(const std::string& kind, const std::map<std::string, double>& params, double voxelM) {
  SceneRequest scene;
  scene.kind = kind;
  scene.params = params;
  if (test::kSanitized && kind == "canyon" && !params.contains("length")) {
    scene.params["length"] = 60.0; // a third of the default 200 m: fewer voxels to build (support/sanitized.hpp)
  }
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), voxelM);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  return map;
}

// Floats compared by their bits (NaN DOPs included): "the same numbers" means the same bits.
bool sameBits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

void expectSameEstimates(const ForecastResult& ref, const ForecastResult& got, const std::string& what) {
  ASSERT_EQ(ref.estimates.size(), got.estimates.size()) << what;
  std::size_t differing = 0;
  for (std::size_t n = 0; n < ref.estimates.size(); ++n) {
    const Estimate& a = ref.estimates[n];
    const Estimate& b = got.estimates[n];
    const bool same = a.aboveMask == b.aboveMask && a.aboveMaskBySystem == b.aboveMaskBySystem && a.clear == b.clear &&
                      a.attenuated == b.attenuated && a.blocked == b.blocked && a.usable == b.usable &&
                      sameBits(a.gdop, b.gdop) && sameBits(a.pdop, b.pdop) && sameBits(a.hdop, b.hdop) &&
                      sameBits(a.vdop, b.vdop) && a.cls == b.cls;
    if (!same && ++differing <= 5) {
      ADD_FAILURE() << what << ": estimate " << n << " differs: usable " << a.usable << " vs " << b.usable
                    << ", blocked " << a.blocked << " vs " << b.blocked << ", attenuated " << a.attenuated << " vs "
                    << b.attenuated;
    }
  }
  EXPECT_EQ(differing, 0U) << what;
  ASSERT_EQ(ref.skies.size(), got.skies.size()) << what;
  for (std::size_t n = 0; n < ref.skies.size(); ++n) {
    ASSERT_EQ(ref.skies[n].size(), got.skies[n].size()) << what << " sky " << n;
    for (std::size_t k = 0; k < ref.skies[n].size(); ++k) {
      const SatOutcome& a = ref.skies[n][k];
      const SatOutcome& b = got.skies[n][k];
      ASSERT_TRUE(a.sat == b.sat && a.status == b.status && a.usable == b.usable &&
                  sameBits(a.attenuation, b.attenuation) && sameBits(a.elevationDeg, b.elevationDeg))
          << what << " sky " << n << " satellite " << k;
    }
  }
}

// Runs the request both ways and compares; returns the coherent run's counters.
SweepStats compareSweeps(ForecastRequest req, const VoxelMap& map, const Ephemeris& eph, const std::string& modelSpec,
                         const std::string& what) {
  const auto model = makeSignalModel(modelSpec);
  req.threads = 2;
  req.exact = true; // the views and DOP of the exact path, so the two must agree bit for bit
  req.sweep = SweepMethod::PerRay;
  const ForecastResult ref = runForecast(req, &map, eph, *model);
  EXPECT_FALSE(ref.sweep.coherent);
  req.sweep = SweepMethod::Coherent;
  const ForecastResult got = runForecast(req, &map, eph, *model);
  EXPECT_TRUE(got.sweep.coherent) << what;
  expectSameEstimates(ref, got, what + " (" + modelSpec + ")");
  EXPECT_EQ(got.sweep.rays, got.sweep.certifiedClear + got.sweep.firstHitBlocked + got.sweep.traced);
  std::printf("%s (%s): %llu rays, %llu certified clear, %llu first-hit blocked, %llu traced\n", what.c_str(),
              modelSpec.c_str(), static_cast<unsigned long long>(got.sweep.rays),
              static_cast<unsigned long long>(got.sweep.certifiedClear),
              static_cast<unsigned long long>(got.sweep.firstHitBlocked),
              static_cast<unsigned long long>(got.sweep.traced));
  return got.sweep;
}

// Under the sanitizers the grid is twice as coarse (a quarter of the receivers, same scenes and
// paths; support/sanitized.hpp).
ForecastRequest gridRequest(const EnuFrame& enu, double half, double spacing, std::vector<double> altitudes) {
  spacing = test::unlessSanitized(spacing, 2.0 * spacing);
  ForecastRequest req;
  const Geodetic sw = ecefToGeodetic(enu.toEcef({-half, -half, 0.0}));
  const Geodetic ne = ecefToGeodetic(enu.toEcef({half, half, 0.0}));
  req.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, spacing);
  req.altitudesM = std::move(altitudes);
  req.altitudeMode = AltitudeMode::Ellipsoidal; // the scenes' ground is the ellipsoid
  const GpsTime start = parseIso8601("2026-12-12T14:00:00Z");
  req.times = timeSeries(start, start + 2 * 3600.0, 3600.0);
  req.sky.systems = "GRE";
  return req;
}

} // namespace

TEST(CoherentSweep, EqualsPerRayOnSyntheticScenes) {
  const auto eph = loadOrbits({"nominal:GRE"});
  const EnuFrame enu(defaultSceneOrigin());
  struct Case {
    std::string kind;
    std::map<std::string, double> params;
    double half, spacing;
  };
  const std::vector<Case> cases = {
      {"canyon", {}, 40.0, 4.0},
      {"large", {{"extent", 100.0}, {"buildings", 4.0}, {"tree-spacing", 10.0}}, 45.0, 5.0},
      {"wall", {}, 30.0, 3.0},
  };
  for (const Case& c : cases) {
    const VoxelMap map = sceneMap(c.kind, c.params, 0.5);
    ForecastRequest req = gridRequest(enu, c.half, c.spacing, {0.0, 1.5, 8.0, 20.0, 40.0});
    req.keepSkiesUpTo = 0; // the first-hit shortcut runs only without per-satellite skies
    // foliage-depth is the model defined outside the library (tests/support/foliage_depth_model.cpp):
    // the sweep gets it from its capabilities alone.
    for (const std::string model : {"voxel-sum", "itu-p833", "binary", "foliage-depth:max=1"}) {
      const SweepStats s = compareSweeps(req, map, *eph, model, c.kind);
      // Both halves of the path ran: most rays certified, some traced or decided by a first hit.
      EXPECT_GT(s.certifiedClear, s.rays / 3) << c.kind << " " << model;
      EXPECT_GT(s.traced + s.firstHitBlocked, 0U) << c.kind << " " << model;
    }
  }
}

TEST(CoherentSweep, EqualsPerRayWithSkiesAndFinerCells) {
  // With skies kept every uncertified ray is traced in full, so the attenuations match too; a
  // finer shadow cell than the voxel changes what is certified, never the numbers.
  const auto eph = loadOrbits({"nominal:GR"});
  const EnuFrame enu(defaultSceneOrigin());
  const VoxelMap map = sceneMap("canyon", {{"shell", 0.0}}, 0.5);
  ForecastRequest req = gridRequest(enu, 25.0, 5.0, {0.0, 12.0, 30.0});
  ASSERT_LE(req.plan.waypoints.size() * 3 * req.times.size(), req.keepSkiesUpTo);
  for (const double cell : {0.0, 0.5, 3.0}) {
    req.shadowCellM = cell;
    const SweepStats s = compareSweeps(req, map, *eph, "voxel-sum", "canyon, cell " + std::to_string(cell));
    EXPECT_EQ(s.firstHitBlocked, 0U);
    EXPECT_GT(s.certifiedClear, 0U);
  }
}

TEST(CoherentSweep, AutoChoosesCoherentForGridsOnly) {
  const auto eph = loadOrbits({"nominal:G"});
  const EnuFrame enu(defaultSceneOrigin());
  const VoxelMap map = sceneMap("wall", {}, 0.5);
  ForecastRequest req = gridRequest(enu, 10.0, 5.0, {1.0});
  const auto voxelSum = makeSignalModel("voxel-sum");
  EXPECT_TRUE(runForecast(req, &map, *eph, *voxelSum).sweep.coherent);
  const auto prob = makeSignalModel("probabilistic:source=itu");
  EXPECT_FALSE(runForecast(req, &map, *eph, *prob).sweep.coherent); // probabilistic: per ray
  req.plan.gridColumns = 0;
  EXPECT_FALSE(runForecast(req, &map, *eph, *voxelSum).sweep.coherent);    // not a grid: per ray
  EXPECT_FALSE(runForecast(req, nullptr, *eph, *voxelSum).sweep.coherent); // no map
}

TEST(CoherentSweep, CertifiedRaysCrossNothingByBruteForce) {
  // Receivers all over a forest with buildings, directions within the accepted spread of a
  // reference: every ray the shadow certifies clear crosses no occupied voxel (the slab test of
  // every voxel, tests/support/brute_force.hpp), and a good share is certified.
  const VoxelMap map = sceneMap("large", {{"extent", 80.0}, {"buildings", 2.0}, {"tree-spacing", 7.0}}, 0.5);
  const VoxelRaycaster caster(map);
  const EnuFrame enu(defaultSceneOrigin());
  const TopMap top(caster, enu, 1.0);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> receivers;
  for (int n = 0; n < 400; ++n) {
    receivers.push_back({-45 + 90 * u(rng), -45 + 90 * u(rng), 25 * u(rng) * u(rng)});
  }
  int certified = 0, checked = 0;
  const int sats = test::unlessSanitized(40, 16);
  for (int sat = 0; sat < sats; ++sat) {
    const double el = 6.0 + 80.0 * u(rng), az = 360.0 * u(rng);
    const Eigen::Vector3d ref = enu.directionToEcef(enuUnitVector(az, el));
    const double spread = 1e-3;
    const SatelliteShadow shadow(top, ref, receivers, spread);
    for (const auto& rx : receivers) {
      // A direction within the spread of the reference.
      const Eigen::Vector3d jitter = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * (spread / 1.8);
      const Eigen::Vector3d dir = (ref + jitter).normalized();
      if (!shadow.certifyClear(rx, dir)) {
        continue;
      }
      ++certified;
      const Ray ray{enu.toEcef(rx), dir};
      const RayStats stats = caster.cast(ray);
      ASSERT_EQ(stats[Layer::Building].voxels + stats[Layer::Foliage].voxels, 0U)
          << "certified ray crosses voxels: receiver " << rx.transpose() << " az " << az << " el " << el;
      if (checked < 300 && certified % 7 == 0) {
        ++checked;
        ASSERT_TRUE(
            test::bruteForceOccupied(map.frame, map.layer(Layer::Building), map.layer(Layer::Foliage), ray).empty());
      }
    }
  }
  EXPECT_GT(certified, sats * 400 / 4);
  EXPECT_GT(checked, 100);
}

TEST(CoherentSweep, EqualsPerRayOnTheRealSurvey) {
  GNSSRAY_REQUIRE_SHARED("lidar/autzen_class.las");
  GNSSRAY_REQUIRE_SHARED("orbits/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3");
  BuildOptions options;
  options.voxelSizeM = 0.5;
  options.threads = 2;
  const BuildResult built =
      buildMap({openLidarSource(test::sharedData() / "lidar/autzen_class.las", SourceRole::Classified, {})}, options);
  const VoxelMap& map = built.map;
  ASSERT_FALSE(map.terrain.empty());
  const auto eph = loadOrbits({(test::sharedData() / "orbits/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3").string()});
  // A grid over the middle of the terrain model, altitudes above the ground.
  const auto b = map.terrain.boundsLatLon();
  const double dLat = b[2] - b[0], dLon = b[3] - b[1];
  ForecastRequest req;
  req.plan = gridPlan(b[0] + 0.2 * dLat, b[1] + 0.2 * dLon, b[2] - 0.2 * dLat, b[3] - 0.2 * dLon,
                      test::unlessSanitized(8.0, 16.0));
  ASSERT_GT(req.plan.waypoints.size(), test::unlessSanitized(200U, 50U));
  req.altitudesM = {0.0, 2.0, 10.0, 25.0, 40.0};
  req.altitudeMode = AltitudeMode::Agl;
  const GpsTime start = parseIso8601("2019-04-11T02:00:00Z");
  req.times = timeSeries(start, start + 4 * 3600.0, 2 * 3600.0);
  req.sky.systems = "GRE";
  req.keepSkiesUpTo = 0;
  for (const std::string model : {"voxel-sum", "itu-p833", "binary"}) {
    const SweepStats s = compareSweeps(req, map, *eph, model, "autzen");
    EXPECT_GT(s.certifiedClear, s.rays / 3) << model;
    EXPECT_GT(s.traced + s.firstHitBlocked, 0U) << model;
  }
}
