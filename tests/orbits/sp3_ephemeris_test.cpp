// The SP3 orbit store: exactness on a closed-form motion, accuracy on real files (held-out
// epochs), merging across midnight and on overlap, unavailability around gaps, coverage errors.
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/kepler.hpp"
#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <set>

using namespace gnssray;
using gnssray::test::sharedData;
using gnssray::test::subsample;

namespace {

const std::string kOrbits = "orbits/";

// A satellite moving on a polynomial of degree <= 10 in the frame of T0 (quasi-inertial), as
// the store's interpolant is exact for such motion once the Earth's rotation is taken out.
Eigen::Vector3d inertialPolynomial(double s) {
  const double u = s / 3600.0;
  return {2.0e7 + 1.0e6 * u - 3.0e4 * u * u + 50.0 * u * u * u, -1.5e7 + 2.0e6 * u + 1.0e3 * u * u * u * u,
          1.0e7 - 4.0e5 * u + 200.0 * u * u * u};
}
Eigen::Vector3d inertialPolynomialRate(double s) {
  const double u = s / 3600.0;
  return Eigen::Vector3d(1.0e6 - 6.0e4 * u + 150.0 * u * u, 2.0e6 + 4.0e3 * u * u * u, -4.0e5 + 600.0 * u * u) / 3600.0;
}

// Truth in ECEF at time s (seconds after T0): position and velocity.
SatState polynomialTruth(double s) {
  SatState st;
  st.positionM = rotateEarthFrame(inertialPolynomial(s), kEarthRotationRate * s);
  const Eigen::Vector3d v = rotateEarthFrame(inertialPolynomialRate(s), kEarthRotationRate * s);
  st.velocityMps =
      v - Eigen::Vector3d(-kEarthRotationRate * st.positionM.y(), kEarthRotationRate * st.positionM.x(), 0);
  return st;
}

Sp3File syntheticFile(GpsTime t0, int epochs, double stepS, const std::string& path = "synthetic.sp3") {
  Sp3File f;
  f.path = path;
  f.header.satellites = {SatId{'G', 1}, SatId{'E', 2}};
  f.intervalS = stepS;
  f.header.intervalS = stepS;
  for (int i = 0; i < epochs; ++i) {
    Sp3Epoch e;
    e.time = t0 + i * stepS;
    const auto truth = polynomialTruth(e.time - t0);
    for (const auto& sat : f.header.satellites) {
      Sp3Record r;
      r.sat = sat;
      r.hasPosition = true;
      r.positionM = truth.positionM + (sat.system == 'E' ? Eigen::Vector3d(1000.0, 0, 0) : Eigen::Vector3d::Zero());
      e.records.push_back(r);
    }
    f.epochs.push_back(e);
  }
  return f;
}

const GpsTime kT0 = GpsTime::fromWeekSeconds(2048, 432000.0);
const Sp3InterpolationOptions kPlain{10, false};

struct Maxima {
  double interior = 0.0; // held-out epochs with a centred window
  double edge = 0.0;     // held-out epochs whose window had to slide at an end of the data
  int interiorCount = 0;
  int edgeCount = 0;
};

// Satellites on markedly eccentric orbits (Galileo E14 and E18, e = 0.16, left in the wrong orbit
// by their launch), found from the file itself: e ~ (rmax - rmin) / (rmax + rmin) > 0.05.
std::set<SatId> eccentricSatellites(const Sp3File& f) {
  std::map<SatId, std::pair<double, double>> range;
  for (const auto& e : f.epochs) {
    for (const auto& r : e.records) {
      if (r.hasPosition) {
        auto& m = range.try_emplace(r.sat, 1e300, 0.0).first->second;
        m.first = std::min(m.first, r.positionM.norm());
        m.second = std::max(m.second, r.positionM.norm());
      }
    }
  }
  std::set<SatId> out;
  for (const auto& [sat, m] : range) {
    if ((m.second - m.first) / (m.second + m.first) > 0.05) {
      out.insert(sat);
    }
  }
  return out;
}

// Key of the eccentric-orbit class in the maps below.
constexpr char kEccentric = '*';

// Subsamples `f` (one epoch in `step`), interpolates at every dropped epoch and compares with
// the file's own value there. Returns the 3-D error maxima per system; satellites on eccentric
// orbits are gathered under kEccentric.
std::map<char, Maxima> heldOutErrors(const Sp3File& f, std::size_t step, std::size_t phase = 0,
                                     const Sp3InterpolationOptions& options = {}) {
  const Sp3File sub = subsample(f, step, phase);
  const Sp3Ephemeris store({sub}, options);
  const int half = store.order() / 2;
  const auto eccentric = eccentricSatellites(f);
  std::map<char, Maxima> out;
  for (std::size_t i = 0; i < f.epochs.size(); ++i) {
    if (i % step == phase % step) {
      continue;
    }
    const GpsTime t = f.epochs[i].time;
    if (!store.coverage().contains(t)) {
      continue;
    }
    // Held-out epoch i lies between kept samples; a centred window needs `half` kept samples on
    // each side (plus one on the nearer side, accounted for by +1).
    const long keptBefore = static_cast<long>((i - phase % step + step - 1) / step);
    const long keptAfter = static_cast<long>(sub.epochs.size()) - keptBefore;
    const bool interior = keptBefore >= half + 1 && keptAfter >= half + 1;
    for (const auto& r : f.epochs[i].records) {
      if (!r.hasPosition) {
        continue;
      }
      const auto st = store.state(r.sat, t);
      if (!st) {
        continue; // a gap near this epoch in this satellite's data
      }
      const double err = (st->positionM - r.positionM).norm();
      auto& m = out[eccentric.count(r.sat) ? kEccentric : r.sat.system];
      if (interior) {
        m.interior = std::max(m.interior, err);
        ++m.interiorCount;
      } else {
        m.edge = std::max(m.edge, err);
        ++m.edgeCount;
      }
    }
  }
  return out;
}

void report(const std::string& label, const std::map<char, Maxima>& m) {
  for (const auto& [sys, v] : m) {
    const std::string name = sys == kEccentric ? std::string("eccentric (e > 0.05)") : std::string(systemName(sys));
    std::cout << "[accuracy] " << label << " " << name << ": max " << formatFixed(v.interior * 100.0, 2) << " cm over "
              << v.interiorCount << " interior points; at the ends " << formatFixed(v.edge * 100.0, 2) << " cm over "
              << v.edgeCount << " points\n";
    ::testing::Test::RecordProperty(label + "_" + std::string(1, sys) + "_max_cm", formatFixed(v.interior * 100.0, 2));
    ::testing::Test::RecordProperty(label + "_" + std::string(1, sys) + "_edge_max_cm", formatFixed(v.edge * 100.0, 2));
  }
}

} // namespace

