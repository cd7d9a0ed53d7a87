#include "gnssray/time/time.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace gnssray {

namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kSecondsPerDay = 86'400;
constexpr std::int64_t kSecondsPerWeek = 604'800;
constexpr std::int64_t kGpsEpochDays = 3657; // 1980-01-06 in days since 1970-01-01
constexpr std::int64_t kTaiMinusGpst = 19;
constexpr std::int64_t kGpstMinusBdt = 14;
constexpr std::int64_t kGlonasstMinusUtc = 3 * 3600;

struct LeapEntry {
  int year;
  int month;
  int taiMinusUtc; // in force from 00:00:00 UTC of the first day of this month
};

// IERS Bulletin C: every step of TAI - UTC since 1972 (no leap second since 2017-01-01).
constexpr std::array<LeapEntry, 28> kLeapTable{{
    {1972, 1, 10}, {1972, 7, 11}, {1973, 1, 12}, {1974, 1, 13}, {1975, 1, 14}, {1976, 1, 15}, {1977, 1, 16},
    {1978, 1, 17}, {1979, 1, 18}, {1980, 1, 19}, {1981, 7, 20}, {1982, 7, 21}, {1983, 7, 22}, {1985, 7, 23},
    {1988, 1, 24}, {1990, 1, 25}, {1991, 1, 26}, {1992, 7, 27}, {1993, 7, 28}, {1994, 7, 29}, {1996, 1, 30},
    {1997, 7, 31}, {1999, 1, 32}, {2006, 1, 33}, {2009, 1, 34}, {2012, 7, 35}, {2015, 7, 36}, {2017, 1, 37},
}};

// Day (since the GPS epoch) on which each table entry takes effect.
std::int64_t entryDay(const LeapEntry& e) { return daysFromCivil(e.year, e.month, 1) - kGpsEpochDays; }

// TAI - UTC in force on a UTC date given as days since the GPS epoch.
int offsetOnUtcDay(std::int64_t day) {
  int off = kLeapTable.front().taiMinusUtc;
  for (const auto& e : kLeapTable) {
    if (entryDay(e) <= day) {
      off = e.taiMinusUtc;
    }
  }
  return off;
}

void civilFromDays(std::int64_t z, int& y, int& m, int& d) {
  // Days since 1970-01-01 to a proleptic Gregorian date (H. Hinnant's algorithm).
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t yy = static_cast<std::int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yy + (m <= 2 ? 1 : 0));
}

int daysInMonth(int y, int m) {
  static constexpr std::array<int, 12> kDays{31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return (m == 2 && leap) ? 29 : kDays[static_cast<std::size_t>(m - 1)];
}

std::string calendarText(const CalendarTime& c) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%s", c.year, c.month, c.day, c.hour, c.minute,
                formatFixed(c.second, 3).c_str());
  return buf;
}

// GpsTime holds int64 nanoseconds since 1980-01-06: about +/-292 years. Calendar input is kept
// to years whose every instant fits, with room for the scale offsets.
constexpr int kMinCalendarYear = 1700;
constexpr int kMaxCalendarYear = 2261;

void validate(const CalendarTime& c) {
  if (c.year < kMinCalendarYear || c.year > kMaxCalendarYear) {
    throw ConfigurationError("year " + std::to_string(c.year) + " is outside " + std::to_string(kMinCalendarYear) +
                             "-" + std::to_string(kMaxCalendarYear) +
                             " (the span of GPS time in nanoseconds): invalid date " + calendarText(c));
  }
  if (c.month < 1 || c.month > 12 || c.day < 1 || c.day > daysInMonth(c.year, c.month) || c.hour < 0 || c.hour > 23 ||
      c.minute < 0 || c.minute > 59 || !(c.second >= 0.0) || !(c.second < 61.0)) {
    throw ConfigurationError("invalid date or time " + calendarText(c));
  }
}

// Splits seconds into whole seconds and nanoseconds, rounding to the nearest nanosecond.
std::int64_t secondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

// Nanoseconds of a continuous count (no leap seconds) since the GPS epoch for a reading.
std::int64_t countNs(const CalendarTime& c) {
  const std::int64_t day = daysFromCivil(c.year, c.month, c.day) - kGpsEpochDays;
  return (day * kSecondsPerDay + c.hour * 3600 + c.minute * 60) * kNsPerSecond + secondsToNs(c.second);
}

