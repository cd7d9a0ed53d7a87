#pragma once
// WGS84 geodesy in double precision: geodetic <-> ECEF, local ENU frames, and the look angles
// (azimuth, elevation, range) from a receiver to a target.

#include <Eigen/Core>

namespace gnssray {

/// Speed of light in vacuum (m/s), as used by GPS ICD-200.
inline constexpr double kSpeedOfLight = 299'792'458.0;
/// WGS84 Earth rotation rate (rad/s).
inline constexpr double kEarthRotationRate = 7.2921151467e-5;

/// A WGS84 geodetic position: latitude and longitude in degrees (north and east positive),
/// height in metres above the WGS84 ellipsoid (not above a geoid).
struct Geodetic {
  double latDeg = 0.0;
  double lonDeg = 0.0;
  double heightM = 0.0;
};

/// ECEF (WGS84, metres) of a geodetic position.
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/// Geodetic position of an ECEF point (metres); longitude in (-180, 180].
Geodetic ecefToGeodetic(const Eigen::Vector3d& ecef);

/// A local East-North-Up frame tangent to the WGS84 ellipsoid at an origin.
class EnuFrame {
public:
  EnuFrame() : EnuFrame(Geodetic{}) {}
  explicit EnuFrame(const Geodetic& origin);

  const Geodetic& originGeodetic() const { return m_origin; }
  /// The origin in ECEF (m).
  const Eigen::Vector3d& originEcef() const { return m_originEcef; }
  /// Rotation taking ECEF vectors to ENU vectors (rows: east, north, up unit vectors in ECEF).
  const Eigen::Matrix3d& ecefToEnuRotation() const { return m_rot; }

  /// ENU coordinates (m) of an ECEF point (m).
  Eigen::Vector3d toEnu(const Eigen::Vector3d& ecef) const { return m_rot * (ecef - m_originEcef); }
  /// ECEF point (m) of ENU coordinates (m).
  Eigen::Vector3d toEcef(const Eigen::Vector3d& enu) const { return m_originEcef + m_rot.transpose() * enu; }
  /// Rotates an ECEF direction into ENU (no translation).
  Eigen::Vector3d directionToEnu(const Eigen::Vector3d& ecefDir) const { return m_rot * ecefDir; }
  /// Rotates an ENU direction into ECEF (no translation).
  Eigen::Vector3d directionToEcef(const Eigen::Vector3d& enuDir) const { return m_rot.transpose() * enuDir; }

private:
  Geodetic m_origin;
  Eigen::Vector3d m_originEcef;
  Eigen::Matrix3d m_rot;
};

/// Direction from a receiver to a target, in the receiver's local ENU frame.
struct LookAngles {
  double azimuthDeg = 0.0;   ///< clockwise from true north, [0, 360)
  double elevationDeg = 0.0; ///< above the local horizontal (ellipsoid normal), [-90, 90]
  double rangeM = 0.0;       ///< straight-line distance (m)
};

/// Look angles of `targetEcef` (m) seen from a receiver with ENU frame `receiver`.
LookAngles lookAngles(const EnuFrame& receiver, const Eigen::Vector3d& targetEcef);

/// Unit ENU vector of an azimuth and elevation (degrees).
Eigen::Vector3d enuUnitVector(double azimuthDeg, double elevationDeg);

/// Rotates an ECEF vector about the z axis by `angleRad` (frame rotation, as the Earth turns
/// during signal travel: a position expressed in the frame of an earlier instant is brought to
/// the frame `angleRad / omega` seconds later with angle = omega * dt).
Eigen::Vector3d rotateEarthFrame(const Eigen::Vector3d& ecef, double angleRad);

/// ECEF velocity (m/s) of a point at `positionEcef` (m) whose velocity `velocityInertial` (m/s) is
/// expressed in a non-rotating frame aligned with ECEF at this instant: v - omega z x r, with the
/// frame's rotation rate `rateRadPerS` about z.
inline Eigen::Vector3d velocityInRotatingFrame(const Eigen::Vector3d& positionEcef,
                                               const Eigen::Vector3d& velocityInertial, double rateRadPerS) {
  return {velocityInertial.x() + rateRadPerS * positionEcef.y(), velocityInertial.y() - rateRadPerS * positionEcef.x(),
          velocityInertial.z()};
}

} // namespace gnssray
