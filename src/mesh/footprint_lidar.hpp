#pragma once
// Private: the lidar pass of the extrusion, streaming the clouds once for every footprint.
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/mesh/footprints.hpp"

#include "mesh/footprint_geometry.hpp"

#include <string>
#include <vector>

namespace gnssray {

/// One footprint as the lidar pass sees it: its outline in the local frame and what it gathered.
struct LidarFootprint {
  PlanarFootprint shape;
  HeightAccumulator roof;   ///< ellipsoidal heights (m) of the roof-class points inside
  HeightAccumulator ground; ///< of the ground-class points outside within the buffer
};

/// Streams every cloud of options.lidar (in chunks; each point to ECEF through its file's CRS or
/// options.lidarCrs, then to its latitude, longitude and ellipsoidal height, and to the east and
/// north of its foot point in `frame`), adding roof-class points inside a footprint to its roof
/// and ground-class points outside it, within options.groundBufferM of its outline, to its
/// ground. A grid over the footprints finds the candidates of a point. Returns the points read;
/// appends notes (files without roof or ground points, CRS warnings) to `warnings`.
std::uint64_t accumulateLidar(const FootprintOptions& options, const EnuFrame& frame,
                              std::vector<LidarFootprint>& footprints, std::vector<std::string>& warnings);

/// The foot-point east and north (m) of a geodetic position in `frame` (its latitude and
/// longitude at the frame origin's height), as the terrain model places points.
Eigen::Vector2d footEastNorth(const EnuFrame& frame, double latDeg, double lonDeg);

} // namespace gnssray