TEST(Sp3Ephemeris, ExactOnPolynomialInertialMotion) {
  // Lagrange order 10 reproduces a polynomial of degree <= 10 exactly; the truth is built with
  // the same Earth-rotation convention, independently of the store's code path.
  const Sp3File f = syntheticFile(kT0, 40, 900.0);
  const Sp3Ephemeris store({f}, kPlain);
  EXPECT_EQ(store.order(), 10);
  EXPECT_FALSE(store.keplerReference());
  for (double s : {0.0, 1.0, 450.0, 3000.0, 17000.0, 20000.0, 34000.0, 35099.0, 35100.0}) {
    SCOPED_TRACE(s);
    const auto st = store.state(SatId{'G', 1}, kT0 + s);
    ASSERT_TRUE(st.has_value());
    const auto truth = polynomialTruth(s);
    // Tolerance: double rounding of 2e7 m positions through 11-term sums (~1e-8 relative).
    EXPECT_LT((st->positionM - truth.positionM).norm(), 1e-4);
    EXPECT_LT((st->velocityMps - truth.velocityMps).norm(), 1e-7);
  }
  // Samples are reproduced exactly at the nodes.
  const auto node = store.state(SatId{'E', 2}, kT0 + 900.0 * 7);
  ASSERT_TRUE(node);
  EXPECT_LT((node->positionM - f.epochs[7].records[1].positionM).norm(), 1e-6);
}

