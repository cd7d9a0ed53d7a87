#pragma once
// Test orbits with exact answers: satellites fixed in inertial space (their ECEF position turns
// with the Earth, velocity -omega z x r) or fixed in ECEF. Coverage one day from t = 0.
#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <algorithm>
#include <map>

namespace gnssray::test {

class AnalyticEphemeris : public Ephemeris {
public:
  std::map<SatId, Eigen::Vector3d> inertial; ///< position in the ECEF frame of t = 0
  std::map<SatId, Eigen::Vector3d> fixed;    ///< constant ECEF position

  std::vector<SatId> satellites() const override {
    std::vector<SatId> out;
    for (const auto& [id, p] : inertial)
      out.push_back(id);
    for (const auto& [id, p] : fixed)
      out.push_back(id);
    std::sort(out.begin(), out.end());
    return out;
  }
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override {
    if (!coverage().contains(t)) throw ProcessingError("outside the analytic coverage");
    SatState s;
    if (auto it = inertial.find(sat); it != inertial.end()) {
      s.positionM = rotateEarthFrame(it->second, kEarthRotationRate * t.seconds());
      s.velocityMps = velocityInRotatingFrame(s.positionM, Eigen::Vector3d::Zero(), kEarthRotationRate);
      return s;
    }
    if (auto it = fixed.find(sat); it != fixed.end()) {
      s.positionM = it->second;
      return s;
    }
    return std::nullopt;
  }
  TimeSpan coverage() const override { return {GpsTime::fromSeconds(0.0), GpsTime::fromSeconds(86400.0)}; }
  /// Model orbits: marked approximate, as nominal constellations are.
  OrbitProvenance provenance(GpsTime, GpsTime) const override { return {{{OrbitClass::Nominal}}}; }
  std::string description() const override { return "analytic test orbits"; }
};

} // namespace gnssray::test
