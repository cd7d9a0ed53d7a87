#pragma once
// Reader for RINEX navigation files: versions 2.x (GPS "N", GLONASS "G", Galileo "E"/"L"; SBAS
// "H" counted and skipped), 3.0x (mixed "M" and per system) and 4.0x (records "> EPH G01 LNAV"
// by message type; "> STO", "> EOP" and "> ION" records counted and skipped). The ephemeris
// records of GPS and QZSS LNAV, Galileo I/NAV and F/NAV, BeiDou D1/D2 and GLONASS FDMA are kept;
// other message types (CNAV, CNV1-3, SBAS, NavIC) are counted per type. Anything the reader cannot
// interpret is an InputError "file:line: expected ... (field, unit) in columns a-b, got '...'".
// docs/orbits.md ("RINEX navigation files") lists the layouts and what each field means here.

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

/// The quasi-Keplerian elements broadcast by GPS, QZSS, Galileo and BeiDou (IS-GPS-200
/// Table 20-III and its equivalents), in the units of the RINEX files.
struct KeplerElements {
  double sqrtA = 0.0;          ///< square root of the semi-major axis (m^1/2)
  double eccentricity = 0.0;   ///< [0, 1)
  double i0 = 0.0;             ///< inclination at toe (rad)
  double omega0 = 0.0;         ///< longitude of the ascending node at the start of the week (rad)
  double omega = 0.0;          ///< argument of perigee (rad)
  double m0 = 0.0;             ///< mean anomaly at toe (rad)
  double deltaN = 0.0;         ///< mean motion difference (rad/s)
  double iDot = 0.0;           ///< rate of inclination (rad/s)
  double omegaDot = 0.0;       ///< rate of right ascension (rad/s)
  double cuc = 0.0, cus = 0.0; ///< argument of latitude corrections (rad)
  double crc = 0.0, crs = 0.0; ///< orbit radius corrections (m)
  double cic = 0.0, cis = 0.0; ///< inclination corrections (rad)
};

/// The GLONASS broadcast state at tb, in PZ-90 (ECEF), from the RINEX km units converted to m.
struct GlonassElements {
  Eigen::Vector3d positionM = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocityMps = Eigen::Vector3d::Zero();
  /// Luni-solar accelerations (m/s^2), taken constant over the validity interval.
  Eigen::Vector3d accelerationMps2 = Eigen::Vector3d::Zero();
  int frequencyChannel = 0; ///< FDMA channel number k, -7 to +13
};

/// One ephemeris record of a navigation file.
struct NavRecord {
  SatId sat;
  /// "LNAV", "INAV", "FNAV", "D1", "D2", "FDMA": the RINEX 4 type, or the one implied by the
  /// system (and, for Galileo, the data-source bits) in versions 2 and 3.
  std::string messageType;
  /// Epoch of the clock (toc; tb for GLONASS), converted to GPST from the system's time (GLONASS
  /// records are in UTC, BeiDou in BDT = GPST - 14 s).
  GpsTime toc;
  /// Reference time of the ephemeris (GPST): toe of the Keplerian systems, tb (= toc) of GLONASS.
  GpsTime toe;
  /// Half-width (s) of the interval around toe in which the record applies: half the GPS fit
  /// interval (default 4 h), 15 min for GLONASS; docs/orbits.md gives every system's value.
  double validityS = 0.0;
  bool healthy = true;
  int health = 0;       ///< the health field as written (GPS SV health, Galileo health bits, SatH1, Bn)
  bool glonass = false; ///< true: `glo` holds the state; false: `kepler` holds the elements
  KeplerElements kepler;
  GlonassElements glo;
  std::uint64_t line = 0; ///< line of the record's first line in its file
  std::size_t file = 0;   ///< index of its file among those a store was built from
};

/// A parsed navigation file.
struct NavFile {
  std::string path;               ///< as given (used in messages)
  double version = 0.0;           ///< 2.11, 3.04, 4.01, ...
  char fileType = 'N';            ///< column 21 of the first line
  char systemLetter = 'G';        ///< column 41 (3.x and 4.x); for 2.x the system the type implies
  std::vector<NavRecord> records; ///< in file order
  /// Records not kept, by kind: "SBAS", "CNAV", "STO", "EOP", "ION", ...
  std::map<std::string, std::uint64_t> skipped;
  std::vector<std::string> warnings; ///< recovered defects, "path:line: what was done"
};

/// Reads a navigation file, plain, gzip or Unix-compress (.Z). Throws InputError.
NavFile readRinexNav(const std::filesystem::path& path);

/// Parses navigation text in memory; `name` is used in messages. Throws InputError.
NavFile parseRinexNav(std::string_view text, const std::string& name);

/// True when `text` starts like a RINEX navigation file (its first line is a "RINEX VERSION /
/// TYPE" line of a navigation file type).
bool looksLikeRinexNav(std::string_view text);

} // namespace gnssray
