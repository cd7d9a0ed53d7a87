#pragma once
// The rule both observation readers (RINEX, NMEA) apply to the epochs they read: returned in
// time order, each time once (docs/observations.md, "Repeated and out-of-order epochs").
#include "gnssray/obs/observations.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// Where an epoch's records are: the file (index into the reader's list of sources) and the
/// lines of its first and last records (1-based).
struct EpochOrigin {
  std::size_t source = 0;
  std::uint64_t firstLine = 0, lastLine = 0;
};

/// Why two epochs of the same time differ ("" when they hold the same records): the first
/// difference (epoch flag, GGA fix, then satellite by satellite: presence, elevation and azimuth,
/// C/N0 of every signal, GSA use).
std::string epochDifference(const ObservationEpoch& a, const ObservationEpoch& b);

/// Puts set.epochs (as read, origins[k] the place of epochs[k], naming files of `sources`) in
/// time order, stably: an epoch earlier than the one before it is counted in outOfOrderEpochs; an
/// epoch whose time comes again with the same records is kept once (the first copy) and counted
/// in duplicateEpochs. Throws InputError at the second copy when the records differ, naming both
/// places and the first difference; `kind` ("NMEA", "RINEX") starts the message.
void putEpochsInTimeOrder(ObservationSet& set, const std::vector<EpochOrigin>& origins,
                          const std::vector<std::string>& sources, std::string_view kind);

/// Sets set.positionEcef to the first epoch's fix (NMEA GGA, GnssLogger Fix), when an epoch has one.
void positionFromFirstFix(ObservationSet& set);

} // namespace gnssray
