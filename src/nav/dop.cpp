#include "gnssray/nav/dop.hpp"

#include "gnssray/core/angles.hpp"
#include "nav/dop_detail.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace gnssray {

// Why a completed Cholesky factorisation of A = fl(N - shift I) proves that the eigen solver's
// singularity test passes (so that skipping the solver changes nothing). N is the computed
// normal matrix (its lower triangle, as the solver reads it), k <= 8 its order, u = 2^-53.
//  - N is a sum of w r r^T with w >= 0, so its diagonal is >= 0 and tr(N) >= 0 bounds every
//    diagonal entry.
//  - Floating-point Cholesky that runs to completion gives R with R^T R = A + E,
//    |E| <= g |R^T| |R| elementwise, g = (k+1) u / (1 - (k+1) u) < 1.1e-15 (Higham, Accuracy
//    and Stability of Numerical Algorithms, thm 10.3). ||E||_2 <= g || |R| ||_F^2 = g tr(R^T R)
//    <= g tr(A) / (1 - g), and R^T R is positive semidefinite, so
//    lambda_min(A) >= -1.2e-15 tr(N).
//  - A differs from N - shift I by the rounding of its diagonal (<= u (tr(N) + shift)), so
//    lambda_min(N) >= shift - 1.4e-15 tr(N) - u shift.
//  - shift = (tol (1 + 1e-6) + 1e-8) tr_c with tr_c the computed trace (>= (1 - 8u) tr(N)),
//    so lambda_min(N) > (tol + 0.99e-8) tr(N): N is positive definite, lambda_max <= tr(N).
//  - Eigen's SelfAdjointEigenSolver (Householder tridiagonalisation, implicit symmetric QR;
//    scaling by the largest entry) is backward stable: each computed eigenvalue is within
//    c u ||N||_2 of the exact one with c a small multiple of k^2; 1e-9 ||N||_2 allows c up to
//    4.5e6. Then computed min >= (tol + 0.89e-8) tr(N) > tol (1 + 1e-9) tr(N) >= tol times
//    computed max, and computed max > 0: the test `max > 0 && min > tol max` passes.
// NaN or infinite entries fail a comparison and fall back to the solver, as does a tolerance
// outside [0, 1e-2] (the margins above assume it).
bool detail::normalMatrixCertified(const Eigen::Ref<const Eigen::MatrixXd>& n, double tol) {
  constexpr int kMax = 8;
  const auto k = static_cast<int>(n.rows());
  if (k > kMax || k != n.cols() || !(tol >= 0.0 && tol <= 1e-2)) {
    return false;
  }
  double trace = 0.0;
  for (int i = 0; i < k; ++i) {
    trace += n(i, i);
  }
  if (!(trace > 0.0 && trace < 1e300)) {
    return false;
  }
  const double shift = (tol * (1.0 + 1e-6) + 1e-8) * trace;
  double l[kMax][kMax] = {}; // the factor, lower triangle, row by row
  for (int j = 0; j < k; ++j) {
    double d = n(j, j) - shift;
    for (int m = 0; m < j; ++m) {
      d -= l[j][m] * l[j][m];
    }
    if (!(d > 0.0)) {
      return false;
    }
    const double pivot = std::sqrt(d);
    l[j][j] = pivot;
    for (int i = j + 1; i < k; ++i) {
      double s = n(i, j);
      for (int m = 0; m < j; ++m) {
        s -= l[i][m] * l[j][m];
      }
      l[i][j] = s / pivot;
    }
  }
  // (Every pivot positive and finite: a NaN or infinity on the way fails `d > 0` or makes a
  // later pivot NaN.)
  for (int i = 0; i < k; ++i) {
    if (!(l[i][i] < 1e300)) {
      return false;
    }
  }
  return true;
}

