#include "gnssray/reception/skymap_model.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace gnssray {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::size_t kCacheLimit = 4096;
constexpr double kInf = std::numeric_limits<double>::infinity();

SkyDirection directionOf(const Eigen::Vector3d& local) {
  const double el = std::atan2(local.z(), std::hypot(local.x(), local.y())) / kDeg;
  double az = std::atan2(local.x(), local.y()) / kDeg;
  return {az < 0 ? az + 360.0 : az, el};
}

// Rotation from the receiver's ENU frame to the frame whose z axis is the unit normal n (ENU):
// y' is north projected on the plane normal to n, x' = y' x z'.
Eigen::Matrix3d tiltTo(const Eigen::Vector3d& n) {
  Eigen::Vector3d y = Eigen::Vector3d::UnitY() - n.y() * n;
  y.normalize();
  const Eigen::Vector3d x = y.cross(n);
  Eigen::Matrix3d t;
  t.row(0) = x;
  t.row(1) = y;
  t.row(2) = n;
  return t;
}

// The terrain's unit normal at a receiver, in the receiver's ENU frame; nullopt outside.
std::optional<Eigen::Vector3d> groundNormal(const TerrainModel& terrain, const Geodetic& rx, const EnuFrame& enu) {
  if (terrain.empty()) {
    return std::nullopt;
  }
  const Eigen::Vector2d foot = terrain.footEnu(rx.latDeg, rx.lonDeg);
  const double h = terrain.cellSizeM();
  const auto e1 = terrain.heightAtEnu(foot.x() + h, foot.y()), e0 = terrain.heightAtEnu(foot.x() - h, foot.y());
  const auto n1 = terrain.heightAtEnu(foot.x(), foot.y() + h), n0 = terrain.heightAtEnu(foot.x(), foot.y() - h);
  if (!e1 || !e0 || !n1 || !n0) {
    return std::nullopt;
  }
  const Eigen::Vector3d normal(-(e1->heightM - e0->heightM) / (2 * h), -(n1->heightM - n0->heightM) / (2 * h), 1.0);
  // From the terrain's frame (the map anchor's ENU) to the receiver's.
  return enu.directionToEnu(terrain.frame().directionToEcef(normal.normalized())).normalized();
}

} // namespace

std::size_t SkyMapModel::KeyHash::operator()(const std::array<double, 3>& k) const {
  std::size_t h = 1469598103934665603ULL;
  for (double v : k) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 1099511628211ULL;
  }
  return h;
}

SkyMapModel::SkyMapModel(const SkyMapModelParams& p) : m_p(p), m_grid(p.sky) {
  if (!(p.radiusM > 0) || !std::isfinite(p.radiusM) || !(p.usable > 0 && p.usable <= 1)) {
    throw ConfigurationError("signal model skymap: expected radius > 0 m and usable in (0, 1]");
  }
}

std::string SkyMapModel::spec() const {
  const SkyMapParams& s = m_p.sky;
  return "skymap:sigma=" + specNumber(s.sigmaDeg) + ",alpha=" + specNumber(s.alpha) + ",beta=" + specNumber(s.beta) +
         ",gamma=" + specNumber(s.gamma) + ",m_occ=" + std::to_string(s.mOcc) +
         ",cell_el=" + specNumber(s.cellElevationDeg) + ",cell_az=" + specNumber(s.cellAzimuthDeg) +
         ",mask=" + specNumber(s.maskDeg) + ",radius=" + specNumber(m_p.radiusM) +
         ",frame=" + (m_p.alignToGround ? "normal" : "vertical") + ",binary=" + (s.binary ? "1" : "0") +
         ",usable=" + specNumber(m_p.usable);
}

SignalResult SkyMapModel::verdict(double q) const {
  SignalResult r;
  r.probability = q;
  r.attenuation = 1.0 - q;
  r.usable = q >= m_p.usable;
  r.status = !r.usable ? SignalStatus::Blocked : q >= 0.999 ? SignalStatus::Clear : SignalStatus::Attenuated;
  return r;
}

SignalResult SkyMapModel::evaluate(const RayStats& ray, double) const {
  if (ray[Layer::Building].voxels + ray[Layer::Foliage].voxels > 0) {
    throw ProcessingError("signal model skymap judges the whole sky around a receiver, not one ray: use it through "
                          "predictSignals or castSatelliteRays (rays, skyplot, forecast, visibility-map)");
  }
  return verdict(1.0);
}

