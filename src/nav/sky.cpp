#include "gnssray/nav/sky.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnssray {

namespace {

// Half-width of the band of sin(elevation) about sin(mask) in which the shared solve hands the
// mask decision to the exact solve (see "the mask decision" below): five orders above the
// direction bound, so the band holds one satellite in about 10^11.
constexpr double kSharedMaskMargin = 1e-12;
// The exact path's conversion of its ENU vector into degrees and back into a unit vector (DOP's
// rows): atan2, hypot, the division by and the multiplication by kRadPerDeg of angles up to
// 2 pi, the wrap by 360, sin and cos, each within an ulp or two: under 4e-15 rad together; and
// the shared solve's normalisation (norm and division: 4 u).
constexpr double kAngleRoundingRad = 4e-15 + 4.0 * 1.12e-16;
constexpr double kUnitRoundoff = 1.12e-16; // 2^-53, rounded up

} // namespace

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
        if (!eph.covers(tx)) { // (an SP3 store answers slightly beyond its first epoch: kEdgeMarginS)
          throw ProcessingError("time " + formatIso8601Utc(t, 3) + " minus the signal travel time (" +
                                std::to_string(tau) + " s) is before the orbit coverage starting " +
                                formatIso8601Utc(cov.first, 3) +
                                ": the signal would have left the satellite before the orbits begin; ask for a "
                                "later time or add the orbits of the time before");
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
    // Exactly the expression of solve()'s first step (tau = tauRef), so the same bits.
    const Eigen::Vector3d first = e.atTransmit - e.velocity * (e.tauRef - e.tauRef);
    e.firstApparent = rotateEarthFrame(first, kEarthRotationRate * e.tauRef);
    // d/dtau R(w tau) q(tau) = R(w tau) (w K q - v), q = atTransmit - v (tau - tauRef), K x = (y, -x, 0).
    const Eigen::Vector3d kq(e.atTransmit.y(), -e.atTransmit.x(), 0.0);
    e.apparentRate = rotateEarthFrame(kEarthRotationRate * kq - e.velocity, kEarthRotationRate * e.tauRef);
    m_sats.push_back(e);
  }
  // The culling's reference: each satellite solved exactly as viewsFrom solves it, from the
  // reference receiver in its own frame.
  const EnuFrame referenceFrame(ecefToGeodetic(referenceEcef));
  m_reference = referenceEcef;
  m_referenceUp = referenceFrame.ecefToEnuRotation().row(2).transpose();
  m_minRangeM = std::numeric_limits<double>::infinity();
  m_referenceElevationDeg.reserve(m_sats.size());
  for (const Entry& e : m_sats) {
    const SatelliteView v = solve(e, referenceEcef, referenceFrame);
    m_referenceElevationDeg.push_back(v.look.elevationDeg);
    m_minRangeM = std::min(m_minRangeM, v.look.rangeM);
    // |d/dtau R(w tau) (p - v (tau - tauRef))| <= w |p - v (tau - tauRef)| + |v|, with
    // |tau - tauRef| < 1 s for every receiver the bound serves.
    const double speed = e.velocity.norm();
    m_maxApparentRateMps = std::max(m_maxApparentRateMps, kEarthRotationRate * (e.atTransmit.norm() + speed) + speed);
    // |d2/dtau2 R(w tau) q(tau)| = |R (w^2 K^2 q - 2 w K v)| <= w^2 |q| + 2 w |v|, |q| <= |p| + |v| (1 s).
    m_maxApparentAccelMps2 =
        std::max(m_maxApparentAccelMps2, kEarthRotationRate * kEarthRotationRate * (e.atTransmit.norm() + speed) +
                                             2.0 * kEarthRotationRate * speed);
    m_maxPositionM = std::max(m_maxPositionM, std::max(e.atTransmit.norm(), e.atT.norm()) + speed);
  }
  const double sinMask = std::sin(opts.elevationMaskDeg * kRadPerDeg);
  m_sinMaskBelow = sinMask - kSharedMaskMargin;
  m_sinMaskAbove = sinMask + kSharedMaskMargin;
}

