// A mesh applied to satellite rays: the street canyon of tests/mesh (walls at x = -10 m, 15 m
// high, and x = +10 m, 40 m high; receiver at (3, 0, 1.5)) with satellites placed by hand, so
// the verdicts are known (see Reflection.StreetCanyonMatchesHandComputation): integrity mode
// drops the blocked and the reflected ones, and the DOP is that of the rest, computed directly.
#include <gnssray/mesh/mesh.hpp>
#include <gnssray/reception/mesh_rays.hpp>
#include <gnssray/scene/scene.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

TEST(MeshRays, IntegrityExcludesBlockedAndReflectedSatellites) {
  const Geodetic origin{47.38, 8.53, 450.0};
  const std::string obj = "g west_wall\nv -10 -100 0\nv -10 100 0\nv -10 100 15\nv -10 -100 15\nf 1 2 3 4\n"
                          "g east_wall\nv 10 -100 0\nv 10 100 0\nv 10 100 40\nv 10 -100 40\nf 5 8 7 6\n";
  test::TempDir dir;
  MeshOptions opt;
  opt.crs.crsOverride = enuFrameString(origin);
  const CityMesh mesh = loadMesh(dir.write("canyon.obj", obj), opt);
  const MeshScene scene(mesh);
  const ReflectionFinder finder(scene);
  const EnuFrame enu(origin);
  const Eigen::Vector3d rx = enu.toEcef({3.0, 0.0, 1.5});
  const EnuFrame rxFrame(ecefToGeodetic(rx));
  // (system, prn, azimuth, elevation, expected verdict)
  struct Sat {
    char sys;
    int prn;
    double az, el;
    PathVerdict verdict;
  };
  const std::vector<Sat> sats{{'G', 1, 270, 20, PathVerdict::Nlos},
                              {'G', 2, 270, 35, PathVerdict::NlosReflected},
                              {'G', 3, 270, 60, PathVerdict::LosMultipath},
                              {'G', 4, 90, 80, PathVerdict::Los},
                              {'E', 5, 0, 30, PathVerdict::Los},
                              {'E', 6, 180, 30, PathVerdict::Los},
                              {'G', 7, 0, 50, PathVerdict::Los},
                              {'E', 8, 180, 60, PathVerdict::Los},
                              {'E', 9, 270, 85, PathVerdict::Los}};
  std::vector<SatelliteView> views;
  for (const auto& s : sats) {
    SatelliteView v;
    v.sat.system = s.sys;
    v.sat.prn = s.prn;
    v.apparentEcef = rx + 2.0e7 * rxFrame.directionToEcef(enuUnitVector(s.az, s.el));
    v.ecefAtT = v.apparentEcef;
    v.look = lookAngles(rxFrame, v.apparentEcef);
    views.push_back(v);
  }
  const auto model = makeSignalModel("binary");
  auto rays = unobstructedSatelliteRays(*model, views);
  const auto result = applyMesh(rays, scene, &finder, rx, true, *model);
  std::vector<LineOfSight> kept;
  for (std::size_t i = 0; i < sats.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(result[i].path.verdict, sats[i].verdict);
    const bool blocked = sats[i].verdict == PathVerdict::Nlos || sats[i].verdict == PathVerdict::NlosReflected;
    const bool reflected =
        sats[i].verdict == PathVerdict::NlosReflected || sats[i].verdict == PathVerdict::LosMultipath;
    EXPECT_EQ(blockedBy(rays[i], result[i]), blocked ? "mesh" : "");
    EXPECT_EQ(rays[i].signal.usable, !blocked && !reflected);
    EXPECT_EQ(result[i].excluded, blocked || reflected);
    if (!blocked && !reflected) kept.push_back({sats[i].sys, sats[i].az, sats[i].el});
  }
  const Dop expected = computeDop(kept);
  const Dop dop = usableDop(rays);
  ASSERT_TRUE(expected.available);
  EXPECT_EQ(dop.satellites, 6);
  EXPECT_NEAR(dop.hdop, expected.hdop, 1e-6); // look angles recomputed from ECEF: 1e-9 deg
  // Without integrity the reflected LOS satellite stays usable.
  auto plain = unobstructedSatelliteRays(*model, views);
  applyMesh(plain, scene, &finder, rx, false, *model);
  EXPECT_TRUE(plain[2].signal.usable);
  EXPECT_FALSE(plain[1].signal.usable);
}
