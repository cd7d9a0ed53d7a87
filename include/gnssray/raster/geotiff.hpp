#pragma once
// GeoTIFF rasters through GDAL, and WGS 84 positions in a CRS named by its EPSG code through
// GDAL's OSR (PROJ). GDAL is loaded with dlopen on first use (cmake/gdal.cmake says why it is not
// linked). Used by the availability, visibility and forecast outputs.

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gnssray {

/// One band of a raster: a name (the GeoTIFF band description) and rows x cols values, row by
/// row from the northern edge ([row * cols + col]), NaN where there is no value (the nodata).
struct RasterBand {
  std::string name;
  std::vector<float> values;
};

/// A raster of Float32 bands in a CRS given by its EPSG code. Pixel (row, col) has its top-left
/// corner at x = originX + col * pixelX + row * xPerRow, y = originY + col * yPerCol - row * pixelY
/// (CRS units, GDAL's geotransform {originX, pixelX, xPerRow, originY, yPerCol, -pixelY}); north-up
/// rasters have xPerRow = yPerCol = 0 and row 0 at the northern edge.
struct GeoRaster {
  int rows = 1;
  int cols = 1;
  double originX = 0.0; ///< x of the top-left corner of pixel (0, 0) (CRS units)
  double originY = 0.0; ///< y of that corner
  double pixelX = 1.0;  ///< x change per column (CRS units; > 0 for a north-up raster)
  double pixelY = 1.0;  ///< y decrease per row (CRS units; > 0 for a north-up raster, rows go south)
  double xPerRow = 0.0; ///< x change per row (CRS units; the rotation term, 0 when north-up)
  double yPerCol = 0.0; ///< y change per column (CRS units; the rotation term, 0 when north-up)
  int epsg = 4326;
  std::vector<RasterBand> bands; ///< rows x cols values each, NaN = nodata
  /// Dataset metadata items (name, value), written to the GeoTIFF's GDAL metadata; none by default.
  std::vector<std::pair<std::string, std::string>> metadata;
};

/// Writes the raster as a GeoTIFF (one Float32 band per band, descriptions set, NaN nodata),
/// atomically (a temporary file renamed into place). Throws ProcessingError when GDAL cannot be
/// loaded or cannot write the file, ConfigurationError when a band does not hold rows x cols values.
void writeGeoTiff(const std::filesystem::path& path, const GeoRaster& raster);

/// The value of the metadata item `key` (default domain, as GeoRaster::metadata writes it) of the
/// GeoTIFF at `path`, read through GDAL; nullopt when the file is no GeoTIFF GDAL opens, has no
/// such item, or GDAL cannot be loaded. GDAL's messages are kept off stderr.
std::optional<std::string> geoTiffMetadataItem(const std::filesystem::path& path, const std::string& key);

/// A GeoTIFF written a row at a time, so that a raster larger than memory can be filled as its
/// values are computed. The file is created as `path` + ".tmp" and renamed to `path` by commit();
/// destroyed without commit() (an error on the way), the temporary file is removed.
class GeoTiffWriter {
public:
  /// Creates the file with the layout of `raster` (size, georeferencing, band names, metadata;
  /// the bands' values are not read). Throws what writeGeoTiff throws.
  GeoTiffWriter(std::filesystem::path path, const GeoRaster& raster);
  ~GeoTiffWriter();
  GeoTiffWriter(const GeoTiffWriter&) = delete;
  GeoTiffWriter& operator=(const GeoTiffWriter&) = delete;

  /// Writes `rowCount` whole rows from `row` of band `band` (0-based), values row by row.
  /// Throws ConfigurationError for a band, row or size out of range, ProcessingError when GDAL fails.
  void writeRows(std::size_t band, int row, int rowCount, std::span<const float> values);
  /// Closes the file and renames it into place. Throws ProcessingError when that fails.
  void commit();
  const std::filesystem::path& path() const { return m_path; }

private:
  struct Impl;
  std::filesystem::path m_path;
  std::unique_ptr<Impl> m;
};

/// "EPSG:32610" (case-insensitive prefix, digits) -> 32610. Throws ConfigurationError quoting
/// the text when it is not of that form; does not check that the code exists (crsName does).
int parseEpsgCode(std::string_view text);

/// The name of the CRS with this EPSG code in GDAL's database (e.g. "WGS 84 / UTM zone 10N").
/// Throws ConfigurationError naming EPSG:code when the database does not know it.
std::string crsName(int epsg);

/// WGS 84 (latitude, longitude in degrees) to the CRS `epsg`, in the CRS's units and in the
/// GeoTIFF's axis order (x = easting or longitude, y = northing or latitude), through GDAL's OSR
/// (PROJ). Throws ConfigurationError for an unknown code, ProcessingError when a point cannot be
/// transformed.
std::vector<std::array<double, 2>> projectFromWgs84(int epsg, std::span<const std::array<double, 2>> latLonDeg);

} // namespace gnssray
