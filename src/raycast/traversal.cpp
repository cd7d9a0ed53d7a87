#include "gnssray/raycast/traversal.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>

namespace gnssray {

namespace {

// Components of the unit direction below this are zero: the ray drifts by less than 1e-13 m per
// metre off the axis plane, and planeM() stays far from overflow (|t| < 1e13 * 2^21 voxels).
constexpr double kSnap = 1e-13;

std::int32_t component(const VoxelIndex& v, int axis) { return axis == 0 ? v.i : axis == 1 ? v.j : v.k; }
std::int32_t& component(VoxelIndex& v, int axis) { return axis == 0 ? v.i : axis == 1 ? v.j : v.k; }

} // namespace

GridRay::GridRay(const GridFrame& frame, const Eigen::Vector3d& originEcef, const Eigen::Vector3d& directionEcef,
                 double maxRangeM)
    : m_maxRange(maxRangeM) {
  const double norm = directionEcef.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    throw ProcessingError("ray direction must be a finite non-zero vector");
  }
  if (!originEcef.allFinite()) {
    throw ProcessingError("ray origin must be finite");
  }
  if (!(maxRangeM >= 0.0)) {
    throw ProcessingError("ray range must be >= 0 m");
  }
  if (!(frame.voxelSizeM > 0.0)) {
    throw ProcessingError("grid voxel size must be > 0 m");
  }
  m_dirUnit = directionEcef / norm;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(m_dirUnit[a]) < kSnap) {
      m_dirUnit[a] = 0.0;
    }
  }
  m_originGridVec = frame.toGrid(originEcef);
  m_dirGridVec = m_dirUnit / frame.voxelSizeM;
  for (int a = 0; a < 3; ++a) {
    m_origin[a] = m_originGridVec[a];
    const double g = m_dirGridVec[a];
    m_step[a] = g > 0.0 ? 1 : g < 0.0 ? -1 : 0;
    m_inverse[a] = m_step[a] != 0 ? 1.0 / g : 0.0;
  }
}

RayInterval GridRay::clip(const IndexBox& box) const {
  RayInterval r{0.0, m_maxRange};
  if (box.empty()) {
    return {0.0, -1.0};
  }
  for (int a = 0; a < 3; ++a) {
    const std::int64_t lo = component(box.min, a);
    const std::int64_t hi = std::int64_t{component(box.max, a)} + 1;
    if (m_step[a] == 0) {
      // Parallel to this axis' planes: inside the closed slab for every t, or never.
      if (m_origin[a] < static_cast<double>(lo) || m_origin[a] > static_cast<double>(hi)) {
        return {0.0, -1.0};
      }
      continue;
    }
    double t0 = planeM(a, lo);
    double t1 = planeM(a, hi);
    if (m_step[a] < 0) {
      std::swap(t0, t1);
    }
    r.lo = std::max(r.lo, t0);
    r.hi = std::min(r.hi, t1);
  }
  return r;
}

VoxelWalker::VoxelWalker(const GridRay& ray, const IndexBox& clip) : m_ray(&ray) {
  const RayInterval iv = ray.clip(clip);
  if (!iv.crossed()) {
    return;
  }
  m_t = iv.lo;
  m_tEnd = iv.hi;
  for (int a = 0; a < 3; ++a) {
    if (ray.step(a) != 0) {
      m_v[a] = ray.locate(a, m_t);
      m_next[a] = ray.planeM(a, ray.exitPlane(a, m_v[a]));
      continue;
    }
    m_next[a] = kInfiniteRange;
    const double o = ray.originGrid()[a];
    const double f = std::floor(o);
    const auto fi = static_cast<std::int32_t>(f);
    if (f != o) {
      m_v[a] = fi;
      continue;
    }
    // In a face: the voxels on both sides, as far as the clip box holds them.
    const bool below = fi - 1 >= component(clip.min, a);
    const bool above = fi <= component(clip.max, a);
    m_v[a] = below ? fi - 1 : fi;
    if (below && above) {
      m_laneAxis[m_laneAxes++] = a;
    }
  }
  m_cellExit = std::min({m_next[0], m_next[1], m_next[2]});
  m_done = false;
}

bool VoxelWalker::next(VoxelCrossing& out) {
  if (m_done) {
    return false;
  }
  out.voxel = {m_v[0], m_v[1], m_v[2]};
  // The first lane axis is the most significant bit: lanes come out in ascending index order.
  for (int n = 0; n < m_laneAxes; ++n) {
    if ((m_lane >> (m_laneAxes - 1 - n)) & 1) {
      component(out.voxel, m_laneAxis[n]) += 1;
    }
  }
  out.enterM = m_t;
  out.exitM = std::min(m_cellExit, m_tEnd);
  if (++m_lane < (1 << m_laneAxes)) {
    return true;
  }
  m_lane = 0;
  if (m_cellExit >= m_tEnd) {
    m_done = true;
    return true;
  }
  for (int a = 0; a < 3; ++a) {
    if (m_next[a] == m_cellExit) {
      m_v[a] += m_ray->step(a);
      m_next[a] = m_ray->planeM(a, m_ray->exitPlane(a, m_v[a]));
    }
  }
  m_t = m_cellExit;
  m_cellExit = std::min({m_next[0], m_next[1], m_next[2]});
  return true;
}

std::vector<VoxelCrossing> voxelsCrossed(const GridFrame& frame, const IndexBox& clip, const Ray& ray) {
  const GridRay r(frame, ray);
  VoxelWalker w(r, clip);
  std::vector<VoxelCrossing> out;
  VoxelCrossing c;
  while (w.next(c)) {
    out.push_back(c);
  }
  return out;
}

} // namespace gnssray
