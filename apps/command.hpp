#pragma once
// The front end's kernel pattern: each subcommand declares its options, the base parses and
// validates them, and main() catches every error in one place and maps it to an exit code.
// Options that several commands share are defined once here, as option groups: a function that
// declares the specs (one help text each, stating unit and frame) and one that reads them.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/reception/signal_model.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gnssray::app {

/// A command line the front end cannot parse: an unknown option, a missing or malformed value,
/// a number out of range. main() prints it and exits with code 2, as it does for the library's
/// ConfigurationError; it is not a gnssray::Error because the library never throws it.
class UsageError : public std::runtime_error {
public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

struct OptionSpec {
  std::string name;      ///< long name without dashes, e.g. "orbits"
  std::string valueName; ///< e.g. "FILE"; empty for a flag
  std::string help;
  bool multi = false; ///< takes several values: "--orbits a.sp3 b.sp3" or "--orbits a.sp3,b.sp3"
  char shortName = 0; ///< optional one-letter alias, e.g. 'o' for "-o FILE"; 0 for none
};

/// The values a numeric option accepts, closed at both ends unless `aboveLo` (lo excluded).
/// Every range is finite, so NaN and infinities are always refused.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  std::string unit; ///< printed after the range, e.g. "m" or "degrees"; empty for counts
  bool aboveLo = false;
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
  /// A finite number, or `fallback` when absent. UsageError naming the option otherwise; the
  /// range of the value is the library's to check (scene parameters).
  double number(const std::string& name, double fallback) const;
  /// A number within `range`, or `fallback` when absent (the fallback is not checked).
  double number(const std::string& name, const Range& range, double fallback) const;
  /// A whole number from lo to hi, or `fallback` when absent.
  long long integer(const std::string& name, long long lo, long long hi, long long fallback) const;
  /// A duration such as 30s, 10min, 2h (seconds) within `range`; `fallback` (text) when absent.
  double duration(const std::string& name, const Range& range, const std::string& fallback) const;
  const std::vector<std::string>& positional() const { return m_positional; }
  /// The options given, each once, in the order of their first appearance on the command line
  /// (for option groups whose order means something: the footprints' height sources).
  const std::vector<std::string>& order() const { return m_order; }

  std::map<std::string, std::vector<std::string>> m_values;
  std::vector<std::string> m_positional;
  std::vector<std::string> m_order;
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
  /// Runs the command; returns the exit code. Throws UsageError or gnssray::Error subclasses.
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

/// Appends the specs of an option group to a command's list.
void add(std::vector<OptionSpec>& to, const std::vector<OptionSpec>& group);

// Outputs, checked before any work: a wrong -o fails in a moment, not after the computation.

/// The file of option `name` (required); Error unless it can be written (requireWritableFile).
std::string outputFileOption(const Args& args, const std::string& name = "output");
/// The folder of -o (required), created when missing; Error unless files can be written in it.
std::filesystem::path outputFolderOption(const Args& args);
/// The PREFIX of -o (required) for the files PREFIX + each of `suffixes`, each checked writable.
std::string outputPrefixOption(const Args& args, const std::vector<std::string>& suffixes);

/// --model SPEC: its help lists every model of the registry (signalModelKinds), the default first.
OptionSpec modelOptionSpec(const std::string& fallback);

/// Makes a signal model ready for `map` (prepareSignalModel: trees segmented when the model needs
/// them, the map attached; nullptr: open sky), the one way every command does it. Its notes
/// (channels the map lacks) go to stderr as "gnssray COMMAND: note: ..." unless `quiet`.
ModelPreparation prepareModel(SignalModel& model, VoxelMap* map, const std::string& command, bool quiet = false);

// Option groups. Each pair declares the options (for parse() and help) and reads them.

/// --orbits SRC... and --time-scale SCALE.
std::vector<OptionSpec> orbitOptions();
/// The orbits named by --orbits (orbit files or nominal[:GREC]); UsageError when absent. `near`
/// is the first instant the command asks (resolves an almanac's week rollover); without it, the
/// instant of --at, --start or the first of --times when the command has one.
std::unique_ptr<Ephemeris> orbitsOption(const Args& args, std::optional<GpsTime> near = std::nullopt);

/// What a command's outputs say about its orbits over [first, last] (GPST): describeOrbits()
/// (the class, and the age of an almanac or TLE) and whether they are approximate.
struct OrbitUse {
  std::string description;
  bool approximate = false;
};
OrbitUse orbitUse(const Ephemeris& eph, GpsTime first, GpsTime last);
/// Prints "orbits: DESCRIPTION" (and "  [APPROXIMATE: why]") for [first, last] to stdout.
void printOrbitsLine(const Ephemeris& eph, GpsTime first, GpsTime last);
/// --time-scale (UTC unless gpst or another scale is named) for times without Z or offset.
TimeScale timeScaleOption(const Args& args);

/// --mask DEG, --systems LETTERS (default `defaultSystems`) and --no-light-time.
std::vector<OptionSpec> skyOptionSpecs(const std::string& defaultSystems);
SkyOptions skyOptions(const Args& args, const std::string& defaultSystems);

/// --lla LAT,LON,H and, with `instant`, --at TIME.
std::vector<OptionSpec> receiverOptions(bool instant);
/// The receiver of --lla (required): geodetic WGS84, height above the ellipsoid.
Geodetic receiverOption(const Args& args);
/// The instant of --at (required), read in --time-scale.
GpsTime instantOption(const Args& args);

/// --start TIME, --end TIME, --step DURATION (default `defaultStep`).
std::vector<OptionSpec> timeWindowOptions(const std::string& defaultStep);
struct TimeWindow {
  GpsTime start;
  GpsTime end;
  double stepS = 0.0;
};
/// The window of --start and --end (both required) and --step, read in --time-scale.
TimeWindow timeWindowOption(const Args& args, const std::string& defaultStep);

/// --threads N.
OptionSpec threadsSpec();
/// The --threads value, 1 to 1024, or 0 (one thread per core) when absent.
unsigned threadsOption(const Args& args);

/// --format FMT, one of `allowed` (the first is the default).
OptionSpec formatSpec(const std::vector<std::string>& allowed);
/// The --format value; UsageError when not one of `allowed`.
std::string formatOption(const Args& args, const std::vector<std::string>& allowed);

/// --quiet.
OptionSpec quietSpec();

} // namespace gnssray::app