SatelliteView SkySnapshot::solve(const Entry& e, const Eigen::Vector3d& receiverEcef, const EnuFrame& frame) const {
  SatelliteView v;
  v.sat = e.sat;
  v.ecefAtT = e.atT;
  v.apparentEcef = e.atT;
  if (m_opts.lightTime) {
    // Solve tau = |R(w tau) p(t - tau) - rx| / c with p linear about the reference
    // transmission instant t - tauRef.
    // (The first of the three steps, from tau = tauRef, is the same for every receiver.)
    // Each step maps the light time of the previous one to an apparent position; when a step's
    // light time equals (bit for bit) the one the current position was computed from, that
    // step would compute the very same position, so it is kept (a rotation saved).
    v.apparentEcef = e.firstApparent;
    double from = e.tauRef; // the light time v.apparentEcef was computed from
    double tau = (v.apparentEcef - receiverEcef).norm() / kSpeedOfLight;
    for (int iter = 1; iter < 3; ++iter) {
      if (tau != from) {
        const Eigen::Vector3d p = e.atTransmit - e.velocity * (tau - e.tauRef);
        v.apparentEcef = rotateEarthFrame(p, kEarthRotationRate * tau);
        from = tau;
        tau = (v.apparentEcef - receiverEcef).norm() / kSpeedOfLight;
      }
    }
    if (tau != from) {
      const Eigen::Vector3d p = e.atTransmit - e.velocity * (tau - e.tauRef);
      v.apparentEcef = rotateEarthFrame(p, kEarthRotationRate * tau);
    }
    v.lightTimeS = tau;
  }
  v.look = lookAngles(frame, v.apparentEcef);
  return v;
}

// Why the culling is exact. Let o0, u0 be the reference receiver and its vertical (the up row
// of its ENU frame), s0 a satellite's apparent position solved for o0 and e0 = pi/2 -
// angle(u0, s0 - o0) its elevation there; let o, u be the origin and vertical of the receiver's
// frame, r the receiver (its light time) and s the apparent position solved for r. Angular
// distance on the unit sphere obeys the triangle inequality, so
//   angle(u, s - o) >= angle(u0, s0 - o0) - angle(u, u0) - angle(s - o, s0 - o0),
// i.e. the elevation e at the receiver is at most e0 + beta + alpha with:
//  - beta = angle(u, u0) = 2 asin(|u - u0| / 2) <= 1.0472 |u - u0| while |u - u0| <= 1 (asin(y)/y
//    grows on [0, 1/2] up to pi/3). This is the turn of the local vertical (about d / R_earth).
//  - alpha = angle(a + f, a) with a = s0 - o0, |a| >= R (the smallest range at the reference)
//    and f = (s - s0) - (o - o0): for x = |f| / R < 1, alpha <= asin(x) <= x / sqrt(1 - x^2)
//    <= x / (1 - x). This is the change of direction (about d / range).
//  - |s - s0|: s(tau) = R(w tau)(p - v (tau - tauRef)) moves at most W = w (|p| + |v|) + |v|
//    metres per second of tau (|tau - tauRef| < 1 s), and both light times are fixed points of
//    tau = |s(tau) - rx| / c, so |tau - tau0| <= (W |tau - tau0| + |r - o0|) / c, hence
//    |s - s0| <= W |r - o0| / (c - W) <= 2 W |r - o0| / c (W is about 6 km/s, far below c/2).
//    Three fixed-point steps leave each tau within (W/c)^3 of its starting error of the fixed
//    point (under 1e-15 s); 1 mm more covers that and the rounding. Without light time s = s0.
// So |f| <= |o - o0| + |s - s0|. The computed elevations differ from the exact angles by a few
// roundings (under 1e-13 rad: orthonormal rows to 1e-16, hypot, atan2), covered by 1e-9 rad.
// A satellite with e0 + bound < mask therefore has a computed elevation below the mask at the
// receiver and would be dropped after its solve: culling it changes nothing, bit for bit.
double SkySnapshot::elevationBoundDeg(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame) const {
  constexpr double kNoBound = std::numeric_limits<double>::infinity();
  const double toReceiver = (receiverEcef - m_reference).norm();
  const double toOrigin = (frame.originEcef() - m_reference).norm();
  const double chord = (frame.ecefToEnuRotation().row(2).transpose() - m_referenceUp).norm();
  // (Written so that NaN fails every test.)
  if (!(toReceiver <= 1e6 && toOrigin <= 1e6 && chord <= 1.0)) {
    return kNoBound;
  }
  const double shift = m_opts.lightTime ? 2.0 * m_maxApparentRateMps * toReceiver / kSpeedOfLight + 1e-3 : 0.0;
  const double x = (toOrigin + shift) / m_minRangeM;
  if (!(x < 0.5)) {
    return kNoBound;
  }
  const double alpha = x / (1.0 - x), beta = 1.0472 * chord;
  return (alpha + beta + 1e-9) / kRadPerDeg;
}

