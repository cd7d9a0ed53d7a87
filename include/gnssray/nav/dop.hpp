#pragma once
// Dilution of precision from line-of-sight geometry, with one receiver clock unknown per
// constellation in use (inter-system biases are not assumed known).

#include <cmath>
#include <limits>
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

} // namespace gnssray
