// Orbit throughput: state() calls per second on a real multi-GNSS SP3 file (with and without
// the two-body reference), on broadcast ephemerides (GPS, GLONASS), an almanac, two-line
// elements, a merge of SP3 and broadcast, a nominal constellation, and the SP3 read itself.
#include "gnssray/orbits/almanac.hpp"
#include "gnssray/orbits/broadcast.hpp"
#include "gnssray/orbits/nominal.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"
#include "gnssray/orbits/tle.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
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

// The small fixtures of the tests (written from brdc1820.10n, tests/data/orbits/README.md).
const std::filesystem::path kFixtures =
    std::filesystem::path(__FILE__).parent_path() / ".." / "tests" / "data" / "orbits";

// Queries spread over the day like a forecast sweep: every satellite at times 7.3 s apart from
// `from` (default the start of the coverage).
void runStates(benchmark::State& state, const Ephemeris& eph, std::optional<GpsTime> from = std::nullopt) {
  const auto sats = eph.satellites();
  TimeSpan cov = eph.coverage();
  if (from) {
    cov.first = *from;
  }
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

// Stores through loadOrbits (the registry), built once per benchmark.
std::unique_ptr<Ephemeris> loaded(const std::vector<std::filesystem::path>& files) {
  std::vector<std::string> sources;
  for (const auto& f : files) {
    if (!std::filesystem::exists(f)) {
      return nullptr;
    }
    sources.push_back(f.string());
  }
  OrbitLoadOptions options;
  options.near = GpsTime::fromWeekSeconds(1590, 388800.0); // the fixtures' toa, 2010-07-01 12:00
  return loadOrbits(sources, nullptr, options);
}

void runLoaded(benchmark::State& state, const std::unique_ptr<Ephemeris>& eph, std::optional<GpsTime> from) {
  if (!eph) {
    state.SkipWithError("data absent");
    return;
  }
  runStates(state, *eph, from);
}

void BM_BroadcastGpsState(benchmark::State& state) {
  static const auto eph = loaded({sharedData() / "nav" / "brdc1820.10n"});
  runLoaded(state, eph, std::nullopt);
}
BENCHMARK(BM_BroadcastGpsState);

void BM_BroadcastGlonassState(benchmark::State& state) {
  static const auto eph = loaded({sharedData() / "nav" / "brdc0910.09g"});
  runLoaded(state, eph, std::nullopt);
}
BENCHMARK(BM_BroadcastGlonassState);

void BM_AlmanacState(benchmark::State& state) {
  static const auto eph = loaded({kFixtures / "brdc1820_noon.yuma"});
  runLoaded(state, eph, GpsTime::fromWeekSeconds(1590, 388800.0));
}
BENCHMARK(BM_AlmanacState);

void BM_TleState(benchmark::State& state) {
  static const auto eph = loaded({kFixtures / "brdc1820_noon.tle"});
  runLoaded(state, eph, GpsTime::fromWeekSeconds(1590, 388800.0));
}
BENCHMARK(BM_TleState);

void BM_MergedSp3AndBroadcastState(benchmark::State& state) {
  static const auto eph = loaded({sharedData() / "nav" / "brdc1820.10n", sharedData() / "orbits" / "igs15904.sp3"});
  runLoaded(state, eph, std::nullopt);
}
BENCHMARK(BM_MergedSp3AndBroadcastState);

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