std::size_t SkySnapshot::viewsFrom(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                                   std::vector<SatelliteView>& out) const {
  out.clear();
  // Below this reference elevation (degrees) a satellite cannot reach the mask here.
  const double floorDeg = m_opts.elevationMaskDeg - elevationBoundDeg(receiverEcef, frame);
  std::size_t solved = 0;
  for (std::size_t n = 0; n < m_sats.size(); ++n) {
    if (m_referenceElevationDeg[n] < floorDeg) {
      continue;
    }
    ++solved;
    const SatelliteView v = solve(m_sats[n], receiverEcef, frame);
    if (!(v.look.elevationDeg < m_opts.elevationMaskDeg)) {
      out.push_back(v);
    }
  }
  return solved;
}

// Why a shared view's direction is within kSharedDirectionBoundRad of the exact one.
// Both paths solve on one apparent position s(tau) = R(w tau) (p - v (tau - tau0)), tau0 the
// reference's light time (tauRef), p and v the state at the reference transmission instant; the
// exact path iterates tau = |s(tau) - r|/c three times from tau0 and lands within (W/c)^3 of the
// fixed point tau* (under 1e-18 s). W = max |s'| (m_maxApparentRateMps), A = max |s''|
// (m_maxApparentAccelMps2, w^2 (|p| + |v|) + 2 w |v|), rho the smallest range (m_minRangeM),
// D = |r - r0| the receiver's distance from the reference.
//  1. tau* and tau0 are fixed points, for r and r0, of maps that contract by W/c, so
//     |tau* - tau0| <= D / (c - W) =: T.
//  2. The shared solve takes one Newton step on g(tau) = |s(tau) - r| - c tau from tau0, with
//     s(tau0) = firstApparent and s'(tau0) = apparentRate: tau1 = tau0 + g(tau0) / (c - u.s').
//     |g'| >= c - W and |g''| <= A + W^2/rho, so |tau1 - tau*| <= (A + W^2/rho) T^2 / (2 (c - W)).
//  3. Its position s(tau0) + s'(tau0) (tau1 - tau0) differs from s(tau1) by at most
//     A (tau1 - tau0)^2 / 2, and s(tau1) from s(tau*) by W |tau1 - tau*|: together the model
//     term e(D). Over the range it turns the direction by at most e / rho: 3e-17 rad at D = 10
//     km (T = 3.3e-5 s, e < 5e-10 m for GNSS orbits), growing as D^2.
//  4. Rounding. The exact path's apparent position (the linear motion, a rotation by a computed
//     sin and cos) carries about 5 u |p| per coordinate, the shared one's (firstApparent's
//     rotation, the first-order term, the sum) about 6 u |p| (u = 2^-53); each then subtracts
//     the receiver and rotates into the same ENU frame (3 u |p| more). Summed over both paths
//     and the three coordinates, under 40 u |p|max / rho rad. Then the exact path's angles and
//     their sines and cosines, and the shared solve's normalisation: kAngleRoundingRad.
// sharedApplies asks e(D) / rho + 40 u |p|max / rho + kAngleRoundingRad <= the bound (2e-14):
// for GNSS orbits (|p| <= 4.3e7 m, rho >= 1.9e7 m) the rounding takes 1.4e-14 of it and D may
// reach about 70 km. Without light time both paths use p at t: only the rounding remains.
// The mask decision: the shared solve's up component z approximates sin(e) of the elevation e
// of the exact path's ENU vector to within the bound, and the exact path's computed elevation
// is e to within 1e-15 rad; sin is 1-Lipschitz, so z >= sin(mask) + 1e-12 (kSharedMaskMargin,
// with sin(mask) itself within an ulp) proves the exact elevation above the mask and
// z < sin(mask) - 1e-12 below it. Between, the satellite is solved exactly and its computed
// elevation decides, as in viewsFrom: the count of satellites above the mask never differs.
bool SkySnapshot::sharedApplies(const Eigen::Vector3d& receiverEcef) const {
  const double d = (receiverEcef - m_reference).norm();
  if (!(d <= 1e6) || !(m_minRangeM > 0.0) || !std::isfinite(m_minRangeM)) {
    return false;
  }
  const double c = kSpeedOfLight, w = m_maxApparentRateMps, a = m_maxApparentAccelMps2;
  const double roundingRad = 40.0 * kUnitRoundoff * m_maxPositionM / m_minRangeM + kAngleRoundingRad;
  double modelM = 0.0;
  if (m_opts.lightTime) {
    const double t = d / (c - w) + 1e-15;
    const double newton = (a + w * w / m_minRangeM) * t * t / (2.0 * (c - w));
    modelM = a * (t + newton) * (t + newton) / 2.0 + w * newton;
  }
  return modelM / m_minRangeM + roundingRad <= kSharedDirectionBoundRad;
}

