#pragma once
// Dilution of precision from line-of-sight geometry, with one receiver clock unknown per
// constellation in use (inter-system biases are not assumed known).

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <optional>
#include <span>

namespace gnssray {

/// One satellite's direction as seen by the receiver (local ENU frame).
struct LineOfSight {
  char system = 'G';         ///< system letter; each distinct letter adds a clock unknown
  double azimuthDeg = 0.0;   ///< clockwise from north (degrees)
  double elevationDeg = 0.0; ///< above the horizontal (degrees)
};

struct DopOptions {
  /// Weight each satellite by the inverse of an elevation-dependent variance,
  /// sigma^2(el) = 1 + 1 / sin^2(el) (relative to zenith-free units; the common a = b model
  /// of RTKLIB). Weighted DOPs are then relative to that sigma model, not to unit variance.
  bool elevationWeighting = false;
  /// Relative eigenvalue floor of the normal matrix below which the geometry is singular.
  double singularTolerance = 1e-10;
};

/// DOP values; all NaN (and available false) when there are fewer satellites than unknowns or
/// the geometry is singular.
struct Dop {
  bool available = false;
  int satellites = 0; ///< satellites used
  int clocks = 0;     ///< clock unknowns (distinct systems)
  double gdop = std::numeric_limits<double>::quiet_NaN();
  double pdop = std::numeric_limits<double>::quiet_NaN();
  double hdop = std::numeric_limits<double>::quiet_NaN();
  double vdop = std::numeric_limits<double>::quiet_NaN();
  /// sqrt of the summed clock variances, so that GDOP^2 = PDOP^2 + TDOP^2 with any number of
  /// clocks; with one system it is the usual TDOP.
  double tdop = std::numeric_limits<double>::quiet_NaN();
  double edop = std::numeric_limits<double>::quiet_NaN();
  double ndop = std::numeric_limits<double>::quiet_NaN();
};

/// DOP of a set of lines of sight: G has rows [-cos el sin az, -cos el cos az, -sin el, 1 in the
/// column of the satellite's system], H = (G^T W G)^-1 (ENU), DOPs from its diagonal.
Dop computeDop(std::span<const LineOfSight> sats, const DopOptions& opts = {});

/// One satellite's direction as a unit vector of the receiver's local ENU frame (the shared views
/// of grid sweeps, SkySnapshot::sharedViewsFrom), instead of angles.
struct UnitLineOfSight {
  char system = 'G';                                  ///< system letter; each distinct letter adds a clock unknown
  Eigen::Vector3d unitEnu = Eigen::Vector3d::UnitZ(); ///< unit vector toward the satellite (east, north, up)
};

/// The relative tolerance of computeDopShared against computeDop.
inline constexpr double kSharedDopRelative = 1e-9;

/// computeDop's DOPs from unit vectors, with no trigonometric function and no allocation (the
/// normal matrix accumulated on the stack, a Cholesky factorisation): when each unit vector is
/// within `directionErrorRad` (rad) of the unit vector of the azimuth and elevation computeDop
/// would be given, every DOP is within kSharedDopRelative (relative) of computeDop's on those
/// angles, and `available`, `satellites` and `clocks` equal its own. The bound is proven for the
/// geometry at hand before anything is returned (dop.cpp): nullopt when the normal matrix is too
/// ill-conditioned for it (or has more than 8 unknowns); the caller then runs computeDop on the
/// exact angles. Fewer satellites than unknowns gives computeDop's unavailable Dop.
std::optional<Dop> computeDopShared(std::span<const UnitLineOfSight> sats, double directionErrorRad,
                                    const DopOptions& opts = {});

} // namespace gnssray
