#pragma once
// The front end's kernel pattern: each subcommand declares its options, the base parses and
// validates them, and main() catches every error in one place and maps it to an exit code.

#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gnssray::app {

struct OptionSpec {
  std::string name;      ///< long name without dashes, e.g. "orbits"
  std::string valueName; ///< e.g. "FILE"; empty for a flag
  std::string help;
  bool multi = false; ///< takes several values: "--orbits a.sp3 b.sp3" or "--orbits a.sp3,b.sp3"
  char shortName = 0; ///< optional one-letter alias, e.g. 'o' for "-o FILE"; 0 for none
};

/// Parsed command line of one subcommand.
class Args {
public:
  bool has(const std::string& name) const { return m_values.count(name) != 0; }
  /// The single value of an option, or `fallback` when absent.
  std::string get(const std::string& name, const std::string& fallback = "") const;
  /// The value of an option that must be given; UsageError otherwise.
  std::string required(const std::string& name) const;
  /// Every value given to a multi option (comma-separated values split).
  std::vector<std::string> all(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
  const std::vector<std::string>& positional() const { return m_positional; }

  std::map<std::string, std::vector<std::string>> m_values;
  std::vector<std::string> m_positional;
};

class Command {
public:
  virtual ~Command() = default;
  virtual std::string name() const = 0;
  virtual std::string summary() const = 0;
  /// Usage line after "gnssray NAME", e.g. "--orbits FILE... --at TIME --lla LAT,LON,H".
  virtual std::string usage() const = 0;
  /// Extra help text printed after the options (formats, examples).
  virtual std::string details() const { return ""; }
  virtual std::vector<OptionSpec> options() const = 0;
  /// Whether positional arguments are accepted (e.g. input files).
  virtual bool takesPositional() const { return false; }
  /// Runs the command; returns the exit code. Throws gnssray::Error subclasses on failure.
  virtual int run(const Args& args) = 0;

  /// Parses argv (after the subcommand name). Throws UsageError.
  Args parse(const std::vector<std::string>& argv) const;
  std::string help() const;
};

/// Every subcommand, by name. Subcommands register themselves with a static Registrar.
std::map<std::string, std::unique_ptr<Command>>& registry();

template <typename T>
struct Registrar {
  Registrar() {
    auto cmd = std::make_unique<T>();
    auto name = cmd->name();
    registry()[name] = std::move(cmd);
  }
};

/// Parses "LAT,LON,H" (degrees, degrees, metres). Throws UsageError.
struct LatLonH {
  double latDeg;
  double lonDeg;
  double heightM;
};
LatLonH parseLla(const std::string& text);

/// Options shared by the commands that read orbits and a receiver position.
std::vector<OptionSpec> orbitOptions();

/// --time-scale (utc unless gpst or another scale is named) for times without Z or offset.
TimeScale timeScaleOption(const Args& args);
/// --mask, --systems (default `defaultSystems`) and --no-light-time.
SkyOptions skyOptions(const Args& args, const std::string& defaultSystems);
/// The orbits named by --orbits (files or nominal[:GREC]); UsageError when absent.
std::unique_ptr<Ephemeris> orbitsOption(const Args& args);
/// --format, one of `allowed` (the first is the default). UsageError otherwise.
std::string formatOption(const Args& args, const std::vector<std::string>& allowed);

} // namespace gnssray::app
