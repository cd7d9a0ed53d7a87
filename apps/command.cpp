#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/time/time.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <iostream>
#include <sstream>

namespace gnssray::app {

namespace {

// A range bound as written on a command line: 0.05, 10, -10, 100000 (the shortest fixed-point
// text that reads back as the same double).
std::string bound(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return std::string(buf, res.ptr);
}

// "from -10 to 90 degrees", "above 0 and at most 100000 m".
std::string describe(const Range& r) {
  const std::string unit = r.unit.empty() ? "" : " " + r.unit;
  return r.aboveLo ? "above " + bound(r.lo) + " and at most " + bound(r.hi) + unit
                   : "from " + bound(r.lo) + " to " + bound(r.hi) + unit;
}

// `text` broken at spaces into lines of at most `width` columns, continuation lines indented by
// `indent` (the first line starts at column `indent` already).
std::string wrap(const std::string& text, std::size_t indent, std::size_t width) {
  std::string out;
  std::size_t column = indent;
  for (const auto word : split(text, ' ')) {
    if (column > indent && column + 1 + word.size() > width) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
    } else if (column > indent) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word.size();
  }
  return out;
}

bool within(double v, const Range& r) { return (r.aboveLo ? v > r.lo : v >= r.lo) && v <= r.hi; }

// The largest --threads value: far more than any machine this runs on, small enough that a
// typo (100000) is caught rather than spawning that many threads.
constexpr long long kMaxThreads = 1024;

} // namespace

std::string Args::get(const std::string& name, const std::string& fallback) const {
  const auto it = m_values.find(name);
  if (it == m_values.end() || it->second.empty()) {
    return fallback;
  }
  return it->second.back();
}

std::string Args::required(const std::string& name) const {
  const auto it = m_values.find(name);
  if (it == m_values.end() || it->second.empty()) {
    throw UsageError("missing required option --" + name);
  }
  return it->second.back();
}

std::vector<std::string> Args::all(const std::string& name) const {
  std::vector<std::string> out;
  const auto it = m_values.find(name);
  if (it == m_values.end()) {
    return out;
  }
  for (const auto& v : it->second) {
    for (auto part : split(v, ',')) {
      part = trim(part);
      if (!part.empty()) {
        out.emplace_back(part);
      }
    }
  }
  return out;
}

double Args::number(const std::string& name, double fallback) const {
  if (!has(name)) {
    return fallback;
  }
  const auto text = get(name);
  const auto v = parseDouble(text);
  if (!v || !std::isfinite(*v)) {
    throw UsageError("--" + name + ": expected a number, got '" + text + "'");
  }
  return *v;
}

double Args::number(const std::string& name, const Range& range, double fallback) const {
  if (!has(name)) {
    return fallback;
  }
  const auto text = get(name);
  const auto v = parseDouble(text);
  if (!v || !within(*v, range)) {
    throw UsageError("--" + name + ": expected a number " + describe(range) + ", got '" + text + "'");
  }
  return *v;
}

long long Args::integer(const std::string& name, long long lo, long long hi, long long fallback) const {
  if (!has(name)) {
    return fallback;
  }
  const auto text = get(name);
  const auto v = parseInt(text);
  if (!v || *v < lo || *v > hi) {
    throw UsageError("--" + name + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                     ", got '" + text + "'");
  }
  return *v;
}

double Args::duration(const std::string& name, const Range& range, const std::string& fallback) const {
  const auto text = get(name, fallback);
  std::optional<double> seconds;
  try {
    seconds = parseDuration(text);
  } catch (const ConfigurationError&) {
  }
  if (!seconds || !within(*seconds, range)) {
    throw UsageError("--" + name + ": expected a duration " + describe(range) + ", such as 30s, 10min or 2h, got '" +
                     text + "'");
  }
  return *seconds;
}

