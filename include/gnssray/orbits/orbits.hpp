#pragma once
// One entry point for every command that needs orbits (--orbits): SP3 files, RINEX navigation
// files, almanacs (YUMA, SEM, Galileo XML), two-line elements or a nominal constellation, told
// apart by their content through one registry of orbit sources (orbitSourceKinds()), merged with
// the most accurate class answering where it covers, and a report of what was read.

#include "gnssray/orbits/ephemeris.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// A kind of orbit source the registry knows, and what it can do.
struct OrbitSourceKind {
  std::string name;      ///< "sp3", "rinex-nav", "yuma", "sem", "galileo-almanac", "tle", "nominal"
  std::string formats;   ///< what it reads, for help texts
  OrbitClass orbitClass; ///< the accuracy class of its positions
  bool file = true;      ///< read from a file told by its content (false: a name such as nominal:GE)
};

/// Every kind, in the order content is tried.
std::vector<OrbitSourceKind> orbitSourceKinds();

/// What one source (a file or a nominal constellation) contributed.
struct OrbitSourceReport {
  std::string source; ///< the path or "nominal:GREC" as given
  std::string kind;   ///< OrbitSourceKind::name of the reader that took it
  OrbitClass orbitClass = OrbitClass::Precise;
  bool nominal = false;
  std::string format;     ///< "SP3-c", "RINEX 3.04 navigation", "YUMA almanac", "TLE", "nominal", ...
  char dataType = 'P';    ///< 'P' positions, 'V' positions and velocities
  std::string agency;     ///< SP3 agency field
  std::string timeSystem; ///< time system of the file's epochs ("GPS", "UTC", ...)
  std::string coordinateFrame;
  double intervalS = 0.0; ///< nominal epoch spacing (s); 0 for nominal
  std::uint64_t epochs = 0;
  TimeSpan coverage;                                 ///< first and last epoch (GPST)
  std::map<char, std::uint64_t> satellitesPerSystem; ///< kept satellites with positions
  std::map<char, std::uint64_t> skippedRecords;      ///< records of kinds not kept (LEO 'L', ...)
  std::uint64_t missingPositions = 0;
  std::uint64_t velocityRecords = 0;
  std::vector<std::string> warnings;                 ///< recovered defects of this file
  std::uint64_t records = 0;                         ///< navigation records, almanac entries, element sets
  std::vector<std::string> unhealthy;                ///< "G01 (13 records)": left out where they apply
  std::map<std::string, std::uint64_t> skippedKinds; ///< records not used, by kind ("STO", "G CNAV", ...)
  std::string weekNote; ///< almanacs: how the week was read (rollover resolved from the date asked)

  std::uint64_t satelliteTotal() const;
  std::uint64_t skippedTotal() const;
};

/// What loadOrbits() read and merged.
struct OrbitLoadReport {
  std::vector<OrbitSourceReport> sources;
  std::string description;  ///< Ephemeris::description() of the result
  std::string classes;      ///< the classes of the merged sources, best first ("precise + broadcast")
  bool approximate = false; ///< Ephemeris::approximate() over the whole coverage
  TimeSpan coverage;
  double intervalS = 0.0; ///< finest nominal spacing among the files (s); 0 for nominal
  std::map<char, std::uint64_t> satellitesPerSystem;
  std::vector<std::string> warnings; ///< about the merge (gaps between files, frames)

  std::uint64_t satelliteTotal() const;
  std::uint64_t skippedTotal() const;
  /// Human-readable text, one block per source and one for the merged store (coverage in UTC
  /// and GPST, interval, time system, frame, systems with satellite counts, skipped records,
  /// warnings).
  std::string summary() const;
  /// The same as a JSON object (times as ISO 8601 UTC and GPST seconds).
  std::string json() const;
};

struct OrbitLoadOptions {
  /// The first instant (GPST) the orbits will be asked for: resolves the week rollover of
  /// almanacs (YUMA and SEM write the week modulo 1024). Without it, the current date.
  std::optional<GpsTime> near;
};

/// Loads orbits from `sources`: each is a file (plain, gzip or .Z) of a kind orbitSourceKinds()
/// lists, told by its content, or "nominal[:GREC]" (default all four systems). The files of one
/// kind merge into one store (SP3: later files winning where they overlap, see Sp3Ephemeris;
/// navigation records, almanac entries and element sets: the nearest reference time, a tie to the
/// later file). Stores of different classes merge with the best class answering for each
/// satellite and instant where it covers (MergedEphemeris); a store alone is returned as it is.
/// Nominal constellations cannot be mixed with other sources (their satellites are slots, not
/// real PRNs). Throws InputError for unreadable, unknown or malformed files, ConfigurationError
/// for an empty list, a bad nominal spec or a mix.
std::unique_ptr<Ephemeris> loadOrbits(const std::vector<std::string>& sources, OrbitLoadReport* report = nullptr,
                                      const OrbitLoadOptions& options = {});

/// True when `source` names a nominal constellation ("nominal" or "nominal:..."),
/// case-insensitively.
bool isNominalSource(const std::string& source);

} // namespace gnssray