CalendarTime calendarFromCountNs(std::int64_t ns) {
  std::int64_t secs = ns / kNsPerSecond;
  std::int64_t frac = ns % kNsPerSecond;
  if (frac < 0) {
    frac += kNsPerSecond;
    secs -= 1;
  }
  std::int64_t day = secs / kSecondsPerDay;
  std::int64_t sod = secs % kSecondsPerDay;
  if (sod < 0) {
    sod += kSecondsPerDay;
    day -= 1;
  }
  CalendarTime c;
  civilFromDays(day + kGpsEpochDays, c.year, c.month, c.day);
  c.hour = static_cast<int>(sod / 3600);
  c.minute = static_cast<int>((sod % 3600) / 60);
  c.second = static_cast<double>(sod % 60) + static_cast<double>(frac) * 1e-9;
  return c;
}

// Moves a reading by whole minutes, carrying into hours and days; the seconds are untouched so
// that a leap-second reading (second >= 60) survives the shift.
CalendarTime shiftMinutes(CalendarTime c, std::int64_t minutes) {
  std::int64_t total = static_cast<std::int64_t>(c.hour) * 60 + c.minute + minutes;
  std::int64_t dayShift = total >= 0 ? total / 1440 : -((-total + 1439) / 1440);
  total -= dayShift * 1440;
  const std::int64_t day = daysFromCivil(c.year, c.month, c.day) + dayShift;
  civilFromDays(day, c.year, c.month, c.day);
  c.hour = static_cast<int>(total / 60);
  c.minute = static_cast<int>(total % 60);
  return c;
}

GpsTime fromUtcCalendar(const CalendarTime& c) {
  validate(c);
  const std::int64_t day = daysFromCivil(c.year, c.month, c.day) - kGpsEpochDays;
  const int off = offsetOnUtcDay(day);
  if (c.second >= 60.0) {
    const bool leapDay = c.hour == 23 && c.minute == 59 && offsetOnUtcDay(day + 1) == off + 1;
    if (!leapDay) {
      throw ConfigurationError("second 60 is only valid during a leap second, not at " + calendarText(c));
    }
  }
  return GpsTime::fromNanoseconds(countNs(c) + (off - kTaiMinusGpst) * kNsPerSecond);
}

CalendarTime toUtcCalendar(GpsTime t) {
  const std::int64_t taiNs = t.nanoseconds() + kTaiMinusGpst * kNsPerSecond;
  // Instant (as TAI count) at which each table entry begins.
  std::size_t k = 0;
  for (std::size_t i = 0; i < kLeapTable.size(); ++i) {
    const std::int64_t start = (entryDay(kLeapTable[i]) * kSecondsPerDay + kLeapTable[i].taiMinusUtc) * kNsPerSecond;
    if (taiNs >= start) {
      k = i;
    }
  }
  const int off = kLeapTable[k].taiMinusUtc;
  if (k + 1 < kLeapTable.size()) {
    const auto& next = kLeapTable[k + 1];
    const std::int64_t nextStart = (entryDay(next) * kSecondsPerDay + next.taiMinusUtc) * kNsPerSecond;
    if (next.taiMinusUtc == off + 1 && taiNs >= nextStart - kNsPerSecond) {
      // Inside the inserted second: reads 23:59:60.x of the day before.
      // (off + 1) puts the count at 23:59:59.x; the reading is one second later, 23:59:60.x.
      CalendarTime c = calendarFromCountNs(taiNs - (off + 1) * kNsPerSecond);
      c.second += 1.0;
      return c;
    }
  }
  return calendarFromCountNs(taiNs - off * kNsPerSecond);
}

} // namespace

