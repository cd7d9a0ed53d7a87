#include "gnssray/orbits/ephemeris.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <cctype>
#include <cmath>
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

std::string_view orbitClassName(OrbitClass c) {
  switch (c) {
  case OrbitClass::Precise: return "precise";
  case OrbitClass::Broadcast: return "broadcast";
  case OrbitClass::Almanac: return "almanac";
  case OrbitClass::Tle: return "TLE";
  case OrbitClass::Nominal: return "nominal";
  }
  return "unknown";
}

namespace {

bool hasAge(const OrbitProvenance::Part& p) { return std::isfinite(p.minAgeDays) && std::isfinite(p.maxAgeDays); }

// "3.2 days", "3.2 to 3.4 days", "1 day" (one decimal; a range only when the ends print apart).
std::string ageText(const OrbitProvenance::Part& p) {
  const std::string lo = formatFixed(p.minAgeDays, 1), hi = formatFixed(p.maxAgeDays, 1);
  return (lo == hi ? lo : lo + " to " + hi) + " days";
}

bool stale(const OrbitProvenance::Part& p) { return hasAge(p) && p.maxAgeDays > p.goodForDays; }

} // namespace

bool OrbitProvenance::approximate() const {
  for (const auto& p : parts) {
    if (p.orbitClass == OrbitClass::Nominal || stale(p)) {
      return true;
    }
  }
  return false;
}

std::string OrbitProvenance::label() const {
  std::string out;
  for (const auto& p : parts) {
    out += (out.empty() ? "" : " + ") + std::string(orbitClassName(p.orbitClass));
    if (hasAge(p)) {
      out += " " + ageText(p) + " old";
    }
  }
  return out.empty() ? "none" : out;
}

std::string OrbitProvenance::approximateReason() const {
  std::string out;
  for (const auto& p : parts) {
    std::string why;
    if (p.orbitClass == OrbitClass::Nominal) {
      why = "nominal constellation";
    } else if (stale(p)) {
      why = std::string(orbitClassName(p.orbitClass)) + " " + ageText(p) + " old, beyond the " +
            formatFixed(p.goodForDays, 0) + " days it is good for";
    }
    if (!why.empty()) {
      out += (out.empty() ? "" : "; ") + why;
    }
  }
  return out;
}

std::string describeOrbits(const Ephemeris& eph, GpsTime first, GpsTime last) {
  const auto prov = eph.provenance(first, last);
  const std::string label = prov.label();
  // Nominal descriptions already say "(approximate)"; every other source names its class, or
  // why it is approximate (which names the class and age too).
  if (label == "nominal") {
    return eph.description();
  }
  const std::string reason = prov.approximateReason();
  return eph.description() + " (" + (reason.empty() ? label : reason) + ")";
}

std::string orbitApproximateReason(std::string_view orbitDescription) {
  // describeOrbits() writes a stale source's reason as "(... beyond the N days it is good for)".
  const auto open = orbitDescription.rfind(" (");
  if (open == std::string_view::npos || orbitDescription.back() != ')' ||
      orbitDescription.find("days it is good for", open) == std::string_view::npos) {
    return "nominal constellation";
  }
  return std::string(orbitDescription.substr(open + 2, orbitDescription.size() - open - 3));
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

void throwCoverageHole(const Ephemeris& eph, GpsTime t, GpsTime holeFirst, GpsTime holeLast) {
  const TimeSpan cov = eph.coverage();
  throw ProcessingError("time " + formatIso8601Utc(t) + " is outside the orbit coverage of " + eph.description() +
                        ": nothing is valid from " + formatIso8601Utc(holeFirst) + " to " + formatIso8601Utc(holeLast) +
                        " inside its span " + formatIso8601Utc(cov.first) + " to " + formatIso8601Utc(cov.last) + " (" +
                        formatGpst(cov.first) + " to " + formatGpst(cov.last) + "); orbits are never extrapolated");
}

} // namespace gnssray