TEST(Sp3Ephemeris, KeplerReferenceIsExactOnATwoBodyOrbit) {
  // An eccentric orbit like Galileo E14 (a = 27977 km, e = 0.16) sampled every 30 minutes:
  // the plain polynomial misses by metres, the departure from the reference is zero up to the
  // error of the reference's own velocity, so the interpolation is exact to well under 1 mm.
  const Eigen::Vector3d r0(27977e3 * (1 - 0.16), 0.0, 0.0);
  const double vPerigee = std::sqrt(kEarthGm * (1 + 0.16) / (27977e3 * (1 - 0.16)));
  const Eigen::Vector3d v0(0.0, vPerigee * std::cos(0.87), vPerigee * std::sin(0.87));
  const auto truthOrbit = KeplerOrbit::fromState(r0, v0);
  ASSERT_TRUE(truthOrbit);
  EXPECT_NEAR(truthOrbit->eccentricity, 0.16, 1e-12);
  const auto truth = [&](double s) {
    Eigen::Vector3d p, v;
    truthOrbit->propagate(s, p, v);
    SatState st;
    st.positionM = rotateEarthFrame(p, kEarthRotationRate * s);
    st.velocityMps = rotateEarthFrame(v, kEarthRotationRate * s) -
                     Eigen::Vector3d(-kEarthRotationRate * st.positionM.y(), kEarthRotationRate * st.positionM.x(), 0);
    return st;
  };
  Sp3File f = syntheticFile(kT0, 49, 1800.0);
  for (std::size_t i = 0; i < f.epochs.size(); ++i) {
    for (auto& r : f.epochs[i].records) {
      r.positionM = truth(1800.0 * static_cast<double>(i)).positionM;
    }
  }
  const Sp3Ephemeris kepler({f});
  const Sp3Ephemeris plain({f}, kPlain);
  EXPECT_TRUE(kepler.keplerReference());
  double worstKepler = 0.0, worstPlain = 0.0, worstVelocity = 0.0;
  for (double s = 900.0; s < 48 * 1800.0; s += 1800.0) {
    const auto a = kepler.state(SatId{'G', 1}, kT0 + s);
    const auto b = plain.state(SatId{'G', 1}, kT0 + s);
    ASSERT_TRUE(a && b);
    worstKepler = std::max(worstKepler, (a->positionM - truth(s).positionM).norm());
    worstVelocity = std::max(worstVelocity, (a->velocityMps - truth(s).velocityMps).norm());
    worstPlain = std::max(worstPlain, (b->positionM - truth(s).positionM).norm());
  }
  std::cout << "[accuracy] two-body e = 0.16, 30-min samples: plain " << formatFixed(worstPlain, 3)
            << " m, with reference " << formatFixed(worstKepler * 1000.0, 6) << " mm\n";
  EXPECT_LT(worstKepler, 1e-4);
  EXPECT_LT(worstVelocity, 1e-6);
  EXPECT_GT(worstPlain, 1.0); // what the reference is for
}

TEST(Sp3Ephemeris, NonUniformSpacingUsesTheGeneralPath) {
  // Two files of different spacing joined: windows across the join are not uniform.
  const Sp3File a = syntheticFile(kT0, 30, 300.0, "a.sp3");
  Sp3File b = syntheticFile(kT0, 60, 900.0, "b.sp3");
  b.epochs.erase(b.epochs.begin(), b.epochs.begin() + 10); // b starts at 9000 s, a ends at 8700 s
  const Sp3Ephemeris store({a, b}, kPlain);
  for (double s : {8000.0, 8850.0, 9300.0, 10000.0}) {
    SCOPED_TRACE(s);
    const auto st = store.state(SatId{'G', 1}, kT0 + s);
    ASSERT_TRUE(st);
    EXPECT_LT((st->positionM - polynomialTruth(s).positionM).norm(), 1e-4);
    EXPECT_LT((st->velocityMps - polynomialTruth(s).velocityMps).norm(), 1e-7);
  }
}

