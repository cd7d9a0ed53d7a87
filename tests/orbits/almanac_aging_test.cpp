// How an almanac ages: the GPS almanac written from brdc1820.10n (toa 2010-07-01 12:00 GPST)
// propagated 1, 3 and 7 days. Shared data hold IGS final SP3 for 2010-07-01 and 07-02 only, so
// beyond them the truth is a reference orbit (orbit_reference.hpp) fitted to those two days of
// SP3 and integrated on; its own error is measured first, on a day it was not fitted to. The
// figures go to docs/orbits.md ("Almanacs: how long they are good for").
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/almanac.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/tle.hpp"

#include "almanac_writer.hpp"
#include "orbit_reference.hpp"
#include "orbits_test_util.hpp"
#include "support/sanitized.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

using namespace gnssray;
using gnssray::test::sharedData;

namespace {

using Samples = std::vector<std::pair<GpsTime, Eigen::Vector3d>>;

std::map<SatId, Samples> samplesOf(const std::vector<Sp3File>& files) {
  std::map<SatId, Samples> out;
  for (const auto& f : files) {
    for (const auto& e : f.epochs) {
      for (const auto& r : e.records) {
        if (r.hasPosition && r.sat.system == 'G') {
          out[r.sat].push_back({e.time, r.positionM});
        }
      }
    }
  }
  return out;
}

// A starting state for the fit: the inertial position and the central difference of the first
// samples (900 s apart).
Eigen::Matrix<double, 7, 1> initialState(const Samples& s) {
  const Eigen::Vector3d r0 = test::ReferenceOrbit::toInertial(s[0].second, s[0].first);
  const Eigen::Vector3d r1 = test::ReferenceOrbit::toInertial(s[1].second, s[1].first);
  Eigen::Matrix<double, 7, 1> x;
  x << r0, (r1 - r0) / (s[1].first - s[0].first), 1.0;
  return x;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

} // namespace

// Under the sanitizers (support/sanitized.hpp) a quarter of the satellites: the same fits and
// propagations, each ten times slower; the Release build checks every satellite.
bool skippedUnderSanitizers(const SatId& sat) { return test::kSanitized && sat.prn % 4 != 1; }

TEST(AlmanacAging, DirectionErrorsOneThreeAndSevenDays) {
  for (const char* f : {"nav/brdc1820.10n", "orbits/igs15904.sp3", "orbits/igs15905.sp3"}) {
    GNSSRAY_REQUIRE_SHARED(f);
  }
  const Sp3File day1 = readSp3(sharedData() / "orbits/igs15904.sp3");
  const Sp3File day2 = readSp3(sharedData() / "orbits/igs15905.sp3");
  const auto one = samplesOf({day1}), both = samplesOf({day1, day2}), second = samplesOf({day2});
  const GpsTime t0 = day1.epochs.front().time;

  // 1. The reference's own error: fitted to day 1, against day 2's SP3 (a prediction of 0-24 h).
  double sum2 = 0.0, worst = 0.0, fitRms = 0.0;
  std::size_t n = 0;
  std::map<SatId, Eigen::Matrix<double, 7, 1>> fitted;
  for (const auto& [sat, s] : one) {
    if (!second.count(sat) || s.size() < 90 || skippedUnderSanitizers(sat)) {
      continue;
    }
    Eigen::Matrix<double, 7, 1> x = initialState(s);
    fitRms = std::max(fitRms, test::ReferenceOrbit::fit(t0, s, x));
    std::vector<GpsTime> times;
    for (const auto& p : second.at(sat)) {
      times.push_back(p.first);
    }
    const auto predicted = test::ReferenceOrbit::trajectory(t0, x, times);
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double d = (predicted[i] - second.at(sat)[i].second).norm();
      sum2 += d * d;
      worst = std::max(worst, d);
      ++n;
    }
  }
  const double predictionRms = std::sqrt(sum2 / static_cast<double>(n));
  std::printf("reference orbit fitted to igs15904 (worst satellite fit RMS %.2f m), predicted over igs15905: "
              "%zu positions, 3-D RMS %.1f m, max %.1f m\n",
              fitRms, n, predictionRms, worst);
  // A day of prediction from a day of fit: metres to tens of metres with this force model. Well
  // under the kilometres the almanac is off by, which makes it a usable reference (see below).
  EXPECT_LT(predictionRms, 200.0);