std::int64_t daysFromCivil(int year, int month, int day) {
  const std::int64_t y = static_cast<std::int64_t>(year) - (month <= 2 ? 1 : 0);
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned mp = static_cast<unsigned>(month > 2 ? month - 3 : month + 9);
  const unsigned doy = (153 * mp + 2) / 5 + static_cast<unsigned>(day) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

TimeScale parseTimeScale(std::string_view name) {
  const std::string n = toLower(trim(name));
  if (n == "gps" || n == "gpst") return TimeScale::GPST;
  if (n == "utc") return TimeScale::UTC;
  if (n == "tai") return TimeScale::TAI;
  if (n == "glo" || n == "glonasst" || n == "glot") return TimeScale::GLONASST;
  if (n == "gal" || n == "gst") return TimeScale::GST;
  if (n == "bdt" || n == "bds") return TimeScale::BDT;
  if (n == "qzs" || n == "qzsst") return TimeScale::QZSST;
  if (n == "irn" || n == "irnsst") return TimeScale::IRNSST;
  throw ConfigurationError("unknown time scale '" + std::string(name) +
                           "', expected one of GPS UTC TAI GLO GAL BDT QZS IRN");
}

std::string_view timeScaleName(TimeScale scale) {
  switch (scale) {
  case TimeScale::GPST: return "GPST";
  case TimeScale::UTC: return "UTC";
  case TimeScale::TAI: return "TAI";
  case TimeScale::GLONASST: return "GLONASST";
  case TimeScale::GST: return "GST";
  case TimeScale::BDT: return "BDT";
  case TimeScale::QZSST: return "QZSST";
  case TimeScale::IRNSST: return "IRNSST";
  }
  return "?";
}

GpsTime GpsTime::fromSeconds(double seconds) { return GpsTime(secondsToNs(seconds)); }

GpsTime GpsTime::fromWeekSeconds(int week, double secondsOfWeek) {
  return GpsTime(static_cast<std::int64_t>(week) * kSecondsPerWeek * kNsPerSecond + secondsToNs(secondsOfWeek));
}

int GpsTime::week() const {
  const std::int64_t w = kSecondsPerWeek * kNsPerSecond;
  return static_cast<int>(m_ns >= 0 ? m_ns / w : -((-m_ns + w - 1) / w));
}

double GpsTime::secondsOfWeek() const {
  const std::int64_t w = kSecondsPerWeek * kNsPerSecond;
  return static_cast<double>(m_ns - static_cast<std::int64_t>(week()) * w) * 1e-9;
}

GpsTime GpsTime::operator+(double seconds) const { return GpsTime(m_ns + secondsToNs(seconds)); }

int taiMinusUtc(GpsTime t) {
  const CalendarTime c = toUtcCalendar(t);
  const std::int64_t day = daysFromCivil(c.year, c.month, c.day) - kGpsEpochDays;
  return offsetOnUtcDay(day);
}

GpsTime fromCalendar(const CalendarTime& cal, TimeScale scale) {
  switch (scale) {
  case TimeScale::UTC: return fromUtcCalendar(cal);
  case TimeScale::GLONASST: {
    validate(cal);
    return fromUtcCalendar(shiftMinutes(cal, -kGlonasstMinusUtc / 60));
  }
  default: break;
  }
  validate(cal);
  if (cal.second >= 60.0) {
    throw ConfigurationError("second 60 does not exist in " + std::string(timeScaleName(scale)) + ": " +
                             calendarText(cal));
  }
  const std::int64_t ns = countNs(cal);
  switch (scale) {
  case TimeScale::TAI: return GpsTime::fromNanoseconds(ns - kTaiMinusGpst * kNsPerSecond);
  case TimeScale::BDT: return GpsTime::fromNanoseconds(ns + kGpstMinusBdt * kNsPerSecond);
  default: return GpsTime::fromNanoseconds(ns); // GPST, GST, QZSST, IRNSST
  }
}

CalendarTime toCalendar(GpsTime t, TimeScale scale) {
  switch (scale) {
  case TimeScale::UTC: return toUtcCalendar(t);
  case TimeScale::GLONASST: return shiftMinutes(toUtcCalendar(t), kGlonasstMinusUtc / 60);
  case TimeScale::TAI: return calendarFromCountNs(t.nanoseconds() + kTaiMinusGpst * kNsPerSecond);
  case TimeScale::BDT: return calendarFromCountNs(t.nanoseconds() - kGpstMinusBdt * kNsPerSecond);
  default: return calendarFromCountNs(t.nanoseconds());
  }
}

namespace {

[[noreturn]] void badIso(std::string_view text) {
  throw ConfigurationError("invalid time '" + std::string(text) +
                           "', expected ISO 8601 such as 2021-04-28T19:00:00Z, 2021-04-28T21:00:00.5+02:00 or "
                           "2021-04-28 19:00");
}

int digits(std::string_view s, std::size_t pos, std::size_t n, std::string_view text) {
  if (pos + n > s.size()) {
    badIso(text);
  }
  int v = 0;
  for (std::size_t i = pos; i < pos + n; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) {
      badIso(text);
    }
    v = v * 10 + (s[i] - '0');
  }
  return v;
}

} // namespace

