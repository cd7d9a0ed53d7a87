#pragma once
// What a receiver reported: per epoch, the satellites it tracked and the signal strength (C/N0)
// of each signal, from RINEX observation files (2.11, 3.0x; plain, gzip or Unix-compress .Z) and
// NMEA logs (GSV with GGA, RMC, ZDA, GSA). docs/observations.md describes the readers, the signal
// codes and what is skipped.

#include "gnssray/core/io.hpp" // uncompressLzw, readDecompressedFile
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// One signal's strength. `code` is the RINEX 3 observation code without its type letter:
/// band digit and tracking attribute ("1C", "2W", "5Q", "7I"). RINEX 2 files give no attribute
/// ("1", "2"); NMEA signal ids are mapped to RINEX codes (docs/observations.md, table).
struct SignalStrength {
  std::string code;
  double cn0DbHz = 0.0; ///< carrier-to-noise density (dB-Hz); NMEA SNR is read as C/N0
};

/// One tracked satellite at one epoch.
struct SatelliteObservation {
  SatId sat;
  std::vector<SignalStrength> signals; ///< every signal with a C/N0 value, in file order
  std::optional<double> elevationDeg;  ///< as the receiver reported it (NMEA GSV), degrees
  std::optional<double> azimuthDeg;    ///< as the receiver reported it, degrees from north, clockwise
  bool usedInFix = false;              ///< listed by GSA as used in the fix (NMEA only)
  /// The strongest signal's C/N0 (dB-Hz), or nullopt when no signal has one.
  std::optional<double> strongestCn0() const;
  /// C/N0 of the signal with `code`, or of the first signal on that band when `code` is a
  /// single band digit; nullopt when absent.
  std::optional<double> cn0(std::string_view code) const;
};

/// The observations of one instant. NMEA epochs also carry the GGA fix of that instant.
struct ObservationEpoch {
  GpsTime time;
  int flag = 0;                                 ///< RINEX epoch flag (0 ok, 1 power failure before); NMEA epochs are 0
  std::vector<SatelliteObservation> satellites; ///< sorted by SatId
  std::optional<Geodetic> fix;                  ///< receiver position from GGA (NMEA only)
  const SatelliteObservation* find(const SatId& sat) const;
};

/// What a reader skipped, so a report can say it rather than hide it.
struct ReadCounts {
  std::uint64_t lines = 0;              ///< lines (or RINEX records) read
  std::uint64_t sentences = 0;          ///< NMEA sentences accepted
  std::uint64_t checksumFailures = 0;   ///< NMEA sentences whose *hh checksum did not match
  std::uint64_t garbageLines = 0;       ///< lines that are no sentence (comments excluded)
  std::uint64_t binaryLines = 0;        ///< lines holding non-text bytes (binary blocks)
  std::uint64_t malformedSentences = 0; ///< sentences with a valid checksum but bad fields
  std::uint64_t unknownSentences = 0;   ///< valid sentences of types the reader does not use
  std::uint64_t epochsWithoutDate = 0;  ///< NMEA epochs dropped because no date was known yet
  std::uint64_t outOfOrderEpochs = 0;   ///< epochs earlier than the one before them (sorted into place)
  std::uint64_t duplicateEpochs = 0;    ///< epochs repeated with the same records (kept once)
};

/// A file of observations.
struct ObservationSet {
  std::string source;   ///< the file's name
  std::string format;   ///< "RINEX 2.11", "RINEX 3.04", "NMEA"
  std::string marker;   ///< RINEX MARKER NAME, "" for NMEA
  std::string receiver; ///< RINEX REC # / TYPE, "" for NMEA
  /// RINEX APPROX POSITION XYZ (ECEF, m); for NMEA the first GGA fix. nullopt when unknown
  /// (RINEX files may give 0,0,0).
  std::optional<Eigen::Vector3d> positionEcef;
  std::vector<ObservationEpoch> epochs; ///< in time order
  ReadCounts counts;
};

/// Reads a RINEX observation file, version 2.10/2.11 or 3.00-3.05; gzip and Unix compress (.Z)
/// are inflated by their magic bytes, and Hatanaka-compressed text (CRINEX 1.0/3.0) decoded.
/// Only the signal-strength observables (S**) are kept. Files concatenated into one are read part
/// by part (each with its header). Epochs are returned in time order, each time once, as readNmea
/// does (ReadCounts::outOfOrderEpochs, duplicateEpochs). Throws InputError naming the file and
/// line for a file that is no RINEX observation file, a malformed record, a part of another
/// marker, or an epoch repeated with different records (naming the lines of both).
ObservationSet readRinexObservations(const std::filesystem::path& path);
ObservationSet parseRinexObservations(std::string_view text, const std::string& source);

/// Reads an NMEA log. Sentences may sit anywhere on a line (a CSV wrapper, as Android logs it);
/// lines that are no sentence, checksum failures and binary blocks are counted and skipped.
/// An epoch is the set of sentences sharing one UTC time of day; its date comes from RMC or ZDA
/// (the last one seen, rolled forward when the time of day wraps past midnight). Epochs are
/// returned in time order, each time once: a log that goes back in time (concatenated logs, a
/// receiver restart) is sorted (ReadCounts::outOfOrderEpochs), and an epoch repeated with the
/// same records is kept once (ReadCounts::duplicateEpochs). Throws InputError when the file
/// cannot be read, holds no usable epoch, or holds one epoch twice with different records (naming
/// the lines of both; docs/observations.md).
ObservationSet readNmea(const std::filesystem::path& path);
ObservationSet parseNmea(std::string_view text, const std::string& source);
/// Several NMEA logs read as one, in the order given (as if concatenated; a date carries over
/// from one file to the next); ObservationSet::source lists them, comma-separated, and errors
/// name the file and line. Throws InputError for an empty list and what readNmea throws.
ObservationSet readNmea(const std::vector<std::filesystem::path>& paths);

/// Reads either kind, telling them apart by content (a RINEX header line "RINEX VERSION / TYPE").
ObservationSet readObservations(const std::filesystem::path& path);

/// Plain RINEX text from Hatanaka-compressed RINEX (Compact RINEX 1.0 or 3.0, .crx / .??d).
/// Throws InputError naming `source` and the line for what it cannot decode.
std::string decompressHatanaka(std::string_view text, const std::string& source);

/// The NMEA GSV satellite number `number` of talker `talker` ("GP", "GL", "GA", "GB", "BD",
/// "GQ", "GI", "GN") as a satellite; nullopt for numbers outside every known range.
std::optional<SatId> nmeaSatellite(std::string_view talker, int number);

/// The RINEX code ("1C", "2L", ...) of NMEA 4.10/4.11 signal id `signalId` (hex digit 1-F) of
/// system `system`; with no signal id (`signalId` 0, NMEA before 4.10) the system's L1-band
/// civil signal. Empty for unknown ids.
std::string nmeaSignalCode(char system, int signalId);

/// CSV, one row per epoch, satellite and signal, header exactly
/// time_utc,sat,signal,cn0_dbhz,el_deg,az_deg
/// (el/az empty when the file does not give them).
std::string formatObservationsCsv(const ObservationSet& set);

} // namespace gnssray
