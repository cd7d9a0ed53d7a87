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
constexpr int kRefreshEvery = 256;         // Gray steps between fresh inversions (bounds drift)
constexpr double kConditionLimit = 1e6;    // tr(N) tr(H) above this: recompute with computeDop
constexpr double kDenominatorFloor = 1e-8; // Sherman-Morrison step through a near-singular state

// One row of the (weighted) geometry matrix: sqrt(w) [-cos el sin az, -cos el cos az, -sin el,
// 1 in the system's clock column], as in computeDop.
struct Row {
  std::array<double, kMaxDim> v{};
  int clock = 0; // column of the system clock
};

// Bin of kGdopBinEdges (unit-wide bins from 3 to 8): O(1), no search.
int binOf(double gdop) {
  static_assert(kGdopBinEdges.front() == 3.0 && kGdopBinEdges.back() == 8.0 && kGdopBinEdges.size() == 6);
  if (!(gdop < 8.0)) {
    return 6; // > 8 and no solution
  }
  return gdop < 3.0 ? 0 : static_cast<int>(gdop) - 2;
}

// Normal matrix N = sum of row row^T over the satellites in use, plus a unit pseudo-observation
// e_c e_c^T on the clock column of every system with no satellite in use (that column would
// otherwise be empty; with the unit diagonal the inverse is block diagonal and the other block is
// exactly the inverse for the systems present). H = N^-1 is carried by Sherman-Morrison steps
// while the state is well conditioned and recomputed from scratch otherwise. D = 3 + systems, a
// compile-time size so the small loops unroll.
template <int D>
class NormalInverse {
  using Vec = Eigen::Matrix<double, D, 1>;

public:
  NormalInverse(const std::vector<Row>& certain, const std::vector<Row>& translucent, std::uint32_t mask)
      : m_certain(certain), m_translucent(translucent) {
    for (const auto& r : m_certain) {
      ++m_count[static_cast<std::size_t>(r.clock - 3)];
    }
    for (std::size_t i = 0; i < m_translucent.size(); ++i) {
      if ((mask >> i) & 1U) {
        ++m_count[static_cast<std::size_t>(m_translucent[i].clock - 3)];
      }
    }
    for (int c = 0; c < D - 3; ++c) {
      m_present += m_count[static_cast<std::size_t>(c)] > 0 ? 1 : 0;
    }
    rebuild(mask);
  }

  void toggle(int index, bool add) {
    const Row& r = m_translucent[static_cast<std::size_t>(index)];
    auto& count = m_count[static_cast<std::size_t>(r.clock - 3)];
    if (add) {
      rankOne(r.v, 1.0);
      if (count++ == 0) {
        ++m_present;
        unitRankOne(r.clock, -1.0);
      }
    } else {
      if (--count == 0) {
        --m_present;
        unitRankOne(r.clock, 1.0);
      }
      rankOne(r.v, -1.0);
    }
  }

  int systemsPresent() const { return m_present; }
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
    double trH = m_h(0, 0) + m_h(1, 1) + m_h(2, 2);
    for (int c = 3; c < D; ++c) {
      trH += m_count[static_cast<std::size_t>(c - 3)] > 0 ? m_h(c, c) : 0.0;
    }
    // tr(N) tr(H) bounds the condition number from above: a small product proves the subset is
    // far from the singular threshold computeDop applies (relative eigenvalue 1e-10).
    if (!(trH > 0.0) || trH * m_trN > kConditionLimit || !(m_h(0, 0) > 0.0) || !(m_h(1, 1) > 0.0)) {
      m_valid = false; // leave the ill-conditioned state by a fresh inversion
      return false;
    }
    gdop2 = trH;
    hdop2 = m_h(0, 0) + m_h(1, 1);
    return true;
  }

