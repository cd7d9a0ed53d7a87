// The forecast with a city model (--mesh): one tall wall written as OBJ, 10 m north of the
// receiver, against the closed-form geometry of each satellite's direction: the direct path is
// blocked when it meets the wall's rectangle; in integrity mode a satellite whose specular
// reflection off the wall's south face reaches the receiver is unusable too.
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"

#include "support/analytic_ephemeris.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

// The wall: the plane north = 10 m, east -1000..1000 m, up -10..1000 m (ENU about the origin).
constexpr double kWallN = 10.0, kHalfWidth = 1000.0, kBottom = -10.0, kTop = 1000.0, kRxUp = 1.5;

Eigen::Vector3d direction(double azDeg, double elDeg) { return enuUnitVector(azDeg, elDeg); }

// Where the ray from (0, 0, kRxUp) in direction d meets the wall plane: inside the rectangle?
bool meetsWall(const Eigen::Vector3d& from, const Eigen::Vector3d& d) {
  if (!(d.y() > 0.0) && from.y() < kWallN) {
    return false;
  }
  const double t = (kWallN - from.y()) / d.y();
  if (t <= 0.0) {
    return false;
  }
  const Eigen::Vector3d p = from + t * d;
  return std::abs(p.x()) < kHalfWidth && p.z() > kBottom && p.z() < kTop;
}

struct WallCase {
  test::TempDir dir;
  Geodetic origin = defaultSceneOrigin();
  test::AnalyticEphemeris eph;
  ForecastRequest req;
  CityMesh mesh;
};

void build(WallCase& s) {
  const std::string obj = "# one wall\nv -1000 10 -10\nv 1000 10 -10\nv 1000 10 1000\nv -1000 10 1000\nf 1 2 3 4\n";
  MeshOptions o;
  o.crs.crsOverride = "enu:" + std::to_string(s.origin.latDeg) + "," + std::to_string(s.origin.lonDeg) + "," +
                      std::to_string(s.origin.heightM);
  s.mesh = loadMesh(s.dir.write("wall.obj", obj), o);
  const EnuFrame enu(s.origin);
  int prn = 1;
  for (double az = 0; az < 360; az += 30) {
    for (double el : {8.0, 20.0, 45.0, 75.0}) {
      // Azimuths az + el: none within 1 deg of east or west, where the wall's ends are.
      s.eph.inertial[{'G', prn++}] = enu.toEcef(20200e3 * direction(az + el, el));
    }
  }
  s.req.plan.waypoints.push_back({"rx", s.origin.latDeg, s.origin.lonDeg, std::nullopt});
  s.req.altitudesM = {s.origin.heightM + kRxUp};
  s.req.altitudeMode = AltitudeMode::Ellipsoidal;
  s.req.times = {GpsTime::fromSeconds(100.0)};
  s.req.sky.systems = "G";
}

} // namespace

TEST(ForecastMesh, WallBlocksExactlyTheDirectionsThatMeetIt) {
  WallCase s;
  build(s);
  const MeshScene scene(s.mesh);
  s.req.mesh = &scene;
  const auto model = makeSignalModel("voxel-sum");
  const ForecastResult r = runForecast(s.req, nullptr, s.eph, *model);
  ASSERT_EQ(r.skies.size(), 1U);
  int blocked = 0;
  for (const SatOutcome& o : r.skies[0]) {
    // The receiver's ENU frame and the wall's differ by 1.5 m of height: the same directions.
    const bool want = meetsWall({0.0, 0.0, kRxUp}, direction(o.azimuthDeg, o.elevationDeg));
    EXPECT_EQ(o.status == static_cast<std::uint8_t>(SignalStatus::Blocked), want)
        << o.sat.str() << " az " << o.azimuthDeg << " el " << o.elevationDeg;
    EXPECT_EQ(o.usable, !want) << o.sat.str();
    blocked += want;
  }
  EXPECT_GT(blocked, 10); // the north half of the sky
  EXPECT_EQ(r.estimates[0].blocked, blocked);
  EXPECT_EQ(r.estimates[0].usable, r.estimates[0].aboveMask - blocked);
  EXPECT_NE(r.mapDescription.find("wall.obj"), std::string::npos) << r.mapDescription;
}

TEST(ForecastMesh, IntegrityExcludesTheReflectedSatellites) {
  WallCase s;
  build(s);
  const MeshScene scene(s.mesh);
  s.req.mesh = &scene;
  s.req.integrity = true;
  const auto model = makeSignalModel("voxel-sum");
  const ForecastResult r = runForecast(s.req, nullptr, s.eph, *model);
  int usable = 0;
  for (const SatOutcome& o : r.skies[0]) {
    const Eigen::Vector3d d = direction(o.azimuthDeg, o.elevationDeg);
    const bool direct = meetsWall({0.0, 0.0, kRxUp}, d);
    // The specular path: from the receiver mirrored across the wall plane (north 20 m) toward
    // the satellite, it meets the wall inside the rectangle (only satellites to the south).
    const bool reflected = !direct && d.y() < 0.0 && meetsWall({0.0, 2 * kWallN, kRxUp}, d);
    EXPECT_EQ(o.usable, !direct && !reflected) << o.sat.str() << " az " << o.azimuthDeg << " el " << o.elevationDeg;
    usable += !direct && !reflected;
  }
  EXPECT_EQ(r.estimates[0].usable, usable);
  EXPECT_NE(r.mapDescription.find("integrity"), std::string::npos);
}
