// computeDop's regularity certificate (src/nav/dop.cpp): the eigen solver is skipped only when
// a Cholesky factorisation proves its singularity test would pass, so every DOP keeps its bits.
// Checked against a transcription of computeDop as it was before the certificate (eigen solver
// always), on random, degenerate and near-singular geometry, and the certificate directly
// against the eigen solver's verdict on matrices whose conditioning straddles the threshold.
#include "gnssray/core/angles.hpp"
#include "gnssray/nav/dop.hpp"
#include "nav/dop_detail.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace gnssray;

namespace {

// computeDop before the certificate, statement for statement.
Dop formerComputeDop(std::span<const LineOfSight> sats, const DopOptions& opts) {
  Dop out;
  out.satellites = static_cast<int>(sats.size());
  std::string systems;
  for (const auto& s : sats) {
    if (systems.find(s.system) == std::string::npos) {
      systems += s.system;
    }
  }
  std::sort(systems.begin(), systems.end());
  out.clocks = static_cast<int>(systems.size());
  const int unknowns = 3 + out.clocks;
  if (out.satellites < unknowns || out.clocks == 0) {
    return out;
  }
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(out.satellites, unknowns);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(out.satellites);
  for (int r = 0; r < out.satellites; ++r) {
    const auto& s = sats[static_cast<std::size_t>(r)];
    const double az = s.azimuthDeg * kRadPerDeg, el = s.elevationDeg * kRadPerDeg;
    g(r, 0) = -std::cos(el) * std::sin(az);
    g(r, 1) = -std::cos(el) * std::cos(az);
    g(r, 2) = -std::sin(el);
    g(r, 3 + static_cast<int>(systems.find(s.system))) = 1.0;
    if (opts.elevationWeighting) {
      const double se = std::sin(el);
      w(r) = se > 0.0 ? 1.0 / (1.0 + 1.0 / (se * se)) : 0.0;
    }
  }
  const Eigen::MatrixXd n = g.transpose() * w.asDiagonal() * g;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
  const double maxEv = eig.eigenvalues().maxCoeff();
  const double minEv = eig.eigenvalues().minCoeff();
  if (!(maxEv > 0.0) || minEv <= opts.singularTolerance * maxEv) {
    return out;
  }
  const Eigen::MatrixXd h = n.inverse();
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
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field, doubles by their bits (NaN payloads included).
void expectSame(const Dop& a, const Dop& b, const std::string& what) {
  EXPECT_EQ(a.available, b.available) << what;
  EXPECT_EQ(a.satellites, b.satellites) << what;
  EXPECT_EQ(a.clocks, b.clocks) << what;
  for (auto [x, y, name] : {std::tuple{a.gdop, b.gdop, "gdop"},
                            {a.pdop, b.pdop, "pdop"},
                            {a.hdop, b.hdop, "hdop"},
                            {a.vdop, b.vdop, "vdop"},
                            {a.tdop, b.tdop, "tdop"},
                            {a.edop, b.edop, "edop"},
                            {a.ndop, b.ndop, "ndop"}}) {
    EXPECT_TRUE(sameBits(x, y)) << what << ": " << name << " " << x << " vs " << y;
  }
}

// The eigen solver's verdict on `n`, as computeDop applies it.
bool eigenTestPasses(const Eigen::MatrixXd& n, double tol) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
  const double maxEv = eig.eigenvalues().maxCoeff(), minEv = eig.eigenvalues().minCoeff();
  return maxEv > 0.0 && minEv > tol * maxEv;
}

} // namespace

TEST(DopCertificate, SameBitsAsTheFormerComputationOnRandomGeometry) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(-5.0, 90.0), unit(0.0, 1.0);
  const std::string letters = "GRECJIS";
  int available = 0, total = 0;
  // Mostly up to 24 satellites of 1-3 systems; every tenth sky 60-80 satellites (beyond 64
  // computeDop leaves its stack matrices for dynamic ones) of 1-6 systems (beyond 5, 8 unknowns).
  for (int trial = 0; trial < 20000; ++trial) {
    const bool big = trial % 10 == 0;
    const int count = big ? 60 + static_cast<int>(rng() % 21) : 1 + static_cast<int>(rng() % 24);
    const int systems = 1 + static_cast<int>(rng() % (big ? 6 : 3));
    std::vector<LineOfSight> sats;
    for (int k = 0; k < count; ++k) {
      sats.push_back({letters[rng() % static_cast<unsigned>(systems)], az(rng), el(rng)});
    }
    DopOptions o;
    o.elevationWeighting = trial % 3 == 0;
    expectSame(computeDop(sats, o), formerComputeDop(sats, o), "trial " + std::to_string(trial));
    available += formerComputeDop(sats, o).available;
    ++total;
  }
  // Both outcomes were exercised.
  EXPECT_GT(available, total / 4);
  EXPECT_LT(available, total);
}