namespace {

// computeDop with the matrices of type G (satellites x unknowns), W (weights) and N (unknowns x
// unknowns). Instantiated with Eigen's dynamic matrices and with stack ones of bounded size
// (at most 64 satellites and 8 unknowns, no allocation). The bounded ones run the very same
// code: the product picks the coefficient-based or the blocked kernel at run time from the
// sizes as for dynamic matrices (both are "large" at compile time), the LU of Inverse is
// partial_lu_impl of a dynamic size either way, and its triangular solves make a single block
// of the whole matrix (kc = the order, or 8 >= the order) either way; so the bits are equal,
// which dop_certificate_test checks against the former dynamic computation.
template <typename G, typename W, typename N>
void fillDop(std::span<const LineOfSight> sats, std::span<const char> systems, const DopOptions& opts, Dop& out) {
  const int unknowns = 3 + out.clocks;
  G g = G::Zero(out.satellites, unknowns);
  W w = W::Ones(out.satellites);
  for (int r = 0; r < out.satellites; ++r) {
    const auto& s = sats[static_cast<std::size_t>(r)];
    const double az = s.azimuthDeg * kRadPerDeg, el = s.elevationDeg * kRadPerDeg;
    g(r, 0) = -std::cos(el) * std::sin(az);
    g(r, 1) = -std::cos(el) * std::cos(az);
    g(r, 2) = -std::sin(el);
    g(r, 3 + static_cast<int>(std::find(systems.begin(), systems.end(), s.system) - systems.begin())) = 1.0;
    if (opts.elevationWeighting) {
      const double se = std::sin(el);
      w(r) = se > 0.0 ? 1.0 / (1.0 + 1.0 / (se * se)) : 0.0;
    }
  }
  const N n = g.transpose() * w.asDiagonal() * g;
  // Singular or nearly singular geometry (all satellites in one plane through the receiver,
  // a system whose only satellite is absorbed by its clock, ...) has no meaningful DOP. The
  // eigen solver decides, unless the cheap certificate proves its test would pass.
  if (!detail::normalMatrixCertified(n, opts.singularTolerance)) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
    const double maxEv = eig.eigenvalues().maxCoeff();
    const double minEv = eig.eigenvalues().minCoeff();
    if (!(maxEv > 0.0) || minEv <= opts.singularTolerance * maxEv) {
      return;
    }
  }
  const N h = n.inverse();
  out.edop = std::sqrt(h(0, 0));
  out.ndop = std::sqrt(h(1, 1));
  out.vdop = std::sqrt(h(2, 2));
  out.hdop = std::sqrt(h(0, 0) + h(1, 1));
  out.pdop = std::sqrt(h(0, 0) + h(1, 1) + h(2, 2));
  double clockVar = 0.0;
  for (int c = 3; c < unknowns; ++c) {
    clockVar += h(c, c);
  }
  out.tdop = std::sqrt(clockVar);
  out.gdop = std::sqrt(h.trace());
  out.available = true;
}

} // namespace

Dop computeDop(std::span<const LineOfSight> sats, const DopOptions& opts) {
  Dop out;
  out.satellites = static_cast<int>(sats.size());
  // The distinct system letters, sorted: each one's clock column is 3 + its rank.
  std::array<char, 256> systems{};
  std::size_t count = 0;
  for (const auto& s : sats) {
    if (std::find(systems.begin(), systems.begin() + count, s.system) == systems.begin() + count) {
      systems[count++] = s.system;
    }
  }
  std::sort(systems.begin(), systems.begin() + count);
  out.clocks = static_cast<int>(count);
  const int unknowns = 3 + out.clocks;
  if (out.satellites < unknowns || out.clocks == 0) {
    return out;
  }
  const std::span<const char> letters(systems.data(), count);
  constexpr int kMaxSats = 64, kMaxUnknowns = 8;
  if (out.satellites <= kMaxSats && unknowns <= kMaxUnknowns) {
    using G = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxSats, kMaxUnknowns>;
    using W = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxSats, 1>;
    using N = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxUnknowns, kMaxUnknowns>;
    fillDop<G, W, N>(sats, letters, opts, out);
  } else {
    fillDop<Eigen::MatrixXd, Eigen::VectorXd, Eigen::MatrixXd>(sats, letters, opts, out);
  }
  return out;
}