Args Command::parse(const std::vector<std::string>& argv) const {
  const auto specs = options();
  Args args;
  const OptionSpec* current = nullptr; // a multi option collecting values
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    // A short alias "-o" stands for its long option; "-5" or "-" stay values and positionals.
    const bool isShort = a.size() == 2 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1]));
    if (isShort || (a.size() > 2 && a.rfind("--", 0) == 0)) {
      std::string name;
      std::optional<std::string> inlineValue;
      const OptionSpec* spec = nullptr;
      if (isShort) {
        for (const auto& s : specs) {
          if (s.shortName == a[1]) {
            spec = &s;
          }
        }
        if (!spec) {
          throw UsageError("unknown option " + a + " (see gnssray " + this->name() + " --help)");
        }
        name = spec->name;
      } else {
        name = a.substr(2);
        if (const auto eq = name.find('='); eq != std::string::npos) {
          inlineValue = name.substr(eq + 1);
          name = name.substr(0, eq);
        }
        for (const auto& s : specs) {
          if (s.name == name) {
            spec = &s;
          }
        }
      }
      if (!spec) {
        throw UsageError("unknown option --" + name + " (see gnssray " + this->name() + " --help)");
      }
      current = nullptr;
      if (!args.has(name)) args.m_order.push_back(name);
      auto& slot = args.m_values[name];
      if (spec->valueName.empty()) {
        if (inlineValue) {
          throw UsageError("option --" + name + " takes no value");
        }
        slot.push_back("1");
        continue;
      }
      if (inlineValue) {
        slot.push_back(*inlineValue);
      } else {
        if (i + 1 >= argv.size()) {
          throw UsageError("option --" + name + " needs a value " + spec->valueName);
        }
        slot.push_back(argv[++i]);
      }
      if (spec->multi) {
        current = spec;
      }
      continue;
    }
    if (current) {
      args.m_values[current->name].push_back(a);
      continue;
    }
    if (!takesPositional()) {
      throw UsageError("unexpected argument '" + a + "'");
    }
    args.m_positional.push_back(a);
  }
  return args;
}

std::string Command::help() const {
  std::ostringstream out;
  out << "gnssray " << name() << ": " << summary() << "\n\nusage: gnssray " << name() << " " << usage()
      << "\n\noptions:\n";
  for (const auto& s : options()) {
    std::string left = std::string(s.shortName ? "  -" + std::string(1, s.shortName) + ", " : "  ") + "--" + s.name +
                       (s.valueName.empty() ? "" : " " + s.valueName) + (s.multi ? "..." : "");
    if (left.size() < 28) {
      left.resize(28, ' ');
    } else {
      left += "\n" + std::string(28, ' ');
    }
    out << left << wrap(s.help, 28, 100) << "\n";
  }
  const auto extra = details();
  if (!extra.empty()) {
    out << "\n" << extra;
    if (extra.back() != '\n') {
      out << "\n";
    }
  }
  return out.str();
}

const HelpText& helpText(const std::string& name) {
  static const std::map<std::string, HelpText> texts = [] {
    std::map<std::string, HelpText> out;
    for (const auto& [command, file] : helpFiles()) {
      const std::string where = "apps/help/" + command + ".txt";
      const auto blank = file.find("\n\n");
      std::string head = file.substr(0, blank);
      while (!head.empty() && head.back() == '\n') {
        head.pop_back(); // a file of a summary and a usage only, ending in a newline
      }
      const auto usageAt = head.find("\nusage: ");
      if (head.rfind("summary: ", 0) != 0 || usageAt == std::string::npos) {
        throw std::logic_error(where + ": expected a line 'summary: ...' and then a line 'usage: ...'");
      }
      HelpText& t = out[command];
      t.summary = head.substr(9, usageAt - 9);
      t.usage = head.substr(usageAt + 8);
      if (blank != std::string::npos) t.details = file.substr(blank + 2);
    }
    return out;
  }();
  const auto it = texts.find(name);
  if (it == texts.end()) {
    throw std::logic_error("command " + name + " has no help text (apps/help/" + name + ".txt)");
  }
  return it->second;
}

std::map<std::string, std::unique_ptr<Command>>& registry() {
  static std::map<std::string, std::unique_ptr<Command>> commands;
  return commands;
}

void add(std::vector<OptionSpec>& to, const std::vector<OptionSpec>& group) {
  to.insert(to.end(), group.begin(), group.end());
}

