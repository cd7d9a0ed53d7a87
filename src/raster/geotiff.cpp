// GeoTIFF output and EPSG coordinates through GDAL's C API (raster/gdal_api.hpp, loaded on first use).
#include "gnssray/raster/geotiff.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#include "raster/gdal_api.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>

namespace gnssray {

namespace {

using Gdal = GdalApi;
using QuietErrors = QuietGdalErrors;

const Gdal& gdal() { return gdalApi("GeoTIFF output"); }

/// A spatial reference from an EPSG code in the GeoTIFF's axis order, GDAL's messages kept off
/// stderr (a bad code is reported by the exception instead).
class Srs {
public:
  explicit Srs(int epsg) : m_api(gdal()), m_srs(m_api.newSrs(nullptr)) {
    m_api.pushErrorHandler(m_api.quietHandler);
    const bool ok = epsg > 0 && m_api.importEpsg(m_srs, epsg) == OGRERR_NONE;
    m_api.popErrorHandler();
    if (!ok) {
      m_api.destroySrs(m_srs);
      throw ConfigurationError("EPSG:" + std::to_string(epsg) + " is not a CRS known to GDAL/PROJ");
    }
    m_api.setAxisMapping(m_srs, OAMS_TRADITIONAL_GIS_ORDER);
  }
  ~Srs() { m_api.destroySrs(m_srs); }
  Srs(const Srs&) = delete;
  Srs& operator=(const Srs&) = delete;
  OGRSpatialReferenceH handle() const { return m_srs; }

private:
  const Gdal& m_api;
  OGRSpatialReferenceH m_srs;
};

} // namespace

std::optional<std::string> geoTiffMetadataItem(const std::filesystem::path& path, const std::string& key) {
  const Gdal* api = nullptr;
  try {
    api = &gdal();
  } catch (const ProcessingError&) {
    return std::nullopt; // without GDAL no file can be told to be ours
  }
  const char* const drivers[] = {"GTiff", nullptr};
  api->pushErrorHandler(api->quietHandler);
  GDALDatasetH ds = api->openEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, nullptr, nullptr);
  std::optional<std::string> value;
  if (ds) {
    if (const char* v = api->getMetadataItem(ds, key.c_str(), nullptr)) {
      value = v;
    }
    api->close(ds);
  }
  api->popErrorHandler();
  return value;
}

struct GeoTiffWriter::Impl {
  const Gdal* api = nullptr;
  GDALDatasetH ds = nullptr;
  std::filesystem::path tmp;
  int rows = 0, cols = 0, bands = 0;
};

GeoTiffWriter::GeoTiffWriter(std::filesystem::path path, const GeoRaster& g)
    : m_path(std::move(path)), m(std::make_unique<Impl>()) {
  if (g.rows < 1 || g.cols < 1 || g.bands.empty()) {
    throw ConfigurationError(m_path.string() + ": a GeoTIFF needs at least one row, one column and one band");
  }
  const Gdal& api = gdal();
  m->api = &api;
  m->rows = g.rows;
  m->cols = g.cols;
  m->bands = static_cast<int>(g.bands.size());
  GDALDriverH driver = api.driverByName("GTiff");
  if (!driver) throw ProcessingError("GDAL has no GTiff driver");
  if (isSpecialFile(m_path)) {
    // Renaming over a device would replace it with a regular file, and GDAL needs to seek.
    throw ConfigurationError(m_path.string() + ": a GeoTIFF is written to a regular file, not to a device or FIFO");
  }
  m->tmp = temporaryPathFor(m_path);
  const QuietErrors quiet(api);
  m->ds = api.create(driver, m->tmp.string().c_str(), g.cols, g.rows, m->bands, GDT_Float32, nullptr);
  if (!m->ds) throw ProcessingError(m_path.string() + ": GDAL cannot create the GeoTIFF: " + api.lastError());
  double transform[6] = {g.originX, g.pixelX, g.xPerRow, g.originY, g.yPerCol, -g.pixelY};
  bool ok = api.setGeoTransform(m->ds, transform) == CE_None;
  OGRSpatialReferenceH srs = api.newSrs(nullptr);
  char* wkt = nullptr;
  ok = ok && api.importEpsg(srs, g.epsg) == OGRERR_NONE && api.exportWkt(srs, &wkt) == OGRERR_NONE &&
       api.setProjection(m->ds, wkt) == CE_None;
  api.free(wkt);
  api.destroySrs(srs);
  for (const auto& [key, value] : g.metadata) {
    ok = ok && api.setMetadataItem(m->ds, key.c_str(), value.c_str(), nullptr) == CE_None;
  }
  for (int b = 0; b < m->bands && ok; ++b) {
    GDALRasterBandH band = api.rasterBand(m->ds, b + 1);
    api.setDescription(band, g.bands[static_cast<std::size_t>(b)].name.c_str());
    ok = api.setNoData(band, std::nan("")) == CE_None;
  }
  if (!ok) {
    const std::string error = api.lastError();
    api.close(m->ds);
    m->ds = nullptr;
    std::error_code ec;
    std::filesystem::remove(m->tmp, ec);
    throw ProcessingError(m_path.string() + ": GDAL failed writing the GeoTIFF: " + error);
  }
}

GeoTiffWriter::~GeoTiffWriter() {
  if (m && m->ds) {
    m->api->close(m->ds);
    std::error_code ec;
    std::filesystem::remove(m->tmp, ec);
  }
}

