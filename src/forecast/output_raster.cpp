// The GeoTIFF rasters of grid forecasts: per altitude the window statistics of summary.csv and,
// on request, the usable count of every epoch, one pixel per grid point, through the raster
// module's GDAL writer.
#include "forecast/output_raster.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <GeographicLib/UTMUPS.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

namespace gnssray {

namespace {

constexpr std::size_t kProjectChunk = 1 << 16; // points projected at once (bounded memory)

// The GNSSRAY_CONTENT metadata item of each kind of raster; removeStaleForecastOutputs recognises
// the rasters of an earlier forecast by it.
constexpr const char* kSummaryContent = "forecast window statistics per grid point (summary.csv)";
constexpr const char* kUsableContent = "usable satellites per grid point, one band per epoch (UTC)";

/// The centre of the waypoints' latitude/longitude box (degrees).
std::array<double, 2> gridCentre(const Plan& plan) {
  double s = 90, n = -90, w = 180, e = -180;
  for (const auto& wp : plan.waypoints) {
    s = std::min(s, wp.latDeg), n = std::max(n, wp.latDeg);
    w = std::min(w, wp.lonDeg), e = std::max(e, wp.lonDeg);
  }
  return {0.5 * (s + n), 0.5 * (w + e)};
}

void requireGrid(const Plan& plan) {
  if (plan.gridColumns <= 0 || plan.gridRows <= 0 ||
      plan.waypoints.size() != static_cast<std::size_t>(plan.gridColumns) * static_cast<std::size_t>(plan.gridRows)) {
    throw ConfigurationError("forecast rasters need a grid plan (--grid), not " + plan.source);
  }
}

/// WGS 84 positions to the rasters' CRS: GeographicLib's UTM for the default zone (the
/// hemisphere of the grid's centre even for points across the equator), GDAL's OSR otherwise.
class Projector {
public:
  Projector(int epsg, bool utm) : m_epsg(epsg), m_utm(utm) {}
  std::vector<std::array<double, 2>> operator()(std::span<const std::array<double, 2>> latLon) const {
    if (!m_utm) {
      return projectFromWgs84(m_epsg, latLon);
    }
    const int zone = m_epsg % 100;
    const bool north = m_epsg < 32700;
    std::vector<std::array<double, 2>> out(latLon.size());
    for (std::size_t k = 0; k < latLon.size(); ++k) {
      int z = 0;
      bool n = true;
      try {
        GeographicLib::UTMUPS::Forward(latLon[k][0], latLon[k][1], z, n, out[k][0], out[k][1], zone);
      } catch (const std::exception& e) {
        throw ProcessingError("forecast rasters: latitude " + formatFixed(latLon[k][0], 7) + ", longitude " +
                              formatFixed(latLon[k][1], 7) + " is too far from UTM zone " + std::to_string(zone) +
                              " (" + e.what() + "); give --raster-crs");
      }
      if (n != north) {
        out[k][1] += n ? 10'000'000.0 : -10'000'000.0; // GeographicLib adds the false northing in the south
      }
    }
    return out;
  }

private:
  int m_epsg;
  bool m_utm;
};

/// Calls each(index, x, y) for every waypoint's projected position, a chunk at a time.
template <class Each>
void forEachProjected(const Plan& plan, const Projector& project, Each each) {
  std::vector<std::array<double, 2>> latLon;
  for (std::size_t first = 0; first < plan.waypoints.size(); first += kProjectChunk) {
    const std::size_t last = std::min(plan.waypoints.size(), first + kProjectChunk);
    latLon.clear();
    for (std::size_t k = first; k < last; ++k) {
      latLon.push_back({plan.waypoints[k].latDeg, plan.waypoints[k].lonDeg});
    }
    const auto xy = project(latLon);
    for (std::size_t k = first; k < last; ++k) {
      each(k, xy[k - first][0], xy[k - first][1]);
    }
  }
}

/// The projected step from waypoint 0 by `eastM`, `northM` along its local axes (for the pixel
/// vector of a grid one point wide, which the fit cannot give).
std::array<double, 2> projectedStep(const Plan& plan, const Projector& project, double eastM, double northM) {
  const auto& wp = plan.waypoints.front();
  const EnuFrame frame({wp.latDeg, wp.lonDeg, 0.0});
  const Geodetic g = ecefToGeodetic(frame.toEcef({eastM, northM, 0.0}));
  const std::array<double, 2> pts[2] = {{wp.latDeg, wp.lonDeg}, {g.latDeg, g.lonDeg}};
  const auto xy = project(pts);
  return {xy[1][0] - xy[0][0], xy[1][1] - xy[0][1]};
}

std::string altitudeText(double altM) {
  std::string s = formatFixed(altM, 2);
  while (s.back() == '0')
    s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

/// The value as summary.csv prints it, read back (so the raster equals the file's text).
float asPrinted(double v, int decimals) {
  const std::string s = formatFixed(v, decimals);
  double d = 0;
  std::from_chars(s.data(), s.data() + s.size(), d);
  return static_cast<float>(d);
}

std::string shortNumber(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 3);
  return {buf, r.ptr};
}

} // namespace

bool isForecastRaster(const std::filesystem::path& path) {
  const auto content = geoTiffMetadataItem(path, "GNSSRAY_CONTENT");
  return content && (*content == kSummaryContent || *content == kUsableContent);
}

int forecastRasterEpsg(const Plan& plan, const RasterOptions& options) {
  requireGrid(plan);
  if (options.epsg != 0) {
    crsName(options.epsg); // throws ConfigurationError for an unknown code
    return options.epsg;
  }
  const auto [lat, lon] = gridCentre(plan);
  const int zone = GeographicLib::UTMUPS::StandardZone(lat, lon);
  if (zone == GeographicLib::UTMUPS::UPS) {
    throw ConfigurationError("forecast rasters: the grid's centre (" + formatFixed(lat, 6) + ", " +
                             formatFixed(lon, 6) + ") is in a polar region without a UTM zone; give --raster-crs");
  }
  const int epsg = (lat >= 0 ? 32600 : 32700) + zone;
  crsName(epsg); // loads GDAL now: a missing library shows before the sweep, not after it
  return epsg;
}

std::vector<std::string> forecastRasterNames(const std::vector<double>& altitudesM, bool epochs) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const double a : altitudesM) {
    const std::string alt = altitudeText(a);
    if (!seen.insert(alt).second) {
      throw ConfigurationError("forecast rasters: two altitudes round to " + alt +
                               " m (raster names use 2 decimals); give altitudes at least 0.01 m apart");
    }
    out.push_back("summary_" + alt + "m.tif");
    if (epochs) {
      out.push_back("usable_" + alt + "m.tif");
    }
  }
  return out;
}

