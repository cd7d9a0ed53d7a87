// libFuzzer target for the point-cloud readers behind openPointCloud (LAS, LAZ through the laz
// crate, PCD and PLY through PCL, XYZ/CSV text), one binary per format: GNSSRAY_FUZZ_EXT is the
// extension the input is stored under. Any input must open and read to the end or throw
// gnssray::Error; a crash, a sanitizer report, another exception or an allocation the input's
// size does not justify (libFuzzer -malloc_limit_mb) is a finding.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/lidar/point_cloud.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  const auto path = fuzz::writeInput(data, size, GNSSRAY_FUZZ_EXT);
  try {
    const auto reader = openPointCloud(path);
    (void)reader->info();
    static std::array<LidarPoint, 4096> chunk;
    // A 64 kB input cannot justify more than a few million points (LAZ compresses a constant
    // record to a few bits); stop there so that a valid highly compressed file is not a timeout.
    std::size_t total = 0;
    while (total < 4'000'000) {
      const std::size_t n = reader->read(chunk);
      if (n == 0) {
        break;
      }
      total += n;
    }
  } catch (const Error&) {
    // Rejected with a message: the expected outcome for most inputs.
  }
  return 0;
}
