// Voxelizing speed, bytes per occupied voxel on synthetic scenes, and map load time.
//   bench_voxel --benchmark_counters_tabular=true
// Scenes are generated here in a local ENU frame near Zurich and streamed through buildMap()
// as a map source, exactly as a lidar file would be.
#include "gnssray/voxel/build_map.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

using namespace gnssray;

namespace {

const EnuFrame kEnu(Geodetic{47.3769, 8.5417, 450.0});

// Streams `total` points drawn by `gen` (ENU metres, class) without holding them.
MapSource generated(std::string name, std::uint64_t total, std::function<LidarPoint(std::mt19937_64&)> gen) {
  auto rng = std::make_shared<std::mt19937_64>(12345);
  auto done = std::make_shared<std::uint64_t>(0);
  MapSource s;
  s.name = std::move(name);
  s.pointCount = total;
  s.read = [=](std::span<LidarPoint> out) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), total - *done));
    for (std::size_t k = 0; k < n; ++k) {
      out[k] = gen(*rng);
    }
    *done += n;
    return n;
  };
  s.makeTransform = [] {
    return PointTransform([](std::span<const LidarPoint> in, std::span<Eigen::Vector3d> out, std::uint64_t) {
      for (std::size_t k = 0; k < in.size(); ++k) {
        out[k] = kEnu.toEcef({in[k].x, in[k].y, in[k].z});
      }
    });
  };
  return s;
}

LidarPoint pt(double e, double n, double u, std::uint8_t cls) {
  LidarPoint p;
  p.x = e;
  p.y = n;
  p.z = u;
  p.classification = cls;
  return p;
}

// Tree crowns: points inside spheres of radius 2-5 m centred 6-15 m up, over `sideM` x `sideM`,
// density falling towards the crown surface like first returns; plus ground under them.
std::function<LidarPoint(std::mt19937_64&)> forest(double sideM) {
  return [sideM](std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng) < 0.2) {
      return pt(sideM * u(rng), sideM * u(rng), 0.3 * std::sin(u(rng) * 6.28), 2);
    }
    // Crown centres on a jittered 8 m lattice: hash the cell for a stable radius and height.
    const double e = sideM * u(rng), n = sideM * u(rng);
    const double ce = std::floor(e / 8.0) * 8.0 + 4.0, cn = std::floor(n / 8.0) * 8.0 + 4.0;
    const std::uint64_t h = static_cast<std::uint64_t>(ce * 7919 + cn * 104729);
    const double radius = 2.0 + static_cast<double>(h % 300) / 100.0;
    const double height = 6.0 + static_cast<double>((h / 300) % 900) / 100.0;
    // A point in the sphere, biased to its outer shell.
    const double r = radius * std::cbrt(0.3 + 0.7 * u(rng));
    const double th = std::acos(2.0 * u(rng) - 1.0), ph = 6.283185307 * u(rng);
    return pt(ce + r * std::sin(th) * std::cos(ph), cn + r * std::sin(th) * std::sin(ph), height + r * std::cos(th),
              static_cast<std::uint8_t>(3 + (h % 3)));
  };
}

