// RINEX observation files, versions 2.10/2.11, 3.00-3.05 and 4.00-4.02: the header (observation
// types per system, approximate position, time system) and every epoch's signal strengths (S**
// types). Column positions follow the RINEX 2.11, 3.04 and 4.01 format descriptions (IGS/RTCM).
// RINEX 4 observation files are RINEX 3 files with new header records (DOI, LICENSE OF USE,
// STATION INFORMATION; SYS / PHASE SHIFT optional), which are not read: the version-3 reader
// reads them.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"
#include "gnssray/time/time.hpp"
#include "obs/epoch_order.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace gnssray {

namespace {

std::string_view field(std::string_view line, std::size_t col, std::size_t width) {
  if (col >= line.size()) {
    return {};
  }
  return line.substr(col, std::min(width, line.size() - col));
}

std::string_view label(std::string_view line) { return trim(field(line, 60, 20)); }

class Lines {
public:
  Lines(std::string_view text, std::string source) : m_text(text), m_source(std::move(source)) {}
  bool next(std::string_view& line) {
    if (m_pos >= m_text.size()) {
      return false;
    }
    const auto end = m_text.find('\n', m_pos);
    line = m_text.substr(m_pos, end == std::string_view::npos ? std::string_view::npos : end - m_pos);
    m_pos = end == std::string_view::npos ? m_text.size() : end + 1;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    ++m_number;
    return true;
  }
  std::uint64_t number() const { return m_number; }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(m_source, m_number, what); }
  /// The next line, or an error naming what was expected there.
  std::string_view require(const std::string& what) {
    std::string_view line;
    if (!next(line)) {
      throw InputError(m_source, m_number + 1, "file ends where " + what + " was expected");
    }
    return line;
  }

private:
  std::string_view m_text;
  std::string m_source;
  std::size_t m_pos = 0;
  std::uint64_t m_number = 0;
};

int intField(Lines& lines, std::string_view line, std::size_t col, std::size_t width, const char* what) {
  const auto t = trim(field(line, col, width));
  if (t.empty()) {
    return 0;
  }
  const auto v = parseInt(t);
  if (!v) {
    lines.fail(std::string("expected ") + what + " in columns " + std::to_string(col + 1) + "-" +
               std::to_string(col + width) + ", got '" + printable(t) + "'");
  }
  return static_cast<int>(*v);
}

/// A count field: a non-negative integer (blank is 0).
std::size_t countField(Lines& lines, std::string_view line, std::size_t col, std::size_t width, const char* what) {
  const int v = intField(lines, line, col, width, what);
  if (v < 0) {
    lines.fail(std::string("expected ") + what + " in columns " + std::to_string(col + 1) + "-" +
               std::to_string(col + width) + ", got the negative " + std::to_string(v));
  }
  return static_cast<std::size_t>(v);
}

/// What `lines.require` expects for the k-th (0-based) of the `count` records an epoch line's
/// number of satellites claims.
std::string claimedRecord(const char* what, std::size_t k, std::size_t count) {
  return std::string(what) + " " + std::to_string(k + 1) + " of the " + std::to_string(count) +
         " claimed by the epoch line's number of satellites";
}

double doubleField(Lines& lines, std::string_view line, std::size_t col, std::size_t width, const char* what) {
  const auto t = trim(field(line, col, width));
  const auto v = parseDouble(t);
  if (!v) {
    lines.fail(std::string("expected ") + what + " in columns " + std::to_string(col + 1) + "-" +
               std::to_string(col + width) + ", got '" + printable(t) + "'");
  }
  return *v;
}

std::optional<double> observationValue(std::string_view line, std::size_t col) {
  const auto t = trim(field(line, col, 14));
  if (t.empty()) {
    return std::nullopt;
  }
  return parseDouble(t);
}

SatId satelliteField(Lines& lines, std::string_view text) {
  std::string s(text);
  if (!s.empty() && s[0] == ' ') {
    s[0] = 'G'; // RINEX 2: a blank system letter means GPS
  }
  const auto sat = SatId::parse(trim(s));
  if (!sat || sat->prn <= 0) {
    lines.fail("expected a satellite such as G05 or R12, got '" + printable(text) + "'");
  }
  return *sat;
}

struct Header {
  double version = 0.0;
  char fileSystem = 'M';
  std::map<char, std::vector<std::string>> types; // RINEX 3: per system; RINEX 2: key ' '
  std::optional<Eigen::Vector3d> position;
  TimeScale scale = TimeScale::GPST;
  std::string marker;
  std::string receiver;
};

