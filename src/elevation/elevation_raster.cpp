// ElevationRaster: a GDAL raster with the lidar module's CRS transformation, sampled bilinearly
// by latitude and longitude.
#include "gnssray/elevation/elevation.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnssray {

LatLonBox LatLonBox::grown(double marginM) const {
  constexpr double kMetresPerDegree = 111320.0;
  const double lat = 0.5 * (southDeg + northDeg);
  const double dLat = marginM / kMetresPerDegree;
  const double dLon = marginM / (kMetresPerDegree * std::max(std::cos(lat * M_PI / 180.0), 0.01));
  return {std::max(southDeg - dLat, -90.0), westDeg - dLon, std::min(northDeg + dLat, 90.0), eastDeg + dLon};
}

LatLonBox LatLonBox::united(const LatLonBox& o) const {
  return {std::min(southDeg, o.southDeg), std::min(westDeg, o.westDeg), std::max(northDeg, o.northDeg),
          std::max(eastDeg, o.eastDeg)};
}

struct ElevationRaster::Impl {
  std::filesystem::path path;
  RasterValues values = RasterValues::Elevation;
  RasterInfo info;
  RasterWindow window;
  std::unique_ptr<CrsTransformer> crs;
  Eigen::Matrix2d inverse = Eigen::Matrix2d::Identity(); ///< CRS (x, y) offsets -> pixel (col, row)
  LatLonBox bounds;
  double pixelM = 0.0;
  std::vector<std::string> warnings;

  Eigen::Vector2d xy(double col, double row) const {
    const auto& t = info.geoTransform;
    return {t[0] + col * t[1] + row * t[2], t[3] + col * t[4] + row * t[5]};
  }
  Eigen::Vector2d pixel(double x, double y) const {
    const auto& t = info.geoTransform;
    return inverse * Eigen::Vector2d(x - t[0], y - t[3]);
  }
  /// ECEF (m) of CRS positions (z in the CRS's vertical as read).
  std::vector<Eigen::Vector3d> ecefOf(const std::vector<Eigen::Vector3d>& xyz) const {
    std::vector<LidarPoint> pts(xyz.size());
    for (std::size_t k = 0; k < xyz.size(); ++k) {
      pts[k].x = xyz[k].x();
      pts[k].y = xyz[k].y();
      pts[k].z = xyz[k].z();
    }
    std::vector<Eigen::Vector3d> out(xyz.size());
    crs->toEcef(pts, out);
    return out;
  }
  void readWindow(const ElevationOptions& options);
  void measure();
};

namespace {

/// Bilinear value at window-relative continuous pixel coordinates (u, v: pixel centres at
/// integers), NaN-valued pixels left out; NaN when none of the four is valid.
double bilinear(const RasterWindow& w, double u, double v) {
  const auto axis = [](double g, int size, int& i0, double& f) {
    const double c = std::clamp(g, 0.0, static_cast<double>(size - 1));
    i0 = size >= 2 ? std::min(static_cast<int>(c), size - 2) : 0;
    f = size >= 2 ? c - i0 : 0.0;
  };
  int c0 = 0, r0 = 0;
  double fc = 0.0, fr = 0.0;
  axis(u, w.cols, c0, fc);
  axis(v, w.rows, r0, fr);
  const int c1 = std::min(c0 + 1, w.cols - 1);
  const int r1 = std::min(r0 + 1, w.rows - 1);
  const double weights[4] = {(1 - fc) * (1 - fr), fc * (1 - fr), (1 - fc) * fr, fc * fr};
  const float values[4] = {w.at(c0, r0), w.at(c1, r0), w.at(c0, r1), w.at(c1, r1)};
  double sum = 0.0, weight = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (std::isnan(values[k]) || weights[k] <= 0.0) continue;
    sum += weights[k] * values[k];
    weight += weights[k];
  }
  constexpr double kMinWeight = 1e-9;
  return weight > kMinWeight ? sum / weight : std::numeric_limits<double>::quiet_NaN();
}

} // namespace