  // 2. The reference fitted to both days; the almanac against it 1, 3 and 7 days after its toa.
  const GpsTime toa = GpsTime::fromWeekSeconds(1590, 388800.0);
  std::vector<test::TestAlmanac> alms;
  for (const auto& r : readRinexNav(sharedData() / "nav/brdc1820.10n").records) {
    if (r.toe == toa && r.healthy) {
      alms.push_back(test::almanacFromBroadcast(r));
    }
  }
  AlmanacReadOptions opts;
  opts.near = toa;
  const AlmanacEphemeris alm({parseYuma(test::writeYuma(alms, 1590), "brdc1820.yuma", opts)});
  for (const auto& [sat, s] : both) {
    if (s.size() >= 180 && alm.entryFor(sat, toa) && !skippedUnderSanitizers(sat)) {
      Eigen::Matrix<double, 7, 1> x = initialState(s);
      test::ReferenceOrbit::fit(t0, s, x);
      fitted[sat] = x;
    }
  }
  const EnuFrame station(Geodetic{49.1442, 12.8789, 666.0}); // Wettzell
  for (const double days : {1.0, 3.0, 7.0}) {
    std::vector<GpsTime> times;
    for (double h = -6.0; h <= 6.0; h += 0.5) {
      times.push_back(toa + (days * 24.0 + h) * 3600.0);
    }
    double worstDeg = 0.0, sumDeg2 = 0.0, worstKm = 0.0;
    std::size_t count = 0;
    for (const auto& [sat, x] : fitted) {
      const auto ref = test::ReferenceOrbit::trajectory(t0, x, times);
      for (std::size_t i = 0; i < times.size(); ++i) {
        const auto a = alm.state(sat, times[i]);
        if (!a || lookAngles(station, ref[i]).elevationDeg < 5.0) {
          continue;
        }
        const double deg = angleDeg(a->positionM - station.originEcef(), ref[i] - station.originEcef());
        worstDeg = std::max(worstDeg, deg);
        worstKm = std::max(worstKm, (a->positionM - ref[i]).norm() * 1e-3);
        sumDeg2 += deg * deg;
        ++count;
      }
    }
    std::printf("almanac %.0f day(s) after its toa (+/- 6 h), against the reference at Wettzell: %zu directions, "
                "RMS %.4f deg, worst %.4f deg (worst 3-D %.1f km)\n",
                days, count, std::sqrt(sumDeg2 / static_cast<double>(count)), worstDeg, worstKm);
    EXPECT_GT(count, test::unlessSanitized(150u, 30u));
    // Guards that the documented figures stay what they were (not acceptance bounds).
    EXPECT_LT(worstDeg, days <= 1.0 ? 0.02 : days <= 3.0 ? 0.05 : 0.2);
  }
}

