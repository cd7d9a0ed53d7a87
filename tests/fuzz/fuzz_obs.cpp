// libFuzzer target for the observation readers (src/obs): GNSSRAY_FUZZ_MODE selects
//  1  parseRinexObservations on the input text (RINEX 2.11/3.0x and Hatanaka CRINEX 1.0/3.0),
//  2  parseNmea on the input text,
//  3  readObservations on the input stored as a file (gzip / Unix compress by magic, then RINEX
//     or NMEA by content): the decompressors and the dispatch,
//  4  parseGnssLogger on the input text (Android GnssLogger Raw, Status and Fix records),
//  5  parseTrack on the input text (CSV, GPX, KML trajectories and routes; validation module).
// Any input must give a set whose epochs are in time order with finite C/N0, or throw
// gnssray::Error; anything else is a finding.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/obs/observations.hpp"
#include "gnssray/validation/receiver_track.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace {

[[maybe_unused]] void check(const gnssray::ObservationSet& set) {
  for (std::size_t i = 0; i < set.epochs.size(); ++i) {
    if (i > 0 && set.epochs[i].time < set.epochs[i - 1].time) {
      __builtin_trap(); // epochs are documented to be in time order
    }
    for (const auto& s : set.epochs[i].satellites) {
      for (const auto& g : s.signals) {
        if (!std::isfinite(g.cn0DbHz)) {
          __builtin_trap(); // a reader accepted a C/N0 it should have refused
        }
      }
    }
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  try {
#if GNSSRAY_FUZZ_MODE == 1
    check(parseRinexObservations(fuzz::text(data, size), "fuzz.rnx"));
#elif GNSSRAY_FUZZ_MODE == 2
    check(parseNmea(fuzz::text(data, size), "fuzz.nmea"));
#elif GNSSRAY_FUZZ_MODE == 3
    check(readObservations(fuzz::writeInput(data, size, ".obs")));
#elif GNSSRAY_FUZZ_MODE == 4
    check(parseGnssLogger(fuzz::text(data, size), "fuzz.txt"));
#else
    for (const auto& p : parseTrack(fuzz::text(data, size), "fuzz.kml").points) {
      if (!(std::abs(p.latDeg) <= 90.0) || !std::isfinite(p.lonDeg) || (p.heightM && !std::isfinite(*p.heightM))) {
        __builtin_trap(); // a track point the reader should have refused
      }
    }
#endif
  } catch (const Error&) {
    // Rejected with a message naming the file and the line.
  }
  return 0;
}
