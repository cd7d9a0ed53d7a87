// computeAvailability against a brute force through the per-satellite path of `gnssray rays`
// (visibleSatellites at each receiver, applyMesh, usableDop): a street canyon with a ground
// surface, nominal GPS+Galileo, HDOP threshold 8 so the answer lies strictly between 0 and 1.
// The two differ only by the light time (grid centre vs each receiver, < 1e-6 rad of direction),
// so an epoch could flip only for a satellite within a microradian of a wall edge: the fractions
// must agree exactly, or at most by one epoch (stated as the tolerance).
#include <gnssray/availability/availability.hpp>
#include <gnssray/core/error.hpp>
#include <gnssray/orbits/orbits.hpp>
#include <gnssray/reception/mesh_rays.hpp>
#include <gnssray/scene/scene.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

TEST(Availability, MatchesThePerSatellitePathAndIntegrityLowersIt) {
  const Geodetic origin{41.88, -87.63, 180.0}; // State Street, Chicago
  const std::string obj = "g ground\nv -60 -120 0\nv 60 -120 0\nv 60 120 0\nv -60 120 0\nf 1 2 3 4\n"
                          "g west_wall\nv -10 -100 0\nv -10 100 0\nv -10 100 14\nv -10 -100 14\nf 5 6 7 8\n"
                          "g east_wall\nv 10 -100 0\nv 10 100 0\nv 10 100 36\nv 10 -100 36\nf 9 12 11 10\n";
  test::TempDir dir;
  MeshOptions mo;
  mo.crs.crsOverride = enuFrameString(origin);
  const CityMesh mesh = loadMesh(dir.write("street.obj", obj), mo);
  const MeshScene scene(mesh);
  const ReflectionFinder finder(scene);
  const EnuFrame enu(origin);
  // One row across the street, x = -8 .. 8 m at y = 0.
  const Geodetic w = ecefToGeodetic(enu.toEcef({-8.0, 0.0, 0.0}));
  const Geodetic e = ecefToGeodetic(enu.toEcef({8.0, 0.0, 0.0}));
  AvailabilityGrid grid;
  grid.rows = 1;
  grid.cols = 5;
  grid.southDeg = grid.northDeg = 0.5 * (w.latDeg + e.latDeg);
  grid.westDeg = w.lonDeg;
  grid.eastDeg = e.lonDeg;
  grid.heightAboveGroundM = 1.5;
  AvailabilityOptions opt;
  opt.systemSets = {"G", "GE"};
  opt.start = parseIso8601("2024-06-01T00:00:00Z");
  opt.durationS = 6 * 3600.0;
  opt.stepS = 600.0;
  opt.hdopMax = 8.0;
  opt.threads = 1;
  const auto eph = loadOrbits({"nominal:GE"});
  const AvailabilityResult res = computeAvailability(*eph, scene, finder, grid, opt);
  ASSERT_EQ(res.epochs, 36);
  ASSERT_EQ(res.bands.size(), 6u);
  EXPECT_EQ(res.bands[4].name, "GE_minus_G");

  const auto model = makeSignalModel("binary");
  double sumPlain = 0.0;
  double sumIntegrity = 0.0;
  for (int col = 0; col < grid.cols; ++col) {
    const Eigen::Vector3d rx = geodeticToEcef({grid.lat(0), grid.lon(col), origin.heightM + 1.5});
    for (std::size_t s = 0; s < 2; ++s) {
      int plain = 0;
      int integrity = 0;
      for (int k = 0; k < res.epochs; ++k) {
        SkyOptions sky;
        sky.systems = opt.systemSets[s];
        const auto views = visibleSatellites(*eph, rx, opt.start + k * opt.stepS, sky);
        for (bool integ : {false, true}) {
          auto rays = unobstructedSatelliteRays(*model, views);
          applyMesh(rays, scene, &finder, rx, integ, *model);
          const Dop dop = usableDop(rays);
          if (dop.available && dop.satellites >= opt.minUsable && dop.hdop < opt.hdopMax) ++(integ ? integrity : plain);
        }
      }
      SCOPED_TRACE(testing::Message() << "col " << col << " set " << opt.systemSets[s]);
      EXPECT_NEAR(res.bands[2 * s].values[static_cast<std::size_t>(col)], plain / 36.0, 1.0 / 36 + 1e-6);
      EXPECT_NEAR(res.bands[2 * s + 1].values[static_cast<std::size_t>(col)], integrity / 36.0, 1.0 / 36 + 1e-6);
      sumPlain += plain;
      sumIntegrity += integrity;
    }
    // The difference band is the difference.
    EXPECT_FLOAT_EQ(res.bands[4].values[static_cast<std::size_t>(col)],
                    res.bands[2].values[static_cast<std::size_t>(col)] -
                        res.bands[0].values[static_cast<std::size_t>(col)]);
  }
  // Not a trivial answer: something is available, not everything, and integrity costs epochs.
  EXPECT_GT(sumPlain, 0.0);
  EXPECT_LT(sumPlain, 2 * 5 * 36.0);
  EXPECT_LT(sumIntegrity, sumPlain);
  std::cout << "[ availability ] epochs available over the row: plain " << sumPlain << ", integrity " << sumIntegrity
            << " of " << 2 * 5 * 36 << "\n";
}

TEST(Availability, PointsUnderARoofAreNaN) {
  const Geodetic origin{41.88, -87.63, 180.0};
  const std::string obj = "g roof\nv -5 -5 10\nv 5 -5 10\nv 5 5 10\nv -5 5 10\nf 1 2 3 4\n";
  test::TempDir dir;
  MeshOptions mo;
  mo.crs.crsOverride = enuFrameString(origin);
  const CityMesh mesh = loadMesh(dir.write("roof.obj", obj), mo);
  const MeshScene scene(mesh);
  const ReflectionFinder finder(scene);
  const EnuFrame enu(origin);
  const Geodetic inside = ecefToGeodetic(enu.toEcef({0.0, 0.0, 0.0}));
  const Geodetic outside = ecefToGeodetic(enu.toEcef({20.0, 0.0, 0.0}));
  AvailabilityGrid grid;
  grid.cols = 2;
  grid.southDeg = grid.northDeg = inside.latDeg;
  grid.westDeg = inside.lonDeg;
  grid.eastDeg = outside.lonDeg;
  AvailabilityOptions opt;
  opt.start = parseIso8601("2024-06-01T00:00:00Z");
  opt.durationS = 3600.0;
  opt.stepS = 1200.0;
  const auto eph = loadOrbits({"nominal"});
  const auto res = computeAvailability(*eph, scene, finder, grid, opt);
  EXPECT_TRUE(std::isnan(res.bands[0].values[0]));
  EXPECT_FLOAT_EQ(res.bands[0].values[1], 1.0F); // open sky, four constellations, HDOP < 10
  EXPECT_NE(availabilityCsv(res).find("\n0,0,"), std::string::npos);
  AvailabilityOptions bad = opt;
  bad.systemSets = {"GX"};
  EXPECT_THROW(computeAvailability(*eph, scene, finder, grid, bad), ConfigurationError);
}