TEST(DopCertificate, SameBitsOnDegenerateAndNearSingularGeometry) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(0.0, 90.0);
  int cases = 0, regular = 0, singular = 0;
  // (1) every satellite on one great circle through the receiver (a plane: one direction
  // unobservable), tilted at random and perturbed by 10^-p degrees (p from 0 to 8 in steps of
  // 1/8), so that the smallest relative eigenvalue runs from about 1e-2 down to rounding level,
  // across the 1e-10 threshold;
  // (2) repeated directions; (3) a lone satellite of a second system; (4) horizon-only skies.
  for (int trial = 0; trial < 1500; ++trial) {
    const double tilt = el(rng) * kRadPerDeg, turn = az(rng) * kRadPerDeg;
    const double jitter = std::pow(10.0, -static_cast<double>(trial % 64) / 8.0);
    std::vector<LineOfSight> sats;
    const int count = 5 + static_cast<int>(rng() % 10);
    for (int k = 0; k < count; ++k) {
      // A direction in the plane spanned by east and (north tilted up by `tilt`), turned about
      // the vertical by `turn`.
      const double a = az(rng) * kRadPerDeg;
      Eigen::Vector3d d(std::sin(a), std::cos(a) * std::cos(tilt), std::cos(a) * std::sin(tilt));
      d = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * d;
      if (d.z() < 0) {
        d = -d;
      }
      double azDeg = std::atan2(d.x(), d.y()) / kRadPerDeg,
             elDeg = std::asin(std::clamp(d.z(), -1.0, 1.0)) / kRadPerDeg;
      azDeg += jitter * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
      elDeg += jitter * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
      sats.push_back({k == 0 && trial % 5 == 0 ? 'R' : 'G', azDeg, elDeg});
    }
    if (trial % 7 == 0) {
      sats.push_back(sats.front());
      sats.push_back(sats.back());
    }
    if (trial % 11 == 0) {
      for (auto& s : sats) {
        s.elevationDeg = jitter * 1e-3 * static_cast<double>(rng() % 3);
      }
    }
    for (bool weighting : {false, true}) {
      DopOptions o;
      o.elevationWeighting = weighting;
      const Dop former = formerComputeDop(sats, o);
      expectSame(computeDop(sats, o), former, "near-singular trial " + std::to_string(trial));
      ++(former.available ? regular : singular);
      ++cases;
    }
  }
  std::printf("near-singular skies: %d with a DOP, %d singular\n", regular, singular);
  EXPECT_GT(regular, 500);
  EXPECT_GT(singular, 500);
  // Other tolerances too, including some the certificate declines (it then leaves the test to
  // the eigen solver).
  for (double tol : {0.0, 1e-14, 1e-6, 1e-3, 0.5, -1.0}) {
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<LineOfSight> sats;
      for (int k = 0; k < 6 + trial % 6; ++k) {
        sats.push_back({k % 3 == 0 ? 'R' : 'G', az(rng), el(rng) * (trial % 2 ? 1.0 : 1e-3)});
      }
      DopOptions o;
      o.singularTolerance = tol;
      expectSame(computeDop(sats, o), formerComputeDop(sats, o), "tolerance " + std::to_string(tol));
      ++cases;
    }
  }
  EXPECT_EQ(cases, 4200);
}

TEST(DopCertificate, NeverCertifiesWhatTheEigenSolverCallsSingular) {
  // Symmetric positive semidefinite matrices with a prescribed spectrum: Q diag(lambda) Q^T
  // with Q random orthogonal, smallest relative eigenvalue 10^-e for e from 0 to 16 in steps of
  // 1/4, so that some land a hair either side of the 1e-10 threshold and of the certificate's
  // own margin (1e-8). Certified must imply the solver's test passes; and far from the
  // threshold (relative eigenvalue >= 1e-7) the certificate must hold, or it would save nothing.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  int certified = 0, eigenPasses = 0, cases = 0;
  for (int k = 4; k <= 8; ++k) {
    for (int step = 0; step <= 64; ++step) {
      for (int rep = 0; rep < 20; ++rep) {
        Eigen::MatrixXd a(k, k);
        for (int i = 0; i < k; ++i) {
          for (int j = 0; j < k; ++j) {
            a(i, j) = normal(rng);
          }
        }
        const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ();
        Eigen::VectorXd lambda(k);
        for (int i = 0; i < k; ++i) {
          lambda(i) = 1.0 + 30.0 * std::abs(normal(rng));
        }
        const double scale = std::pow(10.0, (rng() % 9) - 4.0);
        lambda(0) = lambda.maxCoeff() * std::pow(10.0, -step / 4.0);
        const Eigen::MatrixXd n = scale * (q * lambda.asDiagonal() * q.transpose());
        const bool cert = detail::normalMatrixCertified(n, 1e-10);
        const bool pass = eigenTestPasses(n, 1e-10);
        if (cert) {
          EXPECT_TRUE(pass) << "k " << k << " step " << step;
        }
        if (step <= 24) { // relative eigenvalue >= 1e-6 of the largest, >= about 1e-7 of the trace
          EXPECT_TRUE(cert) << "k " << k << " step " << step;
        }
        certified += cert;
        eigenPasses += pass;
        ++cases;
      }
    }
  }
  EXPECT_GT(eigenPasses, certified); // the band between the threshold and the margin exists
  EXPECT_GT(certified, cases / 3);
  // Not a symmetric positive matrix, NaN, infinity, too large: never certified.
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(5, 5);
  bad(3, 3) = -1.0;
  EXPECT_FALSE(detail::normalMatrixCertified(bad, 1e-10));
  bad(3, 3) = std::nan("");
  EXPECT_FALSE(detail::normalMatrixCertified(bad, 1e-10));
  bad(3, 3) = 1.0;
  bad(4, 2) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(detail::normalMatrixCertified(bad, 1e-10));
  EXPECT_TRUE(detail::normalMatrixCertified(Eigen::MatrixXd::Identity(8, 8), 1e-10));
  EXPECT_FALSE(detail::normalMatrixCertified(Eigen::MatrixXd::Identity(9, 9), 1e-10));
  EXPECT_FALSE(detail::normalMatrixCertified(Eigen::MatrixXd::Zero(5, 5), 1e-10));
}
