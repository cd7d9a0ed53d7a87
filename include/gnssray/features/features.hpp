#pragma once
// Per-point geometry features of an unlabelled cloud (Dandurand et al., "Predicting GNSS
// satellite visibility from dense point clouds"; docs/classify.md):
//   1. a voxel filter keeps one point per cubic cell of d_box (the first point of the input that
//      falls in it; cells are aligned on multiples of d_box from the origin of the given frame);
//   2. for each kept point, its k nearest kept points (the point itself included, ties at equal
//      distance broken by the lower index) and their covariance (divided by k);
//   3. the point is an outlier, and gets no features, when its distance to the mean of those
//      neighbours exceeds d_nn;
//   4. eigenvalues l1 <= l2 <= l3 of the covariance, and
//        u = l1/l3, s = (l2/l3)(l2 - l1)/sqrt(l2^2 + l1^2), delta = u - s,
//        linearity (l3 - l2)/l3, planarity (l2 - l1)/l3, scattering l1/l3,
//        normal = eigenvector of l1 with n_z >= 0, verticality = 1 - |n_z|.
// Distances are single precision; the search (a NeighbourGrid per tile, knn.hpp, or nanoflann's
// kd-tree) is exact either way.
// Neighbours are searched tile by tile (square tiles in x, y, each with an overlap); a point whose
// k-th neighbour lies farther than the tile's gathered box reaches is searched again with a
// larger overlap, so the result equals an untiled search exactly (the same neighbour sets, the
// same arithmetic).
//
// Frame: any Cartesian frame in metres with z up (e.g. local ENU); all lengths below are metres
// in that frame.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace gnssray {

/// How computeFeatures finds the k nearest neighbours. Both are exact with the same distance and
/// tie rule (include/gnssray/features/knn.hpp), so they give identical features.
enum class NeighbourSearch {
  Grid,   ///< NeighbourGrid, a uniform 3-D grid per tile (the faster)
  KdTree, ///< nanoflann's kd-tree per tile (the earlier method, kept for comparison)
};

struct FeatureOptions {
  double voxelFilterM = 0.1;    ///< d_box: edge of the filter's cubic cells (m); 0 keeps every point
  int neighbours = 50;          ///< k_nn, the query point included (>= 3)
  double outlierOffsetM = 0.25; ///< d_nn: largest distance from a point to its neighbours' mean (m)
  double tileSizeM = 50.0;      ///< edge of the square x-y tiles (m); 0 searches the cloud as one tile
  double tileOverlapM = 2.0;    ///< first margin gathered around a tile (m), doubled where needed
  unsigned threads = 0;         ///< worker threads for the tiles; 0 = one per core
  NeighbourSearch search = NeighbourSearch::Grid; ///< neighbour search method (same results)
};

/// Features of one kept point. Eigenvalues in m^2; the ratios are dimensionless.
struct PointFeatures {
  float l1 = 0.0F;
  float l2 = 0.0F;
  float l3 = 0.0F;
  float u = 0.0F;
  float s = 0.0F;
  float delta = 0.0F;
  float linearity = 0.0F;
  float planarity = 0.0F;
  float scattering = 0.0F;
  float verticality = 0.0F;
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ(); ///< unit, n_z >= 0
  float offsetM = 0.0F;                              ///< distance from the point to the mean of its neighbours (m)
  bool shaped = false; ///< the neighbourhood has a spread (l3 > 0): the values above are defined
  bool valid = false;  ///< shaped and not an outlier (offsetM <= d_nn): the paper's kept points
};

struct FeatureCloud {
  std::vector<Eigen::Vector3d> points;       ///< the kept points (same frame as the input)
  std::vector<std::uint32_t> keptInput;      ///< for each kept point, its index in the input
  std::vector<std::uint32_t> representative; ///< for each input point, the kept point of its cell
  std::vector<PointFeatures> features;       ///< one per kept point
  std::size_t outliers = 0;                  ///< kept points over d_nn
  std::size_t tiles = 0;                     ///< tiles searched
  std::size_t researched = 0;                ///< points searched again with a larger overlap
};

/// Throws ConfigurationError for an option out of range, InputError naming the point index for a
/// non-finite coordinate, and InputError when fewer than k points remain after the filter.
FeatureCloud computeFeatures(std::span<const Eigen::Vector3d> points, const FeatureOptions& options = {});

/// The features of one neighbourhood: `neighbours` holds the k points (the query included),
/// `query` the point itself. d_nn is not applied (valid is true); used by computeFeatures.
PointFeatures neighbourhoodFeatures(const Eigen::Vector3d& query, std::span<const Eigen::Vector3d> neighbours);

} // namespace gnssray
