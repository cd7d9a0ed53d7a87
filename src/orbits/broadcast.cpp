#include "gnssray/orbits/broadcast.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "orbits/describe.hpp"
#include "orbits/reference_series.hpp"

#include <algorithm>
#include <cmath>

namespace gnssray {

namespace {

struct KeplerConstants {
  double mu;     // m^3/s^2
  double omegaE; // rad/s
};
// IS-GPS-200 20.3.3.4.3 (QZSS uses the same); Galileo OS SIS ICD 5.1.1; BDS-SIS-ICD 5.2.4.12.
constexpr KeplerConstants kGps{3.986005e14, 7.2921151467e-5};
constexpr KeplerConstants kGalileo{3.986004418e14, 7.2921151467e-5};
constexpr KeplerConstants kBeidou{3.986004418e14, 7.292115e-5};
constexpr double kBeidouGeoTiltRad = -5.0 * 3.14159265358979323846 / 180.0;
constexpr double kWeekS = 604800.0;

// GLONASS ICD (edition 5.1, 2008), PZ-90 constants of the equations of motion.
constexpr double kGloMu = 3.986004418e14;
constexpr double kGloAe = 6378136.0;
constexpr double kGloJ2 = 1.0826257e-3;
constexpr double kGloOmegaE = 7.292115e-5;

// Seconds of week of `toe` in the satellite system's own time (BDT = GPST - 14 s).
double toeSecondsOfWeek(char system, GpsTime toe) {
  return system == 'C' ? (toe - 14.0).secondsOfWeek() : toe.secondsOfWeek();
}

bool isBeidouGeo(const SatId& s) { return s.system == 'C' && (s.prn <= 5 || s.prn >= 59); }

// d/dt of the GLONASS state (position, velocity) in the rotating PZ-90 frame.
void glonassDerivative(const Eigen::Vector3d& r, const Eigen::Vector3d& v, const Eigen::Vector3d& accel,
                       Eigen::Vector3d& dr, Eigen::Vector3d& dv) {
  const double r2 = r.squaredNorm();
  const double rn = std::sqrt(r2);
  const double muR3 = kGloMu / (r2 * rn);
  const double k = 1.5 * kGloJ2 * kGloMu * kGloAe * kGloAe / (r2 * r2 * rn);
  const double z2 = r.z() * r.z() / r2;
  const double w2 = kGloOmegaE * kGloOmegaE;
  dr = v;
  dv.x() = -muR3 * r.x() - k * r.x() * (1.0 - 5.0 * z2) + w2 * r.x() + 2.0 * kGloOmegaE * v.y() + accel.x();
  dv.y() = -muR3 * r.y() - k * r.y() * (1.0 - 5.0 * z2) + w2 * r.y() - 2.0 * kGloOmegaE * v.x() + accel.y();
  dv.z() = -muR3 * r.z() - k * r.z() * (3.0 - 5.0 * z2) + accel.z();
}

} // namespace

SatState keplerBroadcastState(const SatId& sat, const KeplerElements& k, GpsTime toe, GpsTime t) {
  const KeplerConstants& c = sat.system == 'E' ? kGalileo : sat.system == 'C' ? kBeidou : kGps;
  const bool geo = isBeidouGeo(sat);
  const double a = k.sqrtA * k.sqrtA;
  const double tk = t - toe;
  const double n = std::sqrt(c.mu / (a * a * a)) + k.deltaN;
  const double mk = k.m0 + n * tk;
  const double e = k.eccentricity;
  double ek = mk;
  for (int i = 0; i < 30; ++i) {
    const double step = (ek - e * std::sin(ek) - mk) / (1.0 - e * std::cos(ek));
    ek -= step;
    if (std::abs(step) < 1e-14) {
      break;
    }
  }
  const double sinE = std::sin(ek), cosE = std::cos(ek);
  const double root = std::sqrt(1.0 - e * e);
  const double nu = std::atan2(root * sinE, cosE - e);
  const double phi = nu + k.omega;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double u = phi + k.cus * s2 + k.cuc * c2;
  const double r = a * (1.0 - e * cosE) + k.crs * s2 + k.crc * c2;
  const double inc = k.i0 + k.cis * s2 + k.cic * c2 + k.iDot * tk;
  // Rates (IS-GPS-200 Table 20-IV, velocity terms).
  const double eDot = n / (1.0 - e * cosE);
  const double nuDot = eDot * root / (1.0 - e * cosE);
  const double uDot = nuDot * (1.0 + 2.0 * (k.cus * c2 - k.cuc * s2));
  const double rDot = a * e * sinE * eDot + 2.0 * nuDot * (k.crs * c2 - k.crc * s2);
  const double iDot = k.iDot + 2.0 * nuDot * (k.cis * c2 - k.cic * s2);
  const double xp = r * std::cos(u), yp = r * std::sin(u);
  const double xpDot = rDot * std::cos(u) - r * uDot * std::sin(u);
  const double ypDot = rDot * std::sin(u) + r * uDot * std::cos(u);
  const double toeSow = toeSecondsOfWeek(sat.system, toe);
  // GEO satellites: the node moves inertially (no -OmegaE tk) and the frame is rotated after.
  const double nodeRate = geo ? k.omegaDot : k.omegaDot - c.omegaE;
  const double node = k.omega0 + nodeRate * tk - c.omegaE * toeSow;
  const double cO = std::cos(node), sO = std::sin(node), cI = std::cos(inc), sI = std::sin(inc);
  Eigen::Vector3d p(xp * cO - yp * cI * sO, xp * sO + yp * cI * cO, yp * sI);
  Eigen::Vector3d v(xpDot * cO - ypDot * cI * sO + yp * sI * sO * iDot - p.y() * nodeRate,
                    xpDot * sO + ypDot * cI * cO - yp * sI * iDot * cO + p.x() * nodeRate, ypDot * sI + yp * cI * iDot);
  SatState out;
  if (!geo) {
    out.positionM = p;
    out.velocityMps = v;
    return out;
  }
  // BDS-SIS-ICD: [X Y Z] = Rz(OmegaE tk) Rx(-5 deg) [X_GK Y_GK Z_GK], with Rx(f) = [1 0 0; 0 cos f
  // sin f; 0 -sin f cos f] and Rz(f) = [cos f sin f 0; -sin f cos f 0; 0 0 1].
  const double cf = std::cos(kBeidouGeoTiltRad), sf = std::sin(kBeidouGeoTiltRad);
  const Eigen::Vector3d pt(p.x(), cf * p.y() + sf * p.z(), -sf * p.y() + cf * p.z());
  const Eigen::Vector3d vt(v.x(), cf * v.y() + sf * v.z(), -sf * v.y() + cf * v.z());
  const double th = c.omegaE * tk, ct = std::cos(th), st = std::sin(th);
  out.positionM = Eigen::Vector3d(ct * pt.x() + st * pt.y(), -st * pt.x() + ct * pt.y(), pt.z());
  out.velocityMps = Eigen::Vector3d(ct * vt.x() + st * vt.y() + c.omegaE * (-st * pt.x() + ct * pt.y()),
                                    -st * vt.x() + ct * vt.y() + c.omegaE * (-ct * pt.x() - st * pt.y()), vt.z());
  return out;
}

SatState glonassBroadcastState(const GlonassElements& g, GpsTime tb, GpsTime t, double maxStepS) {
  const double span = t - tb;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(span) / maxStepS)));
  const double h = span / steps;
  Eigen::Vector3d r = g.positionM, v = g.velocityMps;
  const Eigen::Vector3d& acc = g.accelerationMps2;
  for (int i = 0; i < steps; ++i) {
    Eigen::Vector3d k1r, k1v, k2r, k2v, k3r, k3v, k4r, k4v;
    glonassDerivative(r, v, acc, k1r, k1v);
    glonassDerivative(r + 0.5 * h * k1r, v + 0.5 * h * k1v, acc, k2r, k2v);
    glonassDerivative(r + 0.5 * h * k2r, v + 0.5 * h * k2v, acc, k3r, k3v);
    glonassDerivative(r + h * k3r, v + h * k3v, acc, k4r, k4v);
    r += h / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return {r, v};
}

