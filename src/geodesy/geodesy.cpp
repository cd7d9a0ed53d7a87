#include "gnssray/geodesy/geodesy.hpp"

#include "gnssray/core/angles.hpp"

#include <GeographicLib/Geocentric.hpp>

#include <cmath>

namespace gnssray {

namespace {
const GeographicLib::Geocentric& wgs84() { return GeographicLib::Geocentric::WGS84(); }
} // namespace

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  Eigen::Vector3d out;
  wgs84().Forward(g.latDeg, g.lonDeg, g.heightM, out.x(), out.y(), out.z());
  return out;
}

Geodetic ecefToGeodetic(const Eigen::Vector3d& ecef) {
  Geodetic g;
  wgs84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.latDeg, g.lonDeg, g.heightM);
  return g;
}

EnuFrame::EnuFrame(const Geodetic& origin) : m_origin(origin), m_originEcef(geodeticToEcef(origin)) {
  const double lat = origin.latDeg * kRadPerDeg;
  const double lon = origin.lonDeg * kRadPerDeg;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  m_rot << -so, co, 0.0,      //
      -sl * co, -sl * so, cl, //
      cl * co, cl * so, sl;
}

LookAngles lookAngles(const EnuFrame& receiver, const Eigen::Vector3d& targetEcef) {
  const Eigen::Vector3d enu = receiver.toEnu(targetEcef);
  LookAngles out;
  out.rangeM = enu.norm();
  const double horiz = std::hypot(enu.x(), enu.y());
  out.elevationDeg = std::atan2(enu.z(), horiz) / kRadPerDeg;
  double az = std::atan2(enu.x(), enu.y()) / kRadPerDeg;
  if (az < 0.0) {
    az += 360.0;
  }
  if (az >= 360.0) {
    az -= 360.0;
  }
  out.azimuthDeg = az;
  return out;
}

Eigen::Vector3d enuUnitVector(double azimuthDeg, double elevationDeg) {
  const double az = azimuthDeg * kRadPerDeg;
  const double el = elevationDeg * kRadPerDeg;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

Eigen::Vector3d rotateEarthFrame(const Eigen::Vector3d& ecef, double angleRad) {
  const double c = std::cos(angleRad), s = std::sin(angleRad);
  return {c * ecef.x() + s * ecef.y(), -s * ecef.x() + c * ecef.y(), ecef.z()};
}

} // namespace gnssray
