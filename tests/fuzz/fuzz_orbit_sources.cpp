// libFuzzer target for the orbit sources of issue 23: GNSSRAY_FUZZ_MODE selects
//  1  parseRinexNav and the broadcast store built from what it accepts,
//  2  parseYuma, 3  parseSem, 4  parseGalileoAlmanacXml, and the almanac store,
//  5  parseTle and the SGP4 store,
//  6  loadOrbits on the input stored as a file (gzip / Unix compress by magic, then the kind by
//     content through the registry).
// Any input must parse (and give a store whose states are finite) or throw gnssray::Error;
// crashes, sanitizer reports, hangs and other exceptions are findings.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/orbits/almanac.hpp"
#include "gnssray/orbits/broadcast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/orbits/rinex_nav.hpp"
#include "gnssray/orbits/tle.hpp"

#include <cstddef>
#include <cstdint>

namespace {

// States at nine instants across the coverage must be finite where they exist.
void check(const gnssray::Ephemeris& eph) {
  const auto cov = eph.coverage();
  const double span = cov.last - cov.first;
  for (const auto& sat : eph.satellites()) {
    for (int k = 0; k <= 8; ++k) {
      const auto t = cov.first + span * k / 8.0;
      if (!eph.covers(t)) {
        continue;
      }
      const auto st = eph.state(sat, t);
      if (st && (!st->positionM.allFinite() || !st->velocityMps.allFinite())) {
        __builtin_trap();
      }
    }
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  [[maybe_unused]] const auto text = fuzz::text(data, size);
  AlmanacReadOptions near;
  near.near = GpsTime::fromWeekSeconds(2000, 0.0);
  try {
#if GNSSRAY_FUZZ_MODE == 1
    check(BroadcastEphemeris({parseRinexNav(text, "fuzz.rnx")}));
#elif GNSSRAY_FUZZ_MODE == 2
    check(AlmanacEphemeris({parseYuma(text, "fuzz.alm", near)}));
#elif GNSSRAY_FUZZ_MODE == 3
    check(AlmanacEphemeris({parseSem(text, "fuzz.al3", near)}));
#elif GNSSRAY_FUZZ_MODE == 4
    check(AlmanacEphemeris({parseGalileoAlmanacXml(text, "fuzz.xml", near)}));
#elif GNSSRAY_FUZZ_MODE == 5
    check(TleEphemeris({parseTle(text, "fuzz.tle")}));
#else
    OrbitLoadOptions options;
    options.near = near.near;
    check(*loadOrbits({fuzz::writeInput(data, size, ".orb").string()}, nullptr, options));
#endif
  } catch (const Error&) {
    // Rejected with a message naming the file, the line and the field.
  }
  return 0;
}
