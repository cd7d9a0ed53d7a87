// Per-point geometry features (k = 50) and the geometric classifier on one real survey, fusa.laz
// (277 573 points), in its local ENU frame; items = input points. Arguments: threads, then the
// neighbour search (0 the grid, the default; 1 nanoflann's kd-tree, the earlier method), so one
// run shows both. CPU is the process's (all threads). Measured with --benchmark_filter=Features
// and recorded in docs/benchmarks.md.
#include <gnssray/features/classify.hpp>
#include <gnssray/geodesy/geodesy.hpp>
#include <gnssray/lidar/point_cloud.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace {

const std::filesystem::path kFile = [] {
  const char* env = std::getenv("GNSSRAY_SHARED_DATA");
  return (env != nullptr ? std::filesystem::path(env)
                         : std::filesystem::path(__FILE__).parent_path() / "../../shared/data") /
         "lidar/fusa.laz";
}();

// The survey in a local ENU frame about its first point (m), read once.
const std::vector<Eigen::Vector3d>& survey() {
  static const std::vector<Eigen::Vector3d> enu = [] {
    std::vector<Eigen::Vector3d> out;
    if (!std::filesystem::exists(kFile) || !gnssray::lazSupported()) {
      return out;
    }
    auto reader = gnssray::openPointCloud(kFile);
    const auto points = gnssray::readAllPoints(*reader);
    const gnssray::CrsTransformer transformer(reader->info(), {});
    std::vector<Eigen::Vector3d> ecef(points.size());
    transformer.toEcef(points, ecef);
    const gnssray::EnuFrame frame(gnssray::ecefToGeodetic(ecef.front()));
    for (const auto& e : ecef) {
      out.push_back(frame.toEnu(e));
    }
    return out;
  }();
  return enu;
}

void BM_Features(benchmark::State& state) {
  const auto& pts = survey();
  if (pts.empty()) {
    state.SkipWithError("fusa.laz absent or LAZ not built");
    return;
  }
  gnssray::FeatureOptions o;
  o.threads = static_cast<unsigned>(state.range(0));
  o.search = state.range(1) == 0 ? gnssray::NeighbourSearch::Grid : gnssray::NeighbourSearch::KdTree;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gnssray::computeFeatures(pts, o).features.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pts.size()));
}
BENCHMARK(BM_Features)
    ->ArgNames({"threads", "kdtree"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_FeaturesAndClassification(benchmark::State& state) {
  const auto& pts = survey();
  if (pts.empty()) {
    state.SkipWithError("fusa.laz absent or LAZ not built");
    return;
  }
  gnssray::ClassifyOptions o;
  o.features.threads = static_cast<unsigned>(state.range(0));
  o.features.search = state.range(1) == 0 ? gnssray::NeighbourSearch::Grid : gnssray::NeighbourSearch::KdTree;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gnssray::classifyCloud(pts, o).classes.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pts.size()));
}
BENCHMARK(BM_FeaturesAndClassification)
    ->ArgNames({"threads", "kdtree"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