/// The header that starts at the next line, or at `line` when it is given (the RINEX VERSION /
/// TYPE line of a second file concatenated to the first).
Header readHeader(Lines& lines, const std::string& source, std::string_view line = {}) {
  Header h;
  if (line.empty() && !lines.next(line)) {
    throw InputError(source, 1, "empty file, expected a RINEX observation header");
  }
  const auto first = label(line);
  if (first != "RINEX VERSION / TYPE") {
    lines.fail("expected 'RINEX VERSION / TYPE' in columns 61-80 of the first line");
  }
  h.version = doubleField(lines, line, 0, 9, "the RINEX version");
  if (field(line, 20, 1) != "O") {
    lines.fail("expected file type 'O' (observation data) in column 21, got '" + printable(field(line, 20, 1)) + "'");
  }
  if (h.version < 2.0 || h.version >= 5.0) {
    lines.fail("RINEX version " + formatFixed(h.version, 2) +
               " is not supported (expected 2.10-2.11, 3.00-3.05 or 4.00-4.02)");
  }
  const auto sys = field(line, 40, 1);
  h.fileSystem = sys.empty() || sys == " " ? 'G' : sys[0];
  bool timeScaleGiven = false;
  char pendingSystem = 0; // RINEX 3 continuation of SYS / # / OBS TYPES
  std::size_t pendingCount = 0;
  std::map<char, std::pair<std::size_t, std::uint64_t>> claimed; // per system: count, its line
  while (true) {
    line = lines.require("END OF HEADER");
    const auto lab = label(line);
    if (lab == "END OF HEADER") {
      break;
    }
    if (lab == "MARKER NAME") {
      h.marker = std::string(trim(field(line, 0, 60)));
    } else if (lab == "REC # / TYPE / VERS") {
      h.receiver = std::string(trim(field(line, 20, 20)));
    } else if (lab == "APPROX POSITION XYZ") {
      const Eigen::Vector3d p(doubleField(lines, line, 0, 14, "X (m)"), doubleField(lines, line, 14, 14, "Y (m)"),
                              doubleField(lines, line, 28, 14, "Z (m)"));
      if (p.norm() > 1.0) {
        h.position = p;
      }
    } else if (lab == "# / TYPES OF OBSERV") {
      auto& types = h.types[' '];
      if (!trim(field(line, 0, 6)).empty()) {
        pendingCount = countField(lines, line, 0, 6, "the number of observation types");
        claimed[' '] = {pendingCount, lines.number()};
        types.clear();
      }
      for (std::size_t k = 0; k < 9 && types.size() < pendingCount; ++k) {
        const auto t = trim(field(line, 6 + 6 * k, 6));
        if (t.empty()) {
          lines.fail("expected " + std::to_string(pendingCount) + " observation types (# / TYPES OF OBSERV), found " +
                     std::to_string(types.size()));
        }
        types.emplace_back(t);
      }
    } else if (lab == "SYS / # / OBS TYPES") {
      if (field(line, 0, 1) != " " && !field(line, 0, 1).empty()) {
        pendingSystem = line[0];
        pendingCount = countField(lines, line, 3, 3, "the number of observation types");
        claimed[pendingSystem] = {pendingCount, lines.number()};
        h.types[pendingSystem].clear();
      } else if (pendingSystem == 0) {
        lines.fail("continuation of SYS / # / OBS TYPES without a system letter before it");
      }
      auto& types = h.types[pendingSystem];
      for (std::size_t k = 0; k < 13 && types.size() < pendingCount; ++k) {
        const auto t = trim(field(line, 7 + 4 * k, 3));
        if (t.empty()) {
          lines.fail("expected " + std::to_string(pendingCount) + " observation types for system " +
                     std::string(1, pendingSystem) + " (SYS / # / OBS TYPES), found " + std::to_string(types.size()));
        }
        types.emplace_back(t);
      }
    } else if (lab == "TIME OF FIRST OBS") {
      const auto ts = trim(field(line, 48, 3));
      if (!ts.empty()) {
        try {
          h.scale = parseTimeScale(ts);
        } catch (const ConfigurationError&) {
          lines.fail("unknown time system '" + printable(ts) +
                     "' in TIME OF FIRST OBS (expected GPS, GLO, GAL, BDT...)");
        }
        timeScaleGiven = true;
      }
    }
  }
  for (const auto& [sys, c] : claimed) {
    if (h.types[sys].size() < c.first) {
      throw InputError(source, c.second,
                       "the header claims " + std::to_string(c.first) + " observation types" +
                           (sys == ' ' ? std::string(" (# / TYPES OF OBSERV)")
                                       : " for system " + std::string(1, sys) + " (SYS / # / OBS TYPES)") +
                           " but lists " + std::to_string(h.types[sys].size()));
    }
  }
  if (h.types.empty()) {
    lines.fail("header ends without observation types (# / TYPES OF OBSERV or SYS / # / OBS TYPES)");
  }
  if (!timeScaleGiven) {
    h.scale = h.fileSystem == 'R' ? TimeScale::GLONASST : h.fileSystem == 'C' ? TimeScale::BDT : TimeScale::GPST;
  }
  return h;
}

