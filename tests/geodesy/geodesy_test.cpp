// Geodesy against closed forms (WGS84 axes) and round trips at the double-precision floor.
#include "gnssray/geodesy/geodesy.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

TEST(Geodesy, EcefOfCardinalPoints) {
  // WGS84: a = 6378137 m, b = a (1 - f) with 1/f = 298.257223563 -> b = 6356752.314245 m.
  const auto eq = geodeticToEcef({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(eq.y(), 0.0, 1e-6);
  const auto pole = geodeticToEcef({90.0, 0.0, 100.0});
  EXPECT_NEAR(pole.z(), 6356752.314245 + 100.0, 1e-5);
  const auto east = geodeticToEcef({0.0, 90.0, 0.0});
  EXPECT_NEAR(east.y(), 6378137.0, 1e-6);
}

TEST(Geodesy, RoundTrip) {
  for (double lat : {-89.9, -45.8776, 0.0, 37.1, 60.0}) {
    for (double lon : {-179.5, -90.0, 0.0, 170.5001}) {
      for (double h : {-100.0, 0.0, 25000.0}) {
        const auto g = ecefToGeodetic(geodeticToEcef({lat, lon, h}));
        EXPECT_NEAR(g.latDeg, lat, 1e-10);
        EXPECT_NEAR(g.lonDeg, lon, 1e-10);
        EXPECT_NEAR(g.heightM, h, 1e-6);
      }
    }
  }
}

TEST(Geodesy, EnuAndLookAngles) {
  const Geodetic o{-45.8776, 170.5001, 50.0};
  const EnuFrame f(o);
  // A point straight up along the ellipsoid normal is at elevation 90.
  const auto up = f.toEcef({0.0, 0.0, 20000e3});
  EXPECT_NEAR(lookAngles(f, up).elevationDeg, 90.0, 1e-9);
  // Due east, north, and 45 deg up to the south-west.
  const auto e = lookAngles(f, f.toEcef({1000.0, 0.0, 0.0}));
  EXPECT_NEAR(e.azimuthDeg, 90.0, 1e-9);
  EXPECT_NEAR(e.elevationDeg, 0.0, 1e-9);
  EXPECT_NEAR(e.rangeM, 1000.0, 1e-6);
  const auto sw = lookAngles(f, f.toEcef({-100.0, -100.0, std::sqrt(2.0) * 100.0}));
  EXPECT_NEAR(sw.azimuthDeg, 225.0, 1e-9);
  EXPECT_NEAR(sw.elevationDeg, 45.0, 1e-9);
  // The rotation is orthonormal.
  EXPECT_NEAR((f.ecefToEnuRotation() * f.ecefToEnuRotation().transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0,
              1e-14);
  const auto v = enuUnitVector(225.0, 45.0);
  EXPECT_NEAR(v.x(), -0.5, 1e-15);
  EXPECT_NEAR(v.y(), -0.5, 1e-15);
  EXPECT_NEAR(v.z(), std::sqrt(0.5), 1e-15);
}

TEST(Geodesy, EarthRotation) {
  // Rotating the frame by +90 deg turns the x axis into -y (the point stays put in inertial space).
  const auto r = rotateEarthFrame({1.0, 0.0, 0.0}, M_PI / 2);
  EXPECT_NEAR(r.x(), 0.0, 1e-15);
  EXPECT_NEAR(r.y(), -1.0, 1e-15);
}
