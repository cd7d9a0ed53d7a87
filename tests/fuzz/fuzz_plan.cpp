// libFuzzer target for the forecast plan readers (src/forecast/plan.cpp): CSV, GeoJSON or KML by
// GNSSRAY_FUZZ_EXT. Any input must give a plan whose waypoints are finite and in range, or throw
// gnssray::Error; anything else is a finding.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/forecast/plan.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  const auto path = fuzz::writeInput(data, size, GNSSRAY_FUZZ_EXT);
  try {
    const Plan plan = loadPlan(path);
    for (const auto& w : plan.waypoints) {
      if (!(std::abs(w.latDeg) <= 90.0) || !(std::abs(w.lonDeg) <= 360.0) || (w.altM && !std::isfinite(*w.altM))) {
        __builtin_trap(); // the reader accepted a waypoint it should have refused
      }
    }
  } catch (const Error&) {
    // Rejected with a message naming the file and the line or feature.
  }
  return 0;
}
