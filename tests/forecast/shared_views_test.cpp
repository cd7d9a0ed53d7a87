// Grid sweeps with shared views (ForecastRequest::exact = false, the default for grids) against
// the exact path (exact = true, itself checked bit for bit against the per-ray reference in
// coherent_sweep_test.cpp): whole tiles at the extremes (a 250 m tile with its corners, heights
// from 0 to 3 km, every epoch of a day so satellites cross the 5 deg mask, real orbits, three
// models; the shadow scans of a small grid cost more than its rays, hence a 2 h step). Tolerances, and why: the count
// of satellites above the mask is exact (the margin proof of sky.cpp), per system too; DOP within kSharedDopRelative,
// so the stored float32 values are equal or adjacent floats; statuses and usable counts equal except for rays whose
// direction, moved within kSharedDirectionBoundRad (2e-14 rad), grazes a voxel edge or puts a
// C/N0 on its threshold: counted, and at most one estimate in 10,000 (none is expected at that
// bound). Then the traced verdicts along the shared directions against predictSignals on the
// same rays: geometry, so equal in every field.
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/sanitized.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

using namespace gnssray;

namespace {

VoxelMap cityMap() {
  SceneRequest scene;
  scene.kind = "large";
  scene.params = {{"extent", 260.0}, {"buildings", 12.0}, {"building-height", 40.0}, {"tree-spacing", 15.0}};
  scene.spacingM = 0.5;
  scene.ground = false;
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 1.0);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  return map;
}

std::shared_ptr<const Ephemeris> orbits() {
  const auto wum = test::sharedData() / "orbits/WUM0MGXFIN_20191010000_01D_15M_ORB.SP3";
  return loadOrbits({std::filesystem::exists(wum) ? wum.string() : std::string("nominal:GRE")});
}

GpsTime startOf(const Ephemeris& eph) { return eph.coverage().first + 600.0; }

// Equal floats, or neighbours (two doubles within 1e-9 relative round to one of these).
bool sameOrAdjacent(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) {
    return std::isnan(a) && std::isnan(b);
  }
  return a == b || std::nextafter(a, b) == b;
}

struct Comparison {
  std::size_t estimates = 0, statusFlips = 0, dopAdjacent = 0;
};

Comparison compare(const ForecastResult& exact, const ForecastResult& shared, const std::string& what) {
  Comparison c;
  EXPECT_EQ(exact.estimates.size(), shared.estimates.size());
  for (std::size_t n = 0; n < exact.estimates.size(); ++n) {
    const Estimate& a = exact.estimates[n];
    const Estimate& b = shared.estimates[n];
    ++c.estimates;
    EXPECT_EQ(a.aboveMask, b.aboveMask) << what << " estimate " << n;
    EXPECT_EQ(a.aboveMaskBySystem, b.aboveMaskBySystem) << what << " estimate " << n;
    if (a.clear != b.clear || a.attenuated != b.attenuated || a.blocked != b.blocked || a.usable != b.usable) {
      ++c.statusFlips;
      continue; // another usable set: another DOP
    }
    EXPECT_EQ(a.cls, b.cls);
    for (auto [x, y] : {std::pair{a.gdop, b.gdop}, {a.pdop, b.pdop}, {a.hdop, b.hdop}, {a.vdop, b.vdop}}) {
      EXPECT_TRUE(sameOrAdjacent(x, y)) << what << " estimate " << n << ": " << x << " vs " << y;
      c.dopAdjacent += x != y && !std::isnan(x);
    }
  }
  return c;
}

} // namespace