void GeoTiffWriter::writeRows(std::size_t band, int row, int rowCount, std::span<const float> values) {
  if (!m->ds) throw ProcessingError(m_path.string() + ": the GeoTIFF is already closed");
  if (band >= static_cast<std::size_t>(m->bands) || row < 0 || rowCount < 1 || row + rowCount > m->rows ||
      values.size() != static_cast<std::size_t>(rowCount) * static_cast<std::size_t>(m->cols)) {
    throw ConfigurationError(m_path.string() + ": rows " + std::to_string(row) + " + " + std::to_string(rowCount) +
                             " of band " + std::to_string(band) + " do not fit a raster of " + std::to_string(m->rows) +
                             " x " + std::to_string(m->cols) + " x " + std::to_string(m->bands) + " with " +
                             std::to_string(values.size()) + " values");
  }
  GDALRasterBandH h = m->api->rasterBand(m->ds, static_cast<int>(band) + 1);
  const QuietErrors quiet(*m->api);
  if (m->api->rasterIo(h, GF_Write, 0, row, m->cols, rowCount, const_cast<float*>(values.data()), m->cols, rowCount,
                       GDT_Float32, 0, 0) != CE_None) {
    throw ProcessingError(m_path.string() + ": GDAL failed writing the GeoTIFF: " + m->api->lastError());
  }
}

void GeoTiffWriter::commit() {
  if (!m->ds) throw ProcessingError(m_path.string() + ": the GeoTIFF is already closed");
  // GDALClose flushes the last blocks: a full disk shows here (GDAL 3.6's GDALClose returns
  // nothing, so the error state tells).
  const QuietErrors quiet(*m->api);
  m->api->errorReset();
  m->api->close(m->ds);
  m->ds = nullptr;
  std::error_code ec;
  if (m->api->lastErrorType() >= CE_Failure) {
    std::filesystem::remove(m->tmp, ec);
    throw ProcessingError(m_path.string() + ": GDAL failed writing the GeoTIFF: " + m->api->lastError());
  }
  std::filesystem::rename(m->tmp, m_path, ec);
  if (ec) {
    std::filesystem::remove(m->tmp, ec);
    throw ProcessingError(m_path.string() + ": cannot move the GeoTIFF into place: " + ec.message());
  }
}

void writeGeoTiff(const std::filesystem::path& path, const GeoRaster& g) {
  const std::size_t n = static_cast<std::size_t>(std::max(g.rows, 0)) * static_cast<std::size_t>(std::max(g.cols, 0));
  for (const auto& b : g.bands) {
    if (b.values.size() != n) {
      throw ConfigurationError(path.string() + ": band " + b.name + " holds " + std::to_string(b.values.size()) +
                               " values, expected " + std::to_string(g.rows) + " x " + std::to_string(g.cols));
    }
  }
  GeoTiffWriter writer(path, g);
  for (std::size_t b = 0; b < g.bands.size(); ++b) {
    writer.writeRows(b, 0, g.rows, g.bands[b].values);
  }
  writer.commit();
}

int parseEpsgCode(std::string_view text) {
  const auto bad = [&]() -> int {
    throw ConfigurationError("expected a CRS as EPSG:CODE such as EPSG:32610, got '" + std::string(text) + "'");
  };
  constexpr std::string_view prefix = "epsg:";
  if (text.size() <= prefix.size()) return bad();
  for (std::size_t k = 0; k < prefix.size(); ++k) {
    if (std::tolower(static_cast<unsigned char>(text[k])) != prefix[k]) return bad();
  }
  const std::string_view digits = text.substr(prefix.size());
  int code = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), code);
  if (ec != std::errc() || end != digits.data() + digits.size() || code <= 0) return bad();
  return code;
}

std::string crsName(int epsg) {
  const Srs srs(epsg);
  const char* name = gdal().srsName(srs.handle());
  return name ? name : "EPSG:" + std::to_string(epsg);
}

std::vector<std::array<double, 2>> projectFromWgs84(int epsg, std::span<const std::array<double, 2>> latLonDeg) {
  const Gdal& api = gdal();
  const Srs from(4326), to(epsg);
  OGRCoordinateTransformationH ct = api.newTransform(from.handle(), to.handle());
  if (!ct) {
    throw ProcessingError("no transformation from WGS 84 to EPSG:" + std::to_string(epsg) + ": " + api.lastError());
  }
  std::vector<double> x(latLonDeg.size()), y(latLonDeg.size());
  for (std::size_t k = 0; k < latLonDeg.size(); ++k) {
    x[k] = latLonDeg[k][1]; // traditional GIS order: longitude first
    y[k] = latLonDeg[k][0];
  }
  api.pushErrorHandler(api.quietHandler);
  const bool ok = latLonDeg.empty() || api.transform(ct, static_cast<int>(x.size()), x.data(), y.data(), nullptr);
  api.popErrorHandler();
  api.destroyTransform(ct);
  std::vector<std::array<double, 2>> out(latLonDeg.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (!ok || !std::isfinite(x[k]) || !std::isfinite(y[k])) {
      throw ProcessingError("latitude " + std::to_string(latLonDeg[k][0]) + ", longitude " +
                            std::to_string(latLonDeg[k][1]) + " cannot be transformed to EPSG:" + std::to_string(epsg));
    }
    out[k] = {x[k], y[k]};
  }
  return out;
}

} // namespace gnssray