void ElevationRaster::Impl::readWindow(const ElevationOptions& options) {
  int col0 = 0, row0 = 0, col1 = info.cols, row1 = info.rows;
  if (options.region) {
    // The region's outline (corners and edge midpoints) in pixel coordinates.
    const LatLonBox& r = *options.region;
    std::vector<Eigen::Vector3d> ecef;
    for (int i = 0; i <= 2; ++i) {
      for (int j = 0; j <= 2; ++j) {
        const double lat = r.southDeg + (r.northDeg - r.southDeg) * i / 2.0;
        const double lon = r.westDeg + (r.eastDeg - r.westDeg) * j / 2.0;
        ecef.push_back(geodeticToEcef({lat, lon, 0.0}));
      }
    }
    std::vector<Eigen::Vector3d> xyz(ecef.size());
    crs->fromEcef(ecef, xyz);
    double cMin = std::numeric_limits<double>::infinity(), cMax = -cMin, rMin = cMin, rMax = -cMin;
    for (const auto& p : xyz) {
      const Eigen::Vector2d px = pixel(p.x(), p.y());
      cMin = std::min(cMin, px.x());
      cMax = std::max(cMax, px.x());
      rMin = std::min(rMin, px.y());
      rMax = std::max(rMax, px.y());
    }
    constexpr double kMarginPixels = 2.0;
    col0 = static_cast<int>(std::clamp(std::floor(cMin - kMarginPixels), 0.0, static_cast<double>(info.cols)));
    col1 = static_cast<int>(std::clamp(std::ceil(cMax + kMarginPixels), 0.0, static_cast<double>(info.cols)));
    row0 = static_cast<int>(std::clamp(std::floor(rMin - kMarginPixels), 0.0, static_cast<double>(info.rows)));
    row1 = static_cast<int>(std::clamp(std::ceil(rMax + kMarginPixels), 0.0, static_cast<double>(info.rows)));
    if (col1 <= col0 || row1 <= row0) {
      throw InputError(path.string(), 0,
                       "does not cover the area needed (latitude " + formatFixed(r.southDeg, 6) + " to " +
                           formatFixed(r.northDeg, 6) + ", longitude " + formatFixed(r.westDeg, 6) + " to " +
                           formatFixed(r.eastDeg, 6) + ")");
    }
  }
  const std::uint64_t pixels = std::uint64_t(col1 - col0) * std::uint64_t(row1 - row0);
  if (pixels > kMaxRasterPixels) {
    throw ProcessingError(path.string() + ": reading " + std::to_string(col1 - col0) + " x " +
                          std::to_string(row1 - row0) + " pixels is more than the limit of " +
                          std::to_string(kMaxRasterPixels) + "; crop the raster (gdal_translate -projwin)");
  }
  window = readRasterWindow(path, options.band, col0, row0, col1 - col0, row1 - row0);
}

void ElevationRaster::Impl::measure() {
  // The window's outline in latitude/longitude, and the ground size of its central pixel.
  std::vector<Eigen::Vector3d> xyz;
  for (int i = 0; i <= 2; ++i) {
    for (int j = 0; j <= 2; ++j) {
      const Eigen::Vector2d p = xy(window.col0 + window.cols * j / 2.0, window.row0 + window.rows * i / 2.0);
      xyz.emplace_back(p.x(), p.y(), 0.0);
    }
  }
  const double cc = window.col0 + 0.5 * window.cols, cr = window.row0 + 0.5 * window.rows;
  for (const auto& [dc, dr] : {std::pair{0.0, 0.0}, std::pair{1.0, 0.0}, std::pair{0.0, 1.0}}) {
    const Eigen::Vector2d p = xy(cc + dc, cr + dr);
    xyz.emplace_back(p.x(), p.y(), 0.0);
  }
  const auto ecef = ecefOf(xyz);
  bounds = {90.0, 180.0, -90.0, -180.0};
  for (std::size_t k = 0; k < 9; ++k) {
    const Geodetic g = ecefToGeodetic(ecef[k]);
    bounds = {std::min(bounds.southDeg, g.latDeg), std::min(bounds.westDeg, g.lonDeg),
              std::max(bounds.northDeg, g.latDeg), std::max(bounds.eastDeg, g.lonDeg)};
  }
  pixelM = std::min((ecef[10] - ecef[9]).norm(), (ecef[11] - ecef[9]).norm());
}

ElevationRaster::ElevationRaster(const std::filesystem::path& path, RasterValues values,
                                 const ElevationOptions& options)
    : m_impl(std::make_unique<Impl>()) {
  Impl& d = *m_impl;
  d.path = path;
  d.values = values;
  d.info = readRasterInfo(path);
  if (!d.info.hasGeoTransform) {
    throw InputError(path.string(), 0, "has no georeferencing (no geotransform): cannot place its pixels");
  }
  const auto& t = d.info.geoTransform;
  Eigen::Matrix2d forward;
  forward << t[1], t[2], t[4], t[5];
  if (std::abs(forward.determinant()) < 1e-300) {
    throw InputError(path.string(), 0, "has a degenerate geotransform (pixels of zero area)");
  }
  d.inverse = forward.inverse();
  if (d.info.crs.empty() && options.crs.crsOverride.empty()) {
    throw InputError(path.string(), 0,
                     "has no CRS (the raster declares none); give it with the raster's CRS option, e.g. --dem-crs "
                     "EPSG:<code>");
  }
  CloudInfo ci;
  ci.path = path;
  ci.crsWkt = d.info.crs;
  ci.crsSource = "GDAL " + d.info.driver;
  const Eigen::Vector2d a = d.xy(0, 0), b = d.xy(d.info.cols, d.info.rows);
  ci.minXyz = Eigen::Vector3d(std::min(a.x(), b.x()), std::min(a.y(), b.y()), 0.0);
  ci.maxXyz = Eigen::Vector3d(std::max(a.x(), b.x()), std::max(a.y(), b.y()), 0.0);
  ci.hasBounds = true;
  CrsOptions crs = options.crs;
  if (values == RasterValues::HeightAboveGround && crs.heights == HeightMode::Auto) {
    crs.heights = HeightMode::Ellipsoidal; // only the horizontal position is used: no geoid needed
  }
  d.crs = std::make_unique<CrsTransformer>(ci, crs);
  d.warnings = d.crs->warnings();
  if (values == RasterValues::Elevation && options.crs.heights == HeightMode::Auto &&
      d.crs->heights() == HeightMode::Ellipsoidal) {
    d.warnings.push_back(path.string() +
                         ": its CRS has no vertical datum, so its heights are read as ellipsoidal; SRTM and the "
                         "Copernicus DEM are orthometric: give --dem-heights orthometric (EGM96) or --dem-crs "
                         "EPSG:4326+3855 (EGM2008)");
  }
  d.readWindow(options);
  d.measure();
}

