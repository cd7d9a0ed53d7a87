#include "gnssray/orbits/orbits.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/merged.hpp"

#include "orbits/source_registry.hpp"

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

std::string kindsText(const std::map<std::string, std::uint64_t>& m) {
  std::uint64_t n = 0;
  std::string parts;
  for (const auto& [k, v] : m) {
    n += v;
    parts += (parts.empty() ? "" : ", ") + k + " " + std::to_string(v);
  }
  return n == 0 ? "0 records" : std::to_string(n) + " records (" + parts + ")";
}

// The lines of a source other than SP3 and nominal: format, class, records, week.
void sourceLines(std::ostringstream& out, const OrbitSourceReport& s) {
  out << "  format         " << s.format << "\n";
  out << "  class          " << orbitClassName(s.orbitClass) << "\n";
  out << "  time system    " << s.timeSystem << "\n";
  out << "  records        " << s.records << "\n";
  if (!s.weekNote.empty()) {
    out << "  week           " << s.weekNote << "\n";
  }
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

std::string OrbitLoadReport::summary() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const auto& s = sources[i];
    out << "source " << (i + 1) << ": " << s.source << "\n";
    if (s.nominal) {
      out << "  format         nominal constellation (approximate)\n";
    } else if (s.kind != "sp3") {
      sourceLines(out, s);
    } else {
      out << "  format         " << s.format << ", " << (s.dataType == 'V' ? "positions and velocities" : "positions")
          << (s.agency.empty() ? "" : ", agency " + s.agency) << "\n";
      out << "  class          precise\n";
      out << "  time system    " << s.timeSystem << "\n";
      out << "  frame          " << (s.coordinateFrame.empty() ? "-" : s.coordinateFrame) << "\n";
      out << "  interval       " << intervalText(s.intervalS) << "\n";
      out << "  epochs         " << s.epochs << "\n";
    }
    coverageLines(out, s.coverage);
    out << "  satellites     " << systemsText(s.satellitesPerSystem) << "\n";
    if (s.kind != "sp3" && !s.nominal) {
      out << "  unhealthy      " << (s.unhealthy.empty() ? "none" : join(s.unhealthy)) << "\n";
      out << "  skipped        " << kindsText(s.skippedKinds) << "\n";
    } else if (!s.nominal) {
      out << "  skipped        " << skippedText(s.skippedRecords) << "\n";
      out << "  missing        " << s.missingPositions << " positions\n";
    }
    warningLines(out, s.warnings);
  }
  out << "merged: " << description << "\n";
  out << "  classes        " << classes << (approximate ? " (approximate somewhere in the coverage)" : "") << "\n";
  coverageLines(out, coverage);
  out << "  interval       " << intervalText(intervalS) << "\n";
  out << "  satellites     " << systemsText(satellitesPerSystem) << "\n";
  out << "  skipped        " << skippedTotal() << " records\n";
  warningLines(out, warnings);
  return out.str();
}

std::string OrbitLoadReport::json() const {
  Json out = {{"description", description},
              {"classes", classes},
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
                    {"kind", s.kind},
                    {"class", std::string(orbitClassName(s.orbitClass))},
                    {"records", s.records},
                    {"unhealthy", s.unhealthy},
                    {"skipped_kinds", s.skippedKinds},
                    {"week", s.weekNote},
                    {"warnings", s.warnings}});
  }
  return jsonText(out, 2);
}

namespace {

const OrbitSourceDriver* driverFor(const std::string& source, std::string& text) {
  for (const auto& d : orbitSourceDrivers()) {
    if (d.claims && d.claims(source)) {
      return &d;
    }
  }
  text = readDecompressedFile(source);
  for (const auto& d : orbitSourceDrivers()) {
    if (d.sniff && d.sniff(text)) {
      return &d;
    }
  }
  if (trim(text).empty()) {
    throw InputError(source, 1,
                     "empty file: expected an orbit source (SP3, RINEX navigation, YUMA or SEM almanac, "
                     "Galileo almanac XML or two-line elements)");
  }
  if (text.size() >= 2 && text[0] == '#' && std::string_view("abcd").find(text[1]) != std::string_view::npos) {
    return &orbitSourceDrivers().front(); // SP3's reader says what is wrong with its first line
  }
  throw InputError(source, 1,
                   "not an orbit source gnssray reads: expected SP3, RINEX navigation, a YUMA or SEM almanac, a "
                   "Galileo almanac XML or two-line elements (docs/orbits.md); the file starts '" +
                       printable(text.substr(0, text.find('\n')), 40) + "'");
}

} // namespace

std::unique_ptr<Ephemeris> loadOrbits(const std::vector<std::string>& sources, OrbitLoadReport* report,
                                      const OrbitLoadOptions& options) {
  if (sources.empty()) {
    throw ConfigurationError("no orbit source given; expected orbit files (SP3, RINEX navigation, almanacs, TLE) or "
                             "nominal[:GREC]");
  }
  OrbitLoadReport local;
  OrbitLoadReport& rep = report ? *report : local;
  rep = OrbitLoadReport{};
  std::vector<const OrbitSourceDriver*> drivers;
  std::vector<std::unique_ptr<OrbitSourceData>> data;
  for (const auto& s : sources) {
    std::string text;
    const OrbitSourceDriver* d = driverFor(s, text);
    OrbitSourceReport r;
    r.source = s;
    r.kind = d->kind.name;
    r.orbitClass = d->kind.orbitClass;
    data.push_back(d->read(d->kind.file ? std::string_view(text) : std::string_view(s), s, options, r));
    rep.sources.push_back(std::move(r));
    drivers.push_back(d);
  }
  const auto nominal = std::count_if(drivers.begin(), drivers.end(),
                                     [](const auto* d) { return d->kind.orbitClass == OrbitClass::Nominal; });
  if (nominal > 0 && nominal < static_cast<std::ptrdiff_t>(drivers.size())) {
    throw ConfigurationError("nominal constellations cannot be combined with orbit files in one orbit source: their "
                             "satellites are reference slots, not the real satellites the files name");
  }
  // One store per build function, in the order their first source was given.
  std::vector<std::unique_ptr<Ephemeris>> stores;
  std::vector<bool> used(drivers.size(), false);
  for (std::size_t i = 0; i < drivers.size(); ++i) {
    if (used[i]) {
      continue;
    }
    std::vector<const OrbitSourceData*> group;
    for (std::size_t j = i; j < drivers.size(); ++j) {
      if (!used[j] && drivers[j]->build == drivers[i]->build) {
        used[j] = true;
        group.push_back(data[j].get());
      }
    }
    stores.push_back(drivers[i]->build(group, rep));
  }
  std::unique_ptr<Ephemeris> eph =
      stores.size() == 1 ? std::move(stores.front()) : std::make_unique<MergedEphemeris>(std::move(stores));
  for (const auto& sat : eph->satellites()) {
    ++rep.satellitesPerSystem[sat.system];
  }
  rep.description = eph->description();
  rep.coverage = eph->coverage();
  const auto prov = eph->provenance(rep.coverage.first, rep.coverage.last);
  rep.approximate = prov.approximate();
  for (const auto& p : prov.parts) {
    rep.classes += (rep.classes.empty() ? "" : " + ") + std::string(orbitClassName(p.orbitClass));
  }
  return eph;
}

} // namespace gnssray
