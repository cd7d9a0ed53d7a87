#include "gnssray/visibility/visibility_map.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/mesh_rays.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <GeographicLib/UTMUPS.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace gnssray {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxCells = 50'000'000;

std::string exact(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return {buf, r.ptr};
}

} // namespace

VisibilityMap computeVisibilityMap(const VoxelMap& map, const Ephemeris& eph, const SignalModel& model,
                                   const VisibilityMapOptions& o, const ProgressFn& progress) {
  if (map.terrain.empty()) {
    throw InputError("", 0, "a visibility map needs a map with a terrain model (ground points, class 2)");
  }
  if (o.times.empty() || !(o.cellM >= 0) || !std::isfinite(o.cellM) || !std::isfinite(o.heightAboveGroundM)) {
    throw ConfigurationError("visibility map: expected at least one time, a cell size >= 0 m and a finite height");
  }
  VisibilityMap out;
  out.modelSpec = model.spec();
  out.epochs = o.times.size();
  const double cell = o.cellM > 0 ? o.cellM : map.terrain.cellSizeM();
  const auto b = map.terrain.boundsLatLon(); // minLat, minLon, maxLat, maxLon
  const double latC = 0.5 * (b[0] + b[2]), lonC = 0.5 * (b[1] + b[3]);
  out.utmZone = GeographicLib::UTMUPS::StandardZone(latC, lonC);
  out.northernHemisphere = latC >= 0;
  if (out.utmZone == GeographicLib::UTMUPS::UPS) {
    throw ConfigurationError("visibility map: the map lies in a polar (UPS) region; UTM is not defined there");
  }
  // The extent: the UTM box of the terrain's corners, snapped outward to whole cells.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const double lat : {b[0], b[2]}) {
    for (const double lon : {b[1], b[3]}) {
      int zone = 0;
      bool north = true;
      double x = 0, y = 0;
      GeographicLib::UTMUPS::Forward(lat, lon, zone, north, x, y, out.utmZone);
      if (north != out.northernHemisphere) { // a map across the equator: false northing of the centre's side
        y += north ? 10'000'000.0 : -10'000'000.0;
      }
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  GeoRaster& r = out.raster;
  r.originX = std::floor(x0 / cell) * cell;
  r.originY = std::ceil(y1 / cell) * cell;
  r.cols = std::max(1, static_cast<int>(std::ceil((x1 - r.originX) / cell)));
  r.rows = std::max(1, static_cast<int>(std::ceil((r.originY - y0) / cell)));
  r.pixelX = r.pixelY = cell;
  r.epsg = (out.northernHemisphere ? 32600 : 32700) + out.utmZone;
  const std::size_t n = static_cast<std::size_t>(r.rows) * static_cast<std::size_t>(r.cols);
  if (n > kMaxCells) {
    throw ConfigurationError("visibility map: " + std::to_string(r.cols) + " x " + std::to_string(r.rows) +
                             " cells of " + formatFixed(cell, 2) + " m is more than " + std::to_string(kMaxCells) +
                             "; give a larger --cell");
  }
  out.latDeg.resize(n);
  out.lonDeg.resize(n);
  out.heightM.assign(n, kNaN);
  std::vector<Eigen::Vector3d> receivers(n);
  std::vector<EnuFrame> frames(n);
  std::vector<std::size_t> inside;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int row = 0; row < r.rows; ++row) {
    for (int col = 0; col < r.cols; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * static_cast<std::size_t>(r.cols) + col;
      GeographicLib::UTMUPS::Reverse(out.utmZone, out.northernHemisphere, r.originX + (col + 0.5) * cell,
                                     r.originY - (row + 0.5) * cell, out.latDeg[k], out.lonDeg[k]);
      const auto ground = map.terrain.heightAt(out.latDeg[k], out.lonDeg[k]);
      if (!ground) {
        continue;
      }
      out.heightM[k] = ground->heightM + o.heightAboveGroundM;
      frames[k] = EnuFrame({out.latDeg[k], out.lonDeg[k], out.heightM[k]});
      receivers[k] = frames[k].originEcef();
      centre += receivers[k];
      inside.push_back(k);
    }
  }
  out.cellsInside = inside.size();
  r.bands = {{"v_hat", std::vector<float>(n, std::nanf(""))},
             {"usable", std::vector<float>(n, std::nanf(""))},
             {"above_mask", std::vector<float>(n, std::nanf(""))}};
  if (inside.empty()) {
    return out;
  }
  centre /= static_cast<double>(inside.size());
  const VoxelRaycaster caster(map);
  std::vector<double> vHat(n, 0.0), usable(n, 0.0), above(n, 0.0);
  tbb::task_arena arena(o.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(o.threads));
  for (std::size_t e = 0; e < o.times.size(); ++e) {
    const SkySnapshot snapshot(eph, o.times[e], centre, o.sky);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, inside.size(), 16), [&](const auto& range) {
        std::vector<SatelliteView> views;
        std::vector<Eigen::Vector3d> targets;
        for (std::size_t m = range.begin(); m != range.end(); ++m) {
          const std::size_t k = inside[m];
          snapshot.viewsFrom(receivers[k], frames[k], views);
          targets.clear();
          for (const auto& v : views) {
            targets.push_back(v.apparentEcef);
          }
          std::vector<SatelliteSignal> signals = predictSignals(caster, model, receivers[k], targets);
          if (o.mesh) {
            applyMeshToSignals(o.mesh, nullptr, receivers[k], targets, signals, model);
          }
          for (const auto& s : signals) {
            usable[k] += s.signal.usable ? 1.0 : 0.0;
            vHat[k] += std::isfinite(s.signal.probability) ? s.signal.probability : (s.signal.usable ? 1.0 : 0.0);
          }
          above[k] += static_cast<double>(views.size());
        }
      });
    });
    if (progress) {
      progress(e + 1, o.times.size());
    }
  }
  const double epochs = static_cast<double>(o.times.size());
  for (const std::size_t k : inside) {
    r.bands[0].values[k] = static_cast<float>(vHat[k] / epochs);
    r.bands[1].values[k] = static_cast<float>(usable[k] / epochs);
    r.bands[2].values[k] = static_cast<float>(above[k] / epochs);
  }
  return out;
}

