#pragma once
// Reader for SP3 precise orbit files (versions a, b, c and d): header, position records and,
// when present, velocity records. The reader validates as it goes and throws InputError
// (file:line: what was expected) on anything it cannot interpret; the few recoverable defects
// of real files (no EOF line, a truncated last line, repeated epochs, wrong epoch count in the
// header) are repaired as documented in docs/orbits.md and listed in Sp3File::warnings.

#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/time/time.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// What the header of an SP3 file says.
struct Sp3Header {
  char version = 'c';  ///< 'a', 'b', 'c' or 'd'
  char dataType = 'P'; ///< 'P' positions only, 'V' positions and velocities
  /// First epoch as written on line 1, converted to GPST.
  GpsTime firstEpoch;
  /// Number of epochs declared on line 1 (may disagree with the file body).
  long long declaredEpochs = 0;
  std::string dataUsed;        ///< data-used descriptor, e.g. "u+U", "ORBIT"
  std::string coordinateFrame; ///< e.g. "IGS20", "IGb08"
  std::string orbitType;       ///< e.g. "FIT", "HLM", "EXT"
  std::string agency;          ///< e.g. "WHU", "AIUB", "IGS"
  /// Epoch interval declared on line 2 (seconds).
  double intervalS = 0.0;
  /// File type letter of the first %c line ('G', 'M', 'R', 'L', ...; ' ' when absent, SP3-a).
  char fileType = ' ';
  /// Time system of the epochs (SP3-a/b files and "ccc" mean GPS).
  TimeScale timeScale = TimeScale::GPST;
  /// The time system as written ("GPS", "UTC", ...; "GPS" when absent).
  std::string timeSystemText = "GPS";
  /// Satellites listed on the '+' lines, in file order, including kinds gnssray skips (LEO 'L').
  std::vector<SatId> satellites;
  /// Header comment lines ("/*" and "%/*"), without the marker; non-printable bytes become '?'.
  std::vector<std::string> comments;
};

/// One satellite at one epoch.
struct Sp3Record {
  SatId sat;
  bool hasPosition = false;                              ///< false: missing (0.000000 or implausible)
  Eigen::Vector3d positionM = Eigen::Vector3d::Zero();   ///< ECEF in the file's frame (m)
  double clockS = 0.0;                                   ///< clock offset (s); NaN when missing
  bool hasVelocity = false;                              ///< a V record gave a velocity
  Eigen::Vector3d velocityMps = Eigen::Vector3d::Zero(); ///< ECEF velocity (m/s), from dm/s
  bool predicted = false;                                ///< orbit prediction flag (column 80)
};

/// The records of one epoch, satellites in file order.
struct Sp3Epoch {
  GpsTime time; ///< GPST
  std::vector<Sp3Record> records;
};

/// A parsed SP3 file: only systems gnssray knows (G R E C J I S) are kept; other records are
/// counted in `skippedRecords`.
struct Sp3File {
  std::string path; ///< as given (used in messages)
  Sp3Header header;
  std::vector<Sp3Epoch> epochs; ///< strictly increasing times
  /// Nominal epoch spacing (seconds): the most common spacing in the body, or the header value
  /// when the file has a single epoch. A warning is recorded when it disagrees with the header.
  double intervalS = 0.0;
  /// Position and velocity records skipped because their system is not kept, by system letter.
  std::map<char, std::uint64_t> skippedRecords;
  std::uint64_t positionRecords = 0;  ///< P records kept
  std::uint64_t velocityRecords = 0;  ///< V records kept
  std::uint64_t missingPositions = 0; ///< kept P records without a usable position
  /// Recovered defects, one line each ("path:line: what was repaired").
  std::vector<std::string> warnings;

  /// Kept satellites that have at least one position, sorted, with their record counts.
  std::map<SatId, std::uint64_t> satelliteCounts() const;
  /// Skipped records in total.
  std::uint64_t skippedTotal() const;
};

/// Reads an SP3 file, plain or gzip-compressed. Throws InputError naming the file and line.
Sp3File readSp3(const std::filesystem::path& path);

/// Parses SP3 text already in memory. `name` is used in messages. Throws InputError.
Sp3File parseSp3(std::string_view text, const std::string& name);

} // namespace gnssray
