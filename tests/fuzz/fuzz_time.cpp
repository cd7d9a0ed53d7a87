// libFuzzer target for the time and list options: ISO 8601 instants, durations, time scale names
// and altitude lists (--at, --step, --scale, --altitudes). The first byte picks the parser, the
// rest is the text. Any text must parse or throw gnssray::Error; a parsed instant must format
// without throwing, a duration and an altitude range must be finite.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/forecast/plan.hpp"
#include "gnssray/time/time.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  if (size == 0) {
    return 0;
  }
  const auto text = fuzz::text(data + 1, size - 1);
  try {
    switch (data[0] % 4) {
    case 0: {
      const GpsTime t = parseIso8601(text);
      (void)formatIso8601Utc(t, 3);
      (void)formatGpst(t, 3);
      break;
    }
    case 1:
      if (!std::isfinite(parseDuration(text))) {
        __builtin_trap(); // a duration is a finite number of seconds
      }
      break;
    case 2: (void)parseTimeScale(text); break;
    default: {
      // A list passes values through (the command range-checks them); a range must be finite.
      const auto altitudes = parseAltitudes(text);
      const bool range = text.find(':') != std::string_view::npos;
      for (const double a : altitudes) {
        if (range && !std::isfinite(a)) {
          __builtin_trap();
        }
      }
    }
    }
  } catch (const Error&) {
    // Rejected with a message.
  }
  return 0;
}
