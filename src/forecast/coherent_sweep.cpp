#include "gnssray/forecast/coherent_sweep.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace gnssray {

namespace {

constexpr float kNone = -std::numeric_limits<float>::infinity();
// Rounding allowance (m) on every coordinate computed in double over a few kilometres.
constexpr double kRoundM = 1e-6;
// At most this many cells in a top map; a coarser cell is used beyond.
constexpr double kMaxTopCells = 64e6;

// The float nearest to x from above, so a stored bound is never below the computed one.
float roundUp(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

} // namespace

TopMap::TopMap(const VoxelRaycaster& caster, const EnuFrame& frame, double cellM) : m_frame(frame), m_cell(cellM) {
  if (!(cellM > 0.0)) {
    throw ConfigurationError("the top map's cell must be positive");
  }
  const IndexBox& box = caster.bounds();
  const GridFrame& grid = caster.frame();
  bool any = false;
  for (std::size_t n = 0; n < caster.layerCount(); ++n) {
    any = any || !caster.layerVoxels(n).empty();
  }
  if (!any) {
    return;
  }
  const Eigen::Matrix3d& rot = frame.ecefToEnuRotation();
  const double v = grid.voxelSizeM;
  // A voxel's ENU box: its centre plus the half extent of a rotated cube.
  const Eigen::Vector3d half = rot.cwiseAbs().rowwise().sum() * (v / 2) + Eigen::Vector3d::Constant(kRoundM);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d g((c & 1) ? box.max.i + 1.0 : box.min.i, (c & 2) ? box.max.j + 1.0 : box.min.j,
                            (c & 4) ? box.max.k + 1.0 : box.min.k);
    const Eigen::Vector3d e = frame.toEnu(grid.toEcef(g));
    lo = lo.cwiseMin(e);
    hi = hi.cwiseMax(e);
  }
  lo -= half;
  hi += half;
  while ((hi.x() - lo.x()) / m_cell * ((hi.y() - lo.y()) / m_cell) > kMaxTopCells) {
    m_cell *= 2.0;
  }
  m_x0 = lo.x();
  m_y0 = lo.y();
  m_nx = static_cast<std::int64_t>(std::floor((hi.x() - lo.x()) / m_cell)) + 1;
  m_ny = static_cast<std::int64_t>(std::floor((hi.y() - lo.y()) / m_cell)) + 1;
  m_top.assign(static_cast<std::size_t>(m_nx * m_ny), kNone);
  const Eigen::Vector3d base = frame.toEnu(grid.toEcef(Eigen::Vector3d::Constant(0.5)));
  const Eigen::Matrix3d step = rot * v; // ENU displacement of one voxel along each grid axis (columns)
  double minX = std::numeric_limits<double>::infinity(), minY = minX, maxX = -minX, maxY = -minX;
  for (std::size_t n = 0; n < caster.layerCount(); ++n) {
    caster.layerVoxels(n).forEach([&](const VoxelIndex& idx, std::uint16_t) {
      const Eigen::Vector3d c = base + step * Eigen::Vector3d(idx.i, idx.j, idx.k);
      const double top = c.z() + half.z();
      const auto x0 = static_cast<std::int64_t>(std::floor((c.x() - half.x() - m_x0) / m_cell));
      const auto x1 = static_cast<std::int64_t>(std::floor((c.x() + half.x() - m_x0) / m_cell));
      const auto y0 = static_cast<std::int64_t>(std::floor((c.y() - half.y() - m_y0) / m_cell));
      const auto y1 = static_cast<std::int64_t>(std::floor((c.y() + half.y() - m_y0) / m_cell));
      for (auto y = std::max<std::int64_t>(y0, 0); y <= std::min(y1, m_ny - 1); ++y) {
        for (auto x = std::max<std::int64_t>(x0, 0); x <= std::min(x1, m_nx - 1); ++x) {
          float& t = m_top[static_cast<std::size_t>(y * m_nx + x)];
          // Rounded up to float, so the stored value is never below the box's top.
          t = std::max(t, roundUp(top));
        }
      }
      m_maxTop = std::max(m_maxTop, top);
      minX = std::min(minX, c.x() - half.x());
      minY = std::min(minY, c.y() - half.y());
      maxX = std::max(maxX, c.x() + half.x());
      maxY = std::max(maxY, c.y() + half.y());
    });
  }
  m_maxTop = std::nextafter(m_maxTop, std::numeric_limits<double>::infinity());
  m_extent = {minX, minY, maxX, maxY};
}

