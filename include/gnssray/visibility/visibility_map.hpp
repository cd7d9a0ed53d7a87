#pragma once
// Visibility maps (Dandurand et al., "Predicting GNSS satellite visibility from dense point
// clouds"): over every cell of a north-up grid in the UTM zone of
// the map's centre, a receiver at a height above the map's terrain, and per cell the mean over
// the epochs of the satellites above the mask, the usable ones and v_hat, the expected count
// received (the sum of each satellite's probability for the skymap and probabilistic models,
// the usable count for the deterministic ones). Cells whose centre lies outside the terrain
// model get no value (NaN, the GeoTIFF's nodata). Outputs: GeoTIFF (the raster module's
// writeGeoTiff), CSV and PNG (docs/visibility-map.md).

#include "gnssray/availability/availability.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/time/time.hpp"

#include <string>
#include <vector>

namespace gnssray {

class Ephemeris;
class SignalModel;
struct VoxelMap;

struct VisibilityMapOptions {
  double cellM = 0.0;              ///< grid cell edge (m, UTM); 0: the terrain's cell size
  double heightAboveGroundM = 1.5; ///< receiver height above the terrain (m)
  std::vector<GpsTime> times;      ///< epochs to average over (at least one)
  SkyOptions sky;                  ///< systems, elevation mask (deg), light time
  unsigned threads = 0;            ///< 0: every core
  /// A city model blocking rays beside the voxels (applyMeshToSignals); not owned, may be null.
  const MeshScene* mesh = nullptr;
};

struct VisibilityMap {
  /// UTM (WGS 84) raster: EPSG 326zz (north) or 327zz (south); bands "v_hat", "usable",
  /// "above_mask" (dimensionless counts, means over the epochs).
  GeoRaster raster;
  int utmZone = 0;
  bool northernHemisphere = true;
  std::vector<double> latDeg, lonDeg; ///< per cell centre (row-major), degrees WGS 84
  std::vector<double> heightM;        ///< receiver ellipsoidal height per cell (m); NaN outside the terrain
  std::string modelSpec;
  std::size_t epochs = 0;
  std::size_t cellsInside = 0; ///< cells with a value
};

/// Computes the map. The model must have been given the map (SignalModel::attachMap) when it
/// reads it (skymap). Throws ConfigurationError for a bad option, InputError when the map has no
/// terrain model, ProcessingError when the orbits do not cover the times. progress, when given,
/// is called with (epochs done, epochs) after each epoch.
VisibilityMap computeVisibilityMap(const VoxelMap& map, const Ephemeris& eph, const SignalModel& model,
                                   const VisibilityMapOptions& options, const ProgressFn& progress = {});

/// CSV, one row per cell: row,col,easting_m,northing_m,lat_deg,lon_deg,height_m,v_hat,usable,above_mask;
/// the band values are the GeoTIFF's float32 values written exactly (shortest round trip), empty
/// outside the terrain.
std::string visibilityMapCsv(const VisibilityMap& map);
/// PNG of band 0 (v_hat) on a scale from 0 to the largest above_mask value, NaN grey.
std::string visibilityMapPng(const VisibilityMap& map, int cellPx = 4);

} // namespace gnssray
