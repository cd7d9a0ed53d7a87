#include "gnssray/orbits/orbits.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "core/json.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace gnssray {

namespace {

std::uint64_t sum(const std::map<char, std::uint64_t>& m) {
  std::uint64_t n = 0;
  for (const auto& [k, v] : m) {
    n += v;
  }
  return n;
}

// Systems in gnssray's order, then any others.
std::vector<char> orderedSystems(const std::map<char, std::uint64_t>& m) {
  std::vector<char> out;
  for (char c : kKnownSystems) {
    if (m.count(c)) {
      out.push_back(c);
    }
  }
  for (const auto& [k, v] : m) {
    if (kKnownSystems.find(k) == std::string_view::npos) {
      out.push_back(k);
    }
  }
  return out;
}

std::string systemsText(const std::map<char, std::uint64_t>& m) {
  std::string out = std::to_string(sum(m));
  std::string parts;
  for (char c : orderedSystems(m)) {
    parts += (parts.empty() ? "" : ", ") + std::string(systemName(c)) + " " + std::to_string(m.at(c));
  }
  return parts.empty() ? out : out + " (" + parts + ")";
}

std::string skippedText(const std::map<char, std::uint64_t>& m) {
  const auto n = sum(m);
  if (n == 0) {
    return "0 records";
  }
  std::string parts;
  for (char c : orderedSystems(m)) {
    const std::string kind = c == 'L' ? "LEO" : std::string("system '") + c + "'";
    parts += (parts.empty() ? "" : ", ") + kind + " " + std::to_string(m.at(c));
  }
  return std::to_string(n) + " records (" + parts + ")";
}

std::string intervalText(double s) {
  if (s <= 0.0) {
    return "-";
  }
  const bool whole = std::abs(s - std::round(s)) < 1e-9;
  return (whole ? std::to_string(static_cast<long long>(std::llround(s))) : formatFixed(s, 3)) + " s";
}

// Whole seconds as an integer, anything else with 6 decimals.
Json jsonSeconds(double v) {
  if (std::abs(v - std::round(v)) < 1e-9 && std::abs(v) < 1e15) {
    return static_cast<long long>(std::llround(v));
  }
  return jsonRounded(v, 6);
}

Json jsonCounts(const std::map<char, std::uint64_t>& m) {
  Json out = Json::object();
  for (char c : orderedSystems(m)) {
    out[std::string(1, c)] = m.at(c);
  }
  return out;
}

Json jsonCoverage(const TimeSpan& c) {
  return {{"first_utc", formatIso8601Utc(c.first)},
          {"last_utc", formatIso8601Utc(c.last)},
          {"first_gpst", formatGpst(c.first)},
          {"last_gpst", formatGpst(c.last)}};
}

void coverageLines(std::ostringstream& out, const TimeSpan& c) {
  out << "  coverage UTC   " << formatIso8601Utc(c.first) << " to " << formatIso8601Utc(c.last) << "\n";
  out << "  coverage GPST  " << formatGpst(c.first) << " to " << formatGpst(c.last) << "\n";
}

void warningLines(std::ostringstream& out, const std::vector<std::string>& w) {
  if (w.empty()) {
    out << "  warnings       none\n";
    return;
  }
  out << "  warnings       " << w.size() << "\n";
  for (const auto& s : w) {
    out << "    " << s << "\n";
  }
}

OrbitSourceReport reportOf(const Sp3File& f) {
  OrbitSourceReport r;
  r.source = f.path;
  r.format = std::string("SP3-") + f.header.version;
  r.dataType = f.header.dataType;
  r.agency = f.header.agency;
  r.timeSystem = f.header.timeSystemText;
  r.coordinateFrame = f.header.coordinateFrame;
  r.intervalS = f.intervalS;
  r.epochs = f.epochs.size();
  r.coverage = {f.epochs.front().time, f.epochs.back().time};
  for (const auto& [sat, n] : f.satelliteCounts()) {
    ++r.satellitesPerSystem[sat.system];
  }
  r.skippedRecords = f.skippedRecords;
  r.missingPositions = f.missingPositions;
  r.velocityRecords = f.velocityRecords;
  r.warnings = f.warnings;
  if (r.satellitesPerSystem.empty()) {
    r.warnings.push_back(f.path + ": no position of a GNSS satellite (G R E C J I S) in the file; it adds nothing");
  }
  return r;
}

} // namespace

std::uint64_t OrbitSourceReport::satelliteTotal() const { return sum(satellitesPerSystem); }
std::uint64_t OrbitSourceReport::skippedTotal() const { return sum(skippedRecords); }
std::uint64_t OrbitLoadReport::satelliteTotal() const { return sum(satellitesPerSystem); }
std::uint64_t OrbitLoadReport::skippedTotal() const {
  std::uint64_t n = 0;
  for (const auto& s : sources) {
    n += s.skippedTotal();
  }
  return n;
}

bool isNominalSource(const std::string& source) {
  const auto l = toLower(source);
  return l == "nominal" || l.rfind("nominal:", 0) == 0;
}

