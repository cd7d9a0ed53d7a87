// DOP distribution over translucent satellites: a two-satellite case worked by hand, the exact
// enumeration (Gray code, Sherman-Morrison) against a brute-force loop over computeDop, Monte
// Carlo against the enumeration, and the P = 1 / P = 0 limits.
#include "gnssray/core/error.hpp"
#include "gnssray/nav/dop_distribution.hpp"
#include "nav/dop_distribution_detail.hpp"
#include "support/sanitized.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace gnssray;

namespace {

// Reference: every subset through computeDop, accumulated independently of the library.
struct Brute {
  double total = 0, fix = 0, usable = 0;
  std::array<double, kGdopBinCount> bins{};
  std::vector<std::pair<double, double>> gdop, hdop; // (value, probability), NaN -> inf
};

Brute bruteForce(const std::vector<LineOfSight>& certain, const std::vector<TranslucentSatellite>& trans,
                 const DopDistributionOptions& o) {
  Brute b;
  const std::uint32_t n = static_cast<std::uint32_t>(trans.size());
  for (std::uint32_t mask = 0; mask < (1U << n); ++mask) {
    std::vector<LineOfSight> sats = certain;
    double p = 1.0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const bool kept = (mask >> i) & 1U;
      p *= kept ? trans[i].probability : 1.0 - trans[i].probability;
      if (kept) {
        sats.push_back(trans[i].los);
      }
    }
    const Dop d = computeDop(sats, o.dop);
    const double inf = std::numeric_limits<double>::infinity();
    const double g = d.available ? d.gdop : inf, h = d.available ? d.hdop : inf;
    b.total += p;
    b.usable += p * static_cast<double>(sats.size());
    b.fix += (d.available && static_cast<int>(sats.size()) >= o.minUsable && h < o.hdopMax) ? p : 0.0;
    std::size_t bin = 0;
    while (bin < kGdopBinEdges.size() && !(g < kGdopBinEdges[bin])) {
      ++bin;
    }
    b.bins[bin] += p;
    b.gdop.emplace_back(g, p);
    b.hdop.emplace_back(h, p);
  }
  return b;
}

double quantile(std::vector<std::pair<double, double>> v, double q) {
  std::sort(v.begin(), v.end());
  double c = 0;
  for (const auto& [x, w] : v) {
    c += w;
    if (c >= q) {
      return x;
    }
  }
  return v.back().first;
}

void randomSky(std::mt19937& rng, int n, const std::string& systems, std::vector<TranslucentSatellite>& out) {
  std::uniform_real_distribution<double> az(0.0, 360.0), el(8.0, 88.0), p(0.05, 0.95);
  std::uniform_int_distribution<std::size_t> sys(0, systems.size() - 1);
  for (int i = 0; i < n; ++i) {
    out.push_back({{systems[sys(rng)], az(rng), el(rng)}, p(rng)});
  }
}

} // namespace

