// Wall planes fitted to a real lidar map (autzen_class.las voxelized at 0.5 m, buildings filled to
// the ground as with --wall-fill): the time to fit them (fitWallPlanes on the solid buildings, one
// call per iteration), and the single-bounce reflection search off them for 30 satellites at one
// receiver (candidates once, then classify per satellite; legs occluded by the voxel ray caster).
#include <gnssray/raycast/raycaster.hpp>
#include <gnssray/reception/wall_planes.hpp>
#include <gnssray/voxel/build_map.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <random>

namespace {

namespace fs = std::filesystem;
using namespace gnssray;

fs::path lidar() {
  const char* env = std::getenv("GNSSRAY_SHARED_DATA");
  return (env ? fs::path(env) : fs::path(GNSSRAY_SOURCE_DIR) / ".." / "shared" / "data") / "lidar" / "autzen_class.las";
}

struct Fixture {
  VoxelMap map;
  VoxelMap solid;
  std::unique_ptr<VoxelRaycaster> caster;
  std::unique_ptr<WallPlaneReflections> reflections;
  std::vector<Eigen::Vector3d> receivers; ///< planes' frame, 3 m in front of a plane, 1.5 m up from its base
  std::vector<Eigen::Vector3d> dirs;      ///< unit, upward
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    BuildOptions bo;
    bo.voxelSizeM = 0.5;
    x.map = buildMap({openLidarSource(lidar(), SourceRole::Classified, {})}, bo).map;
    x.solid = solidBuildings(x.map);
    x.caster = std::make_unique<VoxelRaycaster>(x.map);
    WallPlaneOptions po;
    po.fillToGround = true;
    x.reflections = std::make_unique<WallPlaneReflections>(x.map, *x.caster, nullptr, po);
    const CityMesh& planes = x.reflections->planes();
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<std::size_t> pick(0, planes.facets.size() - 1);
    while (x.receivers.size() < 64) {
      const MeshFacet& facet = planes.facets[pick(rng)];
      float low = std::numeric_limits<float>::infinity();
      for (std::uint32_t t = facet.firstTriangle; t < facet.firstTriangle + facet.triangleCount; ++t)
        for (auto v : planes.triangles[t])
          low = std::min(low, planes.vertices[v].z());
      Eigen::Vector3d p = facet.point + 3.0 * facet.normal;
      p.z() = low + 1.5;
      x.receivers.push_back(p);
    }
    // Upward directions on a Fibonacci spiral: even over the sky above 3 deg.
    constexpr int kDirs = 4096;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < kDirs; ++i) {
      const double up = 0.05 + 0.94 * (i + 0.5) / kDirs;
      const double ring = std::sqrt(1.0 - up * up);
      x.dirs.emplace_back(ring * std::cos(golden * i), ring * std::sin(golden * i), up);
    }
    const auto& st = x.reflections->stats();
    std::cerr << "autzen at 0.5 m: " << x.map.voxelCount(Layer::Building) << " building voxels, filled "
              << st.buildingVoxels << "; " << st.exposedFaces << " faces, " << st.wallFaces << " wall faces, "
              << st.planes << " planes, " << planes.triangles.size() << " triangles\n";
    return x;
  }();
  return f;
}

/// The fixture, or nullptr (the benchmark skipped) without the shared file.
Fixture* ready(benchmark::State& state) {
  if (fs::exists(lidar())) return &fixture();
  state.SkipWithError("shared lidar absent");
  return nullptr;
}

void fitPlanes(benchmark::State& state) {
  Fixture* fx = ready(state);
  if (!fx) return;
  Fixture& f = *fx;
  std::size_t planes = 0;
  for (auto _ : state) {
    const CityMesh m = fitWallPlanes(f.solid);
    planes = m.facets.size();
    benchmark::DoNotOptimize(planes);
  }
  state.counters["planes"] = static_cast<double>(planes);
  state.counters["voxels"] = static_cast<double>(f.solid.voxelCount(Layer::Building));
}

void reflections30(benchmark::State& state) {
  Fixture* fx = ready(state);
  if (!fx) return;
  Fixture& f = *fx;
  const ReflectionFinder& finder = f.reflections->finder();
  std::size_t r = 0;
  std::uint64_t reflected = 0;
  std::uint64_t candidates = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& rx = f.receivers[r++ % f.receivers.size()];
    const auto cands = finder.candidates(rx);
    candidates += cands.size();
    for (int s = 0; s < 30; ++s) {
      const auto res = finder.classify(cands, f.dirs[(static_cast<std::size_t>(s) * 37 + r) % f.dirs.size()]);
      reflected += res.reflected ? 1 : 0;
    }
  }
  state.counters["reflected_share"] = static_cast<double>(reflected) / static_cast<double>(state.iterations() * 30);
  state.counters["candidates"] = static_cast<double>(candidates) / static_cast<double>(state.iterations());
}

} // namespace

BENCHMARK(fitPlanes)->Unit(benchmark::kMillisecond);
BENCHMARK(reflections30)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
