#include "gnssray/nav/sky.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace gnssray {

void validateSystems(const std::string& systems) {
  if (systems.empty()) {
    throw ConfigurationError("empty system list, expected letters of " + std::string(kKnownSystems));
  }
  for (char c : systems) {
    if (kKnownSystems.find(c) == std::string_view::npos) {
      throw ConfigurationError(std::string("unknown GNSS system letter '") + c + "', expected letters of " +
                               std::string(kKnownSystems) +
                               " (G GPS, R GLONASS, E Galileo, C BeiDou, J QZSS, I NavIC, S SBAS)");
    }
  }
}

std::vector<SatelliteView> visibleSatellites(const Ephemeris& eph, const Eigen::Vector3d& receiverEcef, GpsTime t,
                                             const SkyOptions& opts) {
  // A snapshot referenced at the receiver itself interpolates at the receiver's own
  // transmission instants, so nothing is approximated.
  std::vector<SatelliteView> out;
  SkySnapshot(eph, t, receiverEcef, opts).viewsFrom(receiverEcef, EnuFrame(ecefToGeodetic(receiverEcef)), out);
  return out;
}

SkySnapshot::SkySnapshot(const Ephemeris& eph, GpsTime t, const Eigen::Vector3d& referenceEcef, const SkyOptions& opts)
    : m_time(t), m_opts(opts) {
  requireCoverage(eph, t, t);
  const TimeSpan cov = eph.coverage();
  for (const SatId& sat : eph.satellites()) {
    if (opts.systems.find(sat.system) == std::string::npos) {
      continue;
    }
    const auto now = eph.state(sat, t);
    if (!now) {
      continue;
    }
    Entry e;
    e.sat = sat;
    e.atT = now->positionM;
    e.atTransmit = now->positionM;
    e.velocity = now->velocityMps;
    if (opts.lightTime) {
      double tau = (now->positionM - referenceEcef).norm() / kSpeedOfLight;
      bool ok = true;
      for (int iter = 0; iter < 3; ++iter) {
        const GpsTime tx = t - tau;
        if (!cov.contains(tx)) {
          throw ProcessingError("time " + formatIso8601Utc(t, 3) + " minus the signal travel time (" +
                                std::to_string(tau) + " s) is before the orbit coverage starting " +
                                formatIso8601Utc(cov.first, 3) + "; ask for a later time or use --no-light-time");
        }
        const auto s = eph.state(sat, tx);
        if (!s) {
          ok = false;
          break;
        }
        e.atTransmit = s->positionM;
        e.velocity = s->velocityMps;
        e.tauRef = tau;
        tau = (rotateEarthFrame(s->positionM, kEarthRotationRate * tau) - referenceEcef).norm() / kSpeedOfLight;
      }
      if (!ok) {
        continue;
      }
    }
    m_sats.push_back(e);
  }
}

void SkySnapshot::viewsFrom(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                            std::vector<SatelliteView>& out) const {
  out.clear();
  for (const Entry& e : m_sats) {
    SatelliteView v;
    v.sat = e.sat;
    v.ecefAtT = e.atT;
    v.apparentEcef = e.atT;
    if (m_opts.lightTime) {
      // Solve tau = |R(w tau) p(t - tau) - rx| / c with p linear about the reference
      // transmission instant t - tauRef.
      double tau = e.tauRef;
      for (int iter = 0; iter < 3; ++iter) {
        const Eigen::Vector3d p = e.atTransmit - e.velocity * (tau - e.tauRef);
        v.apparentEcef = rotateEarthFrame(p, kEarthRotationRate * tau);
        tau = (v.apparentEcef - receiverEcef).norm() / kSpeedOfLight;
      }
      const Eigen::Vector3d p = e.atTransmit - e.velocity * (tau - e.tauRef);
      v.apparentEcef = rotateEarthFrame(p, kEarthRotationRate * tau);
      v.lightTimeS = tau;
    }
    v.look = lookAngles(frame, v.apparentEcef);
    if (v.look.elevationDeg < m_opts.elevationMaskDeg) {
      continue;
    }
    out.push_back(v);
  }
}

} // namespace gnssray
