// City-model ray tracing on the largest shared model (zurich_subset_lod2.json, EPSG:2056):
// Embree occlusion rays per second from street-level receivers in random upward directions
// (one thread), and the single-bounce reflection search for 30 satellites at one receiver.
#include <gnssray/mesh/mesh.hpp>
#include <gnssray/mesh/mesh_scene.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>

namespace {

namespace fs = std::filesystem;

fs::path model() {
  const char* env = std::getenv("GNSSRAY_SHARED_DATA");
  return (env ? fs::path(env) : fs::path(GNSSRAY_SOURCE_DIR) / ".." / "shared" / "data") / "mesh" /
         "zurich_subset_lod2.json";
}

struct Fixture {
  gnssray::CityMesh mesh;
  std::unique_ptr<gnssray::MeshScene> scene;
  std::unique_ptr<gnssray::ReflectionFinder> finder;
  std::vector<Eigen::Vector3d> receivers; ///< local frame, 1.5 m above a random ground-facet point
  std::vector<Eigen::Vector3f> dirs;
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    x.mesh = gnssray::loadMesh(model());
    x.scene = std::make_unique<gnssray::MeshScene>(x.mesh);
    x.finder = std::make_unique<gnssray::ReflectionFinder>(*x.scene);
    std::mt19937_64 rng(3);
    // Receivers beside walls: 3 m in front of a random wall facet's centre, 1.5 m above its base.
    std::vector<std::uint32_t> walls;
    for (std::uint32_t i = 0; i < x.mesh.facets.size(); ++i) {
      if (x.mesh.facets[i].kind == gnssray::SurfaceKind::Wall) walls.push_back(i);
    }
    std::uniform_int_distribution<std::size_t> pick(0, walls.size() - 1);
    while (x.receivers.size() < 64) {
      const auto& f = x.mesh.facets[walls[pick(rng)]];
      Eigen::Vector3d p = f.point + 3.0 * f.normal;
      x.receivers.push_back(p);
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 4096; ++i) {
      const double sinEl = 0.05 + 0.94 * u(rng);
      const double az = 2 * M_PI * u(rng);
      const double c = std::sqrt(1 - sinEl * sinEl);
      x.dirs.emplace_back(static_cast<float>(std::sin(az) * c), static_cast<float>(std::cos(az) * c),
                          static_cast<float>(sinEl));
    }
    std::cerr << "model: " << x.mesh.triangles.size() << " triangles, " << x.finder->facetCount()
              << " wall facets indexed\n";
    return x;
  }();
  return f;
}

void occlusion(benchmark::State& state) {
  if (!fs::exists(model())) {
    state.SkipWithError("shared model absent");
    return;
  }
  Fixture& f = fixture();
  std::vector<std::uint8_t> blocked;
  std::size_t r = 0;
  std::uint64_t hits = 0;
  for (auto _ : state) {
    f.scene->occludedMany(f.receivers[r++ % f.receivers.size()], f.dirs, blocked);
    for (auto b : blocked)
      hits += b;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.dirs.size()));
  state.counters["blocked_share"] = static_cast<double>(hits) / static_cast<double>(state.iterations() * f.dirs.size());
}

void reflections30(benchmark::State& state) {
  if (!fs::exists(model())) {
    state.SkipWithError("shared model absent");
    return;
  }
  Fixture& f = fixture();
  std::size_t r = 0;
  std::uint64_t reflected = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& rx = f.receivers[r++ % f.receivers.size()];
    const auto cands = f.finder->candidates(rx);
    for (int s = 0; s < 30; ++s) {
      const auto res =
          f.finder->classify(cands, f.dirs[(static_cast<std::size_t>(s) * 37 + r) % f.dirs.size()].cast<double>());
      reflected += res.reflected ? 1 : 0;
    }
  }
  state.counters["reflected_share"] = static_cast<double>(reflected) / static_cast<double>(state.iterations() * 30);
}

} // namespace

BENCHMARK(occlusion)->Unit(benchmark::kMicrosecond);
BENCHMARK(reflections30)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
