#include "gnssray/nav/dop_distribution.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>

namespace gnssray {

namespace {

constexpr int kMaxDim = 3 + 8;             // position + up to 8 system clocks
constexpr int kHardExactLimit = 20;        // 2^20 events at most, whatever the options say
constexpr int kRefreshEvery = 64;          // Gray steps between fresh inversions (bounds drift)
constexpr double kConditionLimit = 1e6;    // tr(N) tr(H) above this: recompute with computeDop
constexpr double kDenominatorFloor = 1e-8; // Sherman-Morrison step through a near-singular state

// One row of the (weighted) geometry matrix: sqrt(w) [-cos el sin az, -cos el cos az, -sin el,
// 1 in the system's clock column], as in computeDop.
struct Row {
  std::array<double, kMaxDim> v{};
  int clock = 0; // column of the system clock
};

int binOf(double gdop) {
  if (!(gdop < kGdopBinEdges.back())) {
    return static_cast<int>(kGdopBinEdges.size()); // > 8 and no solution
  }
  int b = 0;
  while (!(gdop < kGdopBinEdges[static_cast<std::size_t>(b)])) {
    ++b;
  }
  return b;
}

// Normal matrix N = sum of row row^T over the satellites in use, plus a unit pseudo-observation
// e_c e_c^T on the clock column of every system with no satellite in use (that column would
// otherwise be empty; with the unit diagonal the inverse is block diagonal and the other block is
// exactly the inverse for the systems present). H = N^-1 is carried by Sherman-Morrison steps
// while the state is well conditioned and recomputed from scratch otherwise.
class NormalInverse {
public:
  NormalInverse(int dim, const std::vector<Row>& certain, const std::vector<Row>& translucent)
      : m_dim(dim), m_certain(certain), m_translucent(translucent) {
    m_count.fill(0);
    for (const auto& r : m_certain) {
      ++m_count[static_cast<std::size_t>(r.clock - 3)];
    }
    rebuild(0);
  }

  void toggle(int index, bool add) {
    const Row& r = m_translucent[static_cast<std::size_t>(index)];
    auto& count = m_count[static_cast<std::size_t>(r.clock - 3)];
    std::array<double, kMaxDim> e{};
    e[static_cast<std::size_t>(r.clock)] = 1.0;
    if (add) {
      rankOne(r.v, 1.0);
      if (count++ == 0) {
        rankOne(e, -1.0);
      }
    } else {
      if (--count == 0) {
        rankOne(e, 1.0);
      }
      rankOne(r.v, -1.0);
    }
  }

  int systemsPresent() const {
    int k = 0;
    for (int c = 0; c < m_dim - 3; ++c) {
      k += m_count[static_cast<std::size_t>(c)] > 0 ? 1 : 0;
    }
    return k;
  }

  void invalidate() { m_valid = false; }

  // GDOP^2 and HDOP^2 of the current subset `mask`; false when the state is too poorly
  // conditioned to trust (the caller then asks computeDop).
  bool dops(std::uint32_t mask, double& gdop2, double& hdop2) {
    if (!m_valid) {
      rebuild(mask);
      if (!m_valid) {
        return false;
      }
    }
    double trN = 0.0, trH = 0.0;
    for (int i = 0; i < m_dim; ++i) {
      const bool used = i < 3 || m_count[static_cast<std::size_t>(i - 3)] > 0;
      trN += m_n[i][i];
      trH += used ? m_h[i][i] : 0.0;
    }
    if (!(trH > 0.0) || trH * trN > kConditionLimit || !(m_h[0][0] > 0.0) || !(m_h[1][1] > 0.0)) {
      m_valid = false; // leave the ill-conditioned state by a fresh inversion
      return false;
    }
    gdop2 = trH;
    hdop2 = m_h[0][0] + m_h[1][1];
    return true;
  }

private:
  void rankOne(const std::array<double, kMaxDim>& v, double sign) {
    const int d = m_dim;
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < d; ++j) {
        m_n[i][j] += sign * v[static_cast<std::size_t>(i)] * v[static_cast<std::size_t>(j)];
      }
    }
    if (!m_valid) {
      return;
    }
    std::array<double, kMaxDim> u{};
    double vu = 0.0;
    for (int i = 0; i < d; ++i) {
      double s = 0.0;
      for (int j = 0; j < d; ++j) {
        s += m_h[i][j] * v[static_cast<std::size_t>(j)];
      }
      u[static_cast<std::size_t>(i)] = s;
      vu += v[static_cast<std::size_t>(i)] * s;
    }
    const double den = 1.0 + sign * vu;
    if (!(std::abs(den) > kDenominatorFloor)) {
      m_valid = false;
      return;
    }
    const double f = sign / den;
    for (int i = 0; i < d; ++i) {
      const double fi = f * u[static_cast<std::size_t>(i)];
      for (int j = 0; j < d; ++j) {
        m_h[i][j] -= fi * u[static_cast<std::size_t>(j)];
      }
    }
  }

