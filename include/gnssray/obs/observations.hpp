#pragma once
// What a receiver reported: per epoch, the satellites it tracked and the signal strength (C/N0)
// of each signal, from RINEX observation files (2.11, 3.0x, 4.0x; plain, gzip or Unix-compress .Z,
// Hatanaka), NMEA logs (GSV with GGA, RMC, ZDA, GSA) and Android GnssLogger logs, all read through
// one list of formats (observationFormats). docs/observations.md describes the readers, the signal
// codes and what is skipped.

#include "gnssray/core/io.hpp" // uncompressLzw, readDecompressedFile
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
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

/// Whether signal `code` ("1C", "2I", "5Q") of `system` is one that `selector` names: "" every
/// signal; a band digit ("1") or a code ("1C") as RINEX writes them; or a band across systems,
/// case-insensitive: "L1" (GPS L1, GLONASS G1, Galileo E1, BeiDou B1I and B1C, QZSS L1, SBAS L1),
/// "L2" (GPS L2, GLONASS G2, QZSS L2), "L5" (GPS L5, Galileo E5a, BeiDou B2a, QZSS L5, NavIC L5,
/// SBAS L5), "E5b" (Galileo E5b, BeiDou B2I/B2b), "L6" (Galileo E6, BeiDou B3, QZSS L6), or a
/// system's own band name: G1, G2, E1, E5a, E6, B1I, B1C, B2a, B3.
bool signalMatches(char system, std::string_view code, std::string_view selector);
/// Throws ConfigurationError unless `selector` is one signalMatches understands.
void validateSignalSelector(std::string_view selector);

/// One tracked satellite at one epoch.
struct SatelliteObservation {
  SatId sat;
  std::vector<SignalStrength> signals; ///< every signal with a C/N0 value, in file order
  std::optional<double> elevationDeg;  ///< as the receiver reported it (NMEA GSV), degrees
  std::optional<double> azimuthDeg;    ///< as the receiver reported it, degrees from north, clockwise
  bool usedInFix = false;              ///< listed by GSA as used in the fix (NMEA only)
  /// The strongest signal's C/N0 (dB-Hz), or nullopt when no signal has one.
  std::optional<double> strongestCn0() const;
  /// C/N0 of the signal `selector` picks (signalMatches): the signal with that code, the first
  /// signal on a band digit's band, or the strongest signal of a band name across systems ("L1");
  /// nullopt when absent.
  std::optional<double> cn0(std::string_view selector) const;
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
  /// Satellite reports read: NMEA GSV satellite groups (one per satellite and signal sentence),
  /// GnssLogger Raw and Status records.
  std::uint64_t satelliteReports = 0;
  /// Reports (or their C/N0) left out, by reason, e.g. "GSV satellite number outside the
  /// numberings of talker GA": nothing a receiver reported is dropped without being counted here.
  std::map<std::string, std::uint64_t> skippedReports;
  /// Adds every count of `other` (files read together).
  ReadCounts& operator+=(const ReadCounts& other);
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

/// Reads a RINEX observation file, version 2.10/2.11, 3.00-3.05 or 4.00-4.02; gzip and Unix compress (.Z)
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

/// Reads an Android GnssLogger text log: Raw records (GnssMeasurement: C/N0 per signal, the
/// measurement time from the receiver clock), Status records (GnssStatus: elevation and azimuth
/// per signal) and Fix records (the GNSS chip's fixes, heights above the WGS84 ellipsoid), each
/// kind's columns found by name from its "# Kind,..." header line. Epochs are the Raw measurement
/// events (or, in a log without Raw records, the Status times); each satellite takes its direction
/// from the latest Status record of it at most 2 s old, each epoch the fix within 0.5 s. Signals are
/// named by band (from CarrierFrequencyHz) and CodeType (docs/observations.md). Records naming no
/// satellite are counted in ReadCounts::skippedReports. Throws InputError naming the file and line
/// for a field that is no number and for a log without a timed Raw or Status record.
ObservationSet parseGnssLogger(std::string_view text, const std::string& source);

/// One format of observation files, in the list every command reads them through.
struct ObservationFormat {
  std::string name;                    ///< "RINEX", "Hatanaka RINEX", "NMEA", "GnssLogger"
  std::string summary;                 ///< one line for help texts
  std::vector<std::string> extensions; ///< lower case, '?' any character: "rnx", "??o", "crx", "nmea"
  /// Whether the decompressed start of a file (its first 64 KiB at most) is of this format.
  std::function<bool(std::string_view head)> recognises;
  /// Reads one file's whole (decompressed) text.
  std::function<ObservationSet(std::string_view text, const std::string& source)> parse;
  /// Several files of this format read as one log (NMEA: a date carries over); empty when each is
  /// read alone and the epochs merged.
  std::function<ObservationSet(const std::vector<std::filesystem::path>&)> readSeveral;
};

/// Every observation format, in the order their signatures are tried.
const std::vector<ObservationFormat>& observationFormats();

/// The format of a file: the first whose signature its content has, else the first whose extension
/// its name has; throws InputError listing the formats when none fits.
const ObservationFormat& observationFormatOf(std::string_view head, const std::filesystem::path& path);

/// Reads text of any format of observationFormats() (already decompressed); `source` names it in
/// messages and tells its extension when the content says nothing.
ObservationSet parseObservations(std::string_view text, const std::string& source);
/// Reads any format of observationFormats() (gzip and Unix compress inflated by their magic bytes).
ObservationSet readObservations(const std::filesystem::path& path);
/// Several files as one set: files of a format that reads several as one (NMEA) are read so;
/// otherwise each is read and their epochs put in time order as one file's would be (a time given by
/// two files with different records is an error naming both). ObservationSet::source lists them.
/// Throws InputError for an empty list.
ObservationSet readObservations(const std::vector<std::filesystem::path>& paths);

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