// Building walls: rectangular footprints 10-30 m on a 40 m lattice, walls 8-25 m tall, rotated
// by 0-90 degrees (so the walls cut the ECEF-aligned voxels at all angles), plus flat roofs.
std::function<LidarPoint(std::mt19937_64&)> walls(double sideM) {
  return [sideM](std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto cells = static_cast<std::uint64_t>(sideM / 40.0);
    const std::uint64_t c = static_cast<std::uint64_t>(u(rng) * static_cast<double>(cells * cells));
    const double ce = static_cast<double>(c % cells) * 40.0 + 20.0, cn = static_cast<double>(c / cells) * 40.0 + 20.0;
    const double w = 10.0 + static_cast<double>(c * 7 % 20), d = 10.0 + static_cast<double>(c * 13 % 20);
    const double height = 8.0 + static_cast<double>(c * 17 % 17), angle = static_cast<double>(c * 29 % 90) * 0.01745;
    double a = 0.0, b = 0.0, z = 0.0;
    const double pick = u(rng) * (2.0 * (w + d) * height + w * d);
    if (pick < 2.0 * (w + d) * height) { // a wall
      const double along = u(rng) * 2.0 * (w + d);
      z = u(rng) * height;
      if (along < w) {
        a = along - w / 2, b = -d / 2;
      } else if (along < w + d) {
        a = w / 2, b = along - w - d / 2;
      } else if (along < 2 * w + d) {
        a = along - w - d - w / 2, b = d / 2;
      } else {
        a = -w / 2, b = along - 2 * w - d - d / 2;
      }
    } else { // the roof
      a = (u(rng) - 0.5) * w, b = (u(rng) - 0.5) * d, z = height;
    }
    const double ca = std::cos(angle), sa = std::sin(angle);
    return pt(ce + ca * a - sa * b, cn + sa * a + ca * b, z, 6);
  };
}

BuildOptions options() {
  BuildOptions o;
  o.voxelSizeM = 0.5;
  return o;
}

void report(benchmark::State& state, const BuildResult& r, std::uint64_t points, Layer layer) {
  const auto& l = r.map.layer(layer);
  state.counters["points"] = static_cast<double>(points);
  state.counters["voxels"] = static_cast<double>(l.voxelCount());
  state.counters["bricks"] = static_cast<double>(l.bricks().size());
  state.counters["bytes_per_voxel"] = static_cast<double>(l.memoryBytes()) / static_cast<double>(l.voxelCount());
  state.counters["Mpoints_per_s"] =
      benchmark::Counter(static_cast<double>(points) / 1e6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_rss_MiB"] = static_cast<double>(peakResidentBytes()) / (1 << 20);
}

void BM_VoxelizeForest1M(benchmark::State& state) {
  const std::uint64_t n = 1'000'000;
  for (auto _ : state) {
    auto r = buildMap({generated("forest", n, forest(200.0))}, options());
    benchmark::DoNotOptimize(r.map.layers[1].voxelCount());
    state.PauseTiming();
    report(state, r, n, Layer::Foliage);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_VoxelizeForest1M)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_VoxelizeWalls1M(benchmark::State& state) {
  const std::uint64_t n = 1'000'000;
  for (auto _ : state) {
    auto r = buildMap({generated("walls", n, walls(400.0))}, options());
    benchmark::DoNotOptimize(r.map.layers[0].voxelCount());
    state.PauseTiming();
    report(state, r, n, Layer::Building);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_VoxelizeWalls1M)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

struct BigMap {
  std::filesystem::path path;
  BuildSummary summary;
};

// A map of more than 11 million voxels (the paper's run), built and saved once, loaded per
// iteration of the load benchmark.
const BigMap& bigMap() {
  static const BigMap big = [] {
    BigMap b;
    b.path = std::filesystem::temp_directory_path() / "gnssray_bench_11M.gvx";
    auto r = buildMap({generated("forest", 16'000'000, forest(1400.0)), generated("walls", 10'000'000, walls(1400.0))},
                      options());
    saveMap(r.map, b.path);
    b.summary = r.summary;
    return b;
  }();
  return big;
}

void BM_LoadMap11M(benchmark::State& state) {
  const auto& big = bigMap();
  const auto& path = big.path;
  std::size_t voxels = 0;
  for (auto _ : state) {
    const VoxelMap m = loadMap(path);
    voxels = m.layers[0].voxelCount() + m.layers[1].voxelCount();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["build_26M_points_s"] = big.summary.seconds;
  state.counters["build_peak_rss_MiB"] = static_cast<double>(big.summary.peakRssBytes) / (1 << 20);
  state.counters["file_MiB"] = static_cast<double>(std::filesystem::file_size(path)) / (1 << 20);
  state.counters["file_bytes_per_voxel"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(voxels);
}
BENCHMARK(BM_LoadMap11M)->Unit(benchmark::kMillisecond)->Iterations(5);

} // namespace

BENCHMARK_MAIN();