  // N from scratch for the subset (no accumulated rounding), and H from its Cholesky factor.
  void rebuild(std::uint32_t mask) {
    const int d = m_dim;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDim, kMaxDim> n = Eigen::MatrixXd::Zero(d, d);
    auto add = [&](const Row& r) {
      for (int i = 0; i < d; ++i) {
        for (int j = 0; j < d; ++j) {
          n(i, j) += r.v[static_cast<std::size_t>(i)] * r.v[static_cast<std::size_t>(j)];
        }
      }
    };
    for (const auto& r : m_certain) {
      add(r);
    }
    for (std::size_t i = 0; i < m_translucent.size(); ++i) {
      if ((mask >> i) & 1U) {
        add(m_translucent[i]);
      }
    }
    for (int c = 3; c < d; ++c) {
      if (m_count[static_cast<std::size_t>(c - 3)] == 0) {
        n(c, c) += 1.0;
      }
    }
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < d; ++j) {
        m_n[i][j] = n(i, j);
      }
    }
    const Eigen::LLT<decltype(n)> llt(n);
    m_valid = llt.info() == Eigen::Success;
    if (!m_valid) {
      return;
    }
    const decltype(n) h = llt.solve(decltype(n)::Identity(d, d));
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < d; ++j) {
        m_h[i][j] = h(i, j);
      }
    }
    m_valid = h.allFinite();
  }

  int m_dim;
  const std::vector<Row>& m_certain;
  const std::vector<Row>& m_translucent;
  std::array<int, kMaxDim - 3> m_count{};
  double m_n[kMaxDim][kMaxDim] = {};
  double m_h[kMaxDim][kMaxDim] = {};
  bool m_valid = false;
};

// Weighted quantile: the smallest value v with sum of weights of values <= v at least q * total.
// NaN counts as +infinity. Values are bucketed by the leading bits of their IEEE pattern (which
// orders positive doubles), and only the one bucket holding the quantile is sorted, so the cost is
// linear in the number of events and the answer exact.
double weightedQuantile(const std::vector<double>& value, const std::vector<double>& weight, double q, double total) {
  constexpr int kShift = 45; // 7 mantissa bits: 128 buckets per octave
  constexpr std::uint64_t kLow = std::bit_cast<std::uint64_t>(0.0625) >> kShift;
  constexpr int kBuckets = 32 * 128; // 2^-4 .. 2^28
  auto bucketOf = [&](double v) -> int {
    if (!(v < DopDistribution::kInf)) {
      return kBuckets + 1;
    }
    const std::uint64_t b = std::bit_cast<std::uint64_t>(std::max(v, 0.0)) >> kShift;
    if (b < kLow) {
      return 0;
    }
    return 1 + static_cast<int>(std::min<std::uint64_t>(b - kLow, kBuckets - 1));
  };
  std::vector<double> sums(kBuckets + 2, 0.0);
  for (std::size_t i = 0; i < value.size(); ++i) {
    sums[static_cast<std::size_t>(bucketOf(value[i]))] += weight[i];
  }
  const double target = q * total;
  double before = 0.0;
  int bucket = 0;
  for (; bucket < kBuckets + 1; ++bucket) {
    if (before + sums[static_cast<std::size_t>(bucket)] >= target) {
      break;
    }
    before += sums[static_cast<std::size_t>(bucket)];
  }
  if (bucket == kBuckets + 1) {
    return DopDistribution::kInf;
  }
  std::vector<std::pair<double, double>> inBucket;
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (bucketOf(value[i]) == bucket) {
      inBucket.emplace_back(value[i], weight[i]);
    }
  }
  std::sort(inBucket.begin(), inBucket.end());
  for (const auto& [v, w] : inBucket) {
    before += w;
    if (before >= target) {
      return v;
    }
  }
  return inBucket.empty() ? DopDistribution::kInf : inBucket.back().first;
}

void checkOptions(std::span<const TranslucentSatellite> translucent, const DopDistributionOptions& opts) {
  for (std::size_t i = 0; i < translucent.size(); ++i) {
    const double p = translucent[i].probability;
    if (!(p >= 0.0 && p <= 1.0)) {
      throw ConfigurationError("DOP distribution: probability of translucent satellite " + std::to_string(i) + " is " +
                               std::to_string(p) + ", expected a value in [0, 1]");
    }
  }
  if (opts.maxExact < 0 || opts.maxExact > kHardExactLimit) {
    throw ConfigurationError("DOP distribution: maxExact " + std::to_string(opts.maxExact) +
                             " outside 0..20 (2^20 events at most)");
  }
  if (opts.samples < 100) {
    throw ConfigurationError("DOP distribution: " + std::to_string(opts.samples) +
                             " Monte Carlo samples, expected at least 100");
  }
  if (opts.minUsable < 0 || !(opts.hdopMax > 0.0)) {
    throw ConfigurationError("DOP distribution: minUsable must be >= 0 and hdopMax > 0");
  }
}

