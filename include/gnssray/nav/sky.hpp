#pragma once
// Where each satellite is in a receiver's sky at an instant: ECEF position, azimuth, elevation
// and range, with the signal's light time and the Earth's rotation during it applied.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <string>
#include <vector>

namespace gnssray {

struct SkyOptions {
  double elevationMaskDeg = 5.0;   ///< satellites below this elevation (degrees) are dropped
  std::string systems = "GRECJIS"; ///< system letters to keep (subset of kKnownSystems)
  /// Light time: the satellite position used for the look angles is the one at transmission
  /// (t - range/c), rotated into the Earth-fixed frame of the reception instant (Sagnac). Off,
  /// the position at t is used as if the signal were instantaneous (about 20 m of satellite
  /// motion along track and up to 0.0017 deg of direction at GPS altitude).
  bool lightTime = true;
};

/// One satellite as seen by a receiver.
struct SatelliteView {
  SatId sat;
  Eigen::Vector3d ecefAtT = Eigen::Vector3d::Zero();      ///< ECEF (m) at the instant t, no light time
  Eigen::Vector3d apparentEcef = Eigen::Vector3d::Zero(); ///< ECEF (m) the signal comes from: position at
                                                          ///< transmission in the frame at t (= ecefAtT
                                                          ///< without light time)
  LookAngles look;                                        ///< from the receiver to apparentEcef
  double lightTimeS = 0.0;                                ///< signal travel time (s); 0 with light time off
};

/// Every satellite of `eph` in `opts.systems` at or above the elevation mask, seen from
/// `receiverEcef` (m) at GPST instant `t`, sorted by SatId. Satellites that the ephemeris has
/// no state for at t (gaps) are left out. Throws ProcessingError when t is outside coverage.
std::vector<SatelliteView> visibleSatellites(const Ephemeris& eph, const Eigen::Vector3d& receiverEcef, GpsTime t,
                                             const SkyOptions& opts = {});

/// Throws UsageError unless every letter of `systems` is a known system letter.
void validateSystems(const std::string& systems);

} // namespace gnssray