std::string outputFileOption(const Args& args, const std::string& name) {
  const std::string path = args.required(name);
  requireWritableFile(path);
  return path;
}

std::filesystem::path outputFolderOption(const Args& args) {
  const std::filesystem::path dir = args.required("output");
  requireOutputFolder(dir);
  return dir;
}

std::string outputPrefixOption(const Args& args, const std::vector<std::string>& suffixes) {
  const std::string prefix = args.required("output");
  for (const auto& s : suffixes) {
    requireWritableFile(prefix + s);
  }
  return prefix;
}

OptionSpec modelOptionSpec(const std::string& fallback) {
  return {"model", "SPEC",
          "signal model NAME[:KEY=VALUE,...], one of " + join(signalModelNames()) + " (default " + fallback +
              "; docs/signal-models.md)"};
}

ModelPreparation prepareModel(SignalModel& model, VoxelMap* map, const std::string& command, bool quiet) {
  ModelPreparation prep = prepareSignalModel(model, map);
  if (!quiet) {
    for (const auto& note : prep.notes) {
      std::cerr << "gnssray " << command << ": note: " << note << "\n";
    }
  }
  return prep;
}

std::vector<OptionSpec> orbitOptions() {
  return {
      {"orbits", "SRC",
       "orbit files told by their content (plain, .gz or .Z): SP3 precise orbits, RINEX navigation files "
       "(broadcast), YUMA/SEM/Galileo XML almanacs, two-line elements; several merge, the most accurate class "
       "answering where it covers (precise > broadcast > almanac > TLE); or nominal[:GREC] (approximate "
       "constellations). See docs/orbits.md",
       true},
      {"time-scale", "SCALE",
       "time scale of times written without Z or offset: utc (default) or gpst (also tai, glo, gal, bdt)"},
  };
}

std::unique_ptr<Ephemeris> orbitsOption(const Args& args, std::optional<GpsTime> near) {
  const auto sources = args.all("orbits");
  if (sources.empty()) {
    throw UsageError("missing required option --orbits (orbit files, or nominal[:GREC])");
  }
  OrbitLoadOptions options;
  options.near = near;
  for (const char* name : {"at", "start", "times"}) {
    if (!options.near && args.has(name)) {
      options.near = parseIso8601(args.all(name).front(), timeScaleOption(args));
    }
  }
  return loadOrbits(sources, nullptr, options);
}

OrbitUse orbitUse(const Ephemeris& eph, GpsTime first, GpsTime last) {
  return {describeOrbits(eph, first, last), eph.approximate(first, last)};
}

void printOrbitsLine(const Ephemeris& eph, GpsTime first, GpsTime last) {
  const OrbitUse use = orbitUse(eph, first, last);
  std::cout << "orbits: " << use.description
            << (use.approximate ? "  [APPROXIMATE: " + orbitApproximateReason(use.description) + "]" : "") << "\n";
}

TimeScale timeScaleOption(const Args& args) {
  return args.has("time-scale") ? parseTimeScale(args.get("time-scale")) : TimeScale::UTC;
}

// The elevation mask: degrees above the receiver's local horizontal plane (normal to the WGS84
// ellipsoid). Negative masks are accepted because a receiver well above the terrain (a drone, an
// aircraft) sees below that plane: the horizon dips by about 1 degree at 1 km and 3 degrees at
// 10 km; -10 degrees covers every height the forecast is meant for.
const Range kMaskRange{-10.0, 90.0, "degrees"};

std::vector<OptionSpec> skyOptionSpecs(const std::string& defaultSystems) {
  return {
      {"mask", "DEG",
       "elevation mask, degrees above the local horizontal (WGS84 normal), -10 to 90 (default 5); negative for "
       "receivers high above the terrain"},
      {"systems", "LETTERS",
       "GNSS systems, letters of G GPS, R GLONASS, E Galileo, C BeiDou, J QZSS, I NavIC, S SBAS (default " +
           defaultSystems + ")"},
      {"no-light-time", "", "satellite positions at the epoch itself, without light time and Earth rotation"},
  };
}

