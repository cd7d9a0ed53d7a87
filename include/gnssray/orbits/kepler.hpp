#pragma once
// Two-body (Keplerian) elliptic orbits: elements from a position and velocity, and propagation.
// The SP3 store uses one as a reference trajectory so that its polynomial interpolation only has
// to follow the small, smooth departure from it (see sp3_ephemeris.hpp).

#include <Eigen/Core>

#include <optional>

namespace gnssray {

/// WGS84 gravitational constant GM of the Earth (m^3/s^2).
inline constexpr double kEarthGm = 3.986004418e14;

/// An elliptic two-body orbit in an inertial frame.
struct KeplerOrbit {
  double semiMajorAxisM = 0.0;
  double eccentricity = 0.0; ///< [0, 1)
  double meanMotionRadPerS = 0.0;
  double meanAnomalyRad = 0.0;                  ///< at the reference instant (dt = 0)
  Eigen::Vector3d p = Eigen::Vector3d::UnitX(); ///< unit vector towards perigee
  Eigen::Vector3d q = Eigen::Vector3d::UnitY(); ///< unit vector 90 deg ahead of p in the orbit plane

  /// The orbit through position `r` (m) with velocity `v` (m/s), both in one inertial frame,
  /// at the reference instant. nullopt unless the orbit is elliptic with eccentricity below
  /// `maxEccentricity` (parabolic, hyperbolic or degenerate states have no such orbit).
  static std::optional<KeplerOrbit> fromState(const Eigen::Vector3d& r, const Eigen::Vector3d& v, double gm = kEarthGm,
                                              double maxEccentricity = 0.9);

  /// Position (m) and velocity (m/s) `dtS` seconds after the reference instant.
  void propagate(double dtS, Eigen::Vector3d& positionM, Eigen::Vector3d& velocityMps) const;
};

} // namespace gnssray
