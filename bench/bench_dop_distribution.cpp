// DOP distribution: exact enumeration of 2^n subsets of n translucent satellites (Gray code, one
// Sherman-Morrison step per subset) and, for comparison, the same events through computeDop.
// Target (issue 10): 16 translucent satellites, 65,536 subsets, <= 2 ms per estimate on one core.
#include "gnssray/nav/dop_distribution.hpp"

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

using namespace gnssray;

// A GPS + Galileo sky: four satellites in the open, n behind trees (P 0.68 or 0.80).
void sky(int n, std::vector<LineOfSight>& certain, std::vector<TranslucentSatellite>& trans) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> az(0.0, 360.0), el(15.0, 85.0);
  certain = {{'G', 30, 70}, {'G', 150, 35}, {'E', 260, 50}, {'E', 330, 20}};
  trans.clear();
  for (int i = 0; i < n; ++i) {
    trans.push_back({{i % 2 == 0 ? 'G' : 'E', az(rng), el(rng)}, i % 3 == 0 ? 0.68 : 0.80});
  }
}

void BM_DopDistributionExact(benchmark::State& state) {
  std::vector<LineOfSight> certain;
  std::vector<TranslucentSatellite> trans;
  sky(static_cast<int>(state.range(0)), certain, trans);
  double p = 0;
  for (auto _ : state) {
    const auto d = computeDopDistribution(certain, trans);
    p += d.pFix;
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(state.iterations() * (std::int64_t{1} << state.range(0))); // subsets per second
}
BENCHMARK(BM_DopDistributionExact)->Arg(8)->Arg(12)->Arg(16)->Arg(20)->Unit(benchmark::kMillisecond);

// The same 2^n events, each a fresh computeDop (what the rank-one updates replace).
void BM_DopDistributionFreshSolves(benchmark::State& state) {
  std::vector<LineOfSight> certain;
  std::vector<TranslucentSatellite> trans;
  sky(static_cast<int>(state.range(0)), certain, trans);
  std::vector<LineOfSight> subset;
  for (auto _ : state) {
    double s = 0;
    for (std::uint32_t mask = 0; mask < (1U << trans.size()); ++mask) {
      subset = certain;
      for (std::size_t i = 0; i < trans.size(); ++i) {
        if ((mask >> i) & 1U) {
          subset.push_back(trans[i].los);
        }
      }
      s += computeDop(subset).gdop;
    }
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_DopDistributionFreshSolves)->Arg(16)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