SkyOptions skyOptions(const Args& args, const std::string& defaultSystems) {
  SkyOptions sky;
  sky.elevationMaskDeg = args.number("mask", kMaskRange, 5.0);
  sky.systems = args.get("systems", defaultSystems);
  validateSystems(sky.systems);
  sky.lightTime = !args.has("no-light-time");
  return sky;
}

namespace {
const char* const kTimeHelp = "ISO 8601, e.g. 2019-04-12T00:40:00Z (UTC unless an offset or --time-scale says else)";
} // namespace

std::vector<OptionSpec> receiverOptions(bool instant) {
  std::vector<OptionSpec> o = {
      {"lla", "LAT,LON,H",
       "receiver: WGS84 latitude -90 to 90 and longitude -180 to 360 (degrees), height above the WGS84 ellipsoid "
       "-12000 to 100000 (metres; not above the geoid)"},
  };
  if (instant) {
    o.push_back({"at", "TIME", std::string("instant, ") + kTimeHelp});
  }
  return o;
}

Geodetic receiverOption(const Args& args) {
  const std::string text = args.required("lla");
  const auto parts = split(text, ',');
  std::optional<double> lat, lon, h;
  if (parts.size() == 3) {
    lat = parseDouble(parts[0]);
    lon = parseDouble(parts[1]);
    h = parseDouble(parts[2]);
  }
  if (!lat || !lon || !h || !within(*lat, {-90.0, 90.0, ""}) || !within(*lon, {-180.0, 360.0, ""}) ||
      !within(*h, {-12000.0, 100000.0, "m"})) {
    throw UsageError("--lla: expected LAT,LON,H with LAT from -90 to 90 and LON from -180 to 360 degrees and H from "
                     "-12000 to 100000 m above the WGS84 ellipsoid, got '" +
                     text + "'");
  }
  return {*lat, *lon, *h};
}

GpsTime instantOption(const Args& args) { return parseIso8601(args.required("at"), timeScaleOption(args)); }

std::vector<OptionSpec> timeWindowOptions(const std::string& defaultStep) {
  return {
      {"start", "TIME", std::string("first epoch, ") + kTimeHelp},
      {"end", "TIME", "last epoch, inclusive, read as --start"},
      {"step", "DURATION",
       "epoch spacing, above 0 s and at most 1 d, e.g. 30s, 10min, 2h (default " + defaultStep + ")"},
  };
}

TimeWindow timeWindowOption(const Args& args, const std::string& defaultStep) {
  const auto scale = timeScaleOption(args);
  TimeWindow w;
  w.start = parseIso8601(args.required("start"), scale);
  w.end = parseIso8601(args.required("end"), scale);
  w.stepS = args.duration("step", {0.0, 86400.0, "s", true}, defaultStep);
  return w;
}

OptionSpec threadsSpec() {
  return {"threads", "N", "worker threads, 1 to " + std::to_string(kMaxThreads) + " (default: one per core)"};
}

unsigned threadsOption(const Args& args) { return static_cast<unsigned>(args.integer("threads", 1, kMaxThreads, 0)); }

namespace {
std::string listOf(const std::vector<std::string>& allowed) {
  std::string list;
  for (std::size_t n = 0; n < allowed.size(); ++n) {
    list += (n == 0 ? "" : n + 1 == allowed.size() ? " or " : ", ") + allowed[n];
  }
  return list;
}
} // namespace

OptionSpec formatSpec(const std::vector<std::string>& allowed) {
  return {"format", "FMT", "output format: " + listOf(allowed) + " (default " + allowed.front() + ")"};
}

std::string formatOption(const Args& args, const std::vector<std::string>& allowed) {
  const auto format = args.get("format", allowed.front());
  for (const auto& a : allowed) {
    if (a == format) {
      return format;
    }
  }
  throw UsageError("--format: expected " + listOf(allowed) + ", got '" + format + "'");
}

OptionSpec quietSpec() { return {"quiet", "", "no progress bar on stderr"}; }

} // namespace gnssray::app