std::string visibilityMapCsv(const VisibilityMap& m) {
  const GeoRaster& r = m.raster;
  std::string out = "row,col,easting_m,northing_m,lat_deg,lon_deg,height_m";
  for (const auto& b : r.bands) {
    out += "," + b.name;
  }
  out += "\n";
  for (int row = 0; row < r.rows; ++row) {
    for (int col = 0; col < r.cols; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * static_cast<std::size_t>(r.cols) + col;
      out += std::to_string(row) + "," + std::to_string(col) + "," +
             formatFixed(r.originX + (col + 0.5) * r.pixelX, 3) + "," +
             formatFixed(r.originY - (row + 0.5) * r.pixelY, 3) + "," + formatFixed(m.latDeg[k], 8) + "," +
             formatFixed(m.lonDeg[k], 8) + "," + (std::isnan(m.heightM[k]) ? "" : formatFixed(m.heightM[k], 3));
      for (const auto& b : r.bands) {
        out += "," + (std::isnan(b.values[k]) ? std::string() : exact(b.values[k]));
      }
      out += "\n";
    }
  }
  return out;
}

std::string visibilityMapPng(const VisibilityMap& m, int cellPx) {
  const GeoRaster& r = m.raster;
  float top = 0.0F;
  for (const float v : r.bands[2].values) {
    top = std::isnan(v) ? top : std::max(top, v);
  }
  PngScale scale;
  scale.min = 0.0;
  scale.max = std::max(1.0, std::ceil(static_cast<double>(top)));
  scale.top = formatFixed(scale.max, 0);
  scale.middle = formatFixed(0.5 * scale.max, 1);
  scale.bottom = "0";
  const std::string title = "v_hat, " + std::to_string(m.epochs) + " epoch" + (m.epochs == 1 ? "" : "s") + ", UTM " +
                            std::to_string(m.utmZone) + (m.northernHemisphere ? "N" : "S") + ", " +
                            formatFixed(r.pixelX, 2) + " m cells";
  return rasterPng(r.bands[0].values, r.rows, r.cols, scale, title, cellPx);
}

} // namespace gnssray