TEST(Sp3Ephemeris, CoverageErrorsAndUnknownSatellites) {
  const Sp3File f = syntheticFile(kT0, 20, 900.0);
  const Sp3Ephemeris store({f});
  EXPECT_EQ(store.coverage().first, kT0);
  EXPECT_EQ(store.coverage().last, kT0 + 19 * 900.0);
  EXPECT_TRUE(store.state(SatId{'G', 1}, kT0 + 19 * 900.0));
  EXPECT_FALSE(store.state(SatId{'G', 2}, kT0 + 100.0));
  EXPECT_FALSE(store.state(SatId{'L', 2}, kT0 + 100.0));
  try {
    store.state(SatId{'G', 1}, kT0 - 1.001);
    ADD_FAILURE() << "expected a ProcessingError";
  } catch (const ProcessingError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("outside the orbit coverage 2019-04-11T23:59:42Z to 2019-04-12T04:44:42Z"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("GPST"), std::string::npos);
  }
  // Up to kEdgeMarginS beyond the last epoch the end window answers (a light-time solution's
  // margin); beyond it the store refuses.
  EXPECT_TRUE(store.state(SatId{'G', 1}, kT0 + 19 * 900.0 + Sp3Ephemeris::kEdgeMarginS));
  EXPECT_THROW(store.state(SatId{'G', 1}, kT0 + 19 * 900.0 + Sp3Ephemeris::kEdgeMarginS + 1e-6), ProcessingError);
  EXPECT_THROW(store.state(SatId{'G', 1}, kT0 - Sp3Ephemeris::kEdgeMarginS - 1e-6), ProcessingError);
  EXPECT_THROW(Sp3Ephemeris({f}, Sp3InterpolationOptions{0, true}), ConfigurationError);
  EXPECT_THROW(Sp3Ephemeris({f}, Sp3InterpolationOptions{Sp3Ephemeris::kMaxOrder + 1, true}), ConfigurationError);
  EXPECT_THROW(Sp3Ephemeris(std::vector<Sp3File>{}), InputError);
  const auto sats = store.satellites();
  ASSERT_EQ(sats.size(), 2u);
  EXPECT_EQ(sats[0].str(), "E02"); // sorted by system letter, then number
  EXPECT_EQ(sats[1].str(), "G01");
}

TEST(Sp3Ephemeris, MissingSampleMakesTheWindowUnavailable) {
  Sp3File f = syntheticFile(kT0, 40, 900.0);
  const int gap = 20;
  f.epochs[gap].records[0].hasPosition = false; // G01 missing at 05:00
  const Sp3Ephemeris store({f}, kPlain);
  const int half = store.order() / 2;
  EXPECT_EQ(store.sampleCount(SatId{'G', 1}), 39u);
  // A centred window of 11 nearest samples contains epoch `gap` iff the nearest sample to t is
  // within `half` samples of it (ties go to the earlier sample).
  for (int q = 0; q < 39 * 4; ++q) {
    const double s = q * 225.0;
    const double nearest = std::ceil(s / 900.0 - 0.5);
    const bool touches = std::abs(nearest - gap) <= half;
    const auto st = store.state(SatId{'G', 1}, kT0 + s);
    EXPECT_EQ(st.has_value(), !touches) << "t = " << s << " s";
    if (st) {
      EXPECT_LT((st->positionM - polynomialTruth(s).positionM).norm(), 1e-4);
    }
    EXPECT_TRUE(store.state(SatId{'E', 2}, kT0 + s)) << "the other satellite is unaffected";
  }
}

TEST(Sp3Ephemeris, MissingFirstSamplesDoNotSlideTheWindow) {
  Sp3File f = syntheticFile(kT0, 40, 900.0);
  f.epochs[0].records[0].hasPosition = false;
  f.epochs[1].records[0].hasPosition = false;
  const Sp3Ephemeris store({f});
  // G01 starts at 00:30 because data are missing, so its window may not slide there; E02's may.
  EXPECT_FALSE(store.state(SatId{'G', 1}, kT0 + 1900.0));
  EXPECT_TRUE(store.state(SatId{'E', 2}, kT0 + 1900.0));
  EXPECT_FALSE(store.state(SatId{'G', 1}, kT0 + 900.0 * 6.4)); // nearest 6: window 1..11 needs epoch 1
  EXPECT_TRUE(store.state(SatId{'G', 1}, kT0 + 900.0 * 6.6));  // nearest 7: window 2..12
  EXPECT_FALSE(store.state(SatId{'G', 1}, kT0 + 100.0));       // before its first sample
}