TEST(SharedViews, WholeTileAtTheExtremesWithinTheStatedTolerance) {
  const VoxelMap map = cityMap();
  const auto eph = orbits();
  const EnuFrame enu(defaultSceneOrigin());
  ForecastRequest req;
  // A 250 m tile, its corners and edges on the grid (coarse, so the test stays fast).
  const double spacing = test::unlessSanitized(25.0, 62.5);
  const Geodetic sw = ecefToGeodetic(enu.toEcef({-125.0, -125.0, 0.0}));
  const Geodetic ne = ecefToGeodetic(enu.toEcef({125.0, 125.0, 0.0}));
  req.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, spacing);
  req.altitudesM = {0.0, 10.0, 40.0, 3000.0};
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  const GpsTime start = startOf(*eph);
  req.times = timeSeries(start, start + 22 * 3600.0, test::unlessSanitized(7200.0, 4 * 7200.0));
  req.sky.systems = "GRE";
  req.keepSkiesUpTo = 0;
  req.threads = 2;
  Comparison all;
  for (const std::string spec : {"voxel-sum", "itu-p833", "binary"}) {
    const auto model = makeSignalModel(spec);
    req.exact = true;
    const ForecastResult exact = runForecast(req, &map, *eph, *model);
    EXPECT_FALSE(exact.sweep.sharedViews);
    req.exact = false;
    const ForecastResult shared = runForecast(req, &map, *eph, *model);
    EXPECT_TRUE(shared.sweep.sharedViews);
    EXPECT_TRUE(shared.sweep.coherent);
    const Comparison c = compare(exact, shared, spec);
    std::printf("%s: %zu estimates, %zu with another status count, %zu DOPs one float apart; %llu views solved "
                "exactly, %llu DOPs on exact angles\n",
                spec.c_str(), c.estimates, c.statusFlips, c.dopAdjacent,
                static_cast<unsigned long long>(shared.sweep.maskExactSolves),
                static_cast<unsigned long long>(shared.sweep.dopExact));
    EXPECT_LE(c.statusFlips * 10000, c.estimates) << spec;
    all.estimates += c.estimates;
  }
  EXPECT_EQ(all.estimates, 3 * req.plan.waypoints.size() * req.altitudesM.size() * req.times.size());
  EXPECT_GT(all.estimates, test::unlessSanitized(10000U, 300U));
}

TEST(SharedViews, TracedVerdictsEqualThePerRayPathAlongTheSameDirections) {
  // With skies kept, every uncertified ray is traced in full: its status, usability and
  // attenuation must be predictSignals' on the very same ray (receiver to the shared apparent
  // position), whatever the direction's tolerance.
  const VoxelMap map = cityMap();
  const VoxelRaycaster caster(map);
  const auto eph = orbits();
  const EnuFrame enu(defaultSceneOrigin());
  ForecastRequest req;
  const Geodetic sw = ecefToGeodetic(enu.toEcef({-60.0, -40.0, 0.0}));
  const Geodetic ne = ecefToGeodetic(enu.toEcef({60.0, 40.0, 0.0}));
  req.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, test::unlessSanitized(8.0, 20.0));
  req.altitudesM = {0.0, 12.0, 30.0};
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  const GpsTime start = startOf(*eph);
  req.times = {start, start + 5 * 3600.0};
  req.sky.systems = "GR";
  req.threads = 2;
  ASSERT_LE(req.plan.waypoints.size() * 3 * 2, req.keepSkiesUpTo);
  for (const std::string spec : {"voxel-sum", "itu-p833"}) {
    const auto model = makeSignalModel(spec);
    const ForecastResult r = runForecast(req, &map, *eph, *model);
    ASSERT_TRUE(r.sweep.sharedViews);
    ASSERT_EQ(r.skies.size(), r.estimates.size());
    const Eigen::Vector3d centre = forecastSkyReference(req.plan, req.altitudesM, req.altitudeMode, &map);
    std::size_t rays = 0, crossing = 0;
    for (std::size_t t = 0; t < req.times.size(); ++t) {
      const SkySnapshot snapshot(*eph, req.times[t], centre, req.sky);
      for (std::size_t p = 0; p < r.heightsM.size(); ++p) {
        const auto& wp = req.plan.waypoints[p / req.altitudesM.size()];
        const EnuFrame frame({wp.latDeg, wp.lonDeg, r.heightsM[p]});
        std::vector<SharedView> views;
        snapshot.sharedViewsFrom(frame.originEcef(), frame, views);
        std::vector<Eigen::Vector3d> targets;
        for (const auto& v : views) {
          targets.push_back(v.apparentEcef);
        }
        const auto signals = predictSignals(caster, *model, frame.originEcef(), targets);
        const auto& sky = r.skies[p * req.times.size() + t];
        ASSERT_EQ(sky.size(), signals.size());
        for (std::size_t k = 0; k < sky.size(); ++k) {
          ASSERT_EQ(sky[k].sat, views[k].sat);
          // itu-p833's C/N0 reads the elevation, which both paths take within the bound of each
          // other; the statuses and attenuations are the traversal's.
          ASSERT_EQ(sky[k].status, static_cast<std::uint8_t>(signals[k].signal.status)) << spec << " " << p;
          const auto attenuation = static_cast<float>(signals[k].signal.attenuation);
          ASSERT_EQ(std::memcmp(&sky[k].attenuation, &attenuation, sizeof attenuation), 0) << spec << " " << p;
          if (spec == "voxel-sum") {
            ASSERT_EQ(sky[k].usable, signals[k].signal.usable);
          }
          ++rays;
          crossing += signals[k].signal.status != SignalStatus::Clear;
        }
      }
    }
    std::printf("%s: %zu rays compared, %zu crossing voxels\n", spec.c_str(), rays, crossing);
    EXPECT_GT(crossing, rays / 20);
  }
}