std::string OrbitLoadReport::summary() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const auto& s = sources[i];
    out << "source " << (i + 1) << ": " << s.source << "\n";
    if (s.nominal) {
      out << "  format         nominal constellation (approximate)\n";
    } else {
      out << "  format         " << s.format << ", " << (s.dataType == 'V' ? "positions and velocities" : "positions")
          << (s.agency.empty() ? "" : ", agency " + s.agency) << "\n";
      out << "  time system    " << s.timeSystem << "\n";
      out << "  frame          " << (s.coordinateFrame.empty() ? "-" : s.coordinateFrame) << "\n";
      out << "  interval       " << intervalText(s.intervalS) << "\n";
      out << "  epochs         " << s.epochs << "\n";
    }
    coverageLines(out, s.coverage);
    out << "  satellites     " << systemsText(s.satellitesPerSystem) << "\n";
    if (!s.nominal) {
      out << "  skipped        " << skippedText(s.skippedRecords) << "\n";
      out << "  missing        " << s.missingPositions << " positions\n";
    }
    warningLines(out, s.warnings);
  }
  out << "merged: " << description << "\n";
  coverageLines(out, coverage);
  out << "  interval       " << intervalText(intervalS) << "\n";
  out << "  satellites     " << systemsText(satellitesPerSystem) << "\n";
  out << "  skipped        " << skippedTotal() << " records\n";
  warningLines(out, warnings);
  return out.str();
}

std::string OrbitLoadReport::json() const {
  Json out = {{"description", description},
              {"approximate", approximate},
              {"coverage", jsonCoverage(coverage)},
              {"interval_s", jsonSeconds(intervalS)},
              {"satellites", jsonCounts(satellitesPerSystem)},
              {"satellite_total", satelliteTotal()},
              {"skipped_records", skippedTotal()},
              {"warnings", warnings}};
  Json& list = out["sources"] = Json::array();
  for (const auto& s : sources) {
    list.push_back({{"source", s.source},
                    {"nominal", s.nominal},
                    {"format", s.format},
                    {"data_type", std::string(1, s.dataType)},
                    {"agency", s.agency},
                    {"time_system", s.timeSystem},
                    {"frame", s.coordinateFrame},
                    {"interval_s", jsonSeconds(s.intervalS)},
                    {"epochs", s.epochs},
                    {"coverage", jsonCoverage(s.coverage)},
                    {"satellites", jsonCounts(s.satellitesPerSystem)},
                    {"skipped_records", jsonCounts(s.skippedRecords)},
                    {"missing_positions", s.missingPositions},
                    {"velocity_records", s.velocityRecords},
                    {"warnings", s.warnings}});
  }
  return jsonText(out, 2);
}

std::unique_ptr<Ephemeris> loadOrbits(const std::vector<std::string>& sources, OrbitLoadReport* report) {
  if (sources.empty()) {
    throw ConfigurationError("no orbit source given; expected SP3 files or nominal[:GREC]");
  }
  std::string nominalSystems;
  std::vector<std::string> paths;
  for (const auto& s : sources) {
    if (isNominalSource(s)) {
      const auto colon = s.find(':');
      const std::string letters = colon == std::string::npos ? "GREC" : s.substr(colon + 1);
      if (letters.empty()) {
        throw ConfigurationError("'" + s +
                                 "': expected nominal or nominal:SYSTEMS with letters of GREC, e.g. nominal:GE");
      }
      NominalConstellation check(letters); // validates the letters (ConfigurationError)
      nominalSystems += check.systems();
    } else {
      paths.push_back(s);
    }
  }
  if (!nominalSystems.empty() && !paths.empty()) {
    throw ConfigurationError("nominal constellations and SP3 files cannot be combined in one orbit source");
  }

  OrbitLoadReport local;
  OrbitLoadReport& rep = report ? *report : local;
  rep = OrbitLoadReport{};
  std::unique_ptr<Ephemeris> eph;
  if (!nominalSystems.empty()) {
    auto nominal = std::make_unique<NominalConstellation>(nominalSystems);
    OrbitSourceReport r;
    r.source = "nominal:" + nominal->systems();
    r.nominal = true;
    r.format = "nominal";
    r.timeSystem = "GPS";
    r.coverage = nominal->coverage();
    for (const auto& sat : nominal->satellites()) {
      ++r.satellitesPerSystem[sat.system];
    }
    rep.sources.push_back(r);
    rep.satellitesPerSystem = r.satellitesPerSystem;
    eph = std::move(nominal);
  } else {
    std::vector<Sp3File> files;
    files.reserve(paths.size());
    for (const auto& p : paths) {
      files.push_back(readSp3(p));
      rep.sources.push_back(reportOf(files.back()));
    }
    auto store = std::make_unique<Sp3Ephemeris>(files);
    rep.warnings = store->mergeNotes();
    for (const auto& sat : store->satellites()) {
      ++rep.satellitesPerSystem[sat.system];
    }
    double finest = 0.0;
    for (const auto& f : files) {
      if (f.intervalS > 0.0 && (finest == 0.0 || f.intervalS < finest)) {
        finest = f.intervalS;
      }
      if (f.epochs.size() < static_cast<std::size_t>(store->order() + 1)) {
        rep.warnings.push_back(
            f.path + ": only " + std::to_string(f.epochs.size()) + " epochs; interpolation of order " +
            std::to_string(store->order()) + " needs " + std::to_string(store->order() + 1) +
            " consecutive samples, so its satellites are unavailable unless other files add samples");
      }
    }
    rep.intervalS = finest;
    eph = std::move(store);
  }
  rep.description = eph->description();
  rep.approximate = eph->approximate();
  rep.coverage = eph->coverage();
  return eph;
}

} // namespace gnssray