void SkyMapModel::attachMap(const VoxelMap* map) {
  const std::lock_guard lock(m_mutex);
  m_map = map;
  m_attached = true;
  m_cache.clear();
}

SkyReduction SkyMapModel::computeReduction(const Eigen::Vector3d& rx) const {
  SkyReduction out;
  const std::size_t cells = m_grid.cells();
  out.reduction.assign(cells, 1.0);
  out.voxels.assign(cells, 0);
  const EnuFrame enu(ecefToGeodetic(rx));
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();
  if (m_map && m_p.alignToGround) {
    if (const auto n = groundNormal(m_map->terrain, enu.originGeodetic(), enu)) {
      tilt = tiltTo(*n);
    }
  }
  out.ecefToFrame = tilt * enu.ecefToEnuRotation();
  if (!m_map) {
    return out;
  }
  const GridFrame& f = m_map->frame;
  const Eigen::Vector3d g = f.toGrid(rx);
  const double rVox = m_p.radiusM / f.voxelSizeM;
  const double r2 = m_p.radiusM * m_p.radiusM;
  std::array<std::int32_t, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::floor((g[a] - rVox) / kBrickSize));
    hi[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::floor((g[a] + rVox) / kBrickSize));
  }
  const Eigen::Vector3d up = out.ecefToFrame.row(2).transpose(); // the frame's z axis in ECEF
  const double halfDiagonal = 3.5 * std::sqrt(3.0) * f.voxelSizeM + 1e-9;
  // Per cell: the voxels of the nominal deltas (-1 building, +1 foliage) as counts, the channel
  // values as a list; the median is taken over both.
  std::vector<std::array<int, 2>> nominal(cells, {0, 0});
  std::vector<std::vector<float>> byCell(cells);
  for (const MapLayer& layer : m_map->layers) {
    const VoxelChannel* ch = layer.channel("delta");
    std::span<const float> deltas;
    if (ch && ch->type == ChannelType::F32 && ch->components == 1) {
      deltas = ch->values<float>();
    }
    const std::size_t nominalSlot = layer.role == Layer::Building ? 0 : 1;
    const auto bricks = layer.voxels.bricks();
    const auto key = [](const VoxelBrick& b) { return std::array<std::int32_t, 3>{b.bz, b.by, b.bx}; };
    for (std::int32_t bz = lo[2]; bz <= hi[2]; ++bz) {
      for (std::int32_t by = lo[1]; by <= hi[1]; ++by) {
        // Bricks are sorted by (bz, by, bx): one search per row of bricks.
        auto it =
            std::lower_bound(bricks.begin(), bricks.end(), std::array<std::int32_t, 3>{bz, by, lo[0]},
                             [&](const VoxelBrick& b, const std::array<std::int32_t, 3>& k) { return key(b) < k; });
        for (; it != bricks.end() && it->bz == bz && it->by == by && it->bx <= hi[0]; ++it) {
          const Eigen::Vector3d base = (Eigen::Vector3d(it->bx * kBrickSize, it->by * kBrickSize, it->bz * kBrickSize) +
                                        Eigen::Vector3d::Constant(0.5) - g) *
                                       f.voxelSizeM;
          // A brick wholly beyond the radius or below the horizon holds no voxel that counts (its
          // voxel centres lie within halfDiagonal of the brick's centre).
          const Eigen::Vector3d mid = base + Eigen::Vector3d::Constant(3.5 * f.voxelSizeM);
          if (mid.norm() - halfDiagonal > m_p.radiusM || up.dot(mid) + halfDiagonal <= 0.0) {
            continue;
          }
          std::uint32_t rank = it->firstCount;
          for (unsigned word = 0; word < 8; ++word) {
            for (std::uint64_t bits = it->mask[word]; bits != 0; bits &= bits - 1, ++rank) {
              const unsigned l = word * 64 + static_cast<unsigned>(std::countr_zero(bits));
              // The voxel centre from the receiver (ECEF axes, m).
              const Eigen::Vector3d d =
                  base + Eigen::Vector3d(static_cast<double>(l & 7U), static_cast<double>((l >> 3) & 7U),
                                         static_cast<double>(l >> 6)) *
                             f.voxelSizeM;
              if (!(up.dot(d) > 0.0) || d.squaredNorm() > r2) {
                continue;
              }
              const Eigen::Vector3d local = out.ecefToFrame * d;
              if (!(local.z() > 0.0)) {
                continue;
              }
              const auto c = static_cast<std::size_t>(m_grid.cellOfFast(local));
              if (!deltas.empty() && std::isfinite(deltas[rank])) {
                byCell[c].push_back(deltas[rank]);
              } else {
                ++nominal[c][nominalSlot];
              }
            }
          }
        }
      }
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    const int low = nominal[c][0], high = nominal[c][1]; // not a structured binding: the lambda below uses it
    auto& values = byCell[c];
    out.voxels[c] = low + high + static_cast<int>(values.size());
    const int m = out.voxels[c];
    if (m == 0) {
      continue;
    }
    double median = 0.0;
    if (values.empty()) { // low copies of -1, then high copies of +1
      const auto at = [&](int i) { return i < low ? -1.0 : 1.0; };
      median = m % 2 ? at(m / 2) : 0.5 * (at(m / 2 - 1) + at(m / 2));
    } else {
      values.insert(values.end(), static_cast<std::size_t>(low), -1.0F);
      values.insert(values.end(), static_cast<std::size_t>(high), 1.0F);
      median = medianOf(values);
    }
    out.reduction[c] = m_grid.reduction(m, median);
  }
  return out;
}

