#include "gnssray/nav/dop.hpp"

#include "gnssray/core/angles.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <string>

namespace gnssray {

Dop computeDop(std::span<const LineOfSight> sats, const DopOptions& opts) {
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
  // Singular or nearly singular geometry (all satellites in one plane through the receiver,
  // a system whose only satellite is absorbed by its clock, ...) has no meaningful DOP.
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

} // namespace gnssray