ElevationRaster::~ElevationRaster() = default;
ElevationRaster::ElevationRaster(ElevationRaster&&) noexcept = default;
ElevationRaster& ElevationRaster::operator=(ElevationRaster&&) noexcept = default;

void ElevationRaster::sample(std::span<const Eigen::Vector2d> latLonDeg, std::span<double> out) const {
  const Impl& d = *m_impl;
  if (latLonDeg.size() != out.size()) {
    throw ProcessingError("ElevationRaster::sample: " + std::to_string(latLonDeg.size()) + " positions, room for " +
                          std::to_string(out.size()));
  }
  std::vector<Eigen::Vector3d> ecef(latLonDeg.size());
  for (std::size_t k = 0; k < ecef.size(); ++k)
    ecef[k] = geodeticToEcef({latLonDeg[k].x(), latLonDeg[k].y(), 0.0});
  std::vector<Eigen::Vector3d> xyz(ecef.size());
  d.crs->fromEcef(ecef, xyz);
  const RasterWindow& w = d.window;
  std::vector<Eigen::Vector3d> valued;
  std::vector<std::size_t> which;
  for (std::size_t k = 0; k < xyz.size(); ++k) {
    out[k] = std::numeric_limits<double>::quiet_NaN();
    const Eigen::Vector2d px = d.pixel(xyz[k].x(), xyz[k].y());
    if (!(px.x() >= w.col0 && px.x() <= w.col0 + w.cols && px.y() >= w.row0 && px.y() <= w.row0 + w.rows)) continue;
    const double v = bilinear(w, px.x() - w.col0 - 0.5, px.y() - w.row0 - 0.5);
    if (std::isnan(v)) continue;
    if (d.values == RasterValues::HeightAboveGround) {
      out[k] = v;
      continue;
    }
    valued.emplace_back(xyz[k].x(), xyz[k].y(), v);
    which.push_back(k);
  }
  if (valued.empty()) return;
  const auto e = d.ecefOf(valued);
  for (std::size_t n = 0; n < e.size(); ++n)
    out[which[n]] = ecefToGeodetic(e[n]).heightM;
}

std::optional<double> ElevationRaster::sample(double latDeg, double lonDeg) const {
  const Eigen::Vector2d q(latDeg, lonDeg);
  double v = 0.0;
  sample(std::span<const Eigen::Vector2d>(&q, 1), std::span<double>(&v, 1));
  return std::isnan(v) ? std::nullopt : std::optional<double>(v);
}

const std::filesystem::path& ElevationRaster::path() const { return m_impl->path; }
const RasterInfo& ElevationRaster::info() const { return m_impl->info; }
RasterValues ElevationRaster::values() const { return m_impl->values; }
const RasterWindow& ElevationRaster::window() const { return m_impl->window; }
const CrsTransformer& ElevationRaster::crs() const { return *m_impl->crs; }
Eigen::Vector2d ElevationRaster::crsXy(double col, double row) const { return m_impl->xy(col, row); }
double ElevationRaster::pixelSizeM() const { return m_impl->pixelM; }
const LatLonBox& ElevationRaster::bounds() const { return m_impl->bounds; }
const std::vector<std::string>& ElevationRaster::warnings() const { return m_impl->warnings; }

std::string ElevationRaster::description() const {
  const Impl& d = *m_impl;
  return d.path.string() + ": " + d.info.driver + ", " + std::to_string(d.window.cols) + " x " +
         std::to_string(d.window.rows) + " pixels read of " + std::to_string(d.info.cols) + " x " +
         std::to_string(d.info.rows) + ", " + formatFixed(d.pixelM, 2) + " m pixels; " + d.crs->description();
}

} // namespace gnssray
