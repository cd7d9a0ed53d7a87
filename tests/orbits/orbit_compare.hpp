#pragma once
// Statistics of 3-D position differences between an orbit source and a reference (SP3), per
// satellite and overall, printed as the tables of docs/orbits.md.
#include "gnssray/orbits/ephemeris.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

namespace gnssray::test {

class OrbitStats {
public:
  /// Adds the difference of `position` from `reference` (ECEF, m); its radial part (along the
  /// reference's direction from the geocentre) is kept apart, where an antenna offset shows.
  void add(const SatId& sat, const Eigen::Vector3d& position, const Eigen::Vector3d& reference) {
    const Eigen::Vector3d d = position - reference;
    const double radial = d.dot(reference.normalized());
    auto& s = m_per[sat];
    for (Acc* a : {&s, &m_all}) {
      a->n += 1;
      a->sum2 += d.squaredNorm();
      a->max = std::max(a->max, d.norm());
      a->radial += radial;
    }
  }
  std::size_t count() const { return m_all.n; }
  double rms() const { return m_all.rms(); }
  double max() const { return m_all.max; }
  double meanRadial() const { return m_all.n ? m_all.radial / static_cast<double>(m_all.n) : 0.0; }
  /// The largest per-satellite RMS.
  double worstSatelliteRms() const {
    double w = 0.0;
    for (const auto& [sat, a] : m_per) {
      w = std::max(w, a.rms());
    }
    return w;
  }

  void print(const std::string& title) const {
    std::printf("%s: %zu positions, 3-D RMS %.3f m, max %.3f m, mean radial %+.3f m\n", title.c_str(), m_all.n, rms(),
                max(), meanRadial());
    for (const auto& [sat, a] : m_per) {
      std::printf("  %s  n %4zu  rms %7.3f m  max %7.3f m  radial %+7.3f m\n", sat.str().c_str(), a.n, a.rms(), a.max,
                  a.radial / static_cast<double>(a.n));
    }
  }

private:
  struct Acc {
    std::size_t n = 0;
    double sum2 = 0.0, max = 0.0, radial = 0.0;
    double rms() const { return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0; }
  };
  std::map<SatId, Acc> m_per;
  Acc m_all;
};

} // namespace gnssray::test
