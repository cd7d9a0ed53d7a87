// libFuzzer target for the SP3 reader and the orbit store built from what it accepts. Any input
// must either parse or throw gnssray::Error; an accepted file must give a store whose states
// are finite. Crashes, sanitizer reports and other exceptions are findings.
#include "gnssray/core/error.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto file = gnssray::parseSp3(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.sp3");
    const gnssray::Sp3Ephemeris store({file});
    const auto cov = store.coverage();
    const double span = cov.last - cov.first;
    for (const auto& sat : store.satellites()) {
      for (int k = 0; k <= 8; ++k) {
        const auto st = store.state(sat, cov.first + span * k / 8.0);
        if (st && (!st->positionM.allFinite() || !st->velocityMps.allFinite())) {
          __builtin_trap();
        }
      }
    }
  } catch (const gnssray::Error&) {
    // Rejected input, reported as it should be.
  }
  return 0;
}