BroadcastEphemeris::BroadcastEphemeris(const std::vector<NavFile>& files) {
  std::vector<std::string> paths;
  std::vector<NavRecord> all = poolRecords<NavRecord>(
      files, [](const auto& f) -> const auto& { return f.records; }, paths,
      "no ephemeris record of GPS, GLONASS, Galileo, BeiDou or QZSS to build broadcast orbits from");
  m_series = groupBySatellite<Series>(std::move(all), [](const NavRecord& r) { return r.toe; });
  for (auto& s : m_series) {
    dropContradicted(s, paths);
  }
  std::vector<TimeSpan> spans;
  for (const auto& s : m_series) {
    for (const auto& r : s.records) {
      spans.push_back({r.toe - r.validityS, r.toe + r.validityS});
    }
  }
  m_spans = unionOfSpans(std::move(spans));
  m_coverage = {m_spans.front().first, m_spans.back().last};
  m_description = describeSources(paths, "RINEX navigation file", "RINEX navigation files");
}

namespace {

constexpr double kContradictionM = 10e3;
constexpr double kNeighbourS = 6.0 * 3600.0;

SatState recordState(const NavRecord& r, GpsTime t) {
  return r.glonass ? glonassBroadcastState(r.glo, r.toe, t) : keplerBroadcastState(r.sat, r.kepler, r.toe, t);
}

// Whether records a and b describe the same orbit: a's position at b's reference time against
// b's own (both within kNeighbourS, where extrapolation errors stay far below kContradictionM).
bool agree(const NavRecord& a, const NavRecord& b) {
  return (recordState(a, b.toe).positionM - recordState(b, b.toe).positionM).norm() < kContradictionM;
}

} // namespace

