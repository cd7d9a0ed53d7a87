#pragma once
// Where each satellite is in a receiver's sky at an instant: ECEF position, azimuth, elevation
// and range, with the signal's light time and the Earth's rotation during it applied.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gnssray {

struct SkyOptions {
  double elevationMaskDeg = 5.0;                    ///< satellites below this elevation (degrees) are dropped
  std::string systems = std::string(kKnownSystems); ///< system letters to keep (subset of kKnownSystems)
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

/// One satellite as a grid sweep's shared solve sees it (SkySnapshot::sharedViewsFrom): no angles,
/// only what rays, counts and DOP need. Its direction is within kSharedDirectionBoundRad of the
/// exact view's (SkySnapshot::viewsFrom), the bound proven in sky.cpp.
struct SharedView {
  SatId sat;
  std::uint32_t entry = 0;                                ///< the satellite's index in the snapshot (exactView)
  Eigen::Vector3d apparentEcef = Eigen::Vector3d::Zero(); ///< ECEF (m) the signal comes from
  Eigen::Vector3d unitEnu = Eigen::Vector3d::UnitZ();     ///< unit vector toward it in the receiver's ENU frame
  double rangeM = 0.0;                                    ///< from the frame's origin to apparentEcef (m)
};

/// The proven bound (rad) on the angle between a shared view's unit direction and the one the
/// exact path's look angles give (the unit vector of its azimuth and elevation, as DOP uses
/// them), rounding of both paths included (sky.cpp). Its elevation is within this too, its
/// azimuth within this divided by the cosine of the elevation: 1e-6 deg is 1.7e-8 rad.
inline constexpr double kSharedDirectionBoundRad = 2e-14;

/// Every satellite of `eph` in `opts.systems` at or above the elevation mask, seen from
/// `receiverEcef` (m) at GPST instant `t`, sorted by SatId. Satellites that the ephemeris has
/// no state for at t (gaps) are left out. Throws ProcessingError when t is outside coverage.
std::vector<SatelliteView> visibleSatellites(const Ephemeris& eph, const Eigen::Vector3d& receiverEcef, GpsTime t,
                                             const SkyOptions& opts = {});

/// The satellites at one reception instant, prepared once for many receivers near a reference
/// point (a forecast's waypoints and altitudes). The ephemeris is interpolated only for the
/// reference receiver; each receiver's own light time is then solved on the satellite's local
/// linear motion about the reference transmission instant, which differs from a full
/// interpolation by well under a micrometre for receivers within 100 km (the omitted
/// acceleration term is a |dt|^2 / 2 with a < 1 m/s^2 and dt < 0.4 ms).
class SkySnapshot {
public:
  /// @param referenceEcef  a receiver near every receiver this snapshot will serve (m)
  /// Throws ProcessingError when t (or t minus the light time) is outside the coverage.
  SkySnapshot(const Ephemeris& eph, GpsTime t, const Eigen::Vector3d& referenceEcef, const SkyOptions& opts = {});

  /// The satellites above the mask seen from `receiverEcef`, whose ENU frame is `frame`; the
  /// same as visibleSatellites(eph, receiverEcef, t, opts) up to the approximation above.
  /// Satellites whose elevation at the reference receiver is below the mask by more than
  /// elevationBoundDeg(receiverEcef, frame) are skipped before their light time is solved: they
  /// cannot reach the mask at this receiver (proof in sky.cpp), so the result is bit for bit
  /// that of viewsFromAll. Returns how many satellites were solved (culled ones are not).
  std::size_t viewsFrom(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                        std::vector<SatelliteView>& out) const;

  /// viewsFrom without the culling: every satellite's light time and look angles are solved,
  /// then those under the mask dropped (the definition viewsFrom reproduces; for tests).
  void viewsFromAll(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame, std::vector<SatelliteView>& out) const;