GpsTime parseIso8601(std::string_view text, TimeScale bareScale) {
  const std::string_view s = trim(text);
  CalendarTime c;
  c.year = digits(s, 0, 4, text);
  if (s.size() < 10 || s[4] != '-' || s[7] != '-') {
    badIso(text);
  }
  c.month = digits(s, 5, 2, text);
  c.day = digits(s, 8, 2, text);
  std::size_t pos = 10;
  c.hour = 0;
  c.minute = 0;
  c.second = 0.0;
  if (pos < s.size() && (s[pos] == 'T' || s[pos] == 't' || s[pos] == ' ')) {
    c.hour = digits(s, pos + 1, 2, text);
    if (pos + 3 >= s.size() || s[pos + 3] != ':') {
      badIso(text);
    }
    c.minute = digits(s, pos + 4, 2, text);
    pos += 6;
    if (pos < s.size() && s[pos] == ':') {
      std::size_t end = pos + 1;
      while (end < s.size() && (std::isdigit(static_cast<unsigned char>(s[end])) || s[end] == '.')) {
        ++end;
      }
      const std::string_view secText = s.substr(pos + 1, end - pos - 1);
      if (secText.size() < 2 || secText[0] == '.' || secText[1] == '.' || secText.find('.', 2) != secText.rfind('.')) {
        badIso(text);
      }
      const auto sec = parseDouble(secText);
      if (!sec) {
        badIso(text);
      }
      c.second = *sec;
      pos = end;
    }
  }
  TimeScale scale = bareScale;
  std::int64_t offsetMinutes = 0;
  if (pos < s.size()) {
    if ((s[pos] == 'Z' || s[pos] == 'z') && pos + 1 == s.size()) {
      scale = TimeScale::UTC;
    } else if (s[pos] == '+' || s[pos] == '-') {
      const int sign = s[pos] == '+' ? 1 : -1;
      const int oh = digits(s, pos + 1, 2, text);
      std::size_t mpos = pos + 3;
      if (mpos < s.size() && s[mpos] == ':') {
        ++mpos;
      }
      const int om = mpos < s.size() ? digits(s, mpos, 2, text) : 0;
      if ((mpos < s.size() && mpos + 2 != s.size()) || oh > 23 || om > 59) {
        badIso(text);
      }
      offsetMinutes = sign * (oh * 60 + om);
      scale = TimeScale::UTC;
    } else {
      badIso(text);
    }
  }
  try {
    validate(c);
  } catch (const ConfigurationError&) {
    badIso(text);
  }
  if (offsetMinutes != 0) {
    c = shiftMinutes(c, -offsetMinutes);
  }
  return fromCalendar(c, scale);
}

namespace {
std::string formatCalendar(const CalendarTime& c, int decimals) {
  // Round the seconds first so that 59.9996 never prints as 60.000 on an ordinary minute.
  std::string sec = formatFixed(c.second, decimals);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:", c.year, c.month, c.day, c.hour, c.minute);
  if (sec.size() == 1 || sec[1] == '.') {
    sec.insert(0, "0");
  }
  return std::string(buf) + sec;
}

GpsTime roundTo(GpsTime t, int decimals) {
  std::int64_t unit = kNsPerSecond;
  for (int i = 0; i < decimals && unit > 1; ++i) {
    unit /= 10;
  }
  std::int64_t ns = t.nanoseconds();
  const std::int64_t r = ((ns % unit) + unit) % unit;
  ns = r * 2 >= unit ? ns - r + unit : ns - r;
  return GpsTime::fromNanoseconds(ns);
}
} // namespace

std::string formatIso8601Utc(GpsTime t, int decimals) {
  return formatCalendar(toCalendar(roundTo(t, decimals), TimeScale::UTC), decimals) + "Z";
}

std::string formatGpst(GpsTime t, int decimals) {
  return formatCalendar(toCalendar(roundTo(t, decimals), TimeScale::GPST), decimals) + " GPST";
}

double parseDuration(std::string_view text) {
  const std::string_view s = trim(text);
  if (s.empty()) {
    throw ConfigurationError("empty duration, expected for example 30s, 10min, 2h");
  }
  double total = 0.0;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t end = pos;
    while (end < s.size() && (std::isdigit(static_cast<unsigned char>(s[end])) || s[end] == '.')) {
      ++end;
    }
    const auto value = parseDouble(s.substr(pos, end - pos));
    std::size_t uend = end;
    while (uend < s.size() && std::isalpha(static_cast<unsigned char>(s[uend]))) {
      ++uend;
    }
    const std::string_view unit = s.substr(end, uend - end);
    double scale = 0.0;
    if (unit.empty() || unit == "s" || unit == "sec")
      scale = 1.0;
    else if (unit == "ms")
      scale = 1e-3;
    else if (unit == "min" || unit == "m")
      scale = 60.0;
    else if (unit == "h")
      scale = 3600.0;
    else if (unit == "d")
      scale = 86400.0;
    if (!value || scale == 0.0 || (unit.empty() && uend != s.size())) {
      throw ConfigurationError("invalid duration '" + std::string(text) +
                               "', expected for example 30s, 10min, 2h, 1.5h, 1d");
    }
    total += *value * scale;
    pos = uend;
  }
  if (!std::isfinite(total)) {
    throw ConfigurationError("duration '" + printable(text) + "' is too long to represent in seconds");
  }
  return total;
}

} // namespace gnssray
