#pragma once
// Internal to the nav module, for its tests: the regularity certificate with which computeDop
// (src/nav/dop.cpp) skips the eigen solver of its singularity test.

#include <Eigen/Core>

namespace gnssray::detail {

/// True only when the eigen solver's test in computeDop would pass for the normal matrix `n`
/// (lower triangle read, at most 8 x 8): its smallest eigenvalue exceeds
/// (singularTolerance + 1e-8) times its trace, proven by a Cholesky factorisation of
/// n - shift I that completes (proof in dop.cpp). False means "not proven", not "singular".
bool normalMatrixCertified(const Eigen::Ref<const Eigen::MatrixXd>& n, double singularTolerance);

} // namespace gnssray::detail