ForecastRasterSink::ForecastRasterSink(const Plan& plan, const std::vector<double>& altitudesM,
                                       const RasterOptions& options, std::filesystem::path outDir)
    : m_cols(plan.gridColumns), m_rows(plan.gridRows), m_altitudesM(altitudesM), m_options(options),
      m_outDir(std::move(outDir)) {
  m_epsg = forecastRasterEpsg(plan, options);
  m_names = forecastRasterNames(altitudesM, options.epochs);
  const Projector project(m_epsg, options.epsg == 0);
  // Least-squares affine map from pixel indices to the projected grid points. Waypoints go row by
  // row from the south-west corner; raster row 0 is the northern grid row. On a full grid the
  // centred column and row indices are orthogonal, so each coefficient is a ratio of two sums.
  // Coordinates are taken relative to the first point to keep the sums exact to well below 1 mm.
  const double cMid = 0.5 * (m_cols - 1), rMid = 0.5 * (m_rows - 1);
  double x0 = 0, y0 = 0, sx = 0, sy = 0, cx = 0, cy = 0, rx = 0, ry = 0, cc = 0, rr = 0;
  forEachProjected(plan, project, [&](std::size_t k, double x, double y) {
    if (k == 0) x0 = x, y0 = y;
    const double u = static_cast<double>(k % static_cast<std::size_t>(m_cols)) - cMid;
    const double v = static_cast<double>(m_rows - 1 - static_cast<int>(k / static_cast<std::size_t>(m_cols))) - rMid;
    sx += x - x0, sy += y - y0;
    cx += u * (x - x0), cy += u * (y - y0), cc += u * u;
    rx += v * (x - x0), ry += v * (y - y0), rr += v * v;
  });
  const double n = static_cast<double>(plan.waypoints.size());
  // Across a grid one point wide or high, the pixel is as long as the other way's step (1 m for
  // a single point), along the local east or south axis.
  double stepM = 1.0;
  if (m_cols > 1 || m_rows > 1) {
    const auto& a = plan.waypoints[0];
    const auto& b = plan.waypoints[1]; // the next column, or the next row of a one-column grid
    stepM = EnuFrame({a.latDeg, a.lonDeg, 0.0}).toEnu(geodeticToEcef({b.latDeg, b.lonDeg, 0.0})).head<2>().norm();
  }
  std::array<double, 2> col = {cc > 0 ? cx / cc : 0.0, cc > 0 ? cy / cc : 0.0};
  std::array<double, 2> row = {rr > 0 ? rx / rr : 0.0, rr > 0 ? ry / rr : 0.0};
  if (m_cols == 1) col = projectedStep(plan, project, stepM, 0.0);
  if (m_rows == 1) row = projectedStep(plan, project, 0.0, -stepM);
  m_layout.rows = m_rows;
  m_layout.cols = m_cols;
  m_layout.epsg = m_epsg;
  m_layout.pixelX = col[0];
  m_layout.yPerCol = col[1];
  m_layout.xPerRow = row[0];
  m_layout.pixelY = -row[1];
  m_layout.originX = x0 + sx / n - (cMid + 0.5) * col[0] - (rMid + 0.5) * row[0];
  m_layout.originY = y0 + sy / n - (cMid + 0.5) * col[1] - (rMid + 0.5) * row[1];
  // How far the pixel centres are from the projected points (CRS units): the map from the grid's
  // tangent plane to the CRS is not exactly affine.
  forEachProjected(plan, project, [&](std::size_t k, double x, double y) {
    const double c = static_cast<double>(k % static_cast<std::size_t>(m_cols)) + 0.5;
    const double r = static_cast<double>(m_rows - 1 - static_cast<int>(k / static_cast<std::size_t>(m_cols))) + 0.5;
    const double fx = m_layout.originX + c * col[0] + r * row[0];
    const double fy = m_layout.originY + c * col[1] + r * row[1];
    m_residual = std::max(m_residual, std::hypot(fx - x, fy - y));
  });
}