// Events accumulated the same way by the exact and the Monte Carlo paths.
struct Accumulator {
  const DopDistributionOptions& opts;
  std::vector<double> gdop, hdop, weight;
  double total = 0.0, fix = 0.0, noSolution = 0.0, usable = 0.0, usable2 = 0.0;
  std::array<double, kGdopBinCount> bins{};

  void add(double w, int nUsable, double g, double h) {
    const bool solved = g < DopDistribution::kInf;
    gdop.push_back(solved ? g : DopDistribution::kInf);
    hdop.push_back(solved ? h : DopDistribution::kInf);
    weight.push_back(w);
    total += w;
    fix += (solved && nUsable >= opts.minUsable && h < opts.hdopMax) ? w : 0.0;
    noSolution += solved ? 0.0 : w;
    usable += w * nUsable;
    usable2 += w * nUsable * nUsable;
    bins[static_cast<std::size_t>(binOf(solved ? g : DopDistribution::kInf))] += w;
  }

  void finish(DopDistribution& out, bool exact) {
    out.pFix = fix;
    out.pNoSolution = noSolution;
    out.expectedUsable = usable;
    out.gdopBins = bins;
    out.gdopP50 = weightedQuantile(gdop, weight, 0.5, total);
    out.gdopP90 = weightedQuantile(gdop, weight, 0.9, total);
    out.hdopP50 = weightedQuantile(hdop, weight, 0.5, total);
    out.hdopP90 = weightedQuantile(hdop, weight, 0.9, total);
    if (!exact) {
      const double n = static_cast<double>(weight.size());
      auto se = [n](double p) { return std::sqrt(std::max(p * (1.0 - p), 0.0) / n); };
      out.pFixSe = se(fix);
      for (std::size_t b = 0; b < kGdopBinCount; ++b) {
        out.gdopBinsSe[b] = se(bins[b]);
      }
      const double var = std::max(usable2 - usable * usable, 0.0) * n / std::max(n - 1.0, 1.0);
      out.expectedUsableSe = std::sqrt(var / n);
    }
  }
};

Row makeRow(const LineOfSight& s, const std::string& systems, const DopOptions& opts) {
  Row r;
  const double az = s.azimuthDeg * kRadPerDeg, el = s.elevationDeg * kRadPerDeg;
  double w = 1.0;
  if (opts.elevationWeighting) {
    const double se = std::sin(el);
    w = se > 0.0 ? 1.0 / (1.0 + 1.0 / (se * se)) : 0.0;
  }
  const double sw = std::sqrt(w);
  r.v[0] = -std::cos(el) * std::sin(az) * sw;
  r.v[1] = -std::cos(el) * std::cos(az) * sw;
  r.v[2] = -std::sin(el) * sw;
  r.clock = 3 + static_cast<int>(systems.find(s.system));
  r.v[static_cast<std::size_t>(r.clock)] = sw;
  return r;
}

Dop dopOfSubset(std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans,
                std::uint32_t mask, const DopOptions& opts, std::vector<LineOfSight>& scratch) {
  scratch.assign(certain.begin(), certain.end());
  for (std::size_t i = 0; i < trans.size(); ++i) {
    if ((mask >> i) & 1U) {
      scratch.push_back(trans[i].los);
    }
  }
  return computeDop(scratch, opts);
}