SatelliteView SkySnapshot::exactView(std::uint32_t entry, const Eigen::Vector3d& receiverEcef,
                                     const EnuFrame& frame) const {
  return solve(m_sats.at(entry), receiverEcef, frame);
}

std::size_t SkySnapshot::sharedViewsFrom(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                                         std::vector<SharedView>& out, std::size_t* exactSolves) const {
  out.clear();
  const bool shared = sharedApplies(receiverEcef);
  const double floorDeg = m_opts.elevationMaskDeg - elevationBoundDeg(receiverEcef, frame);
  std::size_t examined = 0;
  for (std::size_t n = 0; n < m_sats.size(); ++n) {
    if (m_referenceElevationDeg[n] < floorDeg) {
      continue;
    }
    ++examined;
    const Entry& e = m_sats[n];
    if (!shared) {
      if (exactSolves) {
        ++*exactSolves;
      }
      const SatelliteView v = solve(e, receiverEcef, frame);
      if (v.look.elevationDeg < m_opts.elevationMaskDeg) {
        continue;
      }
      const Eigen::Vector3d enu = frame.toEnu(v.apparentEcef);
      out.push_back({e.sat, static_cast<std::uint32_t>(n), v.apparentEcef, enu / enu.norm(), enu.norm()});
      continue;
    }
    Eigen::Vector3d s = e.atT;
    if (m_opts.lightTime) {
      // One Newton step on |s(tau) - r| = c tau from tauRef (proof above).
      const Eigen::Vector3d a = e.firstApparent - receiverEcef;
      const double rho = a.norm();
      const double dt = (rho - kSpeedOfLight * e.tauRef) / (kSpeedOfLight - a.dot(e.apparentRate) / rho);
      s = e.firstApparent + e.apparentRate * dt;
    }
    const Eigen::Vector3d enu = frame.toEnu(s);
    const double range = enu.norm();
    const Eigen::Vector3d unit = enu / range;
    if (!(unit.z() >= m_sinMaskAbove)) {
      // Under the mask, or near it: then the exact solve decides (the mask decision above).
      if (unit.z() < m_sinMaskBelow) {
        continue;
      }
      if (exactSolves) {
        ++*exactSolves;
      }
      if (solve(e, receiverEcef, frame).look.elevationDeg < m_opts.elevationMaskDeg) {
        continue;
      }
    }
    out.push_back({e.sat, static_cast<std::uint32_t>(n), s, unit, range});
  }
  return examined;
}

void SkySnapshot::viewsFromAll(const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                               std::vector<SatelliteView>& out) const {
  out.clear();
  for (const Entry& e : m_sats) {
    const SatelliteView v = solve(e, receiverEcef, frame);
    if (!(v.look.elevationDeg < m_opts.elevationMaskDeg)) {
      out.push_back(v);
    }
  }
}

} // namespace gnssray
