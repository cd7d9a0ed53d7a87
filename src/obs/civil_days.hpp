#pragma once
// Calendar days for the readers whose times are days and times of day (NMEA) or Unix
// milliseconds (GnssLogger).
#include "gnssray/time/time.hpp"

#include <cstdint>

namespace gnssray {

/// The calendar date of day `z` counted from 1970-01-01 (the inverse of daysFromCivil; H.
/// Hinnant's civil_from_days algorithm, public domain).
CalendarTime civilFromDays(std::int64_t z);

/// The instant of a Unix time in milliseconds (UTC, leap seconds not counted, as Android writes
/// it) in GPST.
GpsTime fromUnixMillis(std::int64_t unixMs);

} // namespace gnssray
