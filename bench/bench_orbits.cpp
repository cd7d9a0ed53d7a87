// Orbit throughput: state() calls per second on a real multi-GNSS SP3 file (with and without
// the two-body reference), on a nominal constellation, and the SP3 read itself.
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

namespace {

using namespace gnssray;

// ../shared/data beside the repository (as the tests find it), or $GNSSRAY_SHARED_DATA.
std::filesystem::path sharedData() {
  if (const char* env = std::getenv("GNSSRAY_SHARED_DATA")) {
    return env;
  }
  return std::filesystem::path(__FILE__).parent_path() / ".." / ".." / "shared" / "data";
}

const std::filesystem::path kCode = sharedData() / "orbits" / "COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz";

const Sp3File& codeFile() {
  static const Sp3File f = readSp3(kCode);
  return f;
}

// Queries spread over the day like a forecast sweep: every satellite at times 7.3 s apart.
void runStates(benchmark::State& state, const Ephemeris& eph) {
  const auto sats = eph.satellites();
  const TimeSpan cov = eph.coverage();
  const double span = std::min(cov.last - cov.first, 86400.0);
  std::size_t i = 0;
  double t = 0.0;
  std::size_t available = 0;
  for (auto _ : state) {
    const auto st = eph.state(sats[i], cov.first + t);
    available += st.has_value();
    benchmark::DoNotOptimize(st);
    if (++i == sats.size()) {
      i = 0;
      t += 7.3;
      if (t > span) {
        t = 0.0;
      }
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["available"] = static_cast<double>(available) / static_cast<double>(state.iterations());
}

void BM_Sp3State(benchmark::State& state) {
  if (!std::filesystem::exists(kCode)) {
    state.SkipWithError("shared data absent");
    return;
  }
  static const Sp3Ephemeris store({codeFile()});
  runStates(state, store);
}
BENCHMARK(BM_Sp3State);

void BM_Sp3StatePlainLagrange(benchmark::State& state) {
  if (!std::filesystem::exists(kCode)) {
    state.SkipWithError("shared data absent");
    return;
  }
  static const Sp3Ephemeris store({codeFile()}, Sp3InterpolationOptions{10, false});
  runStates(state, store);
}
BENCHMARK(BM_Sp3StatePlainLagrange);

void BM_NominalState(benchmark::State& state) {
  static const NominalConstellation nominal;
  runStates(state, nominal);
}
BENCHMARK(BM_NominalState);

void BM_ReadSp3AndBuildStore(benchmark::State& state) {
  if (!std::filesystem::exists(kCode)) {
    state.SkipWithError("shared data absent");
    return;
  }
  for (auto _ : state) {
    const Sp3Ephemeris store({readSp3(kCode)});
    benchmark::DoNotOptimize(store.coverage());
  }
}
BENCHMARK(BM_ReadSp3AndBuildStore)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