  /// An upper bound (degrees) on how much any satellite's elevation seen from `receiverEcef`
  /// (m, ECEF) in `frame` can exceed its elevation seen from the reference receiver in the
  /// reference's own frame; +infinity (nothing is culled) when the receiver is too far for the
  /// bound (more than 1,000 km from the reference, or its vertical more than 60 deg apart).
  double elevationBoundDeg(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame) const;

  /// The fast path of grid sweeps: the same satellites as viewsFrom (the mask decision is exact:
  /// a satellite whose shared elevation is within a proven margin of the mask is solved exactly),
  /// each with its direction within kSharedDirectionBoundRad of viewsFrom's. Each receiver's
  /// light time is one Newton step from the reference's on the satellite's apparent motion, with
  /// no trigonometric function per receiver (proof in sky.cpp). A receiver too far from the
  /// reference for the bound gets every satellite solved exactly. Returns how many satellites
  /// were examined (culled ones are not, as in viewsFrom); adds to `exactSolves` (when given)
  /// how many of them were solved exactly.
  std::size_t sharedViewsFrom(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame, std::vector<SharedView>& out,
                              std::size_t* exactSolves = nullptr) const;
  /// The exact view (viewsFrom's, bit for bit) of the satellite at index `entry` of the snapshot
  /// (SharedView::entry), seen from `receiverEcef` in `frame`, whatever its elevation.
  SatelliteView exactView(std::uint32_t entry, const Eigen::Vector3d& receiverEcef, const EnuFrame& frame) const;
  /// Whether sharedViewsFrom uses the shared solve for this receiver (false: every satellite is
  /// solved exactly): within 1,000 km of the reference with the model term of the bound small
  /// enough (sky.cpp).
  bool sharedApplies(const Eigen::Vector3d& receiverEcef) const;

  GpsTime time() const { return m_time; }
  std::size_t satelliteCount() const { return m_sats.size(); }

private:
  struct Entry {
    SatId sat;
    Eigen::Vector3d atT;        // ECEF at t
    Eigen::Vector3d atTransmit; // ECEF at the reference transmission instant, its own frame
    Eigen::Vector3d velocity;   // ECEF velocity there
    double tauRef = 0.0;        // reference light time (s)
    // The first step of every receiver's light-time solve, which starts at tauRef: atTransmit
    // in the frame of t (R(w tauRef) atTransmit), computed once here instead of per receiver.
    Eigen::Vector3d firstApparent;
    // d/dtau of the apparent position R(w tau) (atTransmit - velocity (tau - tauRef)) at tauRef
    // (m/s): the shared solve's first-order term.
    Eigen::Vector3d apparentRate = Eigen::Vector3d::Zero();
  };
  // The light time and look angles of `e` seen from `receiverEcef` in `frame`.
  SatelliteView solve(const Entry& e, const Eigen::Vector3d& receiverEcef, const EnuFrame& frame) const;

  GpsTime m_time;
  SkyOptions m_opts;
  std::vector<Entry> m_sats;
  // For the culling (see elevationBoundDeg): the reference receiver and its vertical, each
  // satellite's elevation there (degrees, in m_sats order), the smallest range there (m) and
  // the largest rate (m/s) at which an apparent position moves with the light time.
  Eigen::Vector3d m_reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d m_referenceUp = Eigen::Vector3d::UnitZ();
  std::vector<double> m_referenceElevationDeg;
  double m_minRangeM = 0.0;
  double m_maxApparentRateMps = 0.0;
  // For the shared solve: the largest second derivative (m/s^2) of an apparent position in tau,
  // and the band of sin(elevation) about the mask inside which a satellite is solved exactly.
  double m_maxApparentAccelMps2 = 0.0;
  double m_sinMaskBelow = 0.0; // a shared sin(elevation) below this is under the mask
  double m_sinMaskAbove = 0.0; // at or above this, over it
  double m_maxPositionM = 0.0; // the largest |position| (m) a satellite's apparent position can have
};

/// Throws ConfigurationError unless every letter of `systems` is a known system letter.
void validateSystems(const std::string& systems);

} // namespace gnssray