// Why computeDopShared is within kSharedDopRelative of computeDop. Let N_e be the normal matrix
// computeDop forms from its rows (the unit vectors of the angles, clock ones) and N_f the one
// formed here, each in exact arithmetic; H = N^-1; a DOP is the square root of a sum of diagonal
// entries of H.
//  - Directions: each unit vector moves by at most eps = directionErrorRad, so a row term
//    w g g^T (|g| = sqrt 2 with its clock 1) moves by at most w (2 sqrt2 eps + eps^2) + 2 |dw|,
//    with dw = 0 unweighted and, weighted (w = s^2 / (1 + s^2), s = sin el, |dw/ds| <= 0.65),
//    |dw| <= 0.65 eps + 1e-15 (both paths' roundings of w). Summed: eta_dir >= |N_f - N_e|_2.
//  - Rounding, as backward errors: forming N (both paths, n terms per entry, k unknowns):
//    2 k gamma_n tr(N); here, the Cholesky factor L and y = L^-1 e_i by substitution give
//    |y|^2 = [((L + dL)(L + dL)^T)^-1]_ii with |dL| <= gamma_k |L| and L L^T = N + E,
//    |E| <= gamma_(k+1) |L||L^T| (Higham, Accuracy and Stability of Numerical Algorithms, thm
//    10.3 and 8.5), and || |L||L^T| ||_2 <= ||L||_F^2 = tr(N): 4 gamma_(k+1) tr(N) in all;
//    computeDop's inverse solves each column by partial-pivoting LU, column-wise backward
//    stable with |dN| <= gamma_3k |L||U| (thm 9.4), || |L||U| || <= 2^(k-1) k tr(N) with the
//    growth bound of partial pivoting. eta_round is their sum.
//  - With eta = eta_dir + eta_round and lambda <= lambda_min(N_f), eta <= lambda / 2: for a
//    perturbation D of norm <= eta, |[(N + D)^-1]_ii - H_ii| <= |H e_i| eta |(N + D)^-1 e_i|
//    <= 2 (eta / lambda) sqrt(H_ii [(N + D)^-1]_ii) (|H e_i|^2 <= H_ii / lambda_min), i.e. a
//    relative change of at most 2.01 eta / lambda of each diagonal entry, hence of each sum of
//    them, and half of that of its square root; the sums and square roots add (k + 2) u.
// So the DOPs are within 1.01 eta / lambda + (k + 2) u relative when lambda_min(N_f) >= lambda:
// that is proven by a Cholesky factorisation of fl(N - shift I) that completes, as for
// normalMatrixCertified (its proof above: lambda_min(N) >= shift - 1.4e-15 tr(N) - u shift),
// with lambda chosen so that the bound is kSharedDopRelative and at least
// 2 (tol + 1e-8) tr(N) (so that computeDop's singularity test passes on N_e too).
std::optional<Dop> computeDopShared(std::span<const UnitLineOfSight> sats, double directionErrorRad,
                                    const DopOptions& opts) {
  constexpr int kMax = 8;
  constexpr double u = 1.12e-16; // 2^-53, rounded up
  const auto gamma = [](double m) { return m * u / (1.0 - m * u); };
  Dop out;
  out.satellites = static_cast<int>(sats.size());
  std::array<char, kMax> systems{};
  int clocks = 0;
  for (const auto& s : sats) {
    if (std::find(systems.begin(), systems.begin() + clocks, s.system) == systems.begin() + clocks) {
      if (clocks == kMax - 3) {
        return std::nullopt;
      }
      systems[static_cast<std::size_t>(clocks++)] = s.system;
    }
  }
  for (int i = 1; i < clocks; ++i) { // (insertion sort: std::sort trips -Warray-bounds on 5 letters)
    for (int j = i; j > 0 && systems[static_cast<std::size_t>(j)] < systems[static_cast<std::size_t>(j - 1)]; --j) {
      std::swap(systems[static_cast<std::size_t>(j)], systems[static_cast<std::size_t>(j - 1)]);
    }
  }
  out.clocks = clocks;
  const int k = 3 + clocks;
  if (out.satellites < k || clocks == 0) {
    return out;
  }
  const double tol = opts.singularTolerance;
  if (!(tol >= 0.0 && tol <= 1e-2) || !(directionErrorRad >= 0.0 && directionErrorRad < 1e-6)) {
    return std::nullopt;
  }
  const double eps = directionErrorRad;
  double n[kMax][kMax] = {}; // lower triangle
  double etaDir = 0.0;
  for (const auto& s : sats) {
    const double g0 = -s.unitEnu.x(), g1 = -s.unitEnu.y(), g2 = -s.unitEnu.z();
    const int c =
        3 + static_cast<int>(std::find(systems.begin(), systems.begin() + clocks, s.system) - systems.begin());
    double w = 1.0;
    if (opts.elevationWeighting) {
      const double se = s.unitEnu.z();
      w = se > 0.0 ? 1.0 / (1.0 + 1.0 / (se * se)) : 0.0;
      etaDir += 2.0 * (0.65 * eps + 1e-15);
    }
    etaDir += w * (2.0 * std::numbers::sqrt2 * eps + eps * eps);
    const double wg[3] = {w * g0, w * g1, w * g2};
    const double g[3] = {g0, g1, g2};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j <= i; ++j) {
        n[i][j] += wg[i] * g[j];
      }
      n[c][i] += wg[i];
    }
    n[c][c] += w;
  }
  double trace = 0.0;
  for (int i = 0; i < k; ++i) {
    trace += n[i][i];
  }
  if (!(trace > 0.0 && trace < 1e300)) {
    return std::nullopt;
  }
  const double nSat = static_cast<double>(sats.size());
  const double etaRound =
      (2.0 * k * gamma(nSat) + 4.0 * gamma(k + 1) + std::ldexp(1.0, k - 1) * k * gamma(3.0 * k)) * trace;
  const double slack = kSharedDopRelative - (k + 2) * u;
  const double lambda = std::max(1.01 * (etaDir + etaRound) / slack, 2.0 * (tol + 1e-8) * trace);
  // lambda_min(N) >= shift - 1.4e-15 tr - u shift >= lambda (normalMatrixCertified's proof).
  const double shift = (lambda + 1.5e-15 * trace) * (1.0 + 2.0 * u);
  double l[kMax][kMax] = {};
  for (const double sh : {shift, 0.0}) { // the certificate, then the factor used
    for (int j = 0; j < k; ++j) {
      double d = n[j][j] - sh;
      for (int m = 0; m < j; ++m) {
        d -= l[j][m] * l[j][m];
      }
      if (!(d > 0.0 && d < 1e300)) {
        return std::nullopt;
      }
      l[j][j] = std::sqrt(d);
      for (int i = j + 1; i < k; ++i) {
        double t = n[i][j];
        for (int m = 0; m < j; ++m) {
          t -= l[i][m] * l[j][m];
        }
        l[i][j] = t / l[j][j];
      }
    }
  }
  // H_ii = |L^-1 e_i|^2, by forward substitution from row i.
  double h[kMax];
  for (int i = 0; i < k; ++i) {
    double y[kMax] = {};
    y[i] = 1.0 / l[i][i];
    double sum = y[i] * y[i];
    for (int r = i + 1; r < k; ++r) {
      double t = 0.0;
      for (int m = i; m < r; ++m) {
        t -= l[r][m] * y[m];
      }
      y[r] = t / l[r][r];
      sum += y[r] * y[r];
    }
    h[i] = sum;
  }
  out.edop = std::sqrt(h[0]);
  out.ndop = std::sqrt(h[1]);
  out.vdop = std::sqrt(h[2]);
  out.hdop = std::sqrt(h[0] + h[1]);
  out.pdop = std::sqrt(h[0] + h[1] + h[2]);
  double clockVar = 0.0, all = 0.0;
  for (int c = 0; c < k; ++c) {
    all += h[c];
    if (c >= 3) {
      clockVar += h[c];
    }
  }
  out.tdop = std::sqrt(clockVar);
  out.gdop = std::sqrt(all);
  out.available = true;
  return out;
}

} // namespace gnssray
