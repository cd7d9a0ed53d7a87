#pragma once
// Time scales of GNSS and the conversions between them. Every instant inside gnssray is a
// GpsTime: integer nanoseconds of GPS Time (GPST) since the GPS epoch 1980-01-06T00:00:00.
// UTC enters only at the edges (parsing user input, printing), through the leap-second table.

#include <cstdint>
#include <string>
#include <string_view>

namespace gnssray {

/// Time scales found in SP3 headers and user input.
/// GPST and TAI differ by a constant 19 s; GST (Galileo), QZSST and IRNSST are aligned with
/// GPST; BDT = GPST - 14 s; UTC and GLONASST (= UTC + 3 h) follow leap seconds.
enum class TimeScale { GPST, UTC, TAI, GLONASST, GST, BDT, QZSST, IRNSST };

/// Parses "GPS", "UTC", "TAI", "GLO", "GAL", "BDT", "QZS", "IRN" (SP3 %c spelling) and
/// the long names "gpst", "glonasst", "gst", case-insensitively. Throws ConfigurationError.
TimeScale parseTimeScale(std::string_view name);
std::string_view timeScaleName(TimeScale scale);

/// An instant, as integer nanoseconds of GPST since 1980-01-06T00:00:00 GPST. The range,
/// +/-292 years, covers every GNSS epoch; the resolution is exact for SP3's 1e-8 s epochs.
class GpsTime {
public:
  constexpr GpsTime() = default;
  static constexpr GpsTime fromNanoseconds(std::int64_t ns) { return GpsTime(ns); }
  /// @param seconds  seconds of GPST since the GPS epoch (may be fractional)
  static GpsTime fromSeconds(double seconds);
  /// @param week  GPS week number, counted from 1980-01-06 without rollover
  /// @param secondsOfWeek  seconds into the week, [0, 604800)
  static GpsTime fromWeekSeconds(int week, double secondsOfWeek);

  constexpr std::int64_t nanoseconds() const { return m_ns; }
  /// Seconds of GPST since the GPS epoch, as a double (microsecond-exact for centuries).
  double seconds() const { return static_cast<double>(m_ns) * 1e-9; }
  int week() const;
  double secondsOfWeek() const;

  /// Shifted by a duration in seconds (rounded to the nanosecond).
  GpsTime operator+(double seconds) const;
  GpsTime operator-(double seconds) const { return *this + (-seconds); }
  /// Difference in seconds.
  double operator-(GpsTime other) const { return static_cast<double>(m_ns - other.m_ns) * 1e-9; }
  constexpr auto operator<=>(const GpsTime&) const = default;

private:
  constexpr explicit GpsTime(std::int64_t ns) : m_ns(ns) {}
  std::int64_t m_ns = 0;
};

/// A broken-down civil date and time in some time scale. `second` may reach 60.x during a
/// positive leap second in UTC (and GLONASST).
struct CalendarTime {
  int year = 1980;
  int month = 1;
  int day = 6;
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

/// The instant that reads `cal` in time scale `scale`. Throws ConfigurationError for impossible dates
/// (month 13, Feb 30, second 60 outside a leap second).
GpsTime fromCalendar(const CalendarTime& cal, TimeScale scale);

/// The reading of instant `t` in time scale `scale`; in UTC a leap second reads 23:59:60.
CalendarTime toCalendar(GpsTime t, TimeScale scale);

/// TAI - UTC in seconds in force at instant `t` (10 before 1972 is not modelled: instants
/// before 1980-01-06 are outside GPS and give 19).
int taiMinusUtc(GpsTime t);

/// GPST - UTC in seconds at instant `t` (18 s since 2017-01-01).
inline int gpstMinusUtc(GpsTime t) { return taiMinusUtc(t) - 19; }

/// Parses ISO 8601: "2021-04-28T19:00:00Z", "2021-04-28T19:00:00.250Z", "2021-04-28 21:00:00+02:00",
/// "2021-04-28T19:00" (seconds optional). A time without 'Z' or an offset is read in
/// `bareScale` (UTC unless the user asked for --time-scale gpst). Throws ConfigurationError naming the
/// text and the expected form.
GpsTime parseIso8601(std::string_view text, TimeScale bareScale = TimeScale::UTC);

/// Formats `t` as ISO 8601 UTC, "2021-04-28T19:00:00Z", with `decimals` fractional digits.
std::string formatIso8601Utc(GpsTime t, int decimals = 0);

/// Formats `t` as a GPST reading, "2021-04-28T19:00:18 GPST".
std::string formatGpst(GpsTime t, int decimals = 0);

/// Parses a duration: "30s", "10min", "2h", "1d", "1.5h", "90" (seconds), "500ms".
/// Returns seconds. Throws ConfigurationError.
double parseDuration(std::string_view text);

/// Days since 1970-01-01 of a proleptic Gregorian date (negative before).
std::int64_t daysFromCivil(int year, int month, int day);

} // namespace gnssray
