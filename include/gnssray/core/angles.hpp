#pragma once
// Degree/radian conversion factors, one definition for every module.

#include <numbers>

namespace gnssray {

/// Radians per degree (pi / 180): multiply an angle in degrees by it to get radians.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
/// Degrees per radian (180 / pi): multiply an angle in radians by it to get degrees.
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

} // namespace gnssray