TEST(Sp3Ephemeris, TooFewEpochsAreUnavailable) {
  GNSSRAY_REQUIRE_SHARED("orbits/edge_cases/gbm19500_truncated.sp3");
  const auto f = readSp3(sharedData() / "orbits/edge_cases/gbm19500_truncated.sp3");
  const Sp3Ephemeris store({f});
  EXPECT_FALSE(store.state(SatId{'G', 1}, f.epochs.front().time + 60.0));
  // Order 1 (linear) needs two samples: available, and between the two tabulated positions.
  const Sp3Ephemeris linear({f}, Sp3InterpolationOptions{1, false});
  const GpsTime t = f.epochs.front().time + 150.0;
  const auto st = linear.state(SatId{'G', 1}, t);
  ASSERT_TRUE(st);
  // Linear interpolation halfway, both samples brought into the frame of t.
  Eigen::Vector3d r0 = Eigen::Vector3d::Zero(), r1 = Eigen::Vector3d::Zero();
  for (const auto& r : f.epochs[0].records) {
    if (r.sat == SatId{'G', 1}) {
      r0 = rotateEarthFrame(r.positionM, kEarthRotationRate * 150.0);
    }
  }
  for (const auto& r : f.epochs[1].records) {
    if (r.sat == SatId{'G', 1}) {
      r1 = rotateEarthFrame(r.positionM, -kEarthRotationRate * 150.0);
    }
  }
  EXPECT_LT((st->positionM - 0.5 * (r0 + r1)).norm(), 1e-6);
}

TEST(Sp3Ephemeris, VelocityIsTheDerivativeOfPosition) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const Sp3Ephemeris store({readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3")});
  const GpsTime t = store.coverage().first + 12 * 3600.0 + 123.0;
  for (const auto& sat : store.satellites()) {
    const auto s0 = store.state(sat, t);
    const auto sm = store.state(sat, t - 0.5);
    const auto sp = store.state(sat, t + 0.5);
    if (!s0 || !sm || !sp) {
      continue;
    }
    // Central difference over 1 s: truncation error |a'| dt^2 / 24 ~ 1e-5 m/s for MEO/GEO.
    const Eigen::Vector3d numeric = sp->positionM - sm->positionM;
    EXPECT_LT((numeric - s0->velocityMps).norm(), 1e-4) << sat.str();
    EXPECT_GT(s0->velocityMps.norm(), 0.0);
  }
}

TEST(Sp3Ephemeris, AccuracyOnHeldOutEpochsWuhan) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const auto f = readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const auto m = heldOutErrors(f, 2); // 30-minute samples, checked at the dropped 15-minute epochs
  report("WUM_30min", m);
  for (char sys : {'G', 'E', 'R'}) {
    ASSERT_TRUE(m.count(sys));
    EXPECT_GT(m.at(sys).interiorCount, 500);
    // The brief's bound for GPS, Galileo and GLONASS.
    EXPECT_LT(m.at(sys).interior, 0.05) << systemName(sys);
  }
  // E14 and E18 (e = 0.16): the departure from the two-body reference still carries the
  // perturbations, which are stronger and less smooth near their low perigee; 12-15 cm measured.
  ASSERT_TRUE(m.count(kEccentric));
  EXPECT_LT(m.at(kEccentric).interior, 0.25);
  // At the two ends the window slides and the interpolant is one-sided: the Lagrange remainder
  // grows by prod|x - m| ~ 70 times there (see docs/orbits.md); bounded here by 1 m.
  for (const auto& [sys, v] : m) {
    EXPECT_LT(v.edge, 1.0) << sys;
  }
  // Plain Lagrange (no reference), for the record: eccentricity harmonics dominate.
  report("WUM_30min_plain", heldOutErrors(f, 2, 0, kPlain));
}

