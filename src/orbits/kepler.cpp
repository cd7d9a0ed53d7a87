#include "gnssray/orbits/kepler.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace gnssray {

namespace {
constexpr double kTwoPi = 6.28318530717958647692;
// Below this eccentricity the perigee direction is numerically meaningless; the orbit is
// treated as circular with p along r.
constexpr double kCircularEccentricity = 1e-11;
} // namespace

std::optional<KeplerOrbit> KeplerOrbit::fromState(const Eigen::Vector3d& r, const Eigen::Vector3d& v, double gm,
                                                  double maxEccentricity) {
  const double rn = r.norm();
  if (!(rn > 0.0) || !std::isfinite(rn) || !v.allFinite()) {
    return std::nullopt;
  }
  const Eigen::Vector3d h = r.cross(v);
  const double hn = h.norm();
  const double inverseA = 2.0 / rn - v.squaredNorm() / gm;
  if (!(hn > 0.0) || !(inverseA > 0.0)) {
    return std::nullopt; // rectilinear, parabolic or hyperbolic
  }
  KeplerOrbit k;
  k.semiMajorAxisM = 1.0 / inverseA;
  const Eigen::Vector3d eVec = v.cross(h) / gm - r / rn;
  k.eccentricity = eVec.norm();
  if (!(k.eccentricity < maxEccentricity)) {
    return std::nullopt;
  }
  k.meanMotionRadPerS = std::sqrt(gm * inverseA * inverseA * inverseA);
  const Eigen::Vector3d w = h / hn;
  double eccentricAnomaly = 0.0;
  if (k.eccentricity > kCircularEccentricity) {
    k.p = eVec / k.eccentricity;
    const double cosE = (1.0 - rn * inverseA) / k.eccentricity;
    const double sinE = r.dot(v) / (k.eccentricity * std::sqrt(gm * k.semiMajorAxisM));
    eccentricAnomaly = std::atan2(sinE, cosE);
  } else {
    k.eccentricity = 0.0;
    k.p = r / rn;
  }
  k.q = w.cross(k.p);
  k.meanAnomalyRad = eccentricAnomaly - k.eccentricity * std::sin(eccentricAnomaly);
  return k;
}

void KeplerOrbit::propagate(double dtS, Eigen::Vector3d& positionM, Eigen::Vector3d& velocityMps) const {
  const double m = std::remainder(meanAnomalyRad + meanMotionRadPerS * dtS, kTwoPi);
  const double e = eccentricity;
  // Newton on E - e sin E = M from a third-order start (error ~ e^3): two or three steps. The
  // last step is small enough (< 1e-8) to update sin E and cos E to first order instead of
  // evaluating them again (the neglected term is below 1e-16).
  const double sm = std::sin(m), cm = std::cos(m);
  double ea = m + e * sm * (1.0 + e * cm);
  double s = 0.0, c = 1.0;
  for (int i = 0; i < 20; ++i) {
    s = std::sin(ea);
    c = std::cos(ea);
    const double step = (ea - e * s - m) / (1.0 - e * c);
    ea -= step;
    if (std::abs(step) < 1e-8) {
      const double s1 = s - step * c;
      c += step * s;
      s = s1;
      break;
    }
  }
  const double root = std::sqrt(1.0 - e * e);
  const double a = semiMajorAxisM;
  positionM = a * (c - e) * p + a * root * s * q;
  const double rate = meanMotionRadPerS * a / (1.0 - e * c);
  velocityMps = rate * (-s * p + root * c * q);
}

} // namespace gnssray
