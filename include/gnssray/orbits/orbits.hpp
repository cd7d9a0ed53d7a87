#pragma once
// One entry point for every command that needs orbits (--orbits): SP3 files merged into one
// store, or a nominal constellation, with a report of what was read.

#include "gnssray/orbits/ephemeris.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gnssray {

/// What one source (an SP3 file or a nominal constellation) contributed.
struct OrbitSourceReport {
  std::string source; ///< the path or "nominal:GREC" as given
  bool nominal = false;
  std::string format;     ///< "SP3-c", "SP3-d", ... or "nominal"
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
  std::vector<std::string> warnings; ///< recovered defects of this file

  std::uint64_t satelliteTotal() const;
  std::uint64_t skippedTotal() const;
};

/// What loadOrbits() read and merged.
struct OrbitLoadReport {
  std::vector<OrbitSourceReport> sources;
  std::string description; ///< Ephemeris::description() of the result
  bool approximate = false;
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

/// Loads orbits from `sources`: each is a path to an SP3 file (plain or gzip) or
/// "nominal[:GREC]" (default all four systems). Several SP3 files merge into one store, later
/// files winning where they overlap (see Sp3Ephemeris). Nominal and SP3 sources cannot be mixed.
/// Throws InputError for unreadable or malformed files, ConfigurationError for an empty list, a bad
/// nominal spec or a mix.
std::unique_ptr<Ephemeris> loadOrbits(const std::vector<std::string>& sources, OrbitLoadReport* report = nullptr);

/// True when `source` names a nominal constellation ("nominal" or "nominal:..."),
/// case-insensitively.
bool isNominalSource(const std::string& source);

} // namespace gnssray