void enumerateExact(std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans,
                    const DopDistributionOptions& opts, Accumulator& acc, DopDistribution& out) {
  const int n = static_cast<int>(trans.size());
  const std::uint32_t count = 1U << n;
  std::vector<LineOfSight> scratch;
  if (n == 0) { // nothing uncertain: exactly the deterministic DOP
    const Dop d = computeDop(certain, opts.dop);
    acc.add(1.0, static_cast<int>(certain.size()), d.available ? d.gdop : DopDistribution::kInf, d.hdop);
    if (opts.keepEvents) {
      out.events.push_back({0, 1.0, d});
    }
    return;
  }
  std::string systems;
  auto addSystem = [&](char s) {
    if (systems.find(s) == std::string::npos) {
      systems += s;
    }
  };
  for (const auto& s : certain) {
    addSystem(s.system);
  }
  for (const auto& t : trans) {
    addSystem(t.los.system);
  }
  std::sort(systems.begin(), systems.end());
  if (systems.size() > static_cast<std::size_t>(kMaxDim - 3)) {
    throw ConfigurationError("DOP distribution: more than 8 satellite systems");
  }
  const int dim = 3 + static_cast<int>(systems.size());
  std::vector<Row> certainRows, transRows;
  for (const auto& s : certain) {
    certainRows.push_back(makeRow(s, systems, opts.dop));
  }
  for (const auto& t : trans) {
    transRows.push_back(makeRow(t.los, systems, opts.dop));
  }
  // P(mask) = low[mask & lowMask] * high[mask >> half]: every event's probability is one product
  // of two exact tables, no running product to drift.
  const int half = n / 2;
  auto table = [&](int from, int bits) {
    std::vector<double> t(std::size_t{1} << bits);
    for (std::size_t m = 0; m < t.size(); ++m) {
      double p = 1.0;
      for (int b = 0; b < bits; ++b) {
        const double pi = trans[static_cast<std::size_t>(from + b)].probability;
        p *= ((m >> b) & 1U) ? pi : 1.0 - pi;
      }
      t[m] = p;
    }
    return t;
  };
  const std::vector<double> low = table(0, half), high = table(half, n - half);
  const std::uint32_t lowMask = (1U << half) - 1U;
  acc.gdop.reserve(count);
  acc.hdop.reserve(count);
  acc.weight.reserve(count);
  NormalInverse state(dim, certainRows, transRows);
  std::uint32_t mask = 0;
  const int nCertain = static_cast<int>(certain.size());
  for (std::uint32_t step = 0; step < count; ++step) {
    if (step > 0) {
      const int bit = std::countr_zero(step); // Gray code: one satellite in or out per step
      mask ^= 1U << bit;
      state.toggle(bit, ((mask >> bit) & 1U) != 0U);
      if (step % kRefreshEvery == 0) {
        state.invalidate();
      }
    }
    const int used = nCertain + std::popcount(mask);
    const double p = low[mask & lowMask] * high[mask >> half];
    double g = DopDistribution::kInf, h = DopDistribution::kInf;
    Dop full;
    const bool enough = used >= 3 + state.systemsPresent();
    double g2 = 0.0, h2 = 0.0;
    if (enough && state.dops(mask, g2, h2) && !opts.keepEvents) {
      g = std::sqrt(g2);
      h = std::sqrt(h2);
    } else if (enough) { // poorly conditioned (or a full Dop wanted): the reference computation
      full = dopOfSubset(certain, trans, mask, opts.dop, scratch);
      if (full.available) {
        g = full.gdop;
        h = full.hdop;
      }
    } else {
      full.satellites = used;
    }
    acc.add(p, used, g, h);
    if (opts.keepEvents) {
      out.events.push_back({mask, p, full});
    }
  }
}

} // namespace

DopDistribution computeDopDistribution(std::span<const LineOfSight> certainIn,
                                       std::span<const TranslucentSatellite> translucentIn,
                                       const DopDistributionOptions& opts) {
  checkOptions(translucentIn, opts);
  std::vector<LineOfSight> certain(certainIn.begin(), certainIn.end());
  std::vector<TranslucentSatellite> trans;
  for (const auto& t : translucentIn) {
    if (t.probability == 1.0) {
      certain.push_back(t.los);
    } else if (t.probability > 0.0) {
      trans.push_back(t);
    }
  }
  DopDistribution out;
  out.certain = static_cast<int>(certain.size());
  out.translucent = static_cast<int>(trans.size());
  Accumulator acc{opts, {}, {}, {}};
  if (out.translucent <= opts.maxExact) {
    out.exact = true;
    enumerateExact(certain, trans, opts, acc, out);
    out.evaluated = std::uint64_t{1} << out.translucent;
  } else {
    out.exact = false;
    out.note = std::to_string(out.translucent) + " translucent satellites > " + std::to_string(opts.maxExact) +
               ": Monte Carlo with " + std::to_string(opts.samples) + " draws (standard errors given)";
    std::mt19937_64 rng(opts.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<LineOfSight> subset;
    const double w = 1.0 / opts.samples;
    for (int s = 0; s < opts.samples; ++s) {
      subset = certain;
      for (const auto& t : trans) {
        if (u(rng) < t.probability) {
          subset.push_back(t.los);
        }
      }
      const Dop d = computeDop(subset, opts.dop);
      acc.add(w, static_cast<int>(subset.size()), d.available ? d.gdop : DopDistribution::kInf, d.hdop);
    }
    out.evaluated = static_cast<std::uint64_t>(opts.samples);
  }
  acc.finish(out, out.exact);
  return out;
}

} // namespace gnssray
