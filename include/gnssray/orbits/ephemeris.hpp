#pragma once
// Satellite identities and the interface every orbit source implements (SP3 files, nominal
// constellations): the ECEF position and velocity of a satellite at an instant.

#include "gnssray/time/time.hpp"

#include <Eigen/Core>

#include <compare>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// A satellite: system letter as in RINEX/SP3 (G GPS, R GLONASS, E Galileo, C BeiDou,
/// J QZSS, I NavIC/IRNSS, S SBAS) and its PRN or slot number within the system.
struct SatId {
  char system = 'G';
  int prn = 0;

  /// "G05", "E11", "C20" (two digits at least).
  std::string str() const;
  /// Parses "G05", "G5", "E11"; a blank or missing system letter (SP3-a) means GPS.
  /// Returns nullopt for anything else.
  static std::optional<SatId> parse(std::string_view text);

  auto operator<=>(const SatId&) const = default;
};

/// The system letters gnssray knows, in the order used for clock columns and output.
inline constexpr std::string_view kKnownSystems = "GRECJIS";

/// Long name of a system letter ("GPS", "GLONASS", ...); "unknown" for others.
std::string_view systemName(char system);

/// State of a satellite in the ECEF frame (WGS84/ITRF, metres) at one instant.
struct SatState {
  Eigen::Vector3d positionM = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocityMps = Eigen::Vector3d::Zero(); ///< ECEF velocity (m/s), Earth-fixed frame
};

/// A closed interval of GPST instants.
struct TimeSpan {
  GpsTime first;
  GpsTime last;
  bool contains(GpsTime t) const { return first <= t && t <= last; }
};

/// Any source of satellite positions.
class Ephemeris {
public:
  virtual ~Ephemeris() = default;

  /// Every satellite the source knows, sorted.
  virtual std::vector<SatId> satellites() const = 0;

  /// ECEF state of `sat` at instant `t` (GPST). nullopt when the satellite is unavailable at t
  /// (not in the source, or with missing samples or a gap around t). Throws ProcessingError
  /// when `t` lies outside coverage(): nothing is ever extrapolated.
  virtual std::optional<SatState> state(const SatId& sat, GpsTime t) const = 0;

  /// Instants for which state() may be asked.
  virtual TimeSpan coverage() const = 0;

  /// True for model orbits (nominal constellations): outputs that use them say "approximate".
  virtual bool approximate() const = 0;

  /// One line saying what the source is ("2 SP3 files, WUM0MGXFIN_...", "nominal GPS+Galileo").
  virtual std::string description() const = 0;
};

/// Throws ProcessingError unless every instant of [first, last] is inside the coverage of
/// `eph`; the message states the coverage in UTC and GPST.
void requireCoverage(const Ephemeris& eph, GpsTime first, GpsTime last);

} // namespace gnssray
