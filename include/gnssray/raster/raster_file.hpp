#pragma once
// Reading any raster GDAL opens (GeoTIFF, Cloud-Optimised GeoTIFF, ASCII grid, HGT, VRT, ...):
// its size, georeferencing and CRS, and windows of one band's values. GDAL is loaded with
// dlopen on first use, as for the GeoTIFF writer (geotiff.hpp).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

/// What a raster file holds, read without its values.
struct RasterInfo {
  std::filesystem::path path;
  std::string driver; ///< GDAL driver short name, e.g. "GTiff"
  int cols = 0;
  int rows = 0;
  int bands = 0;
  /// GDAL's geotransform: the corner of pixel (col, row) is at x = t[0] + col t[1] + row t[2],
  /// y = t[3] + col t[4] + row t[5] (the CRS's units; north-up rasters have t[2] = t[4] = 0 and
  /// t[5] < 0). A file without one has {0, 1, 0, 0, 0, 1}, hasGeoTransform false.
  std::array<double, 6> geoTransform{0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  bool hasGeoTransform = false;
  /// The file's CRS as a definition PROJ accepts ("EPSG:n" when GDAL identifies one, else WKT2);
  /// empty when the file declares none.
  std::string crs;
  std::string crsName; ///< human-readable name of the CRS, "" when none
};

/// Values of one band over a window of pixels.
struct RasterWindow {
  int col0 = 0; ///< first column of the window in the raster
  int row0 = 0; ///< first row
  int cols = 0;
  int rows = 0;
  /// rows x cols values, row by row from row0 ([r * cols + c] is pixel (col0 + c, row0 + r)), with
  /// the band's scale and offset applied; NaN where the band has its nodata value or no data.
  std::vector<float> values;
  float at(int col, int row) const { return values[static_cast<std::size_t>(row) * cols + col]; }
};

/// Opens the raster and reads its description. Throws InputError naming the file when GDAL cannot
/// open it as a raster (with GDAL's message), ProcessingError when GDAL cannot be loaded.
RasterInfo readRasterInfo(const std::filesystem::path& path);

/// Reads the window [col0, col0 + cols) x [row0, row0 + rows) of band `band` (1-based), which
/// must lie inside the raster. Throws InputError naming the file for a band or window out of
/// range, or when GDAL fails reading.
RasterWindow readRasterWindow(const std::filesystem::path& path, int band, int col0, int row0, int cols, int rows);

} // namespace gnssray