std::shared_ptr<const SkyReduction> SkyMapModel::reductionAt(const Eigen::Vector3d& rx) const {
  const std::array<double, 3> key{rx.x(), rx.y(), rx.z()};
  {
    const std::lock_guard lock(m_mutex);
    if (!m_attached) {
      throw ProcessingError("signal model skymap needs the voxel map around the receiver (SignalModel::attachMap)");
    }
    if (const auto it = m_cache.find(key); it != m_cache.end()) {
      return it->second;
    }
  }
  auto made = std::make_shared<const SkyReduction>(computeReduction(rx));
  const std::lock_guard lock(m_mutex);
  if (m_cache.size() >= kCacheLimit) {
    m_cache.clear();
  }
  return m_cache.emplace(key, std::move(made)).first->second;
}

std::vector<SignalResult> SkyMapModel::evaluateSky(const Eigen::Vector3d& rx,
                                                   std::span<const Eigen::Vector3d> sats) const {
  const auto red = reductionAt(rx);
  std::vector<SignalResult> out;
  out.reserve(sats.size());
  for (const auto& s : sats) {
    const Eigen::Vector3d local = red->ecefToFrame * (s - rx).normalized();
    out.push_back(verdict(m_grid.received(directionOf(local), red->reduction)));
  }
  return out;
}

SignalModelKind skyMapKind() {
  return {"skymap",
          "the sky-map reduction of Dandurand et al. over the map voxels around the receiver, whole sky at once",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const ModelParams p("skymap", params,
                                {"sigma", "alpha", "beta", "gamma", "m_occ", "cell_el", "cell_az", "mask", "radius",
                                 "frame", "binary", "usable"});
            SkyMapModelParams v;
            SkyMapParams& s = v.sky;
            s.sigmaDeg = p.number("sigma", s.sigmaDeg, 0.0, true);
            s.alpha = p.number("alpha", s.alpha, -kInf, true);
            s.beta = p.number("beta", s.beta, -kInf, true);
            s.gamma = p.number("gamma", s.gamma, 0.0, false);
            const double mOcc = p.number("m_occ", s.mOcc, 0.0, false);
            if (mOcc != std::floor(mOcc) || mOcc > 1e9) {
              throw ConfigurationError("signal model skymap: m_occ: expected a whole number of voxels, got '" +
                                       p.text("m_occ") + "'");
            }
            s.mOcc = static_cast<int>(mOcc);
            s.cellElevationDeg = p.number("cell_el", s.cellElevationDeg, 0.0, true);
            s.cellAzimuthDeg = p.number("cell_az", s.cellAzimuthDeg, 0.0, true);
            s.maskDeg = p.number("mask", s.maskDeg, -90.0, false);
            v.radiusM = p.number("radius", v.radiusM, 0.0, true);
            v.usable = p.number("usable", v.usable, 0.0, true);
            v.alignToGround = p.choice("frame", "normal", "vertical", v.alignToGround);
            s.binary = p.choice("binary", "1", "0", s.binary);
            return std::make_unique<SkyMapModel>(v);
          }};
}

} // namespace gnssray