private:
  void rankOne(const std::array<double, kMaxDim>& row, double sign) {
    const Eigen::Map<const Vec> v(row.data());
    m_trN += sign * v.squaredNorm();
    if (!m_valid) {
      return;
    }
    const Vec u = m_h * v; // H symmetric: H v is also v^T H
    update(u, 1.0 + sign * v.dot(u), sign);
  }

  // rankOne with the unit vector of column c: H e_c is a column of H.
  void unitRankOne(int c, double sign) {
    m_trN += sign;
    if (!m_valid) {
      return;
    }
    const Vec u = m_h.col(c);
    update(u, 1.0 + sign * m_h(c, c), sign);
  }

  void update(const Vec& u, double den, double sign) {
    if (!(std::abs(den) > kDenominatorFloor)) {
      m_valid = false;
      return;
    }
    m_h.noalias() -= (sign / den) * u * u.transpose();
  }

  // N from scratch for the subset (no accumulated rounding), and H from its Cholesky factor.
  void rebuild(std::uint32_t mask) {
    Eigen::Matrix<double, D, D> n = Eigen::Matrix<double, D, D>::Zero();
    auto add = [&](const Row& r) {
      const Eigen::Map<const Eigen::Matrix<double, D, 1>> v(r.v.data());
      n.noalias() += v * v.transpose();
    };
    for (const auto& r : m_certain) {
      add(r);
    }
    for (std::size_t i = 0; i < m_translucent.size(); ++i) {
      if ((mask >> i) & 1U) {
        add(m_translucent[i]);
      }
    }
    for (int c = 3; c < D; ++c) {
      if (m_count[static_cast<std::size_t>(c - 3)] == 0) {
        n(c, c) += 1.0;
      }
    }
    m_trN = n.trace();
    const Eigen::LLT<Eigen::Matrix<double, D, D>> llt(n);
    m_valid = llt.info() == Eigen::Success;
    if (!m_valid) {
      return;
    }
    const Eigen::Matrix<double, D, D> h = llt.solve(Eigen::Matrix<double, D, D>::Identity());
    m_h = h;
    // Cholesky succeeds on some singular matrices through rounding: keep H only when the
    // subset is well conditioned (the same bound as dops()).
    m_valid = h.allFinite() && h.trace() * m_trN <= kConditionLimit;
  }

  const std::vector<Row>& m_certain;
  const std::vector<Row>& m_translucent;
  std::array<int, kMaxDim - 3> m_count{};
  int m_present = 0;
  double m_trN = 0.0;
  Eigen::Matrix<double, D, D> m_h = Eigen::Matrix<double, D, D>::Zero();
  bool m_valid = false;
};

// Weighted quantiles: for each q the smallest value v with the weights of values <= v summing to
// at least q * total. Infinity (no solution) sorts last. Values are bucketed as they arrive by
// the leading bits of their IEEE pattern (which orders positive doubles); only the buckets holding
// a quantile are sorted, so the cost is linear in the number of events and the answer exact.
class QuantileSketch {
public:
  static constexpr int kShift = 45;         // 7 mantissa bits: 128 buckets per octave
  static constexpr int kBuckets = 32 * 128; // 2^-4 .. 2^28, then one for infinity
  static constexpr std::uint64_t kLow = std::bit_cast<std::uint64_t>(0.0625) >> kShift;

