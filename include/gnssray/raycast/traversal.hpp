#pragma once
// Exact voxel traversal of a ray through a GridFrame (a 3-D DDA after Amanatides and Woo).
//
// Semantics, shared by every traversal in gnssray and by the tests' brute-force checker:
// - The ray is the segment {o + t d : 0 <= t <= maxRangeM}, d a unit ECEF vector, t in metres.
// - Voxel (i, j, k) is the closed box [i, i+1] x [j, j+1] x [k, k+1] in grid coordinates. It is
//   crossed when the segment's intersection with that closed box has positive length; touching
//   an edge or a corner (zero length) is not a crossing. The receiver's own voxel is the one
//   the segment enters at t = 0 (for an origin on a face, the voxel on the side the ray goes).
// - A ray lying exactly in a voxel face (a direction component of zero, the origin coordinate
//   on that axis an integer) runs along two closed boxes with positive length: both are
//   crossed, in ascending index order, with the same entry and exit parameters. Along an edge,
//   four. This is the only case where crossings overlap.
// - Every ray parameter comes from one formula, planeM(axis, n) = (n - o_axis) / d_axis (in
//   grid units, the inverse taken once), never from running sums, so ties are exact and the
//   same numbers come out of every traversal: when the ray leaves a voxel through an edge or a
//   corner (two or three planes at the same parameter), all those axes step at once and the
//   voxels only touched are skipped.
// - Direction components below 1e-13 of the unit vector are taken as zero (the ray moves by less
//   than 1e-13 m per metre), so no parameter overflows.

#include "gnssray/voxel/voxel_layer.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace gnssray {

inline constexpr double kInfiniteRange = std::numeric_limits<double>::infinity();

/// A ray in ECEF: from a receiver toward a satellite (or any target).
struct Ray {
  Eigen::Vector3d originEcef = Eigen::Vector3d::Zero();     ///< ECEF (m)
  Eigen::Vector3d directionEcef = Eigen::Vector3d::UnitZ(); ///< ECEF direction, any non-zero length
  double maxRangeM = kInfiniteRange;                        ///< segment length (m); infinity for a satellite
};

/// One voxel crossed by a ray: the segment is inside it for enterM <= t <= exitM (m from the origin).
struct VoxelCrossing {
  VoxelIndex voxel;
  double enterM = 0.0;
  double exitM = 0.0;
  double lengthM() const { return exitM - enterM; }
};

/// The parameter interval [lo, hi] of the segment inside a closed box; crossed when lo < hi.
struct RayInterval {
  double lo = 0.0;
  double hi = -1.0;
  bool crossed() const { return lo < hi; }
};

/// A ray set up once in a grid's integer space: origin in grid coordinates relative to the
/// anchor, unit direction, per-axis step and inverse.
class GridRay {
public:
  /// @param frame        the voxel grid
  /// @param originEcef   ECEF (m) of the receiver
  /// @param directionEcef ECEF direction (any non-zero length); throws ProcessingError when zero
  ///                     or not finite
  /// @param maxRangeM    segment length (m), > 0; infinity for a satellite
  GridRay(const GridFrame& frame, const Eigen::Vector3d& originEcef, const Eigen::Vector3d& directionEcef,
          double maxRangeM = kInfiniteRange);
  GridRay(const GridFrame& frame, const Ray& ray) : GridRay(frame, ray.originEcef, ray.directionEcef, ray.maxRangeM) {}

  /// Ray parameter (m) at which the ray meets the grid plane {axis = n}. Only for axes with
  /// step(axis) != 0.
  double planeM(int axis, std::int64_t n) const { return (static_cast<double>(n) - m_origin[axis]) * m_inverse[axis]; }
  /// 1 / (direction in grid units per metre) on an axis; 0 for an axis with step 0.
  double inverse(int axis) const { return m_inverse[axis]; }
  /// +1, -1, or 0 when the ray is parallel to the axis' planes.
  int step(int axis) const { return m_step[axis]; }
  /// Origin in continuous grid coordinates ((ecef - anchor) / voxel size).
  const Eigen::Vector3d& originGrid() const { return m_originGridVec; }
  /// Unit direction (ECEF axes) after snapping tiny components to zero.
  const Eigen::Vector3d& directionUnit() const { return m_dirUnit; }
  /// Direction in grid units per metre of ray parameter (directionUnit / voxel size).
  const Eigen::Vector3d& directionGrid() const { return m_dirGridVec; }
  double maxRangeM() const { return m_maxRange; }

  /// Intersection of the segment with the closed box of voxels box.min..box.max (inclusive
  /// indices), with the semantics above.
  RayInterval clip(const IndexBox& box) const;
  /// Intersection of the segment with one voxel's closed box.
  RayInterval clip(const VoxelIndex& v) const { return clip(IndexBox{v, v}); }

  /// Index on `axis` (step != 0) of the voxel the ray is in just after parameter t: the i with
  /// planeM(entry plane of i) <= t < planeM(exit plane of i).
  std::int32_t locate(int axis, double t) const {
    const double guess = std::floor(m_origin[axis] + t * m_dirGridVec[axis]);
    constexpr double kLimit = 2.0 * kMaxVoxelIndex;
    auto i = static_cast<std::int32_t>(guess < -kLimit ? -kLimit : guess > kLimit ? kLimit : guess);
    // The guess can be one off from rounding; the plane parameters decide.
    while (planeM(axis, exitPlane(axis, i)) <= t) {
      i += m_step[axis];
    }
    while (planeM(axis, entryPlane(axis, i)) > t) {
      i -= m_step[axis];
    }
    return i;
  }

  /// First and last planes crossed by a voxel on `axis`: the entry plane of voxel i is i for a
  /// positive step and i + 1 for a negative one; the exit plane the other.
  std::int64_t entryPlane(int axis, std::int32_t i) const { return m_step[axis] > 0 ? i : std::int64_t{i} + 1; }
  std::int64_t exitPlane(int axis, std::int32_t i) const { return m_step[axis] > 0 ? std::int64_t{i} + 1 : i; }

private:
  std::array<double, 3> m_origin{};
  std::array<double, 3> m_inverse{};
  std::array<int, 3> m_step{};
  Eigen::Vector3d m_originGridVec;
  Eigen::Vector3d m_dirUnit;
  Eigen::Vector3d m_dirGridVec;
  double m_maxRange = kInfiniteRange;
};

/// Walks every voxel of a clip box crossed by a ray, in order of entry (ties of a face-lying ray
/// in ascending index order). No allocation; one step per call.
class VoxelWalker {
public:
  /// @param ray   the ray (must outlive the walker)
  /// @param clip  inclusive index box; only voxels inside it are reported (for a map, the union
  ///              of its layers' bounds: outside them every voxel is empty)
  VoxelWalker(const GridRay& ray, const IndexBox& clip);
  /// The next crossing; false when the ray has left the clip box or reached maxRangeM.
  bool next(VoxelCrossing& out);

private:
  const GridRay* m_ray;
  std::array<std::int32_t, 3> m_v{};
  std::array<double, 3> m_next{};
  std::array<int, 3> m_laneAxis{}; ///< axes with two lanes (face-lying rays)
  int m_laneAxes = 0;
  int m_lane = 0;
  double m_t = 0.0;
  double m_tEnd = 0.0;
  double m_cellExit = 0.0;
  bool m_done = true;
};

/// Every voxel of `clip` crossed by `ray`, in order.
std::vector<VoxelCrossing> voxelsCrossed(const GridFrame& frame, const IndexBox& clip, const Ray& ray);

} // namespace gnssray
