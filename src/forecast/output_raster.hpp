#pragma once
// Internal: the GeoTIFF rasters of a grid forecast (RasterOptions, output.hpp) written as the
// waypoints' results arrive, a block of waypoints at a time in plan order (streamForecast) or all
// at once (writeForecastOutputs). Values are buffered one grid row at a time and each completed
// row goes to GDAL in the same order whatever the blocks, so the files are byte-identical.

#include "gnssray/forecast/output.hpp"
#include "gnssray/raster/geotiff.hpp"

#include <filesystem>
#include <memory>
#include <vector>

namespace gnssray {

/// Whether the file at `path` is a raster a forecast wrote: a TIFF whose GDAL metadata holds the
/// GNSSRAY_CONTENT item of the summary or the usable rasters (read from the file's first image
/// directory, without GDAL). False for any other file, and for one that cannot be read.
bool isForecastRaster(const std::filesystem::path& path);

class ForecastRasterSink {
public:
  /// `plan`: the whole grid; `altitudesM`: the forecast's. Fits the georeferencing (no file is
  /// created before the first block). Throws what forecastRasterEpsg and forecastRasterNames throw.
  ForecastRasterSink(const Plan& plan, const std::vector<double>& altitudesM, const RasterOptions& options,
                     std::filesystem::path outDir);
  ~ForecastRasterSink();
  ForecastRasterSink(const ForecastRasterSink&) = delete;
  ForecastRasterSink& operator=(const ForecastRasterSink&) = delete;

  /// The result of the next waypoints of the plan (the first block creates the temporary files).
  void add(const ForecastResult& block);
  /// Renames every file into place once all the grid's waypoints were added.
  void commit();
  /// The files, in the order of forecastRasterNames.
  const std::vector<std::string>& names() const { return m_names; }
  int epsg() const { return m_epsg; }

private:
  struct Output {
    std::unique_ptr<GeoTiffWriter> writer;
    std::vector<float> row; ///< bands x cols values of the grid row being filled, band by band
  };
  void open(const ForecastResult& first);

  int m_cols = 0, m_rows = 0;
  std::vector<double> m_altitudesM;
  RasterOptions m_options;
  std::filesystem::path m_outDir;
  int m_epsg = 0;
  std::vector<std::string> m_names;
  GeoRaster m_layout; ///< georeferencing and size; no bands
  double m_residual = 0.0;
  std::vector<Output> m_outputs; ///< per altitude: summary, then (with epochs) usable
  std::size_t m_next = 0;        ///< waypoints added so far
};

} // namespace gnssray