TEST(Sp3Ephemeris, AccuracyOnHeldOutEpochsGlonassAndUltraRapid) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "igl15253.sp3");
  GNSSRAY_REQUIRE_SHARED(kOrbits + "esa15253.sp3");
  GNSSRAY_REQUIRE_SHARED(kOrbits + "ESA0OPSULT_20232320600_02D_15M_ORB.SP3.gz");
  for (const char* name : {"igl15253.sp3", "esa15253.sp3", "ESA0OPSULT_20232320600_02D_15M_ORB.SP3.gz"}) {
    SCOPED_TRACE(name);
    const auto m = heldOutErrors(readSp3(sharedData() / kOrbits / name), 2);
    report(std::string(name).substr(0, 8) + "_30min", m);
    ASSERT_TRUE(m.count('R'));
    // The ultra-rapid file joins its observed and predicted halves at 24 h; the largest errors
    // (4.4 cm, GLONASS) are at that junction, where the file itself is not smooth.
    EXPECT_LT(m.at('R').interior, 0.05);
    if (m.count('G')) {
      EXPECT_LT(m.at('G').interior, 0.05);
    }
  }
}

TEST(Sp3Ephemeris, AccuracyOnHeldOutEpochsCode5Minute) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz");
  const auto f = readSp3(sharedData() / kOrbits / "COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz");
  const auto m10 = heldOutErrors(f, 2); // 10-minute samples
  const auto m30 = heldOutErrors(f, 6); // 30-minute samples, checked at 5-minute offsets
  report("COD_10min", m10);
  report("COD_30min", m30);
  for (char sys : {'G', 'E', 'R', 'C'}) {
    ASSERT_TRUE(m10.count(sys) && m30.count(sys));
    EXPECT_LT(m10.at(sys).interior, 0.01) << systemName(sys); // 10-minute samples: sub-centimetre
    EXPECT_LT(m30.at(sys).interior, 0.05) << systemName(sys);
  }
  EXPECT_LT(m10.at(kEccentric).interior, 0.01);
  EXPECT_LT(m30.at(kEccentric).interior, 0.25);
}