ForecastRasterSink::~ForecastRasterSink() = default;

void ForecastRasterSink::open(const ForecastResult& first) {
  const auto& a = first.availability;
  const std::vector<std::string> summaryBands = {"min_usable", "mean_usable",
                                                 "frac_usable_ge_" + std::to_string(a.minUsable),
                                                 "frac_hdop_lt_" + formatFixed(a.hdopMax, 1)};
  std::vector<std::string> epochBands;
  for (const auto& t : first.times) {
    epochBands.push_back(formatIso8601Utc(t));
  }
  std::size_t name = 0;
  for (const double alt : m_altitudesM) {
    for (int kind = 0; kind < (m_options.epochs ? 2 : 1); ++kind) {
      GeoRaster g = m_layout;
      for (const auto& b : kind == 0 ? summaryBands : epochBands) {
        g.bands.push_back({b, {}});
      }
      g.metadata = {{"GNSSRAY_CONTENT", kind == 0 ? kSummaryContent : kUsableContent},
                    {"GNSSRAY_ALTITUDE_M", formatFixed(alt, 2)},
                    {"GNSSRAY_ALTITUDE_MODE", std::string(altitudeModeName(first.altitudeMode))},
                    {"GNSSRAY_EPOCHS", std::to_string(first.times.size())},
                    {"GNSSRAY_START", formatIso8601Utc(first.times.front())},
                    {"GNSSRAY_END", formatIso8601Utc(first.times.back())},
                    {"GNSSRAY_ORBITS", first.orbitDescription},
                    {"GNSSRAY_APPROXIMATE", first.approximate ? "yes" : "no"},
                    {"GNSSRAY_MODEL", first.modelDescription},
                    {"GNSSRAY_GEOREFERENCE_RESIDUAL", shortNumber(m_residual)}};
      Output out;
      out.writer = std::make_unique<GeoTiffWriter>(m_outDir / m_names[name++], g);
      out.row.assign(g.bands.size() * static_cast<std::size_t>(m_cols), std::numeric_limits<float>::quiet_NaN());
      m_outputs.push_back(std::move(out));
    }
  }
}

