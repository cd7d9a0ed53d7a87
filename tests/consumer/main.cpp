// Links the installed static library and checks one closed-form value through its public API.
#include <gnssray/core/version.hpp>
#include <gnssray/geodesy/geodesy.hpp>
#include <gnssray/time/time.hpp>

#include <cmath>
#include <cstdio>

int main() {
  // The equator at the prime meridian lies one semi-major axis (6378137 m) from the centre.
  const auto ecef = gnssray::geodeticToEcef({0.0, 0.0, 0.0});
  const auto t = gnssray::parseIso8601("2017-01-01T00:00:00Z");
  std::printf("gnssray %s: x=%.3f GPST-UTC=%d\n", gnssray::versionString().c_str(), ecef.x(), gnssray::gpstMinusUtc(t));
  return std::abs(ecef.x() - 6378137.0) < 1e-6 && gnssray::gpstMinusUtc(t) == 18 ? 0 : 1;
}
