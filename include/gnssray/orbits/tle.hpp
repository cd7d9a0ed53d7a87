#pragma once
// Two-line element sets (TLE) of GNSS satellites, propagated with SGP4/SDP4: the reference
// implementation of Vallado, Crawford, Hujsak and Kelso, "Revisiting Spacetrack Report #3"
// (2006), vendored in third_party/sgp4, with the WGS-72 constants and the "improved" mode. The
// TEME position is turned into ECEF by the Greenwich mean sidereal time (IAU 1982, UT1 taken as
// UTC); polar motion (< 15 m at GNSS radii) and the equation of the equinoxes (< 0.1 km) are
// ignored, far below a TLE's kilometres.
//
// A TLE names its satellite by a NORAD catalogue number, not a PRN: the satellite is read from
// the name line (three-line format): a system letter and number ("G13", "E11", "C19", alone or
// in parentheses), or "PRN nn" / "PRN Xnn" with the system from the name ("GPS", "NAVSTAR" G;
// "GALILEO", "GSAT" E; "BEIDOU" C; "QZS", "MICHIBIKI" J; "IRNSS", "NAVIC" I; "GLONASS",
// "COSMOS" R). Element sets whose satellite cannot be told are skipped and counted.

#include "gnssray/orbits/ephemeris.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// Age (days from the TLE epoch) up to which TLE positions are not marked approximate.
inline constexpr double kTleGoodForDays = 7.0;
/// Age beyond which a TLE gives no positions.
inline constexpr double kTleMaxAgeDays = 30.0;

/// One element set, as read (angles in degrees, as written).
struct TleRecord {
  SatId sat;
  std::string name;       ///< the name line, trimmed ("" for two-line files)
  std::string catalog;    ///< NORAD catalogue number as written (5 characters, alpha-5 allowed)
  GpsTime epoch;          ///< the element set's epoch (UTC in the file, here GPST)
  double epochDays = 0.0; ///< days since 1949-12-31 00:00 UTC (SGP4's epoch)
  double ndotRevPerDay2 = 0.0, nddotRevPerDay3 = 0.0, bstar = 0.0;
  double inclinationDeg = 0.0, raanDeg = 0.0, eccentricity = 0.0, argPerigeeDeg = 0.0, meanAnomalyDeg = 0.0;
  double meanMotionRevPerDay = 0.0;
  std::uint64_t line = 0; ///< line 1 of the set
  std::size_t file = 0;
};

struct TleFile {
  std::string path;
  std::vector<TleRecord> records;
  std::uint64_t skipped = 0;         ///< element sets without a satellite gnssray can tell
  std::vector<std::string> warnings; ///< one per skipped kind, with its first line
};

/// True when `text` holds a TLE: a line starting "1 " of 69 columns followed by one starting "2 ".
bool looksLikeTle(std::string_view text);

/// Parses two- or three-line element sets. Throws InputError "file:line: ... (field) in columns
/// a-b ..." for a malformed line or a wrong checksum.
TleFile parseTle(std::string_view text, const std::string& name);

/// The satellite a TLE name line names (see the file comment); nullopt when none.
std::optional<SatId> satelliteFromTleName(std::string_view name);

/// SGP4's own output: position and velocity (TEME, m and m/s) `minutesFromEpoch` after the epoch.
/// Throws ProcessingError when SGP4 reports an error.
SatState tleTemeState(const TleRecord& r, double minutesFromEpoch);

/// Position and velocity (ECEF, m and m/s) at `t` (GPST) of an element set through SGP4.
/// Throws ProcessingError when SGP4 reports an error (decayed orbit, eccentricity out of range).
SatState tleState(const TleRecord& r, GpsTime t);

class TleEphemeris final : public Ephemeris {
public:
  explicit TleEphemeris(const std::vector<TleFile>& files);
  ~TleEphemeris() override;

  std::vector<SatId> satellites() const override;
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  TimeSpan coverage() const override { return m_coverage; }
  bool covers(GpsTime t) const override;
  OrbitProvenance provenance(GpsTime first, GpsTime last) const override;
  std::string description() const override { return m_description; }

  /// The element set that applies to `sat` at `t`: the nearest epoch within kTleMaxAgeDays.
  const TleRecord* recordFor(const SatId& sat, GpsTime t) const;

private:
  struct Series {
    SatId sat;
    std::vector<TleRecord> records;
  };
  struct Impl; ///< the SGP4 state of every record, initialised once
  std::vector<Series> m_series;
  std::vector<TimeSpan> m_spans;
  TimeSpan m_coverage;
  std::string m_description;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
