#pragma once
// Exact k nearest neighbours over a fixed set of points, through a uniform 3-D grid of cells
// (docs/classify.md, "Speed"). Used by computeFeatures for its k = 50 search.
//
// Distances are the squared distances of the single-precision copies of the points, computed
// in single precision as ((qx - px)^2 + (qy - py)^2) + (qz - pz)^2, the same arithmetic as
// nanoflann's L2_Simple_Adaptor<float>. The k nearest of a query are the k smallest by
// (distance, id): at equal distance the lower id goes first, so the set and its order are
// defined by the points alone, whatever the search method.
//
// The search gathers the cells that overlap a cube about the query, keeps the points within a
// limit (grown towards the gathered cells' reach until k are kept), ranks them by counting, and
// accepts the k smallest when the k-th distance (with a 1e-4 relative and 1e-6 m margin for the
// rounding) is shorter than the distance from the query to the nearest side of the gathered
// cells that has more cells beyond it; otherwise it grows the cube. So the result is exact. On
// x86-64 with AVX-512 the distances, the keeping and the counting run 16 lanes wide with the
// same single-precision operations (no fused multiply-add), so the bits do not depend on it.
//
// Frame: any Cartesian frame in metres; lengths below are metres.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace gnssray {

struct Neighbour {
  std::uint32_t index; ///< the id given for the point
  float distSq;        ///< squared distance (m^2, single precision as above)
};

/// Per-thread work space of NeighbourGrid::nearest (reused between queries, no allocation per
/// query once grown).
struct NeighbourScratch {
  std::vector<float> all;       ///< distances of every gathered point
  std::vector<float> distances; ///< those kept, with their ids below
  std::vector<std::uint32_t> ids;
  std::vector<std::uint32_t> ranks;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  double radiusHint = 0.0; ///< half edge of the first cube tried (m); 0: the grid's own guess
};

class NeighbourGrid {
public:
  /// `xyz` the points, `ids` one id per point (unique; reported and used to break ties).
  /// `typicalK` sizes the cells (0.4 times the radius that holds typicalK points at the cloud's
  /// mean x-y density, coarsened to at most 2 x-y columns and 4 cells per point). Copies the points.
  NeighbourGrid(std::span<const std::array<float, 3>> xyz, std::span<const std::uint32_t> ids, std::size_t typicalK);

  std::size_t size() const { return ids_.size(); }
  /// Cell edges along x, y, z (m).
  const std::array<double, 3>& cellM() const { return cell_; }

  /// A key of the cell holding `p` whose order follows a Z-order (Morton) curve through the
  /// cells: queries sorted by it are searched near their predecessor (faster; same results).
  std::uint64_t localityKey(const std::array<float, 3>& p) const;

  /// The k nearest points of `query`, sorted by (distSq, index), into `out` (resized to k).
  /// Returns false, leaving `out` empty, when the grid holds fewer than k points.
  bool nearest(const std::array<float, 3>& query, std::size_t k, std::vector<Neighbour>& out,
               NeighbourScratch& scratch) const;

private:
  long cellIndex(double v, int dim) const;

  std::array<double, 3> origin_{};
  std::array<long, 3> dims_{1, 1, 1};
  std::array<double, 3> cell_{1.0, 1.0, 1.0};
  std::array<double, 3> inverseCell_{1.0, 1.0, 1.0};
  double firstRadius_ = 1.0;
  std::vector<std::uint32_t> start_; ///< per cell (x fastest, then y, then z), first point; one past the end last
  std::vector<float> x_, y_, z_;     ///< points sorted by cell
  std::vector<std::uint32_t> ids_;   ///< their ids, same order
};

/// Whether NeighbourGrid::nearest may use its AVX-512 code where the processor has it (the
/// default, true); false forces the portable code, for tests (both give identical results).
void setNeighbourSimd(bool enabled);

/// The k nearest of `query` by brute force, with the same distance and tie rule (for tests).
std::vector<Neighbour> bruteForceNearest(std::span<const std::array<float, 3>> xyz, std::span<const std::uint32_t> ids,
                                         const std::array<float, 3>& query, std::size_t k);

} // namespace gnssray
