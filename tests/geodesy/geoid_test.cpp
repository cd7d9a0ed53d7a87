// EGM96 undulations against NGA's published test values (EGM96 spherical-harmonic synthesis at
// these points, from the test file distributed with NGA's F477 program). The 15' grid with
// bilinear interpolation reproduces them to a few centimetres; tolerance 0.1 m.
#include "gnssray/geodesy/geoid.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace gnssray;

TEST(Geoid, Egm96MatchesNgaTestValues) {
  if (!std::filesystem::exists("/usr/share/proj/egm96_15.gtx")) {
    GTEST_SKIP() << "egm96_15.gtx (Debian proj-data) is not installed";
  }
  const auto& g = GeoidGrid::egm96();
  struct Case {
    double lat, lon, n;
  };
  for (const Case c : {Case{38.6281550, 269.7791550, -31.628}, Case{-14.6212170, 305.0211140, -2.969},
                       Case{46.8743190, 102.4487290, -43.575}, Case{-23.6174460, 133.8747120, 15.871},
                       Case{38.6254730, 359.9995000, 50.066}, Case{-0.4667440, 0.0023000, 17.329}}) {
    EXPECT_NEAR(g.undulationM(c.lat, c.lon), c.n, 0.1) << c.lat << ", " << c.lon;
    // The same point with a longitude in (-180, 180].
    EXPECT_NEAR(g.undulationM(c.lat, c.lon > 180 ? c.lon - 360 : c.lon), c.n, 0.1);
  }
}