float TopMap::maxOver(double x0, double y0, double x1, double y1) const {
  if (m_top.empty()) {
    return kNone;
  }
  const auto cx0 = std::max<std::int64_t>(static_cast<std::int64_t>(std::floor((x0 - m_x0) / m_cell)), 0);
  const auto cx1 = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor((x1 - m_x0) / m_cell)), m_nx - 1);
  const auto cy0 = std::max<std::int64_t>(static_cast<std::int64_t>(std::floor((y0 - m_y0) / m_cell)), 0);
  const auto cy1 = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor((y1 - m_y0) / m_cell)), m_ny - 1);
  float m = kNone;
  for (auto y = cy0; y <= cy1; ++y) {
    const float* row = m_top.data() + y * m_nx;
    for (auto x = cx0; x <= cx1; ++x) {
      m = std::max(m, row[x]);
    }
  }
  return m;
}

SatelliteShadow::SatelliteShadow(const TopMap& top, const Eigen::Vector3d& directionEcef,
                                 const std::vector<Eigen::Vector3d>& receiversEnu, double spreadRad)
    : m_top(&top), m_dirEcef(directionEcef.normalized()), m_spread(spreadRad), m_cell(top.cellM()) {
  const Eigen::Vector3d d = top.frame().directionToEnu(m_dirEcef);
  const double hn = std::hypot(d.x(), d.y());
  if (hn > 1e-12) {
    m_u = Eigen::Vector2d(d.x(), d.y()) / hn;
  }
  m_v = Eigen::Vector2d(m_u.y(), -m_u.x());
  if (receiversEnu.empty()) {
    return;
  }
  if (top.empty()) {
    m_usable = d.z() > m_spread; // nothing to meet: any ray within the spread is clear
    m_topAbove = -std::numeric_limits<double>::infinity();
    return;
  }
  // A receiver's own ray differs from the reference ray through the same origin by at most
  // lambda * spread at parameter lambda (m). Below the highest top, lambda is at most
  // (top - lowest receiver) / (the smallest rise per metre of any ray within the spread).
  const double rise = d.z() - m_spread;
  if (!(rise > 1e-6)) {
    return; // too flat (or downward): certify nothing
  }
  double zMin = std::numeric_limits<double>::infinity();
  double cMin = zMin, cMax = -zMin, sMin = zMin, sMax = -zMin;
  for (const auto& r : receiversEnu) {
    zMin = std::min(zMin, r.z());
    const double s = m_u.dot(r.head<2>()), c = m_v.dot(r.head<2>());
    sMin = std::min(sMin, s);
    sMax = std::max(sMax, s);
    cMin = std::min(cMin, c);
    cMax = std::max(cMax, c);
  }
  const double zTop = top.maxTopM();
  const double lambdaMax = std::max(zTop - zMin, 0.0) / rise + m_cell;
  const double mu = lambdaMax * m_spread + kRoundM;
  m_marginM = mu + kRoundM;
  m_topAbove = zTop + m_marginM;
  m_usable = true;
  if (zMin > m_topAbove) {
    return; // every receiver is above every occupied point
  }
  // Horizontal reach of any ray while it is below the top, and the rise per metre of
  // along-track distance of the reference ray (its slope).
  const double reach = lambdaMax * (hn + m_spread) + m_cell;
  const double slope = hn > 1e-12 ? d.z() / hn : 1e12;
  m_c0 = cMin - m_cell;
  m_s0 = sMin - m_cell;
  m_lines = static_cast<std::int64_t>(std::floor((cMax + m_cell - m_c0) / m_cell)) + 1;
  m_samples = static_cast<std::int64_t>(std::floor((sMax + m_cell - m_s0) / m_cell)) + 1;
  // Samples scanned: up to the reach past the last receiver, cut where the map ends along u.
  const Eigen::Vector4d& ext = top.extent();
  double dataS = -std::numeric_limits<double>::infinity();
  for (const double x : {ext[0], ext[2]}) {
    for (const double y : {ext[1], ext[3]}) {
      dataS = std::max(dataS, m_u.x() * x + m_u.y() * y);
    }
  }
  // (Past dataS + mu no widened cell meets the map; one more cell for the rounding of indices.)
  const double sEnd = std::max(std::min(sMax + reach, dataS + mu + 2 * m_cell), sMax + m_cell);
  const auto scanned =
      std::max<std::int64_t>(static_cast<std::int64_t>(std::floor((sEnd - m_s0) / m_cell)) + 1, m_samples);
  m_bound.assign(static_cast<std::size_t>(m_lines * m_samples), kNone);
  // Each cell (line k, sample j) is the rectangle c in [c0 + k h, c0 + (k+1) h], s in
  // [s0 + j h, s0 + (j+1) h], widened by mu on every side; its ENU box's half extents:
  const double w = m_cell / 2 + mu;
  const double hx = (std::abs(m_v.x()) + std::abs(m_u.x())) * w + kRoundM;
  const double hy = (std::abs(m_v.y()) + std::abs(m_u.y())) * w + kRoundM;
  const double drop = slope * m_cell; // the reference ray rises this much per sample
  for (std::int64_t k = 0; k < m_lines; ++k) {
    const double c = m_c0 + (static_cast<double>(k) + 0.5) * m_cell;
    // G(j) = max over j' >= j of (B(j') - slope (j' - j) h): the lowest height from which the
    // reference ray, entering sample j, stays above every top downstream.
    double g = -std::numeric_limits<double>::infinity();
    for (std::int64_t j = scanned - 1; j >= 0; --j) {
      const double s = m_s0 + (static_cast<double>(j) + 0.5) * m_cell;
      const double x = c * m_v.x() + s * m_u.x(), y = c * m_v.y() + s * m_u.y();
      const double b = top.maxOver(x - hx, y - hy, x + hx, y + hy);
      // The bound of a receiver in sample j: B(j) for its own sample, and G(j + 1) for the rest
      // (the ray enters sample j' >= j + 1 at least (j' - j - 1) h along, so at least that
      // much higher).
      if (j < m_samples) {
        m_bound[static_cast<std::size_t>(k * m_samples + j)] = roundUp(std::max(static_cast<double>(b), g));
      }
      g = std::max(b, g - drop);
    }
  }
}