void ForecastRasterSink::add(const ForecastResult& r) {
  if (r.times.empty() || r.altitudesM.size() != m_altitudesM.size()) {
    throw ProcessingError("forecast rasters: a block with other altitudes or no time");
  }
  if (m_outputs.empty()) {
    open(r);
  }
  // Outside the map's footprint (its latitude/longitude box) the pixels stay nodata.
  double s = -90, n = 90, w = -180, e = 180;
  if (!r.footprintLatLon.empty()) {
    s = w = std::numeric_limits<double>::infinity(), n = e = -s;
    for (const auto& [lat, lon] : r.footprintLatLon) {
      s = std::min(s, lat), n = std::max(n, lat), w = std::min(w, lon), e = std::max(e, lon);
    }
  }
  const auto sums = summarize(r);
  const std::size_t cols = static_cast<std::size_t>(m_cols);
  const std::size_t nT = r.times.size();
  constexpr float kNoData = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t wi = 0; wi < r.plan.waypoints.size(); ++wi, ++m_next) {
    if (m_next >= cols * static_cast<std::size_t>(m_rows)) {
      throw ProcessingError("forecast rasters: more waypoints than the grid holds");
    }
    const auto& wp = r.plan.waypoints[wi];
    const bool inside = wp.latDeg >= s && wp.latDeg <= n && wp.lonDeg >= w && wp.lonDeg <= e;
    const std::size_t c = m_next % cols;
    std::size_t o = 0;
    for (std::size_t a = 0; a < m_altitudesM.size(); ++a) {
      const PointSummary& p = sums[r.pointIndex(wi, a)];
      float* row = m_outputs[o++].row.data();
      row[c] = inside ? static_cast<float>(p.minUsable) : kNoData;
      row[cols + c] = inside ? asPrinted(p.meanUsable, 3) : kNoData;
      row[2 * cols + c] = inside ? asPrinted(p.fractionAtLeastN, 4) : kNoData;
      row[3 * cols + c] = inside ? asPrinted(p.fractionHdopBelow, 4) : kNoData;
      if (m_options.epochs) {
        float* epochs = m_outputs[o++].row.data();
        for (std::size_t t = 0; t < nT; ++t) {
          epochs[t * cols + c] = inside ? static_cast<float>(r.at(wi, a, t).usable) : kNoData;
        }
      }
    }
    if (c + 1 == cols) { // the grid row is complete: raster row 0 is the northern one
      const int rasterRow = m_rows - 1 - static_cast<int>(m_next / cols);
      for (auto& out : m_outputs) {
        const std::size_t bands = out.row.size() / cols;
        for (std::size_t b = 0; b < bands; ++b) {
          out.writer->writeRows(b, rasterRow, 1, std::span<const float>(out.row).subspan(b * cols, cols));
        }
      }
    }
  }
}

void ForecastRasterSink::commit() {
  if (m_next != static_cast<std::size_t>(m_cols) * static_cast<std::size_t>(m_rows) || m_outputs.empty()) {
    throw ProcessingError("forecast rasters: " + std::to_string(m_next) + " of the grid's " +
                          std::to_string(static_cast<std::size_t>(m_cols) * static_cast<std::size_t>(m_rows)) +
                          " points were computed");
  }
  for (auto& out : m_outputs) {
    out.writer->commit();
  }
}

} // namespace gnssray
