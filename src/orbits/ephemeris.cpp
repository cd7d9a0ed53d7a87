#include "gnssray/orbits/ephemeris.hpp"

#include "gnssray/core/error.hpp"

#include <cctype>
#include <cstdio>

namespace gnssray {

std::string SatId::str() const {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%c%02d", system, prn);
  return buf;
}

std::optional<SatId> SatId::parse(std::string_view text) {
  if (text.empty()) {
    return std::nullopt;
  }
  SatId id;
  std::size_t pos = 0;
  if (text[0] == ' ' || std::isdigit(static_cast<unsigned char>(text[0]))) {
    id.system = 'G';
    while (pos < text.size() && text[pos] == ' ') {
      ++pos;
    }
  } else {
    id.system = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
    if (kKnownSystems.find(id.system) == std::string_view::npos && id.system != 'L') {
      return std::nullopt;
    }
    pos = 1;
    while (pos < text.size() && text[pos] == ' ') {
      ++pos; // SP3 writes "G 1" in some old files
    }
  }
  if (pos >= text.size()) {
    return std::nullopt;
  }
  int prn = 0;
  for (; pos < text.size(); ++pos) {
    if (!std::isdigit(static_cast<unsigned char>(text[pos]))) {
      return std::nullopt;
    }
    prn = prn * 10 + (text[pos] - '0');
    if (prn > 999) {
      return std::nullopt;
    }
  }
  id.prn = prn;
  return id;
}

std::string_view systemName(char system) {
  switch (system) {
  case 'G': return "GPS";
  case 'R': return "GLONASS";
  case 'E': return "Galileo";
  case 'C': return "BeiDou";
  case 'J': return "QZSS";
  case 'I': return "NavIC";
  case 'S': return "SBAS";
  default: return "unknown";
  }
}

void requireCoverage(const Ephemeris& eph, GpsTime first, GpsTime last) {
  const TimeSpan cov = eph.coverage();
  if (!cov.contains(first) || !cov.contains(last)) {
    const std::string asked =
        first == last ? formatIso8601Utc(first) : formatIso8601Utc(first) + " to " + formatIso8601Utc(last);
    throw ProcessingError("time " + asked + " is outside the orbit coverage " + formatIso8601Utc(cov.first) + " to " +
                          formatIso8601Utc(cov.last) + " (" + formatGpst(cov.first) + " to " + formatGpst(cov.last) +
                          ") of " + eph.description() + "; orbits are never extrapolated");
  }
}

} // namespace gnssray
