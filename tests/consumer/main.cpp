// Links the installed static library and checks closed-form values through its public API; given a
// LAS or LAZ file, also reads it through the installed package (covering the LAZ decoder that the
// static library carries).
#include <gnssray/core/version.hpp>
#include <gnssray/geodesy/geodesy.hpp>
#include <gnssray/lidar/point_cloud.hpp>
#include <gnssray/time/time.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  // The equator at the prime meridian lies one semi-major axis (6378137 m) from the centre.
  const auto ecef = gnssray::geodeticToEcef({0.0, 0.0, 0.0});
  const auto t = gnssray::parseIso8601("2017-01-01T00:00:00Z");
  std::printf("gnssray %s: x=%.3f GPST-UTC=%d\n", gnssray::versionString().c_str(), ecef.x(), gnssray::gpstMinusUtc(t));
  if (std::abs(ecef.x() - 6378137.0) > 1e-6 || gnssray::gpstMinusUtc(t) != 18) {
    return 1;
  }
  if (argc > 1) {
    auto reader = gnssray::openPointCloud(argv[1]);
    std::vector<gnssray::LidarPoint> buf(65536);
    std::uint64_t n = 0;
    while (const auto got = reader->read(buf)) {
      n += got;
    }
    std::printf("%s: %llu of %llu points\n", reader->info().format.c_str(), static_cast<unsigned long long>(n),
                static_cast<unsigned long long>(reader->info().pointCount));
    return n == reader->info().pointCount && n > 0 ? 0 : 1;
  }
  return 0;
}
