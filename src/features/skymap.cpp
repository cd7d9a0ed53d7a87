#include "gnssray/features/skymap.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace gnssray {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Vector3d unit(double azDeg, double elDeg) {
  const double az = azDeg * kDeg, el = elDeg * kDeg;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

} // namespace

int skyCellOf(const SkyDirection& d, const SkyMapParams& p) {
  const int bands = static_cast<int>(std::ceil(90.0 / p.cellElevationDeg - 1e-9));
  const int sectors = static_cast<int>(std::ceil(360.0 / p.cellAzimuthDeg - 1e-9));
  const int band = std::clamp(static_cast<int>(std::floor(d.elevationDeg / p.cellElevationDeg)), 0, bands - 1);
  const double az = std::fmod(std::fmod(d.azimuthDeg, 360.0) + 360.0, 360.0);
  const int sector = std::clamp(static_cast<int>(std::floor(az / p.cellAzimuthDeg)), 0, sectors - 1);
  return band * sectors + sector;
}

SkyMapResult skyMapVisibility(std::span<const SkyDirection> satellites, std::span<const SkyDirection> points,
                              std::span<const float> deltas, const SkyMapParams& p) {
  if (!(p.cellElevationDeg > 0 && p.cellElevationDeg <= 90) || !(p.cellAzimuthDeg > 0 && p.cellAzimuthDeg <= 360) ||
      !(p.sigmaDeg > 0) || !std::isfinite(p.alpha) || !std::isfinite(p.beta) || !(p.gamma >= 0) || p.mOcc < 0) {
    throw ConfigurationError("skymap: cells must be 0-90 deg by 0-360 deg, sigma > 0, gamma >= 0, m_occ >= 0");
  }
  if (deltas.size() != points.size()) {
    throw ConfigurationError("skymap: one delta per point, got " + std::to_string(deltas.size()) + " for " +
                             std::to_string(points.size()));
  }
  SkyMapResult r;
  r.bands = static_cast<int>(std::ceil(90.0 / p.cellElevationDeg - 1e-9));
  r.sectors = static_cast<int>(std::ceil(360.0 / p.cellAzimuthDeg - 1e-9));
  const auto cells = static_cast<std::size_t>(r.bands * r.sectors);
  r.weight.assign(cells, 0.0);
  r.reduction.assign(cells, 1.0);
  r.points.assign(cells, 0);

  // S: a Gaussian per satellite over the cells above the mask, normalised to 1.
  std::vector<Eigen::Vector3d> centre(cells);
  std::vector<bool> open(cells);
  for (int b = 0; b < r.bands; ++b) {
    for (int s = 0; s < r.sectors; ++s) {
      const double el = std::min(90.0, (b + 0.5) * p.cellElevationDeg);
      const auto c = static_cast<std::size_t>(b * r.sectors + s);
      centre[c] = unit((s + 0.5) * p.cellAzimuthDeg, el);
      open[c] = el >= p.maskDeg;
    }
  }
  std::vector<double> w(cells);
  for (const auto& sat : satellites) {
    const Eigen::Vector3d u = unit(sat.azimuthDeg, sat.elevationDeg);
    double total = 0.0;
    for (std::size_t c = 0; c < cells; ++c) {
      const double angle = std::acos(std::clamp(u.dot(centre[c]), -1.0, 1.0)) / kDeg;
      w[c] = open[c] ? std::exp(-0.5 * (angle / p.sigmaDeg) * (angle / p.sigmaDeg)) : 0.0;
      total += w[c];
    }
    if (total > 0.0) {
      for (std::size_t c = 0; c < cells; ++c) {
        r.weight[c] += w[c] / total;
      }
      r.v += 1.0;
    }
  }

  // P: per cell, the count and median delta of the points in it.
  std::vector<std::vector<float>> byCell(cells);
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (points[n].elevationDeg >= 0.0 && std::isfinite(deltas[n])) {
      byCell[static_cast<std::size_t>(skyCellOf(points[n], p))].push_back(deltas[n]);
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    auto& d = byCell[c];
    r.points[c] = static_cast<int>(d.size());
    if (d.empty()) {
      continue;
    }
    if (p.binary) {
      r.reduction[c] = 0.0;
      continue;
    }
    std::sort(d.begin(), d.end());
    const double median = d.size() % 2 ? d[d.size() / 2] : 0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]);
    const double pc =
        1.0 / (1.0 + std::exp(-p.alpha * (median - p.beta))) * std::exp(-p.gamma * static_cast<double>(d.size()));
    const double bc = static_cast<int>(d.size()) < p.mOcc ? 1.0 : 0.0;
    r.reduction[c] = std::max(pc, bc);
  }
  for (std::size_t c = 0; c < cells; ++c) {
    r.vHat += r.weight[c] * r.reduction[c];
  }
  return r;
}

} // namespace gnssray
