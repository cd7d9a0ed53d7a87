// The observation model's small helpers and the CSV of `gnssray observed`.
#include "gnssray/obs/observations.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "obs/civil_days.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace gnssray {

CalendarTime civilFromDays(std::int64_t z) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  CalendarTime c;
  c.day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  c.month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  c.year = static_cast<int>(static_cast<std::int64_t>(yoe) + era * 400 + (c.month <= 2 ? 1 : 0));
  return c;
}

GpsTime fromUnixMillis(std::int64_t unixMs) {
  constexpr std::int64_t kDayMs = 86400000;
  const std::int64_t days = unixMs >= 0 ? unixMs / kDayMs : -((-unixMs + kDayMs - 1) / kDayMs);
  const std::int64_t msOfDay = unixMs - days * kDayMs;
  return GpsTime::fromNanoseconds(fromCalendar(civilFromDays(days), TimeScale::UTC).nanoseconds() + msOfDay * 1000000);
}

ReadCounts& ReadCounts::operator+=(const ReadCounts& o) {
  lines += o.lines;
  sentences += o.sentences;
  checksumFailures += o.checksumFailures;
  garbageLines += o.garbageLines;
  binaryLines += o.binaryLines;
  malformedSentences += o.malformedSentences;
  unknownSentences += o.unknownSentences;
  epochsWithoutDate += o.epochsWithoutDate;
  outOfOrderEpochs += o.outOfOrderEpochs;
  duplicateEpochs += o.duplicateEpochs;
  satelliteReports += o.satelliteReports;
  for (const auto& [why, n] : o.skippedReports) {
    skippedReports[why] += n;
  }
  return *this;
}

std::optional<double> SatelliteObservation::strongestCn0() const {
  std::optional<double> best;
  for (const auto& s : signals) {
    if (!best || s.cn0DbHz > *best) {
      best = s.cn0DbHz;
    }
  }
  return best;
}

namespace {

struct BandName {
  const char* name;
  const char* bands; ///< per system "G1R1E1..." pairs: system letter, band digit
};

// The bands across systems (ICD band plans; BeiDou B1I is band 2 in RINEX 3, B1C band 1).
const BandName kBandNames[] = {
    {"l1", "G1R1E1C1C2J1S1"},
    {"l2", "G2R2J2"},
    {"l5", "G5E5C5J5I5S5"},
    {"e5b", "E7C7"},
    {"l6", "E6C6J6"},
    {"g1", "R1"},
    {"g2", "R2"},
    {"e1", "E1"},
    {"e5a", "E5"},
    {"e6", "E6"},
    {"b1i", "C2"},
    {"b1c", "C1"},
    {"b1", "C1C2"},
    {"b2a", "C5"},
    {"b2i", "C7"},
    {"b2b", "C7"},
    {"b3", "C6"},
};

const BandName* bandName(std::string_view selector) {
  std::string lower(selector);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const auto& b : kBandNames) {
    if (lower == b.name) {
      return &b;
    }
  }
  return nullptr;
}

} // namespace

bool signalMatches(char system, std::string_view code, std::string_view selector) {
  if (selector.empty()) {
    return true;
  }
  if (code.empty()) {
    return false;
  }
  if (const BandName* b = bandName(selector)) {
    for (const char* p = b->bands; p[0] != 0 && p[1] != 0; p += 2) {
      if (p[0] == system && p[1] == code[0]) {
        return true;
      }
    }
    return false;
  }
  return code == selector || (selector.size() == 1 && code[0] == selector[0]);
}

void validateSignalSelector(std::string_view selector) {
  const bool digit = !selector.empty() && std::isdigit(static_cast<unsigned char>(selector[0])) != 0;
  if (selector.empty() || bandName(selector) || (digit && selector.size() <= 2)) {
    return;
  }
  throw ConfigurationError("signal '" + std::string(selector) +
                           "': expected a band digit (1), a RINEX code (1C) or a band across systems (L1, L2, L5, "
                           "E5b, L6) or of one system (G1, G2, E1, E5a, E6, B1I, B1C, B2a, B2I, B3)");
}

std::optional<double> SatelliteObservation::cn0(std::string_view selector) const {
  const bool acrossBands = bandName(selector) != nullptr;
  std::optional<double> best;
  for (const auto& s : signals) {
    if (signalMatches(sat.system, s.code, selector)) {
      if (!acrossBands) {
        return s.cn0DbHz; // a code, or the first signal on a band digit's band
      }
      best = best ? std::max(*best, s.cn0DbHz) : s.cn0DbHz;
    }
  }
  return best;
}

const SatelliteObservation* ObservationEpoch::find(const SatId& sat) const {
  const auto it = std::lower_bound(satellites.begin(), satellites.end(), sat,
                                   [](const SatelliteObservation& o, const SatId& s) { return o.sat < s; });
  return it != satellites.end() && it->sat == sat ? &*it : nullptr;
}

std::string formatObservationsCsv(const ObservationSet& set) {
  std::ostringstream out;
  out << "time_utc,sat,signal,cn0_dbhz,el_deg,az_deg\n";
  const auto opt = [](const std::optional<double>& v, int decimals) {
    return v ? formatFixed(*v, decimals) : std::string();
  };
  for (const auto& e : set.epochs) {
    const std::string t = formatIso8601Utc(e.time, 3);
    for (const auto& s : e.satellites) {
      const std::string tail = "," + opt(s.elevationDeg, 1) + "," + opt(s.azimuthDeg, 1) + "\n";
      if (s.signals.empty()) {
        out << t << "," << s.sat.str() << ",," << tail; // in view, not tracked
      }
      for (const auto& sig : s.signals) {
        out << t << "," << s.sat.str() << ",S" << sig.code << "," << formatFixed(sig.cn0DbHz, 3) << tail;
      }
    }
  }
  return out.str();
}

} // namespace gnssray
