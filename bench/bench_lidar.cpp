// Point-cloud reading and CRS transformation speed on the real files of ../shared/data/lidar.
// BM_ReadLas1M reads autzen_class.las's 110,000 records repeated ten times (1.1 M points, a
// temporary file) to show the streaming LAS rate on a million points.
#include <gnssray/lidar/point_cloud.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <unistd.h>

namespace {

// ../shared/data beside the repository (CMake compiles this file by its absolute path), or
// $GNSSRAY_SHARED_DATA.
const std::filesystem::path kData = [] {
  const char* env = std::getenv("GNSSRAY_SHARED_DATA");
  return (env != nullptr ? std::filesystem::path(env)
                         : std::filesystem::path(__FILE__).parent_path() / "../../shared/data") /
         "lidar";
}();

std::size_t readAll(const std::filesystem::path& path) {
  auto reader = gnssray::openPointCloud(path);
  std::vector<gnssray::LidarPoint> chunk(65536);
  std::size_t total = 0;
  while (const std::size_t n = reader->read(chunk)) {
    benchmark::DoNotOptimize(chunk.data());
    total += n;
  }
  return total;
}

void readBench(benchmark::State& state, const char* file) {
  const auto path = kData / file;
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data absent");
    return;
  }
  std::size_t points = 0;
  for (auto _ : state) {
    points = readAll(path);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points * state.iterations()));
}

void BM_ReadLas_Autzen(benchmark::State& state) { readBench(state, "autzen_class.las"); }
void BM_ReadLaz_Zurich(benchmark::State& state) { readBench(state, "zurich.laz"); }
void BM_ReadLaz_Lambert93Format8(benchmark::State& state) { readBench(state, "las_with_several_extra_byte_bloc.laz"); }

void BM_ReadLas1M(benchmark::State& state) {
  const auto src = kData / "autzen_class.las";
  if (!std::filesystem::exists(src)) {
    state.SkipWithError("shared data absent");
    return;
  }
  std::ifstream in(src, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t offset = 0, count = 0;
  std::memcpy(&offset, bytes.data() + 96, 4);
  std::memcpy(&count, bytes.data() + 107, 4);
  const std::uint32_t copies = 10, big = count * copies;
  std::vector<char> out(bytes.begin(), bytes.begin() + offset);
  std::memcpy(out.data() + 107, &big, 4);
  for (std::uint32_t c = 0; c < copies; ++c) {
    out.insert(out.end(), bytes.begin() + offset, bytes.begin() + offset + std::size_t{count} * 34);
  }
  const auto path =
      std::filesystem::temp_directory_path() / ("gnssray_bench_1m_" + std::to_string(::getpid()) + ".las");
  std::ofstream(path, std::ios::binary).write(out.data(), static_cast<std::streamsize>(out.size()));
  std::size_t points = 0;
  for (auto _ : state) {
    points = readAll(path);
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(points * state.iterations()));
}

void transformBench(benchmark::State& state, gnssray::HeightMode heights) {
  const auto path = kData / "autzen_class.las";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data absent");
    return;
  }
  auto reader = gnssray::openPointCloud(path);
  const auto points = gnssray::readAllPoints(*reader);
  gnssray::CrsOptions options;
  options.heights = heights;
  const gnssray::CrsTransformer t(reader->info(), options);
  std::vector<Eigen::Vector3d> ecef(points.size());
  for (auto _ : state) {
    t.toEcef(points, ecef);
    benchmark::DoNotOptimize(ecef.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points.size() * state.iterations()));
}

// Oregon Lambert (feet) + NAD83(HARN) -> WGS 84 + EGM96 geoid grid lookups.
void BM_ToEcef_AutzenOrthometric(benchmark::State& state) { transformBench(state, gnssray::HeightMode::Orthometric); }
void BM_ToEcef_AutzenEllipsoidal(benchmark::State& state) { transformBench(state, gnssray::HeightMode::Ellipsoidal); }

} // namespace

BENCHMARK(BM_ReadLas_Autzen)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLas1M)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLaz_Zurich)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLaz_Lambert93Format8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ToEcef_AutzenOrthometric)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ToEcef_AutzenEllipsoidal)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
