#include "gnssray/nav/dop_distribution.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "nav/dop_distribution_detail.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>

namespace gnssray {

namespace {

constexpr int kMaxDim = 3 + 8;             // position + up to 8 system clocks
constexpr int kHardExactLimit = 20;        // 2^20 events at most, whatever the options say
constexpr int kRefreshEvery = 1024;        // Gray steps between fresh inversions (bounds drift)
constexpr double kConditionLimit = 1e4;    // tr(N) tr(H) above this: rebuild, or computeDop
constexpr double kDenominatorFloor = 1e-6; // Sherman-Morrison step through a near-singular state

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

// The exact enumeration walks the 2^n subsets in Gray-code order, so that each step adds or
// removes one satellite: one Sherman-Morrison step on H = N^-1, N = sum of row row^T over the
// satellites in use plus a unit pseudo-observation e_c e_c^T on the clock column of every system
// with no satellite in use (that column would otherwise be empty; with the unit diagonal the
// inverse is block diagonal and the other block is exactly the inverse for the systems present).
// H is carried by the rank-one steps while the subset is well conditioned and recomputed from
// scratch otherwise, and every kRefreshEvery steps (which bounds the drift; tests/nav compare
// every subset with a fresh computeDop).
//
// The top two bits of the mask split the walk into four independent chains that take the same
// Gray step at the same time (the toggled satellite is one of the low bits, so it is added or
// removed in all four at once). The chains are the four lanes of a vector: H is stored packed
// (upper triangle, D (D + 1) / 2 entries of four lanes), D = 3 + systems is a compile-time size so
// every index is a constant, and one rank-one step is about D (D + 1) / 2 + 4 D multiply-adds on
// four chains at once, without a branch. Only the clock column's pseudo-observation (a system
// gaining its first or losing its last satellite) differs between the chains: a second rank-one
// step with a per-lane sign, zero in the lanes it does not concern.
// The loops over 0..D-1 below are unrolled completely (every index a compile-time constant, H
// in registers) in the optimised builds. Under AddressSanitizer (CI's clang -O1 ASan + UBSan +
// libFuzzer-coverage build) they stay loops: the same operations in the same order, so the same
// results, but the unrolled kernels, instrumented, took this file 2-3 minutes of compile there
// (the longest object in the build) for code that runs there only on small cases.
#if defined(__SANITIZE_ADDRESS__)
#define GNSSRAY_UNROLL_FIXED
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GNSSRAY_UNROLL_FIXED
#endif
#endif
#ifndef GNSSRAY_UNROLL_FIXED
#define GNSSRAY_UNROLL_FIXED _Pragma("GCC unroll 16")
#endif

constexpr int kLanes = 4;
using Lanes4 = double __attribute__((vector_size(kLanes * sizeof(double))));
using LaneMask = decltype(Lanes4{} < Lanes4{});

// A geometry row for the rank-one steps: its four non-zero entries and the clock column.
struct GrayRow {
  double x = 0, y = 0, z = 0, s = 0, norm2 = 0; // norm2 = |row|^2 (its part of tr N)
  int clock = 3;
};

template <int D>
constexpr int packedIndex(int i, int j) {
  return i <= j ? i * D - i * (i - 1) / 2 + (j - i) : packedIndex<D>(j, i);
}

// packedIndex<D>(i, c) for a runtime clock column c, by table.
template <int D>
constexpr std::array<std::array<int, D>, D> kColumn = [] {
  std::array<std::array<int, D>, D> t{};
  for (int i = 0; i < D; ++i) {
    for (int c = 0; c < D; ++c) {
      t[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)] = packedIndex<D>(i, c);
    }
  }
  return t;
}();

template <int D>
struct LaneState {
  static constexpr int kPacked = D * (D + 1) / 2;
  Lanes4 h[kPacked] = {}; // H, upper triangle by rows; lane = chain
  Lanes4 trN = {};        // tr N (bounds the condition number with tr H)
  Lanes4 present[D] = {}; // 1 where clock column c (3..D-1) has a satellite in use, else 0
  std::array<std::uint32_t, kLanes> mask{};
  std::array<int, kLanes> used{}, systems{};
  std::array<std::array<int, D>, kLanes> count{}; // satellites in use per clock column
  std::array<bool, kLanes> valid{};

