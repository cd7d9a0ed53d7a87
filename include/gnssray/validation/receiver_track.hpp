#pragma once
// Where the receiver was at each epoch, when its own fixes are not good enough: a timed trajectory
// (interpolated at each epoch), an untimed route (each epoch's own fix snapped to it), and a height
// above the ground (a fixed ground height, a map's terrain or a DEM). docs/validation.md.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/time/time.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// One point of a trajectory or a route: WGS84 latitude and longitude (degrees), and the height
/// above the WGS84 ellipsoid (m) when the file gives one that is (KML altitudes relative to the
/// ground and files without heights give none).
struct TrackPoint {
  std::optional<GpsTime> time; ///< GPST; nullopt on an untimed route
  double latDeg = 0.0;
  double lonDeg = 0.0;
  std::optional<double> heightM;
};

struct Track {
  std::string source;
  std::string format; ///< "CSV", "GPX", "KML"
  std::vector<TrackPoint> points;
  /// Whether every point has a time (a trajectory), in increasing order.
  bool timed() const;
};

/// Reads a trajectory or a route: CSV with a header naming time (ISO 8601, UTC unless an offset
/// says else; absent for a route), lat, lon and optionally h (m above the ellipsoid); GPX (trkpt,
/// rtept or wpt with lat/lon attributes, ele taken as above the ellipsoid, time); KML (gx:Track
/// with when and gx:coord, or Point and LineString coordinates; altitudes clampToGround or
/// relativeToGround give no height, absolute ones are above EGM96 and are converted with the
/// geoid). Told apart by content. Throws InputError naming the file and line for what it cannot
/// read, and for a file without points.
Track readTrack(const std::filesystem::path& path);
Track parseTrack(std::string_view text, const std::string& source);

/// The ground's height above the WGS84 ellipsoid (m) at a place, nullopt where unknown.
using GroundHeight = std::function<std::optional<double>(const Geodetic&)>;

/// How each epoch's receiver position is found (ValidationOptions::placement).
struct ReceiverPlacement {
  enum class Mode { Fixes, Trajectory, Route };
  Mode mode = Mode::Fixes;
  Track track;            ///< the trajectory or route
  double snapMaxM = 15.0; ///< Route: epochs whose fix is farther from the route (horizontally, m) are left out
  /// The receiver this far above the ground (m), the ground from `ground`; nullopt: the height of
  /// the fix, the trajectory or the header.
  std::optional<double> aglM;
  GroundHeight ground;
  /// Trajectory: epochs farther than this from every trajectory time (s) are left out.
  double maxGapS = 5.0;
};

/// Where one epoch's receiver is, or why it has no position.
struct Placement {
  std::optional<Eigen::Vector3d> ecef; ///< m
  std::string skipReason;              ///< when ecef is empty
  double snapDistanceM = 0.0;          ///< Route: horizontal distance from the fix to the route (m)
};

/// The receiver of an epoch at time `t` (GPST) whose own position is `own` (its fix, --lla or the
/// header; may be empty): per `placement`, `own` itself, the trajectory interpolated linearly
/// (ECEF) at t, or `own` snapped to the nearest point of the route's polyline (in the East-North
/// plane of the route's first point), then lifted to aglM above the ground when asked.
Placement placeReceiver(const ReceiverPlacement& placement, GpsTime t, const std::optional<Eigen::Vector3d>& own);

} // namespace gnssray
