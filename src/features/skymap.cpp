#include "gnssray/features/skymap.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace gnssray {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Vector3d unit(double azDeg, double elDeg) {
  const double az = azDeg * kDeg, el = elDeg * kDeg;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

} // namespace

SkyGrid::SkyGrid(const SkyMapParams& p) : m_p(p) {
  if (!(p.cellElevationDeg > 0 && p.cellElevationDeg <= 90) || !(p.cellAzimuthDeg > 0 && p.cellAzimuthDeg <= 360) ||
      !(p.sigmaDeg > 0) || !std::isfinite(p.sigmaDeg) || !std::isfinite(p.alpha) || !std::isfinite(p.beta) ||
      !(p.gamma >= 0) || !std::isfinite(p.gamma) || p.mOcc < 0 || !(p.maskDeg >= -90 && p.maskDeg <= 90)) {
    throw ConfigurationError(
        "skymap: cells must be 0-90 deg by 0-360 deg, sigma > 0, gamma >= 0, m_occ >= 0, mask in [-90, 90] deg");
  }
  m_bands = static_cast<int>(std::ceil(90.0 / p.cellElevationDeg - 1e-9));
  m_sectors = static_cast<int>(std::ceil(360.0 / p.cellAzimuthDeg - 1e-9));
  const auto n = static_cast<std::size_t>(m_bands * m_sectors);
  m_centre.resize(n);
  m_open.resize(n);
  for (int b = 0; b < m_bands; ++b) {
    for (int s = 0; s < m_sectors; ++s) {
      const double el = std::min(90.0, (b + 0.5) * p.cellElevationDeg);
      const auto c = static_cast<std::size_t>(b * m_sectors + s);
      m_centre[c] = unit((s + 0.5) * p.cellAzimuthDeg, el);
      m_open[c] = el >= p.maskDeg;
    }
  }
}

int SkyGrid::cellOf(const SkyDirection& d) const {
  const int band = std::clamp(static_cast<int>(std::floor(d.elevationDeg / m_p.cellElevationDeg)), 0, m_bands - 1);
  const double az = std::fmod(std::fmod(d.azimuthDeg, 360.0) + 360.0, 360.0);
  const int sector = std::clamp(static_cast<int>(std::floor(az / m_p.cellAzimuthDeg)), 0, m_sectors - 1);
  return band * m_sectors + sector;
}

int SkyGrid::cellOf(const Eigen::Vector3d& u) const {
  const double el = std::atan2(u.z(), std::hypot(u.x(), u.y())) / kDeg;
  double az = std::atan2(u.x(), u.y()) / kDeg;
  if (az < 0) {
    az += 360.0;
  }
  return cellOf(SkyDirection{az, el});
}

namespace {

// atan2(y, x) in degrees, error below 1e-8 rad: the ratio a = min/max in [0, 1] is reduced to
// [0, tan(pi/8)] (a > tan(pi/8): pi/4 + atan((a - 1) / (a + 1))), where a degree-9 odd
// polynomial (the Cephes single-precision coefficients) gives atan, then the octant.
double fastAtan2Deg(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay);
  if (hi == 0.0) {
    return 0.0;
  }
  double a = std::min(ax, ay) / hi, offset = 0.0;
  if (a > 0.41421356237309505) {
    a = (a - 1.0) / (a + 1.0);
    offset = 0.78539816339744831;
  }
  const double q = a * a;
  double r =
      offset + (((8.05374449538e-2 * q - 1.38776856032e-1) * q + 1.99777106478e-1) * q - 3.33329491539e-1) * q * a + a;
  if (ay > ax) {
    r = 1.57079632679489662 - r;
  }
  if (x < 0) {
    r = 3.14159265358979324 - r;
  }
  return (y < 0 ? -r : r) / kDeg;
}

// True when x / step lies within margin / step of a whole number.
bool nearEdge(double x, double step, double margin) {
  const double f = x / step;
  return std::abs(f - std::round(f)) * step < margin;
}

} // namespace

