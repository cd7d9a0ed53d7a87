#pragma once
// A numerically integrated reference orbit for the almanac-ageing measurement (docs/orbits.md):
// shared data hold SP3 for two consecutive GPS days only, so the truth 3 and 7 days after an
// almanac's toa is an orbit fitted to those two days and integrated on. Force model: the Earth's
// gravity field to degree and order 4 (EGM96 normalised coefficients, recursion of Montenbruck &
// Gill, "Satellite Orbits", 3.2.4), Sun and Moon as point masses (their low-precision series,
// same book 3.3.2, referred to the equinox of date), and a cannonball solar radiation pressure
// whose scale is fitted with the initial state. The Earth-fixed frame turns with the Greenwich
// mean sidereal time (precession, nutation and polar motion ignored over the week: 1e-5 rad
// of frame drift at most). Integration: fourth-order Runge-Kutta, 60 s steps, in the
// inertial frame of the SP3's first epoch. Its own error is measured on the day it was not
// fitted to (tests/orbits/almanac_aging_test.cpp prints it).
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/time/time.hpp"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace gnssray::test {

class ReferenceOrbit {
public:
  static constexpr double kGm = 3.986004418e14, kRe = 6378136.3;

  /// Earth-fixed positions (m) at `times` (increasing, at least t0, whole minutes after it) from
  /// the inertial state (r, v) at `t0` (x(0..5), m and m/s) and the SRP scale x(6) (1e-7 m/s^2).
  static std::vector<Eigen::Vector3d> trajectory(GpsTime t0, const Eigen::Matrix<double, 7, 1>& x,
                                                 const std::vector<GpsTime>& times) {
    Eigen::Vector3d r = x.head<3>(), v = x.segment<3>(3);
    const double srp = x(6) * 1e-7, h = 60.0;
    std::vector<Eigen::Vector3d> out;
    long step = 0;
    for (const GpsTime t : times) {
      const long target = std::lround((t - t0) / h);
      for (; step < target; ++step) {
        const double tau = static_cast<double>(step) * h;
        const auto acc = [&](double dt, const Eigen::Vector3d& rr) { return acceleration(t0, tau + dt, rr, srp); };
        const Eigen::Vector3d k1v = acc(0, r), k1r = v;
        const Eigen::Vector3d k2v = acc(h / 2, r + h / 2 * k1r), k2r = v + h / 2 * k1v;
        const Eigen::Vector3d k3v = acc(h / 2, r + h / 2 * k2r), k3r = v + h / 2 * k2v;
        const Eigen::Vector3d k4v = acc(h, r + h * k3r), k4r = v + h * k3v;
        r += h / 6 * (k1r + 2 * k2r + 2 * k3r + k4r);
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
      out.push_back(rotateEarthFrame(r, greenwichMeanSiderealTimeRad(t)));
    }
    return out;
  }

  /// The inertial (GMST-rotated) coordinates of an Earth-fixed position at t.
  static Eigen::Vector3d toInertial(const Eigen::Vector3d& ecef, GpsTime t) {
    return rotateEarthFrame(ecef, -greenwichMeanSiderealTimeRad(t));
  }

  /// Gauss-Newton fit of (r0, v0, SRP scale) at t0 to Earth-fixed samples; returns the RMS (m).
  static double fit(GpsTime t0, const std::vector<std::pair<GpsTime, Eigen::Vector3d>>& samples,
                    Eigen::Matrix<double, 7, 1>& x) {
    std::vector<GpsTime> times;
    for (const auto& s : samples) {
      times.push_back(s.first);
    }
    double rms = 0.0;
    for (int iter = 0; iter < 5; ++iter) {
      const std::size_t n = samples.size() * 3;
      Eigen::MatrixXd jac(n, 7);
      Eigen::VectorXd res(n);
      const auto base = trajectory(t0, x, times);
      for (std::size_t i = 0; i < samples.size(); ++i) {
        res.segment<3>(3 * i) = samples[i].second - base[i];
      }
      for (int p = 0; p < 7; ++p) {
        Eigen::Matrix<double, 7, 1> xp = x;
        const double d = p < 3 ? 1.0 : p < 6 ? 1e-4 : 0.01;
        xp(p) += d;
        const auto moved = trajectory(t0, xp, times);
        for (std::size_t i = 0; i < samples.size(); ++i) {
          jac.block<3, 1>(3 * i, p) = (moved[i] - base[i]) / d;
        }
      }
      x += jac.colPivHouseholderQr().solve(res);
      rms = std::sqrt(res.squaredNorm() / static_cast<double>(samples.size()));
    }
    return rms;
  }

private:
  static Eigen::Vector3d thirdBody(const Eigen::Vector3d& r, const Eigen::Vector3d& s, double gm) {
    const Eigen::Vector3d d = s - r;
    return gm * (d / std::pow(d.norm(), 3) - s / std::pow(s.norm(), 3));
  }

  // Sun and Moon (m, inertial of date) by the low-precision series.
  static void sunMoon(GpsTime t, Eigen::Vector3d& sun, Eigen::Vector3d& moon) {
    const double deg = M_PI / 180.0, arcsec = deg / 3600.0;
    const double T = (t.seconds() + 51.184 - 7300.5 * 86400.0) / (36525.0 * 86400.0); // TT centuries from J2000
    const double eps = 23.43929111 * deg;
    const auto ecliptic = [&](double lon, double lat, double dist) {
      const Eigen::Vector3d e(dist * std::cos(lon) * std::cos(lat), dist * std::sin(lon) * std::cos(lat),
                              dist * std::sin(lat));
      return Eigen::Vector3d(e.x(), std::cos(eps) * e.y() - std::sin(eps) * e.z(),
                             std::sin(eps) * e.y() + std::cos(eps) * e.z());
    };
    const double precession = 1.3972 * T * deg; // J2000 longitudes -> equinox of date
    const double M = (357.5256 + 35999.049 * T) * deg;
    const double lonSun = 282.94 * deg + M + 6892 * arcsec * std::sin(M) + 72 * arcsec * std::sin(2 * M) + precession;
    sun = ecliptic(lonSun, 0.0, (149.619 - 2.499 * std::cos(M) - 0.021 * std::cos(2 * M)) * 1e9);
    const double L0 = (218.31617 + 481267.88088 * T) * deg; // of date
    const double l = (134.96292 + 477198.86753 * T) * deg, lp = (357.52543 + 35999.04944 * T) * deg;
    const double F = (93.27283 + 483202.01873 * T) * deg, D = (297.85027 + 445267.11135 * T) * deg;
    const double lon = L0 + arcsec * (22640 * std::sin(l) + 769 * std::sin(2 * l) - 4586 * std::sin(l - 2 * D) +
                                      2370 * std::sin(2 * D) - 668 * std::sin(lp) - 412 * std::sin(2 * F) -
                                      212 * std::sin(2 * l - 2 * D) - 206 * std::sin(l + lp - 2 * D) +
                                      192 * std::sin(l + 2 * D) - 165 * std::sin(lp - 2 * D) + 148 * std::sin(l - lp) -
                                      125 * std::sin(D) - 110 * std::sin(l + lp) - 55 * std::sin(2 * F - 2 * D));
    const double lat =
        arcsec * (18520 * std::sin(F + lon - L0 + arcsec * (412 * std::sin(2 * F) + 541 * std::sin(lp))) -
                  526 * std::sin(F - 2 * D) + 44 * std::sin(l + F - 2 * D) - 31 * std::sin(-l + F - 2 * D) -
                  25 * std::sin(-2 * l + F) - 23 * std::sin(lp + F - 2 * D) + 21 * std::sin(-l + F) +
                  11 * std::sin(-lp + F - 2 * D));
    const double dist = (385000 - 20905 * std::cos(l) - 3699 * std::cos(2 * D - l) - 2956 * std::cos(2 * D) -
                         570 * std::cos(2 * l) + 246 * std::cos(2 * l - 2 * D) - 205 * std::cos(lp - 2 * D) -
                         171 * std::cos(l + 2 * D) - 152 * std::cos(l + lp - 2 * D)) *
                        1e3;
    moon = ecliptic(lon, lat, dist);
  }

  // Gravity to degree and order 4 (EGM96 normalised C, S), Earth-fixed, by the V/W recursion.
  static Eigen::Vector3d gravityEcef(const Eigen::Vector3d& r) {
    constexpr int N = 4;
    static const std::array<std::array<double, N + 2>, N + 2> C = [] {
      std::array<std::array<double, N + 2>, N + 2> c{};
      c[0][0] = 1.0;
      c[2][0] = -4.84165371736e-4, c[2][1] = -1.86987635955e-10, c[2][2] = 2.43914352398e-6;
      c[3][0] = 9.57254173792e-7, c[3][1] = 2.03046201047e-6, c[3][2] = 9.04787894809e-7, c[3][3] = 7.21321757121e-7;
      c[4][0] = 5.39873863789e-7, c[4][1] = -5.36157389388e-7, c[4][2] = 3.50501623962e-7;
      c[4][3] = 9.90856766672e-7, c[4][4] = -1.88519633023e-7;
      return unnormalise(c);
    }();
    static const std::array<std::array<double, N + 2>, N + 2> S = [] {
      std::array<std::array<double, N + 2>, N + 2> s{};
      s[2][1] = 1.19528012031e-9, s[2][2] = -1.40016683654e-6;
      s[3][1] = 2.48200415856e-7, s[3][2] = -6.19005475177e-7, s[3][3] = 1.41434926192e-6;
      s[4][1] = -4.73567346518e-7, s[4][2] = 6.62480026275e-7, s[4][3] = -2.00956723567e-7, s[4][4] = 3.08803882149e-7;
      return unnormalise(s);
    }();
    const double r2 = r.squaredNorm();
    const double rho = kRe * kRe / r2;
    const double x0 = kRe * r.x() / r2, y0 = kRe * r.y() / r2, z0 = kRe * r.z() / r2;
    double V[N + 2][N + 2] = {}, W[N + 2][N + 2] = {};
    V[0][0] = kRe / std::sqrt(r2);
    for (int m = 0; m <= N + 1; ++m) {
      if (m > 0) {
        V[m][m] = (2 * m - 1) * (x0 * V[m - 1][m - 1] - y0 * W[m - 1][m - 1]);
        W[m][m] = (2 * m - 1) * (x0 * W[m - 1][m - 1] + y0 * V[m - 1][m - 1]);
      }
      if (m + 1 <= N + 1) {
        V[m + 1][m] = (2 * m + 1) * z0 * V[m][m];
        W[m + 1][m] = (2 * m + 1) * z0 * W[m][m];
      }
      for (int n = m + 2; n <= N + 1; ++n) {
        V[n][m] = ((2 * n - 1) * z0 * V[n - 1][m] - (n + m - 1) * rho * V[n - 2][m]) / (n - m);
        W[n][m] = ((2 * n - 1) * z0 * W[n - 1][m] - (n + m - 1) * rho * W[n - 2][m]) / (n - m);
      }
    }
    double ax = 0, ay = 0, az = 0;
    for (int m = 0; m <= N; ++m) {
      for (int n = m; n <= N; ++n) {
        if (m == 0) {
          ax -= C[n][0] * V[n + 1][1];
          ay -= C[n][0] * W[n + 1][1];
          az += (n + 1) * (-C[n][0] * V[n + 1][0]);
        } else {
          const double f = 0.5 * (n - m + 1) * (n - m + 2);
          ax += 0.5 * (-C[n][m] * V[n + 1][m + 1] - S[n][m] * W[n + 1][m + 1]) +
                f * (C[n][m] * V[n + 1][m - 1] + S[n][m] * W[n + 1][m - 1]);
          ay += 0.5 * (-C[n][m] * W[n + 1][m + 1] + S[n][m] * V[n + 1][m + 1]) +
                f * (-C[n][m] * W[n + 1][m - 1] + S[n][m] * V[n + 1][m - 1]);
          az += (n - m + 1) * (-C[n][m] * V[n + 1][m] - S[n][m] * W[n + 1][m]);
        }
      }
    }
    return kGm / (kRe * kRe) * Eigen::Vector3d(ax, ay, az);
  }

  static std::array<std::array<double, 6>, 6> unnormalise(std::array<std::array<double, 6>, 6> c) {
    for (int n = 0; n <= 4; ++n) {
      for (int m = 0; m <= n; ++m) {
        double ratio = 1.0; // (n - m)! / (n + m)!
        for (int k = n - m + 1; k <= n + m; ++k) {
          ratio /= k;
        }
        c[n][m] *= std::sqrt((m == 0 ? 1.0 : 2.0) * (2 * n + 1) * ratio);
      }
    }
    return c;
  }

  // The Sun and Moon at t0 + tau (tau a multiple of 30 s), computed once per instant.
  static void sunMoonCached(GpsTime t0, double tau, Eigen::Vector3d& sun, Eigen::Vector3d& moon) {
    struct Entry {
      std::int64_t ns;
      Eigen::Vector3d sun, moon;
    };
    static thread_local std::vector<Entry> cache;
    static thread_local std::int64_t cacheT0 = -1;
    if (cacheT0 != t0.nanoseconds()) {
      cache.clear();
      cacheT0 = t0.nanoseconds();
    }
    const auto k = static_cast<std::size_t>(std::lround(tau / 30.0));
    while (cache.size() <= k) {
      Entry e;
      e.ns = static_cast<std::int64_t>(cache.size());
      sunMoon(t0 + 30.0 * static_cast<double>(cache.size()), e.sun, e.moon);
      cache.push_back(e);
    }
    sun = cache[k].sun;
    moon = cache[k].moon;
  }

  static Eigen::Vector3d acceleration(GpsTime t0, double tau, const Eigen::Vector3d& rInertial, double srp) {
    const GpsTime t = t0 + tau;
    const double theta = greenwichMeanSiderealTimeRad(t);
    const Eigen::Vector3d a =
        rotateEarthFrame(gravityEcef(rotateEarthFrame(rInertial, theta)), -theta); // body-fixed field
    Eigen::Vector3d sun, moon;
    sunMoonCached(t0, tau, sun, moon);
    const Eigen::Vector3d toSun = sun - rInertial;
    const double au = 1.495978707e11;
    return a + thirdBody(rInertial, sun, 1.32712440018e20) + thirdBody(rInertial, moon, 4.9028e12) -
           srp * (au * au / toSun.squaredNorm()) * toSun.normalized();
  }
};

} // namespace gnssray::test