  QuantileSketch() : m_sums(kBuckets + 1, 0.0) {}
  void reserve(std::size_t n) {
    m_value.reserve(n);
    m_key.reserve(n);
  }
  void add(double v, double w) {
    const std::uint64_t b = std::bit_cast<std::uint64_t>(std::max(v, 0.0)) >> kShift;
    const std::uint64_t k =
        !(v < DopDistribution::kInf) ? kBuckets : std::min<std::uint64_t>(b < kLow ? 0 : b - kLow, kBuckets - 1);
    m_value.push_back(v);
    m_key.push_back(static_cast<std::uint16_t>(k));
    m_sums[k] += w;
  }
  /// The quantiles q[0] and q[1] (one pass over the events for both).
  std::array<double, 2> quantiles(std::array<double, 2> q, double total, const std::vector<double>& weight) const {
    std::array<double, 2> before{}, out{DopDistribution::kInf, DopDistribution::kInf};
    std::array<std::size_t, 2> bucket{};
    std::array<std::vector<std::pair<double, double>>, 2> inBucket;
    for (std::size_t n = 0; n < 2; ++n) {
      for (; bucket[n] < kBuckets; ++bucket[n]) {
        if (before[n] + m_sums[bucket[n]] >= q[n] * total) {
          break;
        }
        before[n] += m_sums[bucket[n]];
      }
    }
    for (std::size_t i = 0; i < m_key.size(); ++i) {
      for (std::size_t n = 0; n < 2; ++n) {
        if (m_key[i] == bucket[n]) {
          inBucket[n].emplace_back(m_value[i], weight[i]);
        }
      }
    }
    for (std::size_t n = 0; n < 2; ++n) {
      if (bucket[n] == kBuckets) {
        continue; // the quantile falls on events without a solution
      }
      auto& in = inBucket[n];
      std::sort(in.begin(), in.end());
      out[n] = in.back().first; // reached only through rounding of the running sum
      for (const auto& [v, w] : in) {
        before[n] += w;
        if (before[n] >= q[n] * total) {
          out[n] = v;
          break;
        }
      }
    }
    return out;
  }

private:
  std::vector<double> m_value;
  std::vector<std::uint16_t> m_key;
  std::vector<double> m_sums;
};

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
  QuantileSketch gdop, hdop;
  std::vector<double> weight;
  double total = 0.0, fix = 0.0, noSolution = 0.0, usable = 0.0, usable2 = 0.0;
  std::array<double, kGdopBinCount> bins{};

  void reserve(std::size_t n) {
    gdop.reserve(n);
    hdop.reserve(n);
    weight.reserve(n);
  }

  void add(double w, int nUsable, double g, double h) {
    const bool solved = g < DopDistribution::kInf;
    gdop.add(solved ? g : DopDistribution::kInf, w);
    hdop.add(solved ? h : DopDistribution::kInf, w);
    weight.push_back(w);
    total += w;
    fix += (solved && nUsable >= opts.minUsable && h < opts.hdopMax) ? w : 0.0;
    noSolution += solved ? 0.0 : w;
    const double nu = nUsable;
    usable += w * nu;
    usable2 += w * nu * nu;
    bins[static_cast<std::size_t>(binOf(solved ? g : DopDistribution::kInf))] += w;
  }

  void finish(DopDistribution& out, bool exact) {
    out.pFix = fix;
    out.pNoSolution = noSolution;
    out.expectedUsable = usable;
    out.gdopBins = bins;
    const auto g = gdop.quantiles({0.5, 0.9}, total, weight);
    const auto h = hdop.quantiles({0.5, 0.9}, total, weight);
    out.gdopP50 = g[0];
    out.gdopP90 = g[1];
    out.hdopP50 = h[0];
    out.hdopP90 = h[1];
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

struct GrayInput {
  std::span<const LineOfSight> certain;
  const std::vector<TranslucentSatellite>& trans;
  const std::vector<Row>& certainRows;
  const std::vector<Row>& transRows;
  const std::vector<double>& low;
  const std::vector<double>& high;
  std::uint32_t lowMask;
  int half;
  std::uint32_t count;
};

// The 2^n subsets in Gray-code order: each step adds or removes one satellite, one or two
// Sherman-Morrison steps on H. The top two bits split the events into four independent chains
// walked side by side (the same Gray step in each), so that the processor overlaps their
// dependency chains (each step waits for the previous H).
template <int D>
void runGray(const GrayInput& in, const DopDistributionOptions& opts, Accumulator& acc, DopDistribution& out) {
  const int n = static_cast<int>(in.transRows.size());
  const int chainBits = n >= 4 ? 2 : 0;
  constexpr int kChains = 4;
  const int chains = 1 << chainBits;
  const std::uint32_t steps = in.count >> chainBits;
  acc.reserve(in.count);
  std::vector<LineOfSight> scratch;
  std::vector<NormalInverse<D>> state;
  std::array<std::uint32_t, kChains> mask{};
  std::array<int, kChains> used{};
  for (int c = 0; c < chains; ++c) {
    mask[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(c) << (n - chainBits);
    state.emplace_back(in.certainRows, in.transRows, mask[static_cast<std::size_t>(c)]);
    used[static_cast<std::size_t>(c)] =
        static_cast<int>(in.certain.size()) + std::popcount(mask[static_cast<std::size_t>(c)]);
  }
  for (std::uint32_t step = 0; step < steps; ++step) {
    const int bit = step > 0 ? std::countr_zero(step) : -1;
    for (int c = 0; c < chains; ++c) {
      auto& st = state[static_cast<std::size_t>(c)];
      auto& m = mask[static_cast<std::size_t>(c)];
      auto& u = used[static_cast<std::size_t>(c)];
      if (bit >= 0) {
        m ^= 1U << bit;
        const bool added = ((m >> bit) & 1U) != 0U;
        u += added ? 1 : -1;
        st.toggle(bit, added);
        if (step % kRefreshEvery == 0) {
          st.invalidate();
        }
      }
      const double p = in.low[m & in.lowMask] * in.high[m >> in.half];
      double g = DopDistribution::kInf, h = DopDistribution::kInf;
      Dop full;
      const bool enough = u >= 3 + st.systemsPresent();
      double g2 = 0.0, h2 = 0.0;
      if (enough && !opts.keepEvents && st.dops(m, g2, h2)) {
        g = std::sqrt(g2);
        h = std::sqrt(h2);
      } else if (enough) { // poorly conditioned (or a full Dop wanted): the reference computation
        full = dopOfSubset(in.certain, in.trans, m, opts.dop, scratch);
        if (full.available) {
          g = full.gdop;
          h = full.hdop;
        }
      } else {
        full.satellites = u;
      }
      acc.add(p, u, g, h);
      if (opts.keepEvents) {
        out.events.push_back({m, p, full});
      }
    }
  }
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
  const GrayInput in{certain, trans, certainRows, transRows, low, high, lowMask, half, count};
  switch (dim) {
  case 4: runGray<4>(in, opts, acc, out); break;
  case 5: runGray<5>(in, opts, acc, out); break;
  case 6: runGray<6>(in, opts, acc, out); break;
  case 7: runGray<7>(in, opts, acc, out); break;
  case 8: runGray<8>(in, opts, acc, out); break;
  case 9: runGray<9>(in, opts, acc, out); break;
  case 10: runGray<10>(in, opts, acc, out); break;
  default: runGray<kMaxDim>(in, opts, acc, out); break;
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
