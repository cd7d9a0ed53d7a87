// A forecast without a map (open sky) against the former per-estimate path, bit for bit: each
// receiver's views from the epoch's snapshot, predictSignals through an empty map, the counts
// and computeDop, as runForecast computed them before open-sky forecasts of deterministic models
// skipped the traversals (CoherentEvaluator with openSky, forecast.cpp).
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/analytic_ephemeris.hpp"

#include <gtest/gtest.h>

#include <cstring>

using namespace gnssray;

namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

} // namespace

TEST(OpenSkyForecast, SameEstimatesAsThePerRayPath) {
  const EnuFrame enu(Geodetic{47.3, 8.5, 400.0});
  test::AnalyticEphemeris eph;
  int prn = 1;
  for (double az = 0; az < 360; az += 25) {
    for (double el : {-3.0, 4.99, 6.0, 17.0, 40.0, 71.0}) {
      eph.inertial[{prn % 3 ? 'G' : 'R', prn}] = enu.toEcef(20200e3 * enuUnitVector(az + 0.7 * el, el));
      ++prn;
    }
  }
  ForecastRequest req;
  req.plan = gridPlan(47.2995, 8.4993, 47.3005, 8.5007, 20.0);
  req.altitudesM = {400.0, 420.0, 455.0};
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  req.times = {GpsTime::fromSeconds(100.0), GpsTime::fromSeconds(5000.0), GpsTime::fromSeconds(20000.0)};
  req.sky.systems = "GR";
  req.threads = 2;
  req.exact = true; // the former path's every view and DOP, bit for bit (shared views: shared_views_test.cpp)
  ASSERT_GT(req.plan.waypoints.size(), 20U);
  const VoxelMap empty;
  const VoxelRaycaster caster(empty);
  for (const char* spec : {"voxel-sum", "binary", "itu-p833", "probabilistic"}) {
    const auto model = makeSignalModel(spec);
    const ForecastResult r = runForecast(req, nullptr, eph, *model);
    ASSERT_EQ(r.estimates.size(), req.plan.waypoints.size() * req.altitudesM.size() * req.times.size());
    ASSERT_EQ(r.skies.size(), r.estimates.size());
    const Eigen::Vector3d centre = forecastSkyReference(req.plan, req.altitudesM, req.altitudeMode, nullptr);
    std::size_t usableSeen = 0, available = 0;
    for (std::size_t t = 0; t < req.times.size(); ++t) {
      const SkySnapshot snapshot(eph, req.times[t], centre, req.sky);
      for (std::size_t w = 0; w < req.plan.waypoints.size(); ++w) {
        for (std::size_t a = 0; a < req.altitudesM.size(); ++a) {
          const auto& wp = req.plan.waypoints[w];
          const EnuFrame frame({wp.latDeg, wp.lonDeg, req.altitudesM[a]});
          std::vector<SatelliteView> views;
          snapshot.viewsFrom(frame.originEcef(), frame, views);
          std::vector<Eigen::Vector3d> targets;
          for (const auto& v : views) {
            targets.push_back(v.apparentEcef);
          }
          const auto signals = predictSignals(caster, *model, frame.originEcef(), targets);
          Estimate e;
          e.aboveMask = static_cast<std::uint16_t>(views.size());
          std::vector<LineOfSight> usable;
          const std::vector<SatOutcome>& sky = r.skies[r.index(w, a, t)];
          ASSERT_EQ(sky.size(), views.size());
          for (std::size_t n = 0; n < views.size(); ++n) {
            const auto& s = signals[n].signal;
            ++e.aboveMaskBySystem[kKnownSystems.find(views[n].sat.system)];
            e.clear += s.status == SignalStatus::Clear;
            e.attenuated += s.status == SignalStatus::Attenuated;
            e.blocked += s.status == SignalStatus::Blocked;
            if (s.usable) {
              ++e.usable;
              usable.push_back({views[n].sat.system, views[n].look.azimuthDeg, views[n].look.elevationDeg});
            }
            // What the open-sky shortcut rests on: a traversal of the empty map crosses nothing.
            EXPECT_TRUE(signals[n].ray == RayStats{}) << spec;
            EXPECT_EQ(sky[n].sat, views[n].sat);
            EXPECT_EQ(sky[n].status, static_cast<std::uint8_t>(s.status));
            EXPECT_EQ(sky[n].usable, s.usable);
            EXPECT_TRUE(sameBits(sky[n].attenuation, static_cast<float>(s.attenuation))) << spec;
          }
          const Dop d = computeDop(usable, req.dop);
          const Estimate& got = r.at(w, a, t);
          EXPECT_EQ(got.aboveMask, e.aboveMask) << spec;
          EXPECT_EQ(got.aboveMaskBySystem, e.aboveMaskBySystem) << spec;
          EXPECT_EQ(got.clear, e.clear) << spec;
          EXPECT_EQ(got.attenuated, e.attenuated) << spec;
          EXPECT_EQ(got.blocked, e.blocked) << spec;
          EXPECT_EQ(got.usable, e.usable) << spec;
          EXPECT_TRUE(sameBits(got.gdop, static_cast<float>(d.gdop))) << spec;
          EXPECT_TRUE(sameBits(got.pdop, static_cast<float>(d.pdop))) << spec;
          EXPECT_TRUE(sameBits(got.hdop, static_cast<float>(d.hdop))) << spec;
          EXPECT_TRUE(sameBits(got.vdop, static_cast<float>(d.vdop))) << spec;
          EXPECT_EQ(got.cls, r.thresholds.classify(e.usable)) << spec;
          usableSeen += e.usable;
          available += d.available;
        }
      }
    }
    EXPECT_GT(usableSeen, 10 * r.estimates.size()) << spec; // a full sky, not an empty one
    EXPECT_EQ(available, r.estimates.size()) << spec;
  }
}
