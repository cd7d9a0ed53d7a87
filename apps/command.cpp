#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <cctype>
#include <sstream>

namespace gnssray::app {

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
  if (!v) {
    throw UsageError("--" + name + ": expected a number, got '" + text + "'");
  }
  return *v;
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
          throw UsageError("gnssray " + this->name() + ": unknown option " + a + " (see gnssray " + this->name() +
                           " --help)");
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
        throw UsageError("gnssray " + this->name() + ": unknown option --" + name + " (see gnssray " + this->name() +
                         " --help)");
      }
      current = nullptr;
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
      throw UsageError("gnssray " + name() + ": unexpected argument '" + a + "'");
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
    out << left << s.help << "\n";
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

std::map<std::string, std::unique_ptr<Command>>& registry() {
  static std::map<std::string, std::unique_ptr<Command>> commands;
  return commands;
}

LatLonH parseLla(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) {
    throw UsageError("--lla: expected LAT,LON,H (degrees, degrees, metres above the WGS84 ellipsoid), got '" + text +
                     "'");
  }
  const auto lat = parseDouble(parts[0]);
  const auto lon = parseDouble(parts[1]);
  const auto h = parseDouble(parts[2]);
  if (!lat || !lon || !h || *lat < -90.0 || *lat > 90.0 || *lon < -180.0 || *lon > 360.0) {
    throw UsageError("--lla: expected LAT in [-90, 90], LON in [-180, 360], H in metres, got '" + text + "'");
  }
  return {*lat, *lon, *h};
}

std::vector<OptionSpec> orbitOptions() {
  return {
      {"orbits", "SRC", "SP3 files (plain or .gz), merged in order, later files win on overlap; or nominal[:GREC]",
       true},
      {"time-scale", "SCALE", "time scale of times given without Z or offset: utc (default) or gpst"},
  };
}

TimeScale timeScaleOption(const Args& args) {
  return args.has("time-scale") ? parseTimeScale(args.get("time-scale")) : TimeScale::UTC;
}

SkyOptions skyOptions(const Args& args, const std::string& defaultSystems) {
  SkyOptions sky;
  sky.elevationMaskDeg = args.number("mask", 5.0);
  if (!(sky.elevationMaskDeg >= -90.0 && sky.elevationMaskDeg < 90.0)) {
    throw UsageError("--mask: expected an elevation in degrees below 90");
  }
  sky.systems = args.get("systems", defaultSystems);
  validateSystems(sky.systems);
  sky.lightTime = !args.has("no-light-time");
  return sky;
}

std::unique_ptr<Ephemeris> orbitsOption(const Args& args) {
  const auto sources = args.all("orbits");
  if (sources.empty()) {
    throw UsageError("missing required option --orbits (SP3 files, or nominal[:GREC])");
  }
  return loadOrbits(sources);
}

std::string formatOption(const Args& args, const std::vector<std::string>& allowed) {
  const auto format = args.get("format", allowed.front());
  for (const auto& a : allowed) {
    if (a == format) {
      return format;
    }
  }
  throw UsageError("--format: expected one of " + join(allowed) + ", got '" + format + "'");
}

} // namespace gnssray::app