// Certain: three satellites on the horizon at azimuths 0, 90, 180 deg. Translucent: D on the
// horizon at 270 deg (P = 0.8) and Z at the zenith (P = 0.68). Rows of G are
// A [0,-1,0,1], B [-1,0,0,1], C [0,1,0,1], D [1,0,0,1], Z [0,0,-1,1].
//  - all five: N = diag(2, 2, [[1,-1],[-1,5]]), H = diag(1/2, 1/2, [[5/4,1/4],[1/4,1/4]]):
//    GDOP = sqrt(5/2), HDOP = 1; probability 0.8 * 0.68 = 0.544.
//  - D lost: the (x, z, clock) block [[1,0,-1],[0,1,-1],[-1,-1,4]] has determinant 2 and inverse
//    diagonal 3/2, 3/2, 1/2; y gives 1/2: GDOP = sqrt(4) = 2, HDOP = sqrt(2); probability 0.136.
//  - Z lost: every satellite on the horizon, the vertical is unobservable: no solution; 0.256.
//  - both lost: three satellites for four unknowns: no solution; 0.064.
TEST(DopDistribution, TwoTranslucentSatellitesByHand) {
  const std::vector<LineOfSight> certain = {{'G', 0, 0}, {'G', 90, 0}, {'G', 180, 0}};
  const std::vector<TranslucentSatellite> trans = {{{'G', 270, 0}, 0.8}, {{'G', 0, 90}, 0.68}};
  DopDistributionOptions o;
  o.keepEvents = true;
  const auto d = computeDopDistribution(certain, trans, o);
  ASSERT_TRUE(d.exact);
  ASSERT_EQ(d.events.size(), 4U);
  EXPECT_EQ(d.evaluated, 4U);
  // Tolerances 1e-12: products of two doubles and 4x4 inverses of well-conditioned matrices.
  double sum = 0;
  for (const auto& e : d.events) {
    sum += e.probability;
    switch (e.keptMask) {
    case 3:
      EXPECT_NEAR(e.probability, 0.544, 1e-12);
      ASSERT_TRUE(e.dop.available);
      EXPECT_NEAR(e.dop.gdop, std::sqrt(2.5), 1e-12);
      EXPECT_NEAR(e.dop.hdop, 1.0, 1e-12);
      break;
    case 2:
      EXPECT_NEAR(e.probability, 0.136, 1e-12);
      ASSERT_TRUE(e.dop.available);
      EXPECT_NEAR(e.dop.gdop, 2.0, 1e-12);
      EXPECT_NEAR(e.dop.hdop, std::sqrt(2.0), 1e-12);
      break;
    case 1:
      EXPECT_NEAR(e.probability, 0.256, 1e-12);
      EXPECT_FALSE(e.dop.available);
      break;
    default:
      EXPECT_EQ(e.keptMask, 0U);
      EXPECT_NEAR(e.probability, 0.064, 1e-12);
      EXPECT_FALSE(e.dop.available);
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // The summary, also by hand, and without keepEvents (the Sherman-Morrison path).
  o.keepEvents = false;
  for (const auto& s : {d, computeDopDistribution(certain, trans, o)}) {
    EXPECT_NEAR(s.pFix, 0.68, 1e-12);
    EXPECT_NEAR(s.pNoSolution, 0.32, 1e-12);
    EXPECT_NEAR(s.expectedUsable, 3 + 0.8 + 0.68, 1e-12);
    EXPECT_NEAR(s.gdopBins[0], 0.68, 1e-12);
    EXPECT_NEAR(s.gdopBins[6], 0.32, 1e-12);
    EXPECT_NEAR(s.gdopP50, std::sqrt(2.5), 1e-12);
    EXPECT_EQ(s.gdopP90, DopDistribution::kInf);
    EXPECT_NEAR(s.hdopP50, 1.0, 1e-12);
  }
}

// The enumeration against the brute-force loop, with one to three systems (one clock each) and
// elevation weighting: a lone satellite of a system, subsets short of unknowns and singular
// subsets all occur among the 2^12 events.
TEST(DopDistribution, EnumerationMatchesBruteForce) {
  std::mt19937 rng(11);
  for (const std::string systems : {"G", "GE", "GER"}) {
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<TranslucentSatellite> trans;
      randomSky(rng, 12, systems, trans);
      std::vector<TranslucentSatellite> certainT;
      randomSky(rng, trial, systems, certainT);
      std::vector<LineOfSight> certain;
      for (const auto& c : certainT) {
        certain.push_back(c.los);
      }
      DopDistributionOptions o;
      o.dop.elevationWeighting = trial % 2 == 1;
      o.hdopMax = 3.0;
      const auto d = computeDopDistribution(certain, trans, o);
      const auto b = bruteForce(certain, trans, o);
      ASSERT_TRUE(d.exact);
      // Probabilities: sums of 4096 products, so 1e-12 absolute.
      EXPECT_NEAR(b.total, 1.0, 1e-12);
      double binSum = 0;
      for (std::size_t i = 0; i < kGdopBinCount; ++i) {
        EXPECT_NEAR(d.gdopBins[i], b.bins[i], 1e-12) << systems << " bin " << i;
        binSum += d.gdopBins[i];
      }
      EXPECT_NEAR(binSum, 1.0, 1e-12);
      EXPECT_NEAR(d.pFix, b.fix, 1e-12);
      EXPECT_NEAR(d.expectedUsable, b.usable, 1e-10);
      // Quantiles: the rank-one updates against a fresh inverse, relative 1e-9.
      for (const auto& [got, want] : {std::pair{d.gdopP50, quantile(b.gdop, 0.5)},
                                      {d.gdopP90, quantile(b.gdop, 0.9)},
                                      {d.hdopP50, quantile(b.hdop, 0.5)},
                                      {d.hdopP90, quantile(b.hdop, 0.9)}}) {
        if (std::isinf(want)) {
          EXPECT_EQ(got, want);
        } else {
          EXPECT_NEAR(got, want, 1e-9 * want) << systems;
        }
      }
    }
  }
}

// Monte Carlo against the exact answer on 12 satellites (two systems): within 4 standard errors.
TEST(DopDistribution, MonteCarloAgreesWithEnumeration) {
  std::mt19937 rng(5);
  std::vector<TranslucentSatellite> trans;
  randomSky(rng, 12, "GE", trans);
  const std::vector<LineOfSight> certain = {{'G', 10, 60}, {'E', 200, 40}};
  DopDistributionOptions o;
  o.hdopMax = 2.0;
  const auto exact = computeDopDistribution(certain, trans, o);
  o.maxExact = 0;
  o.samples = 40000;
  const auto mc = computeDopDistribution(certain, trans, o);
  ASSERT_TRUE(exact.exact);
  ASSERT_FALSE(mc.exact);
  EXPECT_FALSE(mc.note.empty());
  EXPECT_EQ(mc.evaluated, 40000U);
  ASSERT_GT(mc.pFixSe, 0.0);
  EXPECT_LE(std::abs(mc.pFix - exact.pFix), 4 * mc.pFixSe);
  EXPECT_LE(std::abs(mc.expectedUsable - exact.expectedUsable), 4 * mc.expectedUsableSe);
  for (std::size_t i = 0; i < kGdopBinCount; ++i) {
    EXPECT_LE(std::abs(mc.gdopBins[i] - exact.gdopBins[i]), 4 * mc.gdopBinsSe[i] + 1e-12) << "bin " << i;
  }
}

TEST(DopDistribution, LimitsReproduceDeterministicDop) {
  std::mt19937 rng(3);
  std::vector<TranslucentSatellite> trans;
  randomSky(rng, 9, "GR", trans);
  const std::vector<LineOfSight> certain = {
      {'G', 10, 60}, {'R', 200, 40}, {'G', 100, 20}, {'G', 300, 30}, {'R', 45, 15}};
  std::vector<LineOfSight> all = certain;
  for (auto& t : trans) {
    t.probability = 1.0;
    all.push_back(t.los);
  }
  const Dop ref = computeDop(all);
  ASSERT_TRUE(ref.available);
  const auto one = computeDopDistribution(certain, trans);
  EXPECT_EQ(one.translucent, 0);
  EXPECT_EQ(one.gdopP50, ref.gdop); // exactly: the same computation
  EXPECT_EQ(one.gdopP90, ref.gdop);
  EXPECT_EQ(one.hdopP50, ref.hdop);
  EXPECT_EQ(one.pFix, 1.0);
  EXPECT_EQ(one.expectedUsable, static_cast<double>(all.size()));
  for (auto& t : trans) {
    t.probability = 0.0;
  }
  const Dop bin = computeDop(certain);
  const auto zero = computeDopDistribution(certain, trans);
  EXPECT_EQ(zero.certain, 5);
  ASSERT_TRUE(bin.available);
  EXPECT_EQ(zero.gdopP50, bin.gdop);
  EXPECT_EQ(zero.hdopP90, bin.hdop);
  EXPECT_EQ(zero.expectedUsable, 5.0);
}

TEST(DopDistribution, BadInputAndLargeN) {
  std::vector<TranslucentSatellite> trans = {{{'G', 0, 45}, 1.2}};
  EXPECT_THROW(computeDopDistribution({}, trans), ConfigurationError);
  trans[0].probability = std::nan("");
  EXPECT_THROW(computeDopDistribution({}, trans), ConfigurationError);
  trans[0].probability = -0.1;
  EXPECT_THROW(computeDopDistribution({}, trans), ConfigurationError);
  DopDistributionOptions o;
  o.maxExact = 21;
  trans[0].probability = 0.5;
  EXPECT_THROW(computeDopDistribution({}, trans, o), ConfigurationError);
  // 40 translucent satellites: never 2^40 events, a Monte Carlo estimate with a note.
  std::mt19937 rng(9);
  trans.clear();
  randomSky(rng, 40, "GE", trans);
  o = {};
  o.samples = 2000;
  const auto d = computeDopDistribution({}, trans, o);
  EXPECT_FALSE(d.exact);
  EXPECT_EQ(d.evaluated, 2000U);
  EXPECT_NE(d.note.find("Monte Carlo"), std::string::npos);
  EXPECT_GT(d.pFix, 0.0);
}

// Every subset of the fast path (rank-one updates of H, refreshed every 1024 Gray steps, rebuilt
// after any state with tr N tr H > 1e4) against a fresh computeDop: the same availability, and
// GDOP and HDOP within relative 1e-9 (the tolerance the quantiles are held to above; each step
// through a state of condition number kappa adds about kappa * 1e-16, and the states walked stay
// below kappa 1e4). Stressful skies: 1 to 4 systems (frequent first/last satellite of a system),
// elevations down to 8 deg, with and without elevation weighting. The worst error is printed
// (4e-11 when written).
TEST(DopDistribution, EverySubsetMatchesFreshSolve) {
  std::mt19937 rng(21);
  double worst = 0.0;
  for (const std::string systems : {"G", "GE", "GER", "GECR"}) {
    for (int trial = 0; trial < 3; ++trial) {
      const int n = test::unlessSanitized(13, 10) + trial; // 2^n subsets; support/sanitized.hpp
      std::vector<TranslucentSatellite> trans;
      randomSky(rng, n, systems, trans);
      std::vector<TranslucentSatellite> certainT;
      randomSky(rng, trial + 1, systems, certainT);
      std::vector<LineOfSight> certain;
      for (const auto& c : certainT) {
        certain.push_back(c.los);
      }
      DopOptions o;
      o.elevationWeighting = trial == 1;
      const auto fast = detail::enumerateSubsetDops(certain, trans, o);
      ASSERT_EQ(fast.gdop.size(), std::size_t{1} << n);
      std::vector<LineOfSight> sats;
      for (std::uint32_t mask = 0; mask < (1U << n); ++mask) {
        sats = certain;
        for (int i = 0; i < n; ++i) {
          if ((mask >> i) & 1U) {
            sats.push_back(trans[static_cast<std::size_t>(i)].los);
          }
        }
        const Dop d = computeDop(sats, o);
        ASSERT_EQ(d.available, std::isfinite(fast.gdop[mask])) << systems << " mask " << mask;
        if (!d.available) {
          EXPECT_TRUE(std::isinf(fast.hdop[mask]));
          continue;
        }
        const double err =
            std::max(std::abs(fast.gdop[mask] - d.gdop) / d.gdop, std::abs(fast.hdop[mask] - d.hdop) / d.hdop);
        worst = std::max(worst, err);
        ASSERT_LE(err, 1e-9) << systems << " mask " << mask;
      }
    }
  }
  std::printf("worst relative DOP error of the rank-one path: %.3g\n", worst);
}
