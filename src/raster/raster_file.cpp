// Raster reading through GDAL's C API (raster/gdal_api.hpp).
#include "gnssray/raster/raster_file.hpp"

#include "gnssray/core/error.hpp"

#include "raster/gdal_api.hpp"

#include <cmath>
#include <limits>

namespace gnssray {

namespace {

const GdalApi& api() { return gdalApi("reading rasters"); }

/// An open raster dataset, closed when it goes.
class Dataset {
public:
  explicit Dataset(const std::filesystem::path& path) : m_api(api()), m_path(path) {
    const QuietGdalErrors quiet(m_api);
    m_api.errorReset();
    m_ds = m_api.openEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
    if (!m_ds) {
      throw InputError(path.string(), 0, "GDAL cannot open it as a raster: " + gdalLastError(m_api));
    }
  }
  ~Dataset() { m_api.close(m_ds); }
  Dataset(const Dataset&) = delete;
  Dataset& operator=(const Dataset&) = delete;
  GDALDatasetH handle() const { return m_ds; }
  const GdalApi& gdal() const { return m_api; }

private:
  const GdalApi& m_api;
  std::filesystem::path m_path;
  GDALDatasetH m_ds = nullptr;
};

} // namespace

RasterInfo readRasterInfo(const std::filesystem::path& path) {
  const Dataset ds(path);
  const GdalApi& g = ds.gdal();
  RasterInfo info;
  info.path = path;
  if (GDALDriverH driver = g.datasetDriver(ds.handle())) {
    if (const char* name = g.driverShortName(driver)) info.driver = name;
  }
  info.cols = g.rasterXSize(ds.handle());
  info.rows = g.rasterYSize(ds.handle());
  info.bands = g.rasterCount(ds.handle());
  if (info.cols < 1 || info.rows < 1 || info.bands < 1) {
    throw InputError(path.string(), 0,
                     "holds no raster band (" + std::to_string(info.cols) + " x " + std::to_string(info.rows) +
                         " pixels, " + std::to_string(info.bands) + " bands)");
  }
  double t[6];
  const QuietGdalErrors quiet(g);
  if (g.getGeoTransform(ds.handle(), t) == CE_None) {
    info.hasGeoTransform = true;
    for (int k = 0; k < 6; ++k)
      info.geoTransform[static_cast<std::size_t>(k)] = t[k];
  }
  if (OGRSpatialReferenceH srs = g.getSpatialRef(ds.handle())) {
    info.crs = srsDefinition(g, srs);
    if (const char* name = g.srsName(srs)) info.crsName = name;
  }
  return info;
}

RasterWindow readRasterWindow(const std::filesystem::path& path, int band, int col0, int row0, int cols, int rows) {
  const Dataset ds(path);
  const GdalApi& g = ds.gdal();
  const int width = g.rasterXSize(ds.handle());
  const int height = g.rasterYSize(ds.handle());
  if (band < 1 || band > g.rasterCount(ds.handle())) {
    throw InputError(path.string(), 0,
                     "has no band " + std::to_string(band) + " (it has " + std::to_string(g.rasterCount(ds.handle())) +
                         ")");
  }
  if (cols < 1 || rows < 1 || col0 < 0 || row0 < 0 || col0 > width - cols || row0 > height - rows) {
    throw InputError(path.string(), 0,
                     "window of " + std::to_string(cols) + " x " + std::to_string(rows) + " pixels at column " +
                         std::to_string(col0) + ", row " + std::to_string(row0) + " is not inside its " +
                         std::to_string(width) + " x " + std::to_string(height) + " pixels");
  }
  GDALRasterBandH h = g.rasterBand(ds.handle(), band);
  RasterWindow w;
  w.col0 = col0;
  w.row0 = row0;
  w.cols = cols;
  w.rows = rows;
  std::vector<double> values(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows));
  const QuietGdalErrors quiet(g);
  g.errorReset();
  if (g.rasterIo(h, GF_Read, col0, row0, cols, rows, values.data(), cols, rows, GDT_Float64, 0, 0) != CE_None) {
    throw InputError(path.string(), 0, "GDAL failed reading band " + std::to_string(band) + ": " + gdalLastError(g));
  }
  int hasNoData = 0;
  const double noData = g.getNoData(h, &hasNoData);
  int hasScale = 0;
  int hasOffset = 0;
  const double scale = g.getScale(h, &hasScale);
  const double offset = g.getOffset(h, &hasOffset);
  w.values.resize(values.size());
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t n = 0; n < values.size(); ++n) {
    const double v = values[n];
    // A nodata of NaN compares unequal to everything: isnan covers it.
    const bool missing = !std::isfinite(v) || (hasNoData && v == noData);
    w.values[n] = missing ? kNan : static_cast<float>(v * (hasScale ? scale : 1.0) + (hasOffset ? offset : 0.0));
  }
  return w;
}

} // namespace gnssray
