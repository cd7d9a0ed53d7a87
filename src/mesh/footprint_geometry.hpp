#pragma once
// Private: plane geometry of footprints in a local metric frame (east, north in metres): ring
// clean-up, validity (self-intersection, holes outside), point in polygon with holes, distance
// to the outline, and the quantile accumulators of the lidar heights.
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace gnssray {

using Ring2 = std::vector<Eigen::Vector2d>;

/// Signed area (m^2) of a ring, positive when counter-clockwise.
double signedArea(const Ring2& ring);

/// What is wrong with a polygon (outer ring, then holes) for an extrusion, or "" when nothing:
/// a ring of fewer than 3 distinct vertices or of zero area, a ring that crosses itself or another
/// ring (touching at a vertex included), a hole outside the outer ring.
std::string polygonProblem(const std::vector<Ring2>& rings);

/// A polygon set (several polygons with holes, as one footprint) prepared for point queries.
class PlanarFootprint {
public:
  explicit PlanarFootprint(std::vector<std::vector<Ring2>> polygons);
  /// Inside by the even-odd rule over every ring (holes are outside).
  bool contains(const Eigen::Vector2d& p) const;
  /// Distance (m) from p to the nearest edge of any ring.
  double distanceToOutline(const Eigen::Vector2d& p) const;
  const Eigen::Vector2d& boxMin() const { return m_min; }
  const Eigen::Vector2d& boxMax() const { return m_max; }
  /// The area-weighted centroid of the outer rings minus the holes.
  Eigen::Vector2d centroid() const;

private:
  std::vector<std::vector<Ring2>> m_polygons;
  Eigen::Vector2d m_min, m_max;
};

/// Heights gathered for a percentile, quantised to 1 mm and counted, so that the memory follows
/// the distinct values (at most a few thousand over a roof's few metres), not the points.
class HeightAccumulator {
public:
  static constexpr double kPerM = 1000.0; ///< quanta per metre
  void add(double heightM);
  std::uint64_t count() const { return m_count; }
  /// numpy's default (linear) percentile of the heights added, p in [0, 100] (m); NaN when empty.
  double percentile(double p);

private:
  void compact();
  std::vector<std::int32_t> m_pending;
  std::vector<std::pair<std::int32_t, std::uint32_t>> m_counts; ///< sorted (millimetres, count)
  std::uint64_t m_count = 0;
};

} // namespace gnssray