int SkyGrid::cellOfFast(const Eigen::Vector3d& v) const {
  constexpr double kMarginDeg = 0.002; // > 4000 x the polynomial's error (5e-7 deg)
  const double el = fastAtan2Deg(v.z(), std::sqrt(v.x() * v.x() + v.y() * v.y()));
  double az = fastAtan2Deg(v.x(), v.y());
  if (az < 0) {
    az += 360.0;
  }
  if (nearEdge(el, m_p.cellElevationDeg, kMarginDeg) || nearEdge(az, m_p.cellAzimuthDeg, kMarginDeg) ||
      az > 360.0 - kMarginDeg || el > 90.0 - kMarginDeg || el < 0.0) {
    return cellOf(v);
  }
  const int band = std::min(static_cast<int>(el / m_p.cellElevationDeg), m_bands - 1);
  const int sector = std::min(static_cast<int>(az / m_p.cellAzimuthDeg), m_sectors - 1);
  return band * m_sectors + sector;
}

double SkyGrid::gaussian(const SkyDirection& sat, std::span<double> w) const {
  const Eigen::Vector3d u = unit(sat.azimuthDeg, sat.elevationDeg);
  double total = 0.0;
  for (std::size_t c = 0; c < m_centre.size(); ++c) {
    const double angle = std::acos(std::clamp(u.dot(m_centre[c]), -1.0, 1.0)) / kDeg;
    w[c] = m_open[c] ? std::exp(-0.5 * (angle / m_p.sigmaDeg) * (angle / m_p.sigmaDeg)) : 0.0;
    total += w[c];
  }
  return total;
}

bool SkyGrid::addSatellite(const SkyDirection& sat, std::span<double> weights) const {
  std::vector<double> w(m_centre.size());
  const double total = gaussian(sat, w);
  if (!(total > 0.0)) {
    return false;
  }
  for (std::size_t c = 0; c < w.size(); ++c) {
    weights[c] += w[c] / total;
  }
  return true;
}

double SkyGrid::received(const SkyDirection& sat, std::span<const double> reduction) const {
  if (std::all_of(reduction.begin(), reduction.end(), [](double r) { return r == 1.0; })) {
    return 1.0; // nothing reduced: the weights sum to 1 whatever the satellite
  }
  thread_local std::vector<double> w;
  w.resize(m_centre.size());
  const double total = gaussian(sat, w);
  if (!(total > 0.0)) {
    return 1.0;
  }
  double kept = 0.0;
  for (std::size_t c = 0; c < w.size(); ++c) {
    kept += w[c] * reduction[c];
  }
  return kept / total;
}

double SkyGrid::reduction(int m, double medianDelta) const {
  if (m <= 0) {
    return 1.0;
  }
  if (m_p.binary) {
    return 0.0;
  }
  const double pc =
      1.0 / (1.0 + std::exp(-m_p.alpha * (medianDelta - m_p.beta))) * std::exp(-m_p.gamma * static_cast<double>(m));
  const double bc = m < m_p.mOcc ? 1.0 : 0.0;
  return std::max(pc, bc);
}

double medianOf(std::span<float> d) {
  if (d.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  if (d.size() % 2) {
    return *mid;
  }
  const float below = *std::max_element(d.begin(), mid);
  return 0.5 * (static_cast<double>(below) + static_cast<double>(*mid));
}

int skyCellOf(const SkyDirection& d, const SkyMapParams& p) { return SkyGrid(p).cellOf(d); }

SkyMapResult skyMapVisibility(std::span<const SkyDirection> satellites, std::span<const SkyDirection> points,
                              std::span<const float> deltas, const SkyMapParams& p) {
  const SkyGrid grid(p);
  if (deltas.size() != points.size()) {
    throw ConfigurationError("skymap: one delta per point, got " + std::to_string(deltas.size()) + " for " +
                             std::to_string(points.size()));
  }
  SkyMapResult r;
  r.bands = grid.bands();
  r.sectors = grid.sectors();
  const std::size_t cells = grid.cells();
  r.weight.assign(cells, 0.0);
  r.reduction.assign(cells, 1.0);
  r.points.assign(cells, 0);
  for (const auto& sat : satellites) {
    if (grid.addSatellite(sat, r.weight)) {
      r.v += 1.0;
    }
  }
  // P: per cell, the count and median delta of the points in it.
  std::vector<std::vector<float>> byCell(cells);
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (points[n].elevationDeg >= 0.0 && std::isfinite(deltas[n])) {
      byCell[static_cast<std::size_t>(grid.cellOf(points[n]))].push_back(deltas[n]);
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    r.points[c] = static_cast<int>(byCell[c].size());
    r.reduction[c] = byCell[c].empty() ? 1.0 : grid.reduction(r.points[c], medianOf(byCell[c]));
  }
  for (std::size_t c = 0; c < cells; ++c) {
    r.vHat += r.weight[c] * r.reduction[c];
  }
  return r;
}

} // namespace gnssray