TEST(Sp3Ephemeris, SplitFileMergesBackExactly) {
  // The merge mechanism alone: one day cut into two files (and into two overlapping files)
  // must give the very same store as the whole file, at every instant, seam included.
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const auto f = readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const Sp3Ephemeris whole({f});
  Sp3File am = f, pm = f, early = f, late = f;
  am.epochs.assign(f.epochs.begin(), f.epochs.begin() + 48);    // 00:00-11:45
  pm.epochs.assign(f.epochs.begin() + 48, f.epochs.end());      // 12:00-23:45
  early.epochs.assign(f.epochs.begin(), f.epochs.begin() + 60); // 00:00-14:45
  late.epochs.assign(f.epochs.begin() + 40, f.epochs.end());    // 10:00-23:45
  const Sp3Ephemeris split({am, pm});
  const Sp3Ephemeris overlap({early, late});
  int compared = 0;
  for (double s = 0.0; s <= 95 * 900.0; s += 137.0) {
    const GpsTime t = f.epochs.front().time + s;
    for (const auto& sat : whole.satellites()) {
      const auto a = whole.state(sat, t);
      const auto b = split.state(sat, t);
      const auto c = overlap.state(sat, t);
      ASSERT_EQ(a.has_value(), b.has_value()) << sat.str() << " at " << s;
      ASSERT_EQ(a.has_value(), c.has_value()) << sat.str() << " at " << s;
      if (a) {
        // Each run gets its own reference orbit, so the split differs only by rounding.
        EXPECT_LT((a->positionM - b->positionM).norm(), 1e-6);
        EXPECT_LT((a->positionM - c->positionM).norm(), 1e-6);
        EXPECT_LT((a->velocityMps - b->velocityMps).norm(), 1e-9);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 50000);
}

namespace {

struct SeamResult {
  std::map<char, double> heldOutMax; // per system, held-out 23:30, 00:00, 00:30
  std::map<char, double> switchMax;  // per system, full-rate vs 30-min store at 23:52:30, 00:07:30
  double stepMax = 0.0;              // continuity through 23:52:30, 00:00, 00:07:30 (G, E, R)
  int points = 0;
};

// Two consecutive days merged. Held-out truth across the seam: keep the odd 15-minute epochs of
// both days (..., 23:15, 23:45 | 00:15, 00:45, ...: one uniform 30-minute series through
// midnight) and interpolate at the dropped 23:30, 00:00 and 00:30, whose windows take samples
// from both files; the truth is the files' own value there. Only satellites of both days on
// near-circular orbits count: a satellite absent from one day ends at midnight (an end of data).
SeamResult seam(const Sp3File& d1, const Sp3File& d2) {
  SeamResult out;
  const Sp3Ephemeris full({d1, d2});
  const Sp3Ephemeris odd({subsample(d1, 2, 1), subsample(d2, 2, 1)});
  EXPECT_EQ(full.coverage().first, d1.epochs.front().time);
  EXPECT_EQ(full.coverage().last, d2.epochs.back().time);
  EXPECT_TRUE(full.mergeNotes().empty());
  std::set<SatId> both;
  const auto c1 = d1.satelliteCounts(), c2 = d2.satelliteCounts();
  const auto ecc = eccentricSatellites(d2);
  for (const auto& [sat, count] : c1) {
    if (c2.count(sat) && !ecc.count(sat)) {
      both.insert(sat);
    }
  }
  const GpsTime midnight = d2.epochs.front().time;
  for (const auto& [epoch, file] :
       {std::pair{d1.epochs.size() - 2, &d1}, std::pair{std::size_t{0}, &d2}, std::pair{std::size_t{2}, &d2}}) {
    const Sp3Epoch& e = file->epochs[epoch];
    for (const auto& r : e.records) {
      const auto st = both.count(r.sat) && r.hasPosition ? odd.state(r.sat, e.time) : std::nullopt;
      if (st) {
        auto& m = out.heldOutMax[r.sat.system];
        m = std::max(m, (st->positionM - r.positionM).norm());
        ++out.points;
      }
    }
  }
  for (const auto& sat : both) {
    for (double offset : {-450.0, 450.0}) {
      const auto a = full.state(sat, midnight + offset);
      const auto b = odd.state(sat, midnight + offset);
      if (a && b) {
        auto& m = out.switchMax[sat.system];
        m = std::max(m, (a->positionM - b->positionM).norm());
      }
    }
    // Over +/-1 ms the position must move by v * 2 ms; the step where the window moves by one
    // sample is the difference of two interpolants through the same data (mm).
    for (double offset : {-450.0, 0.0, 450.0}) {
      const auto before = full.state(sat, midnight + (offset - 1e-3));
      const auto after = full.state(sat, midnight + (offset + 1e-3));
      if (before && after && sat.system != 'C' && sat.system != 'J') {
        out.stepMax = std::max(out.stepMax, (after->positionM - before->positionM - before->velocityMps * 2e-3).norm());
      }
    }
  }
  return out;
}

void reportSeam(const std::string& label, const SeamResult& r) {
  for (const auto& [sys, v] : r.heldOutMax) {
    std::cout << "[accuracy] " << label << " midnight held-out (23:30, 00:00, 00:30) " << systemName(sys) << ": max "
              << formatFixed(v * 100.0, 2) << " cm; 15-min vs 30-min store at 23:52:30/00:07:30: "
              << formatFixed(r.switchMax.count(sys) ? r.switchMax.at(sys) * 100.0 : 0.0, 2) << " cm\n";
    ::testing::Test::RecordProperty(label + "_" + std::string(1, sys) + "_midnight_max_cm", formatFixed(v * 100.0, 2));
  }
  std::cout << "[accuracy] " << label
            << " largest step through 23:52:30, 00:00, 00:07:30 (G, E, R): " << formatFixed(r.stepMax * 1000.0, 2)
            << " mm\n";
}

} // namespace

TEST(Sp3Ephemeris, MergeAcrossMidnightIgsFinal) {
  // IGS final orbits are combined day by day; consecutive days still differ by a few cm at
  // midnight (4 cm measured at the held-out 00:00, against ~1 cm inside a day), within 5 cm.
  GNSSRAY_REQUIRE_SHARED(kOrbits + "igs15904.sp3");
  GNSSRAY_REQUIRE_SHARED(kOrbits + "igs15905.sp3");
  const auto d2 = readSp3(sharedData() / kOrbits / "igs15905.sp3");
  const auto r = seam(readSp3(sharedData() / kOrbits / "igs15904.sp3"), d2);
  reportSeam("IGS_2010", r);
  report("IGS_2010_within_day_30min", heldOutErrors(d2, 2)); // for comparison with the seam
  EXPECT_GT(r.points, 80);
  EXPECT_LT(r.heldOutMax.at('G'), 0.05);
  EXPECT_LT(r.switchMax.at('G'), 0.05);
  EXPECT_LT(r.stepMax, 0.01);
}

TEST(Sp3Ephemeris, MergeAcrossMidnightWuhanMgex) {
  // Wuhan's daily MGEX solutions are independent days: at midnight they disagree by a few cm for
  // GPS and up to ~10 cm for Galileo and GLONASS (12 cm for E26), ~1 m for BeiDou GEOs, which
  // the held-out midnight epochs show while the same test at 12:00 gives < 0.5 cm. The bounds
  // below are those of the data; the mechanism itself is checked exactly by SplitFileMergesBackExactly.
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3");
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const auto r = seam(readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3"),
                      readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3"));
  reportSeam("WUM_2019", r);
  EXPECT_GT(r.points, 200);
  EXPECT_LT(r.heldOutMax.at('G'), 0.05);
  EXPECT_LT(r.heldOutMax.at('E'), 0.15);
  EXPECT_LT(r.heldOutMax.at('R'), 0.15);
  EXPECT_LT(r.switchMax.at('G'), 0.05);
  EXPECT_LT(r.stepMax, 0.02);
}

TEST(Sp3Ephemeris, LaterFileWinsOnOverlap) {
  const Sp3File a = syntheticFile(kT0, 40, 900.0, "a.sp3");
  Sp3File b = syntheticFile(kT0, 40, 900.0, "b.sp3");
  // b covers only epochs 20..39 and is 1 m off in x.
  b.epochs.erase(b.epochs.begin(), b.epochs.begin() + 20);
  for (auto& e : b.epochs) {
    for (auto& r : e.records) {
      r.positionM.x() += 1.0;
    }
  }
  const Sp3Ephemeris ab({a, b}, kPlain);
  const Sp3Ephemeris ba({b, a}, kPlain);
  const GpsTime early = kT0 + 5 * 900.0;
  const GpsTime late = kT0 + 30 * 900.0 + 100.0;
  const Eigen::Vector3d truthEarly = polynomialTruth(early - kT0).positionM;
  const Eigen::Vector3d truthLate = polynomialTruth(late - kT0).positionM;
  // a then b: b owns 05:00-09:45.
  EXPECT_LT((ab.state(SatId{'G', 1}, early).value().positionM - truthEarly).norm(), 1e-4);
  EXPECT_NEAR((ab.state(SatId{'G', 1}, late).value().positionM - truthLate).x(), 1.0, 1e-4);
  // b then a: a owns everything.
  EXPECT_LT((ba.state(SatId{'G', 1}, late).value().positionM - truthLate).norm(), 1e-4);
  // Around the join of a and b (epoch 20) the window mixes a's samples with b's shifted ones:
  // still available (no gap), but the 1 m offset shows, as it would in real data.
  EXPECT_TRUE(ab.state(SatId{'G', 1}, kT0 + 20 * 900.0));
}

TEST(Sp3Ephemeris, GapBetweenFilesIsNoted) {
  const Sp3File a = syntheticFile(kT0, 20, 900.0, "a.sp3");
  Sp3File b = syntheticFile(kT0, 60, 900.0, "b.sp3");
  b.epochs.erase(b.epochs.begin(), b.epochs.begin() + 30);
  const Sp3Ephemeris store({a, b});
  ASSERT_EQ(store.mergeNotes().size(), 1u);
  EXPECT_NE(store.mergeNotes().front().find("no orbit data from"), std::string::npos);
  EXPECT_FALSE(store.state(SatId{'G', 1}, kT0 + 25 * 900.0)); // inside the gap
  EXPECT_TRUE(store.state(SatId{'G', 1}, kT0 + 8 * 900.0));
  EXPECT_TRUE(store.state(SatId{'G', 1}, kT0 + 45 * 900.0));
  EXPECT_EQ(store.description(), "2 SP3 files, a.sp3, b.sp3");
}
