#pragma once
// Internal to the nav module, for its tests and benchmark: the per-subset DOPs of the exact
// enumeration (src/nav/dop_distribution.cpp), so that every event of the fast path can be checked
// against a fresh computeDop, not only the summary statistics.

#include "gnssray/nav/dop_distribution.hpp"

#include <span>
#include <vector>

namespace gnssray::detail {

/// GDOP and HDOP of every subset of `translucent` (index = kept mask, bit i for translucent[i]),
/// as computeDopDistribution's exact enumeration computes them: rank-one updates of the inverse
/// normal matrix, computeDop where the subset is poorly conditioned; +infinity without a
/// solution. Every probability must be strictly inside (0, 1) and at most 20 satellites given.
struct SubsetDops {
  std::vector<double> gdop, hdop;
};
SubsetDops enumerateSubsetDops(std::span<const LineOfSight> certain, std::span<const TranslucentSatellite> translucent,
                               const DopOptions& opts = {});

} // namespace gnssray::detail