GpsTime epochTime(Lines& lines, std::string_view line, bool v3, TimeScale scale) {
  CalendarTime c;
  if (v3) {
    c.year = intField(lines, line, 2, 4, "the year");
    c.month = intField(lines, line, 7, 2, "the month");
    c.day = intField(lines, line, 10, 2, "the day");
    c.hour = intField(lines, line, 13, 2, "the hour");
    c.minute = intField(lines, line, 16, 2, "the minute");
    c.second = doubleField(lines, line, 18, 11, "the seconds");
  } else {
    const int yy = intField(lines, line, 1, 2, "the two-digit year");
    c.year = yy >= 80 ? 1900 + yy : 2000 + yy;
    c.month = intField(lines, line, 4, 2, "the month");
    c.day = intField(lines, line, 7, 2, "the day");
    c.hour = intField(lines, line, 10, 2, "the hour");
    c.minute = intField(lines, line, 13, 2, "the minute");
    c.second = doubleField(lines, line, 15, 11, "the seconds");
  }
  try {
    return fromCalendar(c, scale);
  } catch (const ConfigurationError& e) {
    lines.fail(std::string("bad epoch date: ") + e.what());
  }
}

void addSignals(SatelliteObservation& obs, const std::vector<std::string>& types, std::size_t k,
                std::optional<double> value) {
  if (!value || !(*value > 0.0) || types[k].size() < 2 || types[k][0] != 'S') {
    return;
  }
  obs.signals.push_back({types[k].substr(1), *value});
}

/// Keeps a read epoch (its records at lines firstLine to the current one) unless `keep` is false.
void finishEpoch(const Lines& lines, ObservationSet& set, std::vector<EpochOrigin>& origins, ObservationEpoch&& epoch,
                 std::uint64_t firstLine, bool keep) {
  if (!keep) {
    return;
  }
  std::sort(epoch.satellites.begin(), epoch.satellites.end(),
            [](const SatelliteObservation& a, const SatelliteObservation& b) { return a.sat < b.sat; });
  set.epochs.push_back(std::move(epoch));
  origins.push_back({0, firstLine, lines.number()});
}

/// The satellites of a RINEX 2 epoch: listed on the epoch line (12 per line, continuation lines
/// after it), then each one's observations, 5 per line.
void readV2Satellites(Lines& lines, const std::vector<std::string>& types, std::string_view line, std::size_t count,
                      ObservationEpoch& epoch) {
  const std::size_t linesPerSat = (types.size() + 4) / 5;
  std::vector<SatId> sats;
  std::string_view satLine = line;
  for (std::size_t k = 0; k < count; ++k) {
    if (k > 0 && k % 12 == 0) {
      satLine = lines.require(claimedRecord("the continuation line for satellite", k, count));
    }
    sats.push_back(satelliteField(lines, field(satLine, 32 + 3 * (k % 12), 3)));
  }
  for (const SatId& sat : sats) {
    SatelliteObservation obs;
    obs.sat = sat;
    for (std::size_t l = 0; l < linesPerSat; ++l) {
      const auto obsLine = lines.require("observations of " + sat.str());
      for (std::size_t j = 0; j < 5 && l * 5 + j < types.size(); ++j) {
        addSignals(obs, types, l * 5 + j, observationValue(obsLine, 16 * j));
      }
    }
    if (!obs.signals.empty()) {
      epoch.satellites.push_back(std::move(obs));
    }
  }
}