  double at(int i, int j, int lane) const { return h[packedIndex<D>(i, j)][lane]; }
  void clearLane(int lane) {
    for (auto& e : h) {
      e[lane] = 0.0; // a zero H keeps the rank-one steps finite until the lane is rebuilt
    }
  }
};

// H -= k u u^T, k per lane (the upper triangle only: H stays exactly symmetric).
template <int D>
[[gnu::always_inline]] inline void symmetricUpdate(Lanes4* h, const Lanes4* u, const Lanes4& k) {
  GNSSRAY_UNROLL_FIXED
  for (int i = 0; i < D; ++i) {
    const Lanes4 t = k * u[i];
    GNSSRAY_UNROLL_FIXED
    for (int j = i; j < D; ++j) {
      h[packedIndex<D>(i, j)] -= t * u[j];
    }
  }
}

// Sherman-Morrison for N +- v v^T with v = (x, y, z, 0.., s in column c): u = H v,
// H -= sigma u u^T / (1 + sigma v^T u). Lanes whose denominator is below the floor (a step
// through a near-singular N) are flagged in `bad`.
template <int D>
[[gnu::always_inline]] inline void rowUpdate(Lanes4* h, const GrayRow& r, double sigma, LaneMask& bad) {
  const auto& col = kColumn<D>[static_cast<std::size_t>(r.clock)];
  Lanes4 u[D];
  GNSSRAY_UNROLL_FIXED
  for (int i = 0; i < D; ++i) {
    u[i] = (h[packedIndex<D>(i, 0)] * r.x + h[packedIndex<D>(i, 1)] * r.y) +
           (h[packedIndex<D>(i, 2)] * r.z + h[col[static_cast<std::size_t>(i)]] * r.s);
  }
  // u_c again from the column (u[c] with c a runtime index would leave the registers).
  const Lanes4 uc =
      (h[col[0]] * r.x + h[col[1]] * r.y) + (h[col[2]] * r.z + h[col[static_cast<std::size_t>(r.clock)]] * r.s);
  const Lanes4 den = 1.0 + sigma * ((r.x * u[0] + r.y * u[1]) + (r.z * u[2] + r.s * uc));
  bad |= ~((den > kDenominatorFloor) | (den < -kDenominatorFloor));
  const Lanes4 k = sigma / den;
  symmetricUpdate<D>(h, u, k);
}

// The same for N +- e_c e_c^T with a per-lane sign (0: no change in that lane).
template <int D>
[[gnu::always_inline]] inline void unitUpdate(Lanes4* h, int c, const Lanes4& sigma, LaneMask& bad) {
  const auto& col = kColumn<D>[static_cast<std::size_t>(c)];
  Lanes4 u[D];
  GNSSRAY_UNROLL_FIXED
  for (int i = 0; i < D; ++i) {
    u[i] = h[col[static_cast<std::size_t>(i)]];
  }
  const Lanes4 den = 1.0 + sigma * h[col[static_cast<std::size_t>(c)]];
  bad |= ~((den > kDenominatorFloor) | (den < -kDenominatorFloor));
  const Lanes4 k = sigma / den;
  symmetricUpdate<D>(h, u, k);
}

struct GrayInput {
  std::span<const LineOfSight> certain;
  const std::vector<TranslucentSatellite>& trans;
  const std::vector<Row>& certainRows;
  const std::vector<Row>& transRows;
  const DopOptions& dop;
  int chainBits = 0;
};

// N from scratch for lane `lane`'s subset (no accumulated rounding), and H from its Cholesky
// factor; the lane stays invalid (and zero) when the subset is not well conditioned.
template <int D>
void rebuildLane(LaneState<D>& st, int lane, const GrayInput& in) {
  Eigen::Matrix<double, D, D> n = Eigen::Matrix<double, D, D>::Zero();
  auto add = [&](const Row& r) {
    const Eigen::Map<const Eigen::Matrix<double, D, 1>> v(r.v.data());
    n.noalias() += v * v.transpose();
  };
  for (const auto& r : in.certainRows) {
    add(r);
  }
  const std::uint32_t mask = st.mask[static_cast<std::size_t>(lane)];
  for (std::size_t i = 0; i < in.transRows.size(); ++i) {
    if ((mask >> i) & 1U) {
      add(in.transRows[i]);
    }
  }
  for (int c = 3; c < D; ++c) {
    if (st.count[static_cast<std::size_t>(lane)][static_cast<std::size_t>(c)] == 0) {
      n(c, c) += 1.0;
    }
  }
  st.trN[lane] = n.trace();
  auto& valid = st.valid[static_cast<std::size_t>(lane)];
  const Eigen::LLT<Eigen::Matrix<double, D, D>> llt(n);
  valid = llt.info() == Eigen::Success;
  if (valid) {
    const Eigen::Matrix<double, D, D> h = llt.solve(Eigen::Matrix<double, D, D>::Identity());
    // Cholesky succeeds on some singular matrices through rounding: keep H only when the
    // subset is well conditioned (the same bound as laneDops).
    valid = h.allFinite() && h.trace() * st.trN[lane] <= kConditionLimit;
    for (int i = 0; valid && i < D; ++i) {
      for (int j = i; j < D; ++j) {
        st.h[packedIndex<D>(i, j)][lane] = h(i, j);
      }
    }
  }
  if (!valid) {
    st.clearLane(lane);
  }
}

// GDOP^2 and HDOP^2 of a lane from its H; false when the subset is too poorly conditioned to trust
// (tr N tr H bounds the condition number from above: a small product proves the subset is far
// from the singular threshold computeDop applies, relative eigenvalue 1e-10). The vector test in
// grayKernel is the same, lane by lane.
template <int D>
bool laneDops(const LaneState<D>& st, int lane, double& gdop2, double& hdop2) {
  double trH = st.at(0, 0, lane) + st.at(1, 1, lane) + st.at(2, 2, lane);
  for (int c = 3; c < D; ++c) {
    trH += st.present[c][lane] * st.at(c, c, lane);
  }
  if (!(trH > 0.0) || trH * st.trN[lane] > kConditionLimit || !(st.at(0, 0, lane) > 0.0) ||
      !(st.at(1, 1, lane) > 0.0)) {
    return false;
  }
  gdop2 = trH;
  hdop2 = st.at(0, 0, lane) + st.at(1, 1, lane);
  return true;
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

// Weighted quantiles: for each q the smallest value v with the weights of values <= v summing to
// at least q * total. Infinity (no solution) sorts last. Values are bucketed as they arrive by
// the leading bits of their IEEE pattern (which orders positive doubles), each bucket keeping its
// weight and a list of its events; only the buckets holding a quantile are sorted, so the cost is
// linear in the number of events and the answer exact.
class QuantileSketch {
public:
  static constexpr int kShift = 44;         // 8 mantissa bits: 256 buckets per octave
  static constexpr int kBuckets = 16 * 256; // 2^-3 .. 2^13 (outside: the end buckets), then infinity
  static constexpr std::uint64_t kLow = std::bit_cast<std::uint64_t>(0.125) >> kShift;
  static constexpr std::uint32_t kEnd = 0xFFFFFFFFU; // end of a bucket's list

  struct Bucket {
    double weight = 0.0;
    std::uint32_t head = kEnd; // last event added, then next[event] ...
  };
  // Storage reused between estimates (see EventBuffers).
  struct Storage {
    std::vector<Bucket> buckets;
    std::vector<std::uint32_t> next;
  };

  QuantileSketch(Storage& s, std::size_t events) : m_buckets(s.buckets), m_next(s.next) {
    m_buckets.assign(kBuckets + 1, Bucket{});
    m_next.resize(events);
  }
  static std::size_t bucketOf(double v) {
    const std::uint64_t b = std::bit_cast<std::uint64_t>(std::max(v, 0.0)) >> kShift;
    return !(v < DopDistribution::kInf) ? kBuckets : std::min<std::uint64_t>(b < kLow ? 0 : b - kLow, kBuckets - 1);
  }
  // Event i with value v and weight w.
  void add(std::size_t i, double v, double w) {
    Bucket& b = m_buckets[bucketOf(v)];
    b.weight += w;
    m_next[i] = b.head;
    b.head = static_cast<std::uint32_t>(i);
  }
  /// The quantiles q[0] and q[1] of the events' `value` with weights `weight`.
  std::array<double, 2> quantiles(std::array<double, 2> q, double total, const std::vector<double>& value,
                                  const std::vector<double>& weight) const {
    std::array<double, 2> out{DopDistribution::kInf, DopDistribution::kInf};
    for (std::size_t n = 0; n < 2; ++n) {
      double before = 0.0;
      std::size_t bucket = 0;
      for (; bucket < kBuckets; ++bucket) {
        if (before + m_buckets[bucket].weight >= q[n] * total) {
          break;
        }
        before += m_buckets[bucket].weight;
      }
      if (bucket == kBuckets) {
        continue; // the quantile falls on events without a solution
      }
      std::vector<std::pair<double, double>> in;
      for (std::uint32_t i = m_buckets[bucket].head; i != kEnd; i = m_next[i]) {
        in.emplace_back(value[i], weight[i]);
      }
      std::sort(in.begin(), in.end());
      out[n] = in.back().first; // reached only through rounding of the running sum
      for (const auto& [v, w] : in) {
        before += w;
        if (before >= q[n] * total) {
          out[n] = v;
          break;
        }
      }
    }
    return out;
  }

private:
  std::vector<Bucket>& m_buckets;
  std::vector<std::uint32_t>& m_next;
};

// Running sums over the events, each added in event order.
struct EventSums {
  double total = 0.0, fix = 0.0, noSolution = 0.0, usable = 0.0, usable2 = 0.0;
  std::array<double, kGdopBinCount> bins{};
};

// The events of one estimate (exact or Monte Carlo): their GDOP, HDOP and probability stored for
// the quantiles, and the sums. add() is called for i = 0, 1, ... in order, with the sums in a
// local EventSums (so that they stay in registers: the stores to the arrays could alias members).
struct Accumulator {
  int minUsable = 0;
  double hdopMax = 0.0;
  std::vector<double>& gdop;
  std::vector<double>& hdop;
  std::vector<double>& weight;
  QuantileSketch gdopSketch, hdopSketch;
  EventSums sums;

  // Event i: GDOP g and HDOP h (+infinity or NaN without a solution), probability w, usable
  // satellites nUsable.
  [[gnu::always_inline]] void add(EventSums& s, std::size_t i, double g, double h, double w, int nUsable) {
    const bool solved = g < DopDistribution::kInf;
    g = solved ? g : DopDistribution::kInf;
    h = solved ? h : DopDistribution::kInf;
    gdop[i] = g;
    hdop[i] = h;
    weight[i] = w;
    gdopSketch.add(i, g, w);
    hdopSketch.add(i, h, w);
    s.total += w;
    s.fix += (solved && nUsable >= minUsable && h < hdopMax) ? w : 0.0;
    s.noSolution += solved ? 0.0 : w;
    const double nu = nUsable;
    s.usable += w * nu;
    s.usable2 += w * nu * nu;
    s.bins[static_cast<std::size_t>(binOf(g))] += w;
  }

  void finish(DopDistribution& out, bool exact) {
    out.pFix = sums.fix;
    out.pNoSolution = sums.noSolution;
    out.expectedUsable = sums.usable;
    out.gdopBins = sums.bins;
    const auto g = gdopSketch.quantiles({0.5, 0.9}, sums.total, gdop, weight);
    const auto h = hdopSketch.quantiles({0.5, 0.9}, sums.total, hdop, weight);
    out.gdopP50 = g[0];
    out.gdopP90 = g[1];
    out.hdopP50 = h[0];
    out.hdopP90 = h[1];
    if (!exact) {
      const double n = static_cast<double>(weight.size());
      auto se = [n](double p) { return std::sqrt(std::max(p * (1.0 - p), 0.0) / n); };
      out.pFixSe = se(sums.fix);
      for (std::size_t b = 0; b < kGdopBinCount; ++b) {
        out.gdopBinsSe[b] = se(sums.bins[b]);
      }
      const double var = std::max(sums.usable2 - sums.usable * sums.usable, 0.0) * n / std::max(n - 1.0, 1.0);
      out.expectedUsableSe = std::sqrt(var / n);
    }
  }
};

// Per-event storage reused between estimates of one thread (no page faults and zero-filling per
// estimate), released after estimates larger than kKeptEvents.
struct EventBuffers {
  static constexpr std::size_t kKeptEvents = std::size_t{1} << 18; // 8 MB per thread at most
  std::vector<double> gdop, hdop, weight;
  QuantileSketch::Storage gdopSketch, hdopSketch;

  Accumulator accumulator(const DopDistributionOptions& opts, std::size_t events) {
    gdop.resize(events);
    hdop.resize(events);
    weight.resize(events);
    return {opts.minUsable, opts.hdopMax, gdop, hdop, weight, {gdopSketch, events}, {hdopSketch, events}, {}};
  }
  void release() {
    if (gdop.capacity() > kKeptEvents) {
      *this = {};
    }
  }
};

// The walk. Event i = step * chains + chain is the subset (chain << (n - chainBits)) ^
// gray(step); sink(i, mask, used, gdop, hdop) receives it, in that order (+infinity without a
// solution). Compiled twice on x86-64, for AVX2 (one register per four-lane vector) and the
// baseline (two SSE2 registers), chosen at load time; both round identically (no fused
// multiply-add). The sink is copied into the kernel (its sums then stay in registers).
template <int D, class Sink>
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void grayKernel(const GrayInput& in, Sink& sinkOut) {
  Sink sink = sinkOut;
  const int n = static_cast<int>(in.transRows.size());
  const int chains = 1 << in.chainBits;
  const std::uint32_t steps = (std::uint32_t{1} << n) >> in.chainBits;
  std::vector<GrayRow> rows;
  for (const auto& r : in.transRows) {
    GrayRow g{r.v[0], r.v[1], r.v[2], r.v[static_cast<std::size_t>(r.clock)], 0.0, r.clock};
    g.norm2 = Eigen::Map<const Eigen::Matrix<double, D, 1>>(r.v.data()).squaredNorm();
    rows.push_back(g);
  }
  LaneState<D> st;
  for (int lane = 0; lane < kLanes; ++lane) {
    const auto l = static_cast<std::size_t>(lane);
    st.mask[l] = lane < chains ? static_cast<std::uint32_t>(lane) << (n - in.chainBits) : 0U;
    for (const auto& r : in.certainRows) {
      ++st.count[l][static_cast<std::size_t>(r.clock)];
    }
    for (int i = 0; i < n; ++i) {
      if ((st.mask[l] >> i) & 1U) {
        ++st.count[l][static_cast<std::size_t>(in.transRows[static_cast<std::size_t>(i)].clock)];
        ++st.used[l];
      }
    }
    st.used[l] += static_cast<int>(in.certain.size());
    for (int c = 3; c < D; ++c) {
      const bool present = st.count[l][static_cast<std::size_t>(c)] > 0;
      st.present[c][lane] = present ? 1.0 : 0.0;
      st.systems[l] += present ? 1 : 0;
    }
    rebuildLane(st, lane, in);
  }
  std::vector<LineOfSight> scratch;
  constexpr double kInf = DopDistribution::kInf;
  for (std::uint32_t step = 0; step < steps; ++step) {
    LaneMask bad = {};
    if (step > 0) {
      const int bit = std::countr_zero(step);
      const GrayRow& r = rows[static_cast<std::size_t>(bit)];
      const bool added = (((step ^ (step >> 1)) >> bit) & 1U) != 0U;
      Lanes4 unitSign = {};
      bool transition = false;
      for (int lane = 0; lane < kLanes; ++lane) {
        const auto l = static_cast<std::size_t>(lane);
        st.mask[l] ^= 1U << bit;
        st.used[l] += added ? 1 : -1;
        int& count = st.count[l][static_cast<std::size_t>(r.clock)];
        if (added ? count++ == 0 : --count == 0) {
          transition = true;
          unitSign[lane] = added ? -1.0 : 1.0; // the pseudo-observation leaves or returns
          st.present[r.clock][lane] = added ? 1.0 : 0.0;
          st.systems[l] += added ? 1 : -1;
        }
      }
      if (added) {
        rowUpdate<D>(st.h, r, 1.0, bad);
        st.trN += r.norm2;
        if (transition) {
          unitUpdate<D>(st.h, r.clock, unitSign, bad);
          st.trN += unitSign;
        }
      } else {
        if (transition) {
          unitUpdate<D>(st.h, r.clock, unitSign, bad);
          st.trN += unitSign;
        }
        rowUpdate<D>(st.h, r, -1.0, bad);
        st.trN -= r.norm2;
      }
      if (step % kRefreshEvery == 0) {
        st.valid = {};
      }
    }
    // laneDops on four lanes at once, after every step: a state that is not well conditioned
    // (or took a step through a near-singular one) is invalid until rebuilt from scratch, so
    // that no rank-one step starts from an inaccurate H. With too few satellites N is singular
    // and the state always invalid.
    const Lanes4 h00 = st.h[packedIndex<D>(0, 0)], h11 = st.h[packedIndex<D>(1, 1)];
    Lanes4 trH = h00 + h11 + st.h[packedIndex<D>(2, 2)];
    GNSSRAY_UNROLL_FIXED
    for (int c = 3; c < D; ++c) {
      trH += st.present[c] * st.h[packedIndex<D>(c, c)];
    }
    const Lanes4 horizontal = h00 + h11;
    const LaneMask ok = (trH > 0.0) & ~(trH * st.trN > kConditionLimit) & (h00 > 0.0) & (h11 > 0.0) & ~bad;
    for (int lane = 0; lane < kLanes; ++lane) {
      if (ok[lane] == 0 && st.valid[static_cast<std::size_t>(lane)]) [[unlikely]] {
        st.valid[static_cast<std::size_t>(lane)] = false;
        st.clearLane(lane); // keeps the following steps finite
      }
    }
    const std::size_t first = static_cast<std::size_t>(step) * static_cast<std::size_t>(chains);
    for (int lane = 0; lane < chains; ++lane) {
      const auto l = static_cast<std::size_t>(lane);
      double g = kInf, h = kInf;
      if (st.used[l] >= 3 + st.systems[l]) { // as many satellites as unknowns
        double g2 = trH[lane], h2 = horizontal[lane];
        bool have = st.valid[l];
        if (!have) [[unlikely]] { // leave an invalid state by a fresh inversion
          rebuildLane(st, lane, in);
          have = st.valid[l] && laneDops(st, lane, g2, h2);
          st.valid[l] = have;
        }
        if (have) [[likely]] {
          g = std::sqrt(g2);
          h = std::sqrt(h2);
        } else { // poorly conditioned: the reference computation
          const Dop full = dopOfSubset(in.certain, in.trans, st.mask[l], in.dop, scratch);
          g = full.available ? full.gdop : kInf;
          h = full.available ? full.hdop : kInf;
        }
      }
      sink(first + l, st.mask[l], st.used[l], g, h);
    }
  }
  sinkOut = sink;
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

// Bits set in a 32-bit mask (std::popcount is a library call without -mpopcnt).
int bitCount(std::uint32_t m) {
  m = m - ((m >> 1) & 0x55555555U);
  m = (m & 0x33333333U) + ((m >> 2) & 0x33333333U);
  return static_cast<int>((((m + (m >> 4)) & 0x0F0F0F0FU) * 0x01010101U) >> 24);
}

// The 2^n subsets of `trans` (n >= 1): the geometry rows, and the walk over them.
struct ExactWalk {
  std::vector<Row> certainRows, transRows;
  int dim = 0, n = 0, chainBits = 0;

  ExactWalk(std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans,
            const DopOptions& opts)
      : n(static_cast<int>(trans.size())), chainBits(trans.size() >= 4 ? 2 : 0) {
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
    dim = 3 + static_cast<int>(systems.size());
    for (const auto& s : certain) {
      certainRows.push_back(makeRow(s, systems, opts));
    }
    for (const auto& t : trans) {
      transRows.push_back(makeRow(t.los, systems, opts));
    }
  }
  std::size_t count() const { return std::size_t{1} << n; }
  // The subset of event i (the kernel's order).
  std::uint32_t maskAt(std::size_t i) const {
    const auto step = static_cast<std::uint32_t>(i >> chainBits);
    const auto chain = static_cast<std::uint32_t>(i & ((std::size_t{1} << chainBits) - 1));
    return (chain << (n - chainBits)) ^ (step ^ (step >> 1));
  }
  // Every event through sink (see grayKernel).
  template <class Sink>
  void run(std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans, const DopOptions& opts,
           Sink& sink) const {
    const GrayInput in{certain, trans, certainRows, transRows, opts, chainBits};
    switch (dim) {
    case 4: grayKernel<4>(in, sink); break;
    case 5: grayKernel<5>(in, sink); break;
    case 6: grayKernel<6>(in, sink); break;
    case 7: grayKernel<7>(in, sink); break;
    case 8: grayKernel<8>(in, sink); break;
    case 9: grayKernel<9>(in, sink); break;
    case 10: grayKernel<10>(in, sink); break;
    default: grayKernel<kMaxDim>(in, sink); break;
    }
  }
};

// P(mask) = low[mask & lowMask] * high[mask >> half]: one product of two exact tables per event,
// no running product to drift.
struct SubsetProbabilities {
  int half = 0;
  std::uint32_t lowMask = 0;
  std::vector<double> low, high;

  explicit SubsetProbabilities(const std::vector<TranslucentSatellite>& trans)
      : half(static_cast<int>(trans.size()) / 2), lowMask((1U << half) - 1U) {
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
    low = table(0, half);
    high = table(half, static_cast<int>(trans.size()) - half);
  }
};

// The kernel's events into the accumulator, with their probabilities. This is the kernel's only
// sink (detail::enumerateSubsetDops reads the events back from the accumulator): each sink type
// would be another eight instances of the kernel to compile, the largest code in the library.
struct DistributionSink {
  Accumulator* acc;
  const double* low;
  const double* high;
  std::uint32_t lowMask;
  int half;
  EventSums sums;
  [[gnu::always_inline]] void operator()(std::size_t i, std::uint32_t mask, int used, double g, double h) {
    acc->add(sums, i, g, h, low[mask & lowMask] * high[mask >> half], used);
  }
};

// Every event of the walk into acc, in the kernel's order (event i at index i).
void walkInto(Accumulator& acc, const ExactWalk& walk, const SubsetProbabilities& prob,
              std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans,
              const DopOptions& opts) {
  DistributionSink sink{&acc, prob.low.data(), prob.high.data(), prob.lowMask, prob.half, {}};
  walk.run(certain, trans, opts, sink);
  acc.sums = sink.sums;
}

void enumerateExact(std::span<const LineOfSight> certain, const std::vector<TranslucentSatellite>& trans,
                    const DopDistributionOptions& opts, EventBuffers& buffers, DopDistribution& out) {
  const int n = static_cast<int>(trans.size());
  std::vector<LineOfSight> scratch;
  EventSums sums;
  if (n == 0) { // nothing uncertain: exactly the deterministic DOP
    const Dop d = computeDop(certain, opts.dop);
    Accumulator acc = buffers.accumulator(opts, 1);
    acc.add(sums, 0, d.available ? d.gdop : DopDistribution::kInf, d.hdop, 1.0, static_cast<int>(certain.size()));
    acc.sums = sums;
    if (opts.keepEvents) {
      out.events.push_back({0, 1.0, d});
    }
    acc.finish(out, true);
    return;
  }
  const ExactWalk walk(certain, trans, opts.dop);
  const SubsetProbabilities prob(trans);
  Accumulator acc = buffers.accumulator(opts, walk.count());
  if (!opts.keepEvents) {
    walkInto(acc, walk, prob, certain, trans, opts.dop);
    acc.finish(out, true);
    return;
  }
  for (std::size_t i = 0; i < walk.count(); ++i) { // every event's full Dop, from the reference
    const std::uint32_t m = walk.maskAt(i);
    const double p = prob.low[m & prob.lowMask] * prob.high[m >> prob.half];
    const Dop full = dopOfSubset(certain, trans, m, opts.dop, scratch);
    acc.add(sums, i, full.available ? full.gdop : DopDistribution::kInf, full.hdop, p,
            static_cast<int>(certain.size()) + bitCount(m));
    out.events.push_back({m, p, full});
  }
  acc.sums = sums;
  acc.finish(out, true);
}

} // namespace

namespace detail {

SubsetDops enumerateSubsetDops(std::span<const LineOfSight> certain, std::span<const TranslucentSatellite> translucent,
                               const DopOptions& opts) {
  const std::vector<TranslucentSatellite> trans(translucent.begin(), translucent.end());
  for (const auto& t : trans) {
    if (!(t.probability > 0.0 && t.probability < 1.0)) {
      throw ConfigurationError("enumerateSubsetDops: every probability must be inside (0, 1)");
    }
  }
  if (trans.empty() || trans.size() > static_cast<std::size_t>(kHardExactLimit)) {
    throw ConfigurationError("enumerateSubsetDops: 1 to 20 translucent satellites");
  }
  const ExactWalk walk(certain, trans, opts);
  DopDistributionOptions distOpts;
  distOpts.dop = opts;
  EventBuffers buffers;
  Accumulator acc = buffers.accumulator(distOpts, walk.count());
  walkInto(acc, walk, SubsetProbabilities(trans), certain, trans, opts);
  SubsetDops out; // from the kernel's order to the subsets' (both values +infinity without a solution)
  out.gdop.resize(walk.count());
  out.hdop.resize(walk.count());
  for (std::size_t i = 0; i < walk.count(); ++i) {
    const std::uint32_t m = walk.maskAt(i);
    out.gdop[m] = buffers.gdop[i];
    out.hdop[m] = buffers.hdop[i];
  }
  return out;
}

} // namespace detail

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
  thread_local EventBuffers buffers;
  if (out.translucent <= opts.maxExact) {
    out.exact = true;
    enumerateExact(certain, trans, opts, buffers, out);
    out.evaluated = std::uint64_t{1} << out.translucent;
  } else {
    out.exact = false;
    out.note = std::to_string(out.translucent) + " translucent satellites > " + std::to_string(opts.maxExact) +
               ": Monte Carlo with " + std::to_string(opts.samples) + " draws (standard errors given)";
    std::mt19937_64 rng(opts.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<LineOfSight> subset;
    const double w = 1.0 / opts.samples;
    Accumulator acc = buffers.accumulator(opts, static_cast<std::size_t>(opts.samples));
    EventSums sums;
    for (std::size_t s = 0; s < static_cast<std::size_t>(opts.samples); ++s) {
      subset = certain;
      for (const auto& t : trans) {
        if (u(rng) < t.probability) {
          subset.push_back(t.los);
        }
      }
      const Dop d = computeDop(subset, opts.dop);
      acc.add(sums, s, d.available ? d.gdop : DopDistribution::kInf, d.hdop, w, static_cast<int>(subset.size()));
    }
    acc.sums = sums;
    acc.finish(out, false);
    out.evaluated = static_cast<std::uint64_t>(opts.samples);
  }
  buffers.release();
  return out;
}

} // namespace gnssray
