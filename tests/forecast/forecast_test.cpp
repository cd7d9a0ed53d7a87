// The forecast sweep against a brute-force evaluation of every estimate (per-receiver light
// time, rays and model, DOP from scratch) on a synthetic wall scene with analytic orbits; thread
// count independence; height modes.
#include "gnssray/core/error.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/geodesy/geoid.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/analytic_ephemeris.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

struct Fixture {
  VoxelMap map;
  test::AnalyticEphemeris eph;
  ForecastRequest req;
  EnuFrame enu;
};

Fixture makeFixture() {
  Fixture f;
  SceneRequest scene;
  scene.kind = "wall";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  f.map.frame = layers.frame;
  f.map.layers = std::move(layers.layers);
  f.enu = layers.enu;
  // Satellites all around the sky, several low enough for the wall to block them.
  int prn = 1;
  for (double az = 0; az < 360; az += 30) {
    for (double el : {8.0, 20.0, 45.0, 75.0}) {
      const char sys = prn % 2 ? 'G' : 'R';
      f.eph.inertial[{sys, prn++}] = f.enu.toEcef(20200e3 * enuUnitVector(az + el, el));
    }
  }
  // Waypoints on both sides of the wall and far from it (ENU metres about the scene origin).
  for (const auto& [name, e, n] :
       {std::tuple{"near", 0.0, 3.0}, {"mid", 0.0, 15.0}, {"far", 40.0, 80.0}, {"behind", 0.0, -4.0}}) {
    const Geodetic g = ecefToGeodetic(f.enu.toEcef({e, n, 0.0}));
    f.req.plan.waypoints.push_back({name, g.latDeg, g.lonDeg, std::nullopt});
  }
  f.req.altitudesM = {1.5, 6.0, 30.0};
  f.req.altitudeMode = AltitudeMode::Ellipsoidal;
  f.req.times = {GpsTime::fromSeconds(100.0), GpsTime::fromSeconds(3700.0), GpsTime::fromSeconds(9000.0)};
  f.req.sky.systems = "GR";
  return f;
}

} // namespace

TEST(Forecast, EqualsBruteForcePerEstimate) {
  auto f = makeFixture();
  const auto model = makeSignalModel("voxel-sum");
  const auto r = runForecast(f.req, &f.map, f.eph, *model);
  const VoxelRaycaster caster(f.map.frame, f.map.layer(Layer::Building), f.map.layer(Layer::Foliage));
  std::size_t blockedSeen = 0;
  for (std::size_t w = 0; w < f.req.plan.waypoints.size(); ++w) {
    for (std::size_t a = 0; a < f.req.altitudesM.size(); ++a) {
      const auto& wp = f.req.plan.waypoints[w];
      const Eigen::Vector3d rx = geodeticToEcef({wp.latDeg, wp.lonDeg, f.req.altitudesM[a]});
      EXPECT_DOUBLE_EQ(r.heightsM[r.pointIndex(w, a)], f.req.altitudesM[a]);
      for (std::size_t t = 0; t < f.req.times.size(); ++t) {
        const auto views = visibleSatellites(f.eph, rx, f.req.times[t], f.req.sky);
        std::vector<Eigen::Vector3d> targets;
        for (const auto& v : views)
          targets.push_back(v.apparentEcef);
        const auto signals = predictSignals(caster, *model, rx, targets);
        int usable = 0, blocked = 0, clear = 0;
        std::vector<LineOfSight> los;
        for (std::size_t n = 0; n < views.size(); ++n) {
          usable += signals[n].signal.usable;
          blocked += signals[n].signal.status == SignalStatus::Blocked;
          clear += signals[n].signal.status == SignalStatus::Clear;
          if (signals[n].signal.usable)
            los.push_back({views[n].sat.system, views[n].look.azimuthDeg, views[n].look.elevationDeg});
        }
        const Dop d = computeDop(los);
        const Estimate& e = r.at(w, a, t);
        EXPECT_EQ(e.aboveMask, views.size());
        EXPECT_EQ(e.usable, usable) << wp.name << " " << f.req.altitudesM[a] << " m, t" << t;
        EXPECT_EQ(e.blocked, blocked);
        EXPECT_EQ(e.clear, clear);
        EXPECT_EQ(e.cls, r.thresholds.classify(usable));
        // DOP is stored as float: relative tolerance 1e-6.
        if (d.available) {
          EXPECT_NEAR(e.hdop, d.hdop, 1e-6 * d.hdop);
          EXPECT_NEAR(e.gdop, d.gdop, 1e-6 * d.gdop);
        } else {
          EXPECT_TRUE(std::isnan(e.hdop));
        }
        blockedSeen += static_cast<std::size_t>(blocked);
      }
    }
  }
  EXPECT_GT(blockedSeen, 10U); // the wall matters in this scene
  ASSERT_EQ(r.skies.size(), r.estimates.size());
  EXPECT_EQ(r.skies[0].size(), r.estimates[0].aboveMask);
}

TEST(Forecast, SameResultOnOneAndTwoThreads) {
  auto f = makeFixture();
  const auto model = makeSignalModel("itu-p833");
  f.req.threads = 1;
  const auto one = runForecast(f.req, &f.map, f.eph, *model);
  f.req.threads = 2;
  const auto two = runForecast(f.req, &f.map, f.eph, *model);
  ASSERT_EQ(one.estimates.size(), two.estimates.size());
  for (std::size_t i = 0; i < one.estimates.size(); ++i) {
    EXPECT_EQ(one.estimates[i].usable, two.estimates[i].usable);
    EXPECT_EQ(one.estimates[i].attenuated, two.estimates[i].attenuated);
    EXPECT_TRUE(one.estimates[i].hdop == two.estimates[i].hdop ||
                (std::isnan(one.estimates[i].hdop) && std::isnan(two.estimates[i].hdop)));
  }
}

TEST(Forecast, HeightModesAndErrors) {
  auto f = makeFixture();
  const auto model = makeSignalModel("binary");
  // The map has no terrain: altitudes above ground cannot be resolved.
  f.req.altitudeMode = AltitudeMode::Agl;
  EXPECT_THROW(runForecast(f.req, &f.map, f.eph, *model), InputError);
  if (std::filesystem::exists("/usr/share/proj/egm96_15.gtx")) {
    f.req.altitudeMode = AltitudeMode::Msl;
    const auto r = runForecast(f.req, &f.map, f.eph, *model);
    const auto& wp = f.req.plan.waypoints[0];
    EXPECT_NEAR(r.heightsM[0], 1.5 + GeoidGrid::egm96().undulationM(wp.latDeg, wp.lonDeg), 1e-9);
  }
  // Coverage is checked before any work.
  f.req.altitudeMode = AltitudeMode::Ellipsoidal;
  f.req.times.push_back(GpsTime::fromSeconds(90000.0));
  EXPECT_THROW(runForecast(f.req, &f.map, f.eph, *model), ProcessingError);
  // Open sky (no map): everything above the mask is usable.
  f.req.times.pop_back();
  const auto open = runForecast(f.req, nullptr, f.eph, *model);
  for (const auto& e : open.estimates) {
    EXPECT_EQ(e.usable, e.aboveMask);
  }
  EXPECT_THROW(timeSeries(GpsTime::fromSeconds(10), GpsTime::fromSeconds(0), 60), ConfigurationError);
  EXPECT_EQ(timeSeries(GpsTime::fromSeconds(0), GpsTime::fromSeconds(600), 60).size(), 11U);
}