/// The satellites of a RINEX 3/4 epoch: one record per satellite, its system's types in order.
void readV3Satellites(Lines& lines, const Header& h, std::size_t count, ObservationEpoch& epoch) {
  for (std::size_t k = 0; k < count; ++k) {
    const auto obsLine = lines.require(claimedRecord("observation record", k, count));
    const SatId sat = satelliteField(lines, field(obsLine, 0, 3));
    const auto it = h.types.find(sat.system);
    if (it == h.types.end()) {
      lines.fail("satellite " + sat.str() + " of a system without SYS / # / OBS TYPES in the header");
    }
    SatelliteObservation obs;
    obs.sat = sat;
    for (std::size_t j = 0; j < it->second.size(); ++j) {
      addSignals(obs, it->second, j, observationValue(obsLine, 3 + 16 * j));
    }
    if (!obs.signals.empty()) {
      epoch.satellites.push_back(std::move(obs));
    }
  }
}

/// Where an epoch line keeps its fields: RINEX 2 (no marker, flag in column 29) or RINEX 3 and 4
/// (a '>' first, flag in column 32); the satellite count follows the flag.
struct EpochLayout {
  bool marker = false;
  std::size_t flagColumn = 28;
};

/// Reads epochs to the end of the file or to the first line of another header (a file concatenated
/// to this one), which it returns (empty at the end of the file). Blank lines, event epochs (flags
/// 2-5, their special records skipped) and the flag/count fields are handled alike for every
/// version; only the satellite records differ.
std::string_view readEpochs(Lines& lines, const Header& h, ObservationSet& set, std::vector<EpochOrigin>& origins) {
  const bool v3 = h.version >= 3.0;
  const EpochLayout layout = v3 ? EpochLayout{true, 31} : EpochLayout{false, 28};
  const std::vector<std::string>* v2Types = nullptr;
  if (!v3) {
    const auto it = h.types.find(' ');
    if (it == h.types.end()) {
      // found by fuzz_obs_rinex: a RINEX 2 header without the line
      lines.fail("RINEX 2 header without # / TYPES OF OBSERV: the observation types are needed to read epochs");
    }
    v2Types = &it->second;
  }
  std::string_view line;
  while (lines.next(line)) {
    if (trim(line).empty()) {
      continue;
    }
    if (label(line) == "RINEX VERSION / TYPE") {
      return line;
    }
    if (layout.marker && line[0] != '>') {
      lines.fail("expected an epoch record starting with '>', got '" + printable(line, 40) + "'");
    }
    const int flag = intField(lines, line, layout.flagColumn, 1, "the epoch flag (0-6)");
    const std::size_t count = countField(lines, line, layout.flagColumn + 1, 3, "the number of satellites");
    if (flag >= 2 && flag <= 5) {
      for (std::size_t k = 0; k < count; ++k) {
        lines.require(claimedRecord("special record", k, count));
      }
      continue;
    }
    const std::uint64_t firstLine = lines.number();
    ObservationEpoch epoch;
    epoch.time = epochTime(lines, line, v3, h.scale);
    epoch.flag = flag;
    if (v3) {
      readV3Satellites(lines, h, count, epoch);
    } else {
      readV2Satellites(lines, *v2Types, line, count, epoch);
    }
    finishEpoch(lines, set, origins, std::move(epoch), firstLine, flag <= 1);
  }
  return {};
}

} // namespace

ObservationSet parseRinexObservations(std::string_view text, const std::string& source) {
  if (text.substr(0, std::min<std::size_t>(text.find('\n'), 200)).find("CRINEX VERS") != std::string_view::npos) {
    return parseRinexObservations(decompressHatanaka(text, source), source);
  }
  Lines lines(text, source);
  Header h = readHeader(lines, source);
  ObservationSet set;
  set.source = source;
  set.format = "RINEX " + formatFixed(h.version, 2);
  set.marker = h.marker;
  set.receiver = h.receiver;
  set.positionEcef = h.position;
  std::vector<EpochOrigin> origins;
  while (true) {
    const auto next = readEpochs(lines, h, set, origins);
    if (next.empty()) {
      break;
    }
    // Files concatenated into one (cat a.rnx b.rnx): each part is read with its own header, as
    // long as they are of one receiver; a second station's epochs cannot join the first's.
    const std::uint64_t headerLine = lines.number();
    h = readHeader(lines, source, next);
    if (h.marker != set.marker) {
      throw InputError(source, headerLine,
                       "a second RINEX header (files concatenated) for marker '" + printable(h.marker) +
                           "', expected the marker of the first header, '" + printable(set.marker) + "'");
    }
  }
  set.counts.lines = lines.number();
  putEpochsInTimeOrder(set, origins, {source}, "RINEX");
  return set;
}

ObservationSet readRinexObservations(const std::filesystem::path& path) {
  return parseRinexObservations(readDecompressedFile(path), path.string());
}

} // namespace gnssray