bool SatelliteShadow::certifyClear(const Eigen::Vector3d& rx, const Eigen::Vector3d& dir) const {
  if (!m_usable || (dir - m_dirEcef).norm() > m_spread) {
    return false;
  }
  if (rx.z() > m_topAbove) {
    return true;
  }
  const double s = m_u.dot(rx.head<2>()), c = m_v.dot(rx.head<2>());
  const double kf = std::floor((c - m_c0) / m_cell), jf = std::floor((s - m_s0) / m_cell);
  if (!(kf >= 0 && jf >= 0 && kf < static_cast<double>(m_lines) && jf < static_cast<double>(m_samples))) {
    return false;
  }
  const auto k = static_cast<std::int64_t>(kf), j = static_cast<std::int64_t>(jf);
  return rx.z() > static_cast<double>(m_bound[static_cast<std::size_t>(k * m_samples + j)]) + m_marginM;
}

EpochShadows::EpochShadows(const TopMap& top, const Eigen::Vector3d& referenceEcef,
                           const std::vector<SatelliteView>& referenceViews,
                           const std::vector<Eigen::Vector3d>& receiversEcef,
                           const std::vector<Eigen::Vector3d>& receiversEnu) {
  double radius = 0.0;
  for (const auto& r : receiversEcef) {
    radius = std::max(radius, (r - referenceEcef).norm());
  }
  m_shadows.resize(referenceViews.size());
  // One scan per satellite, independent of the others (in the caller's task arena).
  tbb::parallel_for(std::size_t{0}, referenceViews.size(), [&](std::size_t n) {
    const SatelliteView& v = referenceViews[n];
    const Eigen::Vector3d d = v.apparentEcef - referenceEcef;
    const double range = d.norm();
    // Two unit vectors toward points `range` away from origins `radius` apart differ by at most
    // radius / (range - radius); twice that, plus what the receivers' own light times move the
    // apparent position (centimetres over 20,000 km), is the accepted spread. Rays outside it
    // are traced, so the figure is a speed choice, never a correctness one.
    const double spread = range > 4.0 * radius ? 2.0 * radius / (range - radius) + 1e-7 : 0.0;
    m_shadows[n] = {v.sat, SatelliteShadow(top, d, receiversEnu, spread)};
  });
  std::sort(m_shadows.begin(), m_shadows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
}

const SatelliteShadow* EpochShadows::find(const SatId& sat) const {
  const auto it = std::lower_bound(m_shadows.begin(), m_shadows.end(), sat,
                                   [](const auto& e, const SatId& s) { return e.first < s; });
  return it != m_shadows.end() && it->first == sat ? &it->second : nullptr;
}

std::size_t EpochShadows::cells() const {
  std::size_t n = 0;
  for (const auto& s : m_shadows) {
    n += s.second.cells();
  }
  return n;
}

bool coherentSweepApplies(const SignalModel& model, bool hasMesh, const VoxelMap* map) {
  return model.verdictPerRay() && !hasMesh && map != nullptr;
}

void coherentSignals(const VoxelRaycaster& caster, const SignalModel& model, const EpochShadows* shadows,
                     const Eigen::Vector3d& receiverEcef, const Eigen::Vector3d& receiverEnu,
                     const std::vector<SatelliteView>& views, bool allowFirstHit, std::vector<SatelliteSignal>& out,
                     SweepCounters& counters) {
  CoherentEvaluator(caster, model, allowFirstHit).signals(shadows, receiverEcef, receiverEnu, views, out, counters);
}

CoherentEvaluator::CoherentEvaluator(const VoxelRaycaster& caster, const SignalModel& model, bool allowFirstHit,
                                     bool openSky)
    : m_caster(&caster), m_model(&model), m_hitMask(model.firstHitMask()), m_openSky(openSky) {
  // The elevation the model sees is predictSignals' own (the receiver's frame from its ECEF),
  // computed only for models that read it.
  m_needsElevation = model.usesElevation();
  m_buildingHit = allowFirstHit && m_hitMask == 0 && model.blockedByAnyBuildingVoxel();
}

void CoherentEvaluator::judge(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef,
                              const Eigen::Vector3d& receiverEnu, const SatId& sat, const Eigen::Vector3d& apparentEcef,
                              SatelliteSignal& s, SweepCounters& counters) const {
  const SignalModel& model = *m_model;
  ++counters.rays;
  if (m_openSky) {
    ++counters.certifiedClear;
    s.signal = m_hitMask != 0 ? model.evaluateHit(false, s.elevationDeg) : model.evaluate(s.ray, s.elevationDeg);
    return;
  }
  const Eigen::Vector3d d = apparentEcef - receiverEcef;
  const double range = d.norm();
  const SatelliteShadow* shadow = shadows ? shadows->find(sat) : nullptr;
  if (shadow && shadow->certifyClear(receiverEnu, d / range)) {
    ++counters.certifiedClear;
    s.signal = m_hitMask != 0 ? model.evaluateHit(false, s.elevationDeg) : model.evaluate(s.ray, s.elevationDeg);
    return;
  }
  const Ray ray{receiverEcef, d, range};
  if (m_hitMask != 0) {
    ++counters.traced;
    s.signal = model.evaluateHit(m_caster->firstHit(ray, m_hitMask).hit, s.elevationDeg);
  } else if (m_buildingHit) {
    // The first building voxel decides (blocked, not usable) or, when the ray meets none, the
    // statistics the traversal gathered on the way are the full ones: one traversal for both.
    const VoxelRaycaster::Until until = m_caster->castUntil(ray, layerBit(Layer::Building));
    if (until.stopped) {
      ++counters.firstHitBlocked;
      RayStats one;
      one[Layer::Building].voxels = 1;
      s.signal = model.evaluate(one, s.elevationDeg);
    } else {
      ++counters.traced;
      s.ray = until.stats;
      s.signal = model.evaluate(s.ray, s.elevationDeg);
    }
  } else {
    ++counters.traced;
    s.ray = m_caster->cast(ray, {kAllLayers, false});
    s.signal = model.evaluate(s.ray, s.elevationDeg);
  }
}

void CoherentEvaluator::signals(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef,
                                const Eigen::Vector3d& receiverEnu, const std::vector<SatelliteView>& views,
                                std::vector<SatelliteSignal>& out, SweepCounters& counters) const {
  out.clear();
  out.reserve(views.size());
  std::optional<EnuFrame> enu;
  if (m_needsElevation) {
    enu.emplace(ecefToGeodetic(receiverEcef));
  }
  for (const auto& v : views) {
    SatelliteSignal s;
    if (enu) {
      const LookAngles look = lookAngles(*enu, v.apparentEcef);
      s.azimuthDeg = look.azimuthDeg;
      s.elevationDeg = look.elevationDeg;
    } else {
      s.azimuthDeg = v.look.azimuthDeg;
      s.elevationDeg = v.look.elevationDeg;
    }
    judge(shadows, receiverEcef, receiverEnu, v.sat, v.apparentEcef, s, counters);
    out.push_back(s);
  }
}

void CoherentEvaluator::signals(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef,
                                const Eigen::Vector3d& receiverEnu, const std::vector<SharedView>& views,
                                std::vector<SatelliteSignal>& out, SweepCounters& counters) const {
  out.clear();
  out.reserve(views.size());
  for (const auto& v : views) {
    SatelliteSignal s;
    s.azimuthDeg = 0.0;
    s.elevationDeg = m_needsElevation ? std::asin(std::clamp(v.unitEnu.z(), -1.0, 1.0)) * kDegPerRad : 0.0;
    judge(shadows, receiverEcef, receiverEnu, v.sat, v.apparentEcef, s, counters);
    out.push_back(s);
  }
}

} // namespace gnssray