void BroadcastEphemeris::dropContradicted(Series& s, const std::vector<std::string>& paths) {
  auto& recs = s.records;
  const auto near = [&](std::size_t i, std::size_t j) { return std::abs(recs[i].toe - recs[j].toe) <= kNeighbourS; };
  std::vector<bool> drop(recs.size(), false);
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const bool hasPrev = i > 0 && near(i - 1, i), hasNext = i + 1 < recs.size() && near(i, i + 1);
    if (!hasPrev && !hasNext) {
      continue;
    }
    if ((hasPrev && agree(recs[i - 1], recs[i])) || (hasNext && agree(recs[i + 1], recs[i]))) {
      continue;
    }
    // Contradicts every neighbour: dropped when a neighbour is backed by its other neighbour.
    const bool prevBacked = hasPrev && i >= 2 && near(i - 2, i - 1) && agree(recs[i - 2], recs[i - 1]);
    const bool nextBacked = hasNext && i + 2 < recs.size() && near(i + 1, i + 2) && agree(recs[i + 2], recs[i + 1]);
    drop[i] = prevBacked || nextBacked;
  }
  std::vector<NavRecord> kept;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (!drop[i]) {
      kept.push_back(std::move(recs[i]));
      continue;
    }
    const std::string file = recs[i].file < paths.size() ? paths[recs[i].file] : std::string("?");
    m_notes.push_back(file + ":" + std::to_string(recs[i].line) + ": record of " + s.sat.str() + " at " +
                      formatGpst(recs[i].toe) +
                      " dropped: its orbit is more than 10 km from the records before and after it (a record "
                      "under a wrong satellite number, or corrupt)");
  }
  recs = std::move(kept);
}

std::vector<SatId> BroadcastEphemeris::satellites() const { return seriesSatellites(m_series); }

bool BroadcastEphemeris::covers(GpsTime t) const { return spansContain(m_spans, t); }

const NavRecord* BroadcastEphemeris::recordFor(const SatId& sat, GpsTime t) const {
  return recordAt(
      m_series, sat, t, [](const NavRecord& r) { return r.toe; }, [](const NavRecord& r) { return r.validityS; });
}

std::optional<SatState> BroadcastEphemeris::state(const SatId& sat, GpsTime t) const {
  requireInside(*this, m_spans, t);
  const NavRecord* r = recordFor(sat, t);
  if (!r || !r->healthy) {
    return std::nullopt;
  }
  return recordState(*r, t);
}

std::vector<std::pair<SatId, std::size_t>> BroadcastEphemeris::unhealthy() const {
  std::vector<std::pair<SatId, std::size_t>> out;
  for (const auto& s : m_series) {
    const auto n = static_cast<std::size_t>(
        std::count_if(s.records.begin(), s.records.end(), [](const NavRecord& r) { return !r.healthy; }));
    if (n > 0) {
      out.emplace_back(s.sat, n);
    }
  }
  return out;
}

} // namespace gnssray
