#pragma once
// Elevation rasters: a terrain model (DTM, SRTM, the Copernicus DEM) or a canopy height model read
// through GDAL in any CRS, with the lidar reader's CRS and vertical-datum handling
// (CrsTransformer: orthometric heights through the CRS's geoid, else EGM96 with a warning), and
// sampled bilinearly by latitude and longitude. From them: the map's terrain (terrainFromDem) and
// a foliage layer of canopy columns (canopyLayer), so that a place with no lidar survey gets AGL
// altitudes, footprint bases and forests.
//
// Sampling: a latitude/longitude is taken into the raster's CRS (the inverse of the CRS's
// operation), then to continuous pixel coordinates through the geotransform; the value is the
// bilinear interpolation of the four nearest pixel centres, those with no data left out and the
// weights of the others renormalised (none valid: no value). In the outer half pixel the edge
// centres are extended (as TerrainModel does). A DEM value is a height in the CRS's vertical
// datum, returned as an ellipsoidal height (m); a canopy value is metres above the ground, as is.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/raster/raster_file.hpp"
#include "gnssray/voxel/terrain.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// A latitude/longitude box (degrees, WGS84), south <= north, west <= east.
struct LatLonBox {
  double southDeg = 0.0, westDeg = 0.0, northDeg = 0.0, eastDeg = 0.0;
  /// The box grown by `marginM` metres on every side (at its centre's latitude).
  LatLonBox grown(double marginM) const;
  /// The smallest box holding both.
  LatLonBox united(const LatLonBox& other) const;
  bool contains(double latDeg, double lonDeg) const {
    return latDeg >= southDeg && latDeg <= northDeg && lonDeg >= westDeg && lonDeg <= eastDeg;
  }
};

/// What the raster's values are.
enum class RasterValues : std::uint8_t {
  Elevation,         ///< heights in the CRS's vertical datum (a DEM): sampled as ellipsoidal heights
  HeightAboveGround, ///< metres above the ground (a canopy height model): sampled as they are
};

struct ElevationOptions {
  /// The raster's CRS override (--dem-crs; "EPSG:4326+3855" for the Copernicus DEM's EGM2008
  /// heights) and how its values are read as heights (--dem-heights), as for lidar.
  CrsOptions crs;
  int band = 1; ///< 1-based
  /// When given, only the pixels covering this box (with a margin of two pixels) are read; a
  /// sample outside it has no value. Whole-raster reads are refused above kMaxRasterPixels.
  std::optional<LatLonBox> region;
};

/// Most pixels read from one raster (4 bytes each, plus the transient double of the read).
inline constexpr std::uint64_t kMaxRasterPixels = 400'000'000;

class ElevationRaster {
public:
  /// Opens the raster, builds its CRS transformation and reads the pixels (of the region).
  /// Throws InputError naming the file when GDAL cannot read it, it has no geotransform or no CRS
  /// (naming the CRS option), or the region does not overlap it; ProcessingError above
  /// kMaxRasterPixels.
  ElevationRaster(const std::filesystem::path& path, RasterValues values, const ElevationOptions& options = {});
  ~ElevationRaster();
  ElevationRaster(ElevationRaster&&) noexcept;
  ElevationRaster& operator=(ElevationRaster&&) noexcept;

  /// The value at each latitude/longitude (degrees, WGS84): an ellipsoidal height (m) for a DEM,
  /// metres above the ground for a canopy raster; NaN outside the pixels read or with no data
  /// around. Thread-safe.
  void sample(std::span<const Eigen::Vector2d> latLonDeg, std::span<double> out) const;
  std::optional<double> sample(double latDeg, double lonDeg) const;

  const std::filesystem::path& path() const;
  const RasterInfo& info() const;
  RasterValues values() const;
  /// The window of pixels read and their values (NaN: no data), in raster coordinates.
  const RasterWindow& window() const;
  /// The CRS transformation of the raster (x, y in the CRS; z its height as read for a DEM).
  const CrsTransformer& crs() const;
  /// CRS x, y of continuous pixel coordinates of the raster (pixel (c, r) spans [c, c + 1) x [r, r + 1)).
  Eigen::Vector2d crsXy(double col, double row) const;
  /// Ground size of a pixel (m): the shorter of its two sides, measured at the window's centre.
  double pixelSizeM() const;
  /// The latitude/longitude box of the pixels read.
  const LatLonBox& bounds() const;
  /// "FILE: driver, cols x rows pixels of SIZE m, CRS; heights ..." for reports.
  std::string description() const;
  /// CRS warnings (EGM96 fallback, ellipsoidal heights assumed for a geographic DEM, ...).
  const std::vector<std::string>& warnings() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// Most cells terrainFromDem makes (16 bytes each in the model).
inline constexpr std::uint64_t kMaxDemTerrainCells = 50'000'000;

/// The DEM as the map's terrain model: cells of `cellSizeM` (m) in the ENU frame of `origin` (the
/// map anchor; cell layout as TerrainModel's) over the foot-point extent of `region`, each
/// measured with the DEM's ellipsoidal height at its centre (cells without a value are left to
/// TerrainModel's fill). Throws ConfigurationError for a cell size outside 0.1 to 1000 m,
/// ProcessingError above kMaxDemTerrainCells or when no cell of the region has a value.
TerrainModel terrainFromDem(const ElevationRaster& dem, const Geodetic& origin, double cellSizeM,
                            const LatLonBox& region, unsigned threads = 0);

struct CanopyOptions {
  /// The crown's base as a fraction of the canopy height: foliage fills each column from the
  /// ground + crownBase x height to the ground + height (0 to 1).
  double crownBase = 0.3;
  /// Pixels lower than this (m above the ground) hold no foliage (grass, noise).
  double minHeightM = 1.0;
  std::string layerName = "canopy"; ///< the layer's name in the map ([a-z0-9_]+)
  unsigned threads = 0;             ///< 0: every core
};

/// What canopyLayer did.
struct CanopySummary {
  std::uint64_t pixels = 0;        ///< pixels read
  std::uint64_t columns = 0;       ///< pixels that became foliage columns
  std::uint64_t belowMinimum = 0;  ///< pixels with no value or lower than minHeightM
  std::uint64_t withoutGround = 0; ///< pixels outside the ground model
  std::uint64_t voxels = 0;        ///< foliage voxels of the layer
};

/// A foliage layer (role Foliage) of canopy columns on the map's grid: per pixel of the canopy
/// raster, the voxels of `grid` whose sample points fall in the prism of the pixel (its four
/// corners) between the ground + crownBase x h and the ground + h along the local vertical, h the
/// pixel's value and the ground `ground` at the pixel's centre. Sample points: a lattice of
/// spacing at most half a voxel across the pixel and up the column, as the synthetic scenes
/// sample solids, so every voxel whose inscribed ball lies in the prism is filled. Each voxel
/// counts one point. Throws ConfigurationError for options out of range, ProcessingError when a
/// column lies beyond the grid's index range.
MapLayer canopyLayer(const ElevationRaster& canopy, const TerrainModel& ground, const GridFrame& grid,
                     const CanopyOptions& options = {}, CanopySummary* summary = nullptr);

/// A map with no layers and no terrain for rasters to fill when there is no voxel map: its grid
/// anchored at the lower centre of `region` at `heightM` (ellipsoidal, m), snapped to the voxel
/// size on each ECEF axis like voxelize's anchors.
VoxelMap emptyMapFor(const LatLonBox& region, double heightM, double voxelSizeM);

} // namespace gnssray
