#pragma once
// Broadcast ephemerides: satellite positions from the records of RINEX navigation files.
//
// GPS and QZSS LNAV follow IS-GPS-200 Table 20-IV (and IS-QZSS-PNT, which uses it), with
// mu = 3.986005e14 m^3/s^2 and OmegaE = 7.2921151467e-5 rad/s; Galileo I/NAV and F/NAV the
// Galileo OS SIS ICD 5.1.1 (mu = 3.986004418e14); BeiDou D1/D2 the BDS-SIS-ICD 5.2.4.12 (CGCS2000:
// mu = 3.986004418e14, OmegaE = 7.292115e-5), the GEO satellites (PRN 1-5 and 59-63) through their
// own frame rotated by -5 degrees about x. Velocities are the time derivatives of the same
// expressions (not differences). GLONASS: the broadcast PZ-90 state at tb is integrated to t with a
// fourth-order Runge-Kutta scheme (steps of at most 30 s) of the GLONASS ICD's equations of motion
// in the Earth-fixed frame (central term, J2, centrifugal and Coriolis terms and the broadcast
// luni-solar accelerations, constant), PZ-90 constants GM = 3.986004418e14, ae = 6378136 m,
// J2 = 1.0826257e-3, OmegaE = 7.292115e-5. Positions are those of the antenna phase centre in the
// systems' own frames (WGS 84, GTRF, CGCS2000, PZ-90), taken as ITRF: the frames agree within
// a few decimetres, below the accuracy of broadcast orbits. Clocks and relativity are not needed
// for positions and are not computed.
//
// For each satellite and instant the record that applies is the one whose reference time (toe;
// tb for GLONASS) is nearest, among those whose validity interval contains the instant; an
// instant midway between two reference times takes the later record; records of one satellite
// with the same reference time keep the last one read (later file on the command line, then
// later in the file). When the record that applies is unhealthy the satellite is unavailable.
// Merged broadcast files (IGS brdc) hold the odd record under a wrong PRN: a record whose position
// at its reference time is more than 10 km from that of each neighbouring record of the satellite
// (within 6 hours), while a neighbour agrees with its own other neighbour, is dropped with a note.
// An instant in no record's validity interval (of any satellite) is outside the coverage.

#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/orbits/rinex_nav.hpp"

#include <string>
#include <vector>

namespace gnssray {

/// Position and velocity (ECEF, m and m/s) of a GPS, QZSS, Galileo or BeiDou satellite at `t`
/// (GPST) from its broadcast elements with reference time `toe` (GPST). `system` selects the
/// constants (and, for BeiDou GEO PRNs, the GEO algorithm).
SatState keplerBroadcastState(const SatId& sat, const KeplerElements& k, GpsTime toe, GpsTime t);

/// Position and velocity (PZ-90 ECEF, m and m/s) of a GLONASS satellite at `t` (GPST) from its
/// broadcast state at `tb` (GPST), integrated with Runge-Kutta steps of at most `maxStepS` seconds.
SatState glonassBroadcastState(const GlonassElements& g, GpsTime tb, GpsTime t, double maxStepS = 30.0);

class BroadcastEphemeris final : public Ephemeris {
public:
  /// The records of every file, merged per satellite (see the file comment for which applies).
  /// Throws InputError when no file holds a record.
  explicit BroadcastEphemeris(const std::vector<NavFile>& files);

  std::vector<SatId> satellites() const override;
  /// nullopt when no record of `sat` is valid at t, or when the record that applies is unhealthy.
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  /// From the start of the first validity interval to the end of the last.
  TimeSpan coverage() const override { return m_coverage; }
  /// True when t lies in some record's validity interval (the coverage may have holes).
  bool covers(GpsTime t) const override;
  OrbitProvenance provenance(GpsTime, GpsTime) const override { return {{{OrbitClass::Broadcast}}}; }
  std::string description() const override { return m_description; }

  /// The record that applies to `sat` at `t` (healthy or not), or nullptr.
  const NavRecord* recordFor(const SatId& sat, GpsTime t) const;
  /// Satellites with at least one unhealthy record, sorted, with the number of such records.
  std::vector<std::pair<SatId, std::size_t>> unhealthy() const;
  /// The validity intervals of all records, merged (GPST, increasing, disjoint).
  const std::vector<TimeSpan>& spans() const { return m_spans; }
  /// Records dropped because they contradict their neighbours, one line each.
  const std::vector<std::string>& notes() const { return m_notes; }

private:
  struct Series {
    SatId sat;
    std::vector<NavRecord> records; ///< increasing toe, one per toe
  };
  void dropContradicted(Series& s, const std::vector<std::string>& paths);

  std::vector<Series> m_series; ///< sorted by satellite
  std::vector<TimeSpan> m_spans;
  TimeSpan m_coverage;
  std::string m_description;
  std::vector<std::string> m_notes;
};

} // namespace gnssray
