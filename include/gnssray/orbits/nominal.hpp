#pragma once
// Nominal constellations: circular reference orbits of the published constellation designs
// (GPS 24-slot baseline, Galileo, GLONASS and BeiDou MEO Walker 24/3/1), propagated with the
// secular J2 drift of the node and of the argument of latitude. They stand in for real orbits
// when no SP3 file covers the time asked (planning months ahead): the geometry is typical of the
// system, not that of particular satellites on a particular day. Sources: docs/orbits.md.

#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/orbits/kepler.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// The systems that have a nominal constellation, in output order (a subset of kKnownSystems).
inline constexpr std::string_view kNominalSystems = "GREC";

/// Earth's second zonal harmonic J2 (EGM96/EGM2008 value, unnormalised).
inline constexpr double kEarthJ2 = 1.08262668e-3;
/// WGS84 equatorial radius (m).
inline constexpr double kEarthEquatorialRadiusM = 6378137.0;
/// Rate of Greenwich mean sidereal time (rad per SI second, UT1 ticking with UTC).
inline constexpr double kGmstRateRadPerS = 360.98564736629 * 3.14159265358979323846 / 180.0 / 86400.0;

/// Greenwich mean sidereal time at instant `t` (radians, [0, 2 pi)), IAU 1982 expression in the
/// form of Meeus (1998) eq. 12.4, with UT1 approximated by UTC (|UT1 - UTC| < 0.9 s).
double greenwichMeanSiderealTimeRad(GpsTime t);

/// One reference orbit: circular, with elements at `epoch` in an inertial frame (equator and
/// equinox of date, taken as J2000; precession is below this model's accuracy).
struct NominalSlot {
  SatId sat;
  std::string name; ///< slot name: "A1" (GPS), "B3" (plane B, slot 3)
  double semiMajorAxisM = 0.0;
  double inclinationDeg = 0.0;
  double raanDeg = 0.0;        ///< right ascension of the ascending node at `epoch`
  double argLatitudeDeg = 0.0; ///< argument of latitude at `epoch`
  GpsTime epoch;
};

class NominalConstellation final : public Ephemeris {
public:
  /// @param systems  letters of the systems to include, any of kNominalSystems (ConfigurationError otherwise)
  explicit NominalConstellation(std::string_view systems = kNominalSystems);

  std::vector<SatId> satellites() const override;
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  /// 1980-01-06 to 2100-01-01: the model has no end, but distant dates say nothing more.
  TimeSpan coverage() const override;
  OrbitProvenance provenance(GpsTime, GpsTime) const override { return {{{OrbitClass::Nominal}}}; }
  std::string description() const override;

  const std::vector<NominalSlot>& slots() const { return m_slots; }
  /// The systems included, in "GREC" order.
  const std::string& systems() const { return m_systems; }

  /// Secular J2 rates of a circular orbit (rad/s): node and argument of latitude.
  /// @param semiMajorAxisM  metres;  @param inclinationRad  radians
  static double nodeRateRadPerS(double semiMajorAxisM, double inclinationRad);
  static double argLatitudeRateRadPerS(double semiMajorAxisM, double inclinationRad);

private:
  struct Orbit {
    double aM, cosI, sinI, raan0, u0, raanRate, uRate;
    std::int64_t epochNs;
  };
  std::string m_systems;
  TimeSpan m_coverage;
  std::vector<NominalSlot> m_slots;
  std::vector<Orbit> m_orbits;
  std::vector<int> m_lookup; ///< system index * 100 + prn -> slot, or -1
};

} // namespace gnssray
