#pragma once
// Availability maps (Nagai et al., "Evaluating GNSS Navigation Availability in 3-D Mapped Urban
// Environments"): over a grid of receivers beside a city model, the fraction of
// epochs of a window (default 24 h every 2 min) at which the usable satellites of a system set
// give HDOP below a threshold with at least a minimum count, with and without the integrity
// exclusion of satellites that have a reflected path. Several system sets in one run
// (--compare G,GREC), with their difference.

#include "gnssray/core/io.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/raster/geotiff.hpp"
#include "gnssray/time/time.hpp"
#include "gnssray/voxel/terrain.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

/// A regular latitude/longitude grid: cell centres from (south, west) to (north, east)
/// inclusive, `rows` x `cols` points (row 0 is the northern edge, as in an image).
struct AvailabilityGrid {
  double southDeg = 0.0, westDeg = 0.0, northDeg = 0.0, eastDeg = 0.0;
  int rows = 1;
  int cols = 1;
  /// Receiver height above the ground under it (m); the ground is the first mesh surface
  /// straight down (a GroundSurface of an obstacle, or a terrain object), else the terrain model
  /// of AvailabilityOptions::terrain (a DEM) when given, else the mesh's lowest vertex.
  double heightAboveGroundM = 1.5;
  double lat(int row) const { return rows == 1 ? northDeg : northDeg - (northDeg - southDeg) * row / (rows - 1); }
  double lon(int col) const { return cols == 1 ? westDeg : westDeg + (eastDeg - westDeg) * col / (cols - 1); }
};

struct AvailabilityOptions {
  std::vector<std::string> systemSets{"GREC"}; ///< e.g. {"G", "GREC"}: letters of each set
  GpsTime start;
  double durationS = 86400.0;
  double stepS = 120.0;
  double hdopMax = 10.0; ///< an epoch is available when HDOP < hdopMax ...
  int minUsable = 4;     ///< ... with at least this many usable satellites
  double maskDeg = 5.0;  ///< elevation mask (deg)
  unsigned threads = 0;  ///< 0: every core
  /// The ground where the mesh has no surface below a grid point (a DEM: terrainFromDem); nullptr:
  /// the mesh's lowest vertex. Must outlive the call.
  const TerrainModel* terrain = nullptr;
};

/// One output band: a fraction (0..1) per grid point, NaN where the point lies inside a
/// building (the mesh straight down meets a roof or wall of an obstacle before any ground
/// surface or terrain object).
/// Its name is e.g. "GREC", "GREC_integrity", "GREC_minus_G_integrity"; values [row * cols + col].
using AvailabilityBand = RasterBand;

struct AvailabilityResult {
  AvailabilityGrid grid;
  int epochs = 0;
  std::vector<AvailabilityBand> bands;
};

/// Computes the bands: per set its availability and its integrity availability; with two sets
/// also the difference (second minus first) of both. Satellite directions come from the
/// ephemeris with light time at the grid centre (1 km off-centre changes them by < 1e-6 rad).
/// progress, when given, is called with (grid points done, grid points) from the worker threads,
/// one call at a time.
AvailabilityResult computeAvailability(const Ephemeris& eph, const MeshScene& scene, const ReflectionFinder& finder,
                                       const AvailabilityGrid& grid, const AvailabilityOptions& options,
                                       const ProgressFn& progress = {});

/// CSV: row,col,lat_deg,lon_deg then one column per band (fractions, 6 decimals; empty for NaN).
std::string availabilityCsv(const AvailabilityResult& result);
/// GeoTIFF (EPSG:4326, one Float32 band per result band, NaN nodata, band descriptions set), via GDAL.
/// Throws ProcessingError when GDAL cannot write the file.
void writeAvailabilityGeoTiff(const std::filesystem::path& path, const AvailabilityResult& result);
/// PNG of one band with a colour scale (0 % red, 50 % yellow, 100 % green; grey for NaN).
std::string availabilityPng(const AvailabilityResult& result, std::size_t band, int cellPx = 4);

// GeoRaster and writeGeoTiff, the GeoTIFF writer the visibility maps use too: gnssray/raster/geotiff.hpp.

/// The colour scale of rasterPng: values from `min` (red) through the middle (yellow) to `max`
/// (green), clamped; labels at the top, middle and bottom of the bar.
struct PngScale {
  double min = 0.0;
  double max = 1.0;
  std::string top = "100 %", middle = "50 %", bottom = "0 %";
};
/// A PNG of rows x cols values (row 0 at the top), `cellPx` pixels per value, NaN grey, with the
/// colour bar and a title line. Throws ConfigurationError for cellPx outside 1..64.
std::string rasterPng(const std::vector<float>& values, int rows, int cols, const PngScale& scale,
                      const std::string& title, int cellPx = 4);

} // namespace gnssray
