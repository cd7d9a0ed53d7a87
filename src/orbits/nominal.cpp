#include "gnssray/orbits/nominal.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <vector>

namespace gnssray {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPrnSlots = 100;

// GPS 24-slot baseline: SPS Performance Standard (2001 Table 3-1; carried on as Table 3.2-1 in
// the 2008 and 2020 editions): RAAN and argument of latitude in degrees at 1993-07-01 00:00 UTC,
// FK5/J2000. Slots A1..F4 become G01..G24 in this order (slot numbers, not real PRNs).
struct GpsSlotRow {
  const char* name;
  double raanDeg;
  double argLatDeg;
};
constexpr std::array<GpsSlotRow, 24> kGpsSlots{{
    {"A1", 272.847, 268.126}, {"A2", 272.847, 161.786}, {"A3", 272.847, 11.676},  {"A4", 272.847, 41.806},
    {"B1", 332.847, 80.956},  {"B2", 332.847, 173.336}, {"B3", 332.847, 309.976}, {"B4", 332.847, 204.376},
    {"C1", 32.847, 111.876},  {"C2", 32.847, 11.796},   {"C3", 32.847, 339.666},  {"C4", 32.847, 241.556},
    {"D1", 92.847, 135.226},  {"D2", 92.847, 265.446},  {"D3", 92.847, 35.156},   {"D4", 92.847, 167.356},
    {"E1", 152.847, 197.046}, {"E2", 152.847, 302.596}, {"E3", 152.847, 66.066},  {"E4", 152.847, 333.686},
    {"F1", 212.847, 238.886}, {"F2", 212.847, 345.226}, {"F3", 212.847, 105.206}, {"F4", 212.847, 135.346},
}};
constexpr double kGpsSemiMajorAxisM = 26'559'700.0;
constexpr double kGpsInclinationDeg = 55.0;

// Walker 24/3/1 constellations: 3 planes 120 deg apart, 8 slots 45 deg apart in each plane,
// neighbouring planes phased by 360 * F / T = 15 deg.
struct WalkerDesign {
  char system;
  double semiMajorAxisM;
  double inclinationDeg;
};
constexpr std::array<WalkerDesign, 3> kWalker{{
    {'E', 29'600'000.0, 56.0}, // Galileo
    {'R', 25'508'000.0, 64.8}, // GLONASS (draconic period 11 h 15 min 44 s)
    {'C', 27'906'000.0, 55.0}, // BeiDou MEO
}};

int systemIndex(char system) {
  const auto p = kKnownSystems.find(system);
  return p == std::string_view::npos ? -1 : static_cast<int>(p);
}

double wrap2Pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

// angle0 + rate * dt, reduced to [0, 2 pi), for dt up to a century. The argument of latitude
// grows by ~2e5 rad over such spans, where a plain double product would lose ~1e-11 rad (a mm at
// GNSS radii); the exact product error (fma) and 2 pi split into two doubles keep ~1e-15 rad.
double advanceAngle(double angle0, double rateRadPerS, std::int64_t dtNs) {
  constexpr double kTwoPiHi = 6.283185307179586;      // double nearest to 2 pi
  constexpr double kTwoPiLo = 2.4492935982947064e-16; // 2 pi - kTwoPiHi
  const std::int64_t wholeS = dtNs / 1'000'000'000;
  const double fracS = static_cast<double>(dtNs - wholeS * 1'000'000'000) * 1e-9;
  const double whole = static_cast<double>(wholeS);
  const double prod = rateRadPerS * whole;
  const double prodErr = std::fma(rateRadPerS, whole, -prod);
  const double turns = std::floor(prod / kTwoPiHi);
  double r = std::fma(-turns, kTwoPiHi, prod);
  r = std::fma(-turns, kTwoPiLo, r);
  return wrap2Pi(angle0 + r + prodErr + rateRadPerS * fracS);
}

// GPST - UTC (s) at `t` from a table of its steps, built once: the time module's general
// conversion walks a calendar, too slow for a per-call sidereal time. Leap seconds are only
// inserted at the end of June or December, so probing the first of every January and July finds
// every step up to 2100 (the table has none after 2017).
int fastGpstMinusUtc(GpsTime t) {
  struct Step {
    std::int64_t fromNs;
    int offset;
  };
  static const std::vector<Step> steps = [] {
    std::vector<Step> out;
    int last = gpstMinusUtc(GpsTime::fromNanoseconds(0));
    out.push_back({std::numeric_limits<std::int64_t>::min(), last});
    for (int y = 1980; y <= 2100; ++y) {
      for (int m : {1, 7}) {
        const GpsTime at = fromCalendar({y, m, 1, 0, 0, 0.0}, TimeScale::UTC);
        const int off = gpstMinusUtc(at);
        if (off != last) {
          out.push_back({at.nanoseconds(), off});
          last = off;
        }
      }
    }
    return out;
  }();
  const auto it = std::upper_bound(steps.begin(), steps.end(), t.nanoseconds(),
                                   [](std::int64_t ns, const Step& s) { return ns < s.fromNs; });
  return std::prev(it)->offset;
}

} // namespace

double greenwichMeanSiderealTimeRad(GpsTime t) {
  // Days of UT1 (~UTC) since J2000.0 = 2000-01-01T12:00:00 UT, which is 7300.5 days after the
  // GPS epoch 1980-01-06T00:00:00 UTC. Split into whole and fractional days so that the
  // 360-degree turns per day drop out exactly.
  const std::int64_t utcNs = t.nanoseconds() - static_cast<std::int64_t>(fastGpstMinusUtc(t)) * 1'000'000'000;
  const std::int64_t j2000Ns = static_cast<std::int64_t>(7300.5 * 86400.0) * 1'000'000'000;
  const std::int64_t dayNs = 86'400LL * 1'000'000'000;
  std::int64_t rel = utcNs - j2000Ns;
  std::int64_t whole = rel / dayNs;
  std::int64_t fracNs = rel % dayNs;
  if (fracNs < 0) {
    fracNs += dayNs;
    whole -= 1;
  }
  const double frac = static_cast<double>(fracNs) / static_cast<double>(dayNs);
  const double d = static_cast<double>(whole) + frac;
  const double T = d / 36525.0;
  // 360.98564736629 d = 360 d + 0.98564736629 d; 360 * whole is a multiple of 360.
  double deg = 280.46061837 + 360.0 * frac + 0.98564736629 * d + 0.000387933 * T * T - T * T * T / 38710000.0;
  deg = std::fmod(deg, 360.0);
  if (deg < 0.0) {
    deg += 360.0;
  }
  return deg * kRadPerDeg;
}

double NominalConstellation::nodeRateRadPerS(double a, double i) {
  const double n = std::sqrt(kEarthGm / (a * a * a));
  const double k = 1.5 * kEarthJ2 * (kEarthEquatorialRadiusM / a) * (kEarthEquatorialRadiusM / a);
  return -k * n * std::cos(i);
}

double NominalConstellation::argLatitudeRateRadPerS(double a, double i) {
  // Circular orbit: u = omega + M; d(omega)/dt = 3/4 n J2 (Re/a)^2 (5 cos^2 i - 1),
  // dM/dt = n [1 + 3/4 J2 (Re/a)^2 (3 cos^2 i - 1)].
  const double n = std::sqrt(kEarthGm / (a * a * a));
  const double k = 0.75 * kEarthJ2 * (kEarthEquatorialRadiusM / a) * (kEarthEquatorialRadiusM / a);
  const double c2 = std::cos(i) * std::cos(i);
  return n * (1.0 + k * (5.0 * c2 - 1.0) + k * (3.0 * c2 - 1.0));
}

NominalConstellation::NominalConstellation(std::string_view systems) {
  if (systems.empty()) {
    throw ConfigurationError("nominal: no system given; expected letters of " + std::string(kNominalSystems));
  }
  for (char c : systems) {
    const char u = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
    if (kNominalSystems.find(u) == std::string_view::npos) {
      throw ConfigurationError(std::string("nominal: unknown system '") + c + "'; expected letters of " +
                               std::string(kNominalSystems));
    }
    if (m_systems.find(u) == std::string::npos) {
      m_systems += u;
    }
  }
  std::string ordered;
  for (char c : kNominalSystems) {
    if (m_systems.find(c) != std::string::npos) {
      ordered += c;
    }
  }
  m_systems = ordered;

  m_coverage = {GpsTime::fromNanoseconds(0), fromCalendar({2100, 1, 1, 0, 0, 0.0}, TimeScale::UTC)};
  const GpsTime gpsEpoch = fromCalendar({1993, 7, 1, 0, 0, 0.0}, TimeScale::UTC);
  const GpsTime walkerEpoch = fromCalendar({2020, 1, 1, 0, 0, 0.0}, TimeScale::UTC);
  for (char sys : m_systems) {
    if (sys == 'G') {
      for (std::size_t k = 0; k < kGpsSlots.size(); ++k) {
        m_slots.push_back({SatId{'G', static_cast<int>(k + 1)}, kGpsSlots[k].name, kGpsSemiMajorAxisM,
                           kGpsInclinationDeg, kGpsSlots[k].raanDeg, kGpsSlots[k].argLatDeg, gpsEpoch});
      }
      continue;
    }
    for (const auto& w : kWalker) {
      if (w.system != sys) {
        continue;
      }
      for (int plane = 0; plane < 3; ++plane) {
        for (int slot = 0; slot < 8; ++slot) {
          const std::string name = std::string(1, static_cast<char>('A' + plane)) + std::to_string(slot + 1);
          m_slots.push_back({SatId{sys, plane * 8 + slot + 1}, name, w.semiMajorAxisM, w.inclinationDeg, 120.0 * plane,
                             45.0 * slot + 15.0 * plane, walkerEpoch});
        }
      }
    }
  }
  m_lookup.assign(kKnownSystems.size() * kPrnSlots, -1);
  for (std::size_t k = 0; k < m_slots.size(); ++k) {
    const auto& s = m_slots[k];
    const double i = s.inclinationDeg * kRadPerDeg;
    m_orbits.push_back({s.semiMajorAxisM, std::cos(i), std::sin(i), s.raanDeg * kRadPerDeg,
                        s.argLatitudeDeg * kRadPerDeg, nodeRateRadPerS(s.semiMajorAxisM, i),
                        argLatitudeRateRadPerS(s.semiMajorAxisM, i), s.epoch.nanoseconds()});
    m_lookup[static_cast<std::size_t>(systemIndex(s.sat.system) * kPrnSlots + s.sat.prn)] = static_cast<int>(k);
  }
}

std::vector<SatId> NominalConstellation::satellites() const {
  std::vector<SatId> out;
  for (const auto& s : m_slots) {
    out.push_back(s.sat);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TimeSpan NominalConstellation::coverage() const { return m_coverage; }

std::string NominalConstellation::description() const {
  std::string names;
  for (char c : m_systems) {
    names += (names.empty() ? "" : "+") + std::string(systemName(c));
  }
  return "nominal " + names + " constellation" + (m_systems.size() > 1 ? "s" : "") + " (approximate)";
}

std::optional<SatState> NominalConstellation::state(const SatId& sat, GpsTime t) const {
  if (!m_coverage.contains(t)) {
    requireCoverage(*this, t, t);
  }
  const int sys = systemIndex(sat.system);
  if (sys < 0 || sat.prn < 0 || sat.prn >= kPrnSlots) {
    return std::nullopt;
  }
  const int k = m_lookup[static_cast<std::size_t>(sys * kPrnSlots + sat.prn)];
  if (k < 0) {
    return std::nullopt;
  }
  const Orbit& o = m_orbits[static_cast<std::size_t>(k)];
  const std::int64_t dtNs = t.nanoseconds() - o.epochNs;
  const double raan = advanceAngle(o.raan0, o.raanRate, dtNs);
  const double u = advanceAngle(o.u0, o.uRate, dtNs);
  const double cu = std::cos(u), su = std::sin(u), cO = std::cos(raan), sO = std::sin(raan);
  // Inertial position of a circular orbit, and its rate from du/dt and dRAAN/dt.
  const Eigen::Vector3d r = o.aM * Eigen::Vector3d(cu * cO - su * o.cosI * sO, cu * sO + su * o.cosI * cO, su * o.sinI);
  const Eigen::Vector3d drdu =
      o.aM * Eigen::Vector3d(-su * cO - cu * o.cosI * sO, -su * sO + cu * o.cosI * cO, cu * o.sinI);
  const Eigen::Vector3d v = o.uRate * drdu + o.raanRate * Eigen::Vector3d(-r.y(), r.x(), 0.0);
  const double theta = greenwichMeanSiderealTimeRad(t);
  SatState out;
  out.positionM = rotateEarthFrame(r, theta);
  const Eigen::Vector3d ve = rotateEarthFrame(v, theta);
  out.velocityMps = velocityInRotatingFrame(out.positionM, ve, kGmstRateRadPerS);
  return out;
}

} // namespace gnssray
