#pragma once
// A top-down picture of a voxel map for plan views (forecast.html): per pixel, the height above
// the terrain of the highest building voxel and of the highest foliage voxel, over the
// hill-shaded terrain.
//
// Frame: the map's local ENU frame (the terrain model's frame, at the map anchor; the anchor's
// EnuFrame when the map has no terrain). Pixel (column c, row r) spans east
// westM + [c, c + 1) * pixelSizeM and north northM - [r, r + 1) * pixelSizeM: row 0 is the
// northmost, as in images. A voxel counts in the pixel holding its centre's east and north and
// in every pixel whose centre lies within half a voxel edge of it horizontally (under the voxel
// whatever its tilt), so one-voxel-thick roofs show without gaps.

#include "gnssray/geodesy/geodesy.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace gnssray {

struct VoxelMap;

struct MapRasterOptions {
  double pixelSizeM = 0.5;            ///< wanted pixel edge (m, > 0); grown when the map would exceed maxSidePixels
  std::uint32_t maxSidePixels = 2048; ///< most pixels on the long side (>= 16)
};

/// The rasterised map. Heights are metres above the terrain at the pixel centre (above the
/// lowest terrain cell where the pixel lies outside the terrain model, above the ENU origin when
/// the map has no terrain); NaN where the pixel holds no voxel of that role.
struct MapRaster {
  Geodetic origin;       ///< geodetic origin of the ENU frame (the map anchor)
  double pixelSizeM = 0; ///< pixel edge (m)
  double westM = 0;      ///< east (m) of the raster's west edge
  double northM = 0;     ///< north (m) of the raster's north edge
  std::uint32_t width = 0, height = 0;
  std::vector<float> buildingM; ///< top of the highest building voxel above the terrain (m), row-major
  std::vector<float> canopyM;   ///< top of the highest foliage voxel above the terrain (m)
  std::vector<float> terrainM;  ///< ground height above the ENU origin (m); NaN outside the terrain model

  std::size_t index(std::uint32_t column, std::uint32_t row) const { return std::size_t{row} * width + column; }
  /// The pixel holding an ENU east/north (m); {-1, -1} outside.
  std::pair<long, long> pixelOf(double eastM, double northM) const;
};

/// Rasterises the map. Voxel tops are their centres' ENU up plus half their vertical extent
/// (voxels are ECEF-aligned cubes), with the earth's curvature added back ((e^2 + n^2) / 2R), so
/// heights are within a few centimetres of ellipsoidal heights on maps up to 10 km across.
/// Throws ConfigurationError for a bad option; an empty map (no voxels, no terrain) gives an
/// empty raster (width 0).
MapRaster rasterizeMap(const VoxelMap& map, const MapRasterOptions& options = {});

/// A colour ramp: stops of (fraction of maxM in [0, 1], "#rrggbb"), linear in between.
struct ColourRamp {
  double maxM = 0; ///< height (m) of the last stop
  std::vector<std::pair<double, std::string>> stops;
  std::array<std::uint8_t, 3> at(double heightM) const; ///< clamped to [0, maxM]
};

/// The picture of a raster: building ramp over canopy ramp over hill-shaded terrain (sun from
/// the north-west, 45 degrees up), transparent where there is neither terrain nor voxel. PNG.
struct MapImage {
  std::string png; ///< PNG file bytes
  std::uint32_t width = 0, height = 0;
  double pixelSizeM = 0;
  Geodetic origin; ///< ENU origin of the raster
  double westM = 0, northM = 0;
  /// Latitude, longitude (degrees) of the outer corners: north-west, north-east, south-east, south-west.
  std::array<std::pair<double, double>, 4> cornersLatLon{};
  ColourRamp building, canopy;
};

/// Renders the raster and encodes it as PNG (libpng); throws ProcessingError when encoding fails.
MapImage renderMapImage(const MapRaster& raster);

} // namespace gnssray