namespace {

// TLE elements fitted to Earth-fixed samples through SGP4 (a differential correction of the six
// mean elements, BSTAR and the mean-motion derivatives zero, as TLEs of GNSS satellites write them).
double fitTle(TleRecord& r, const Samples& s) {
  double rms = 0.0;
  for (int iter = 0; iter < 8; ++iter) {
    const auto get = [](TleRecord& t, int p) -> double& {
      switch (p) {
      case 0: return t.inclinationDeg;
      case 1: return t.raanDeg;
      case 2: return t.eccentricity;
      case 3: return t.argPerigeeDeg;
      case 4: return t.meanAnomalyDeg;
      default: return t.meanMotionRevPerDay;
      }
    };
    Eigen::MatrixXd jac(s.size() * 3, 6);
    Eigen::VectorXd res(s.size() * 3);
    for (std::size_t i = 0; i < s.size(); ++i) {
      res.segment<3>(3 * i) = s[i].second - tleState(r, s[i].first).positionM;
    }
    for (int p = 0; p < 6; ++p) {
      TleRecord q = r;
      const double d = p == 2 ? 1e-7 : p == 5 ? 1e-8 : 1e-5;
      get(q, p) += d;
      for (std::size_t i = 0; i < s.size(); ++i) {
        jac.block<3, 1>(3 * i, p) = (tleState(q, s[i].first).positionM - tleState(r, s[i].first).positionM) / d;
      }
    }
    const Eigen::VectorXd dx = jac.colPivHouseholderQr().solve(res);
    for (int p = 0; p < 6; ++p) {
      get(r, p) += dx(p);
    }
    rms = std::sqrt(res.squaredNorm() / static_cast<double>(s.size()));
  }
  return rms;
}

} // namespace

TEST(AlmanacAging, TleFittedToADayOfSp3) {
  // How a TLE of a GNSS satellite ages (kTleGoodForDays): elements fitted through SGP4 to the
  // IGS final orbit of 2010-07-01 (the way element sets are made from observations, here from
  // the best orbit there is), epoch at noon, then 1, 3 and 7 days on against the reference orbit
  // of the test above (1 day also against igs15905 itself).
  for (const char* f : {"orbits/igs15904.sp3", "orbits/igs15905.sp3"}) {
    GNSSRAY_REQUIRE_SHARED(f);
  }
  const Sp3File day1 = readSp3(sharedData() / "orbits/igs15904.sp3");
  const Sp3File day2 = readSp3(sharedData() / "orbits/igs15905.sp3");
  const auto one = samplesOf({day1}), both = samplesOf({day1, day2});
  const GpsTime t0 = day1.epochs.front().time;
  // Start from the fixture TLEs (the broadcast elements of the same day, tests/data/orbits).
  const TleFile start = parseTle(test::slurp(test::testData() / "orbits/brdc1820_noon.tle"), "fixture.tle");
  const EnuFrame station(Geodetic{49.1442, 12.8789, 666.0});
  std::map<double, std::pair<double, std::size_t>> worst; // days -> (worst deg, count)
  double fitWorst = 0.0;
  for (TleRecord r : start.records) {
    if (skippedUnderSanitizers(r.sat) || !one.count(r.sat) || one.at(r.sat).size() < 90 || !both.count(r.sat) ||
        both.at(r.sat).size() < 180) {
      continue;
    }
    fitWorst = std::max(fitWorst, fitTle(r, one.at(r.sat)));
    Eigen::Matrix<double, 7, 1> x = initialState(both.at(r.sat));
    test::ReferenceOrbit::fit(t0, both.at(r.sat), x);
    for (const double days : {0.0, 1.0, 3.0, 7.0}) {
      std::vector<GpsTime> times;
      for (double h = -6.0; h <= 6.0; h += 0.5) {
        times.push_back(r.epoch + (days * 24.0 + h) * 3600.0);
      }
      const auto ref = test::ReferenceOrbit::trajectory(t0, x, times);
      for (std::size_t i = 0; i < times.size(); ++i) {
        if (lookAngles(station, ref[i]).elevationDeg < 5.0) {
          continue;
        }
        const double deg =
            angleDeg(tleState(r, times[i]).positionM - station.originEcef(), ref[i] - station.originEcef());
        worst[days].first = std::max(worst[days].first, deg);
        ++worst[days].second;
      }
    }
  }
  std::printf("TLEs fitted through SGP4 to igs15904 (worst fit RMS %.0f m):", fitWorst);
  for (const auto& [days, w] : worst) {
    std::printf(" %.0f d: worst %.4f deg (%zu directions);", days, w.first, w.second);
  }
  std::printf("\n");
  EXPECT_GT(worst[7.0].second, test::unlessSanitized(150u, 30u));
  EXPECT_LT(worst[1.0].first, 0.2); // a guard on the documented figure, not an acceptance bound
}
