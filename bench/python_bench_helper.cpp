// The C++ side of bench/python_bench.py (docs/benchmarks.md, "Python package"):
//
//   python_bench_helper large-map OUT.gvx      the synthetic "large" scene of bench_forecast,
//                                              voxelized at 0.5 m and saved (11.5 M voxels)
//   python_bench_helper cast MAP.gvx RAYS.bin [REPEAT]
//                                              casts the rays of RAYS.bin (written by the Python
//                                              script: uint64 N, then N x 7 float64: origin
//                                              ECEF m, direction ECEF, max range m) on one
//                                              thread; prints "rays_per_s=<best of REPEAT>"
//
// Built by cmake/python.cmake with the benchmarks (target python_bench_helper, not by default).
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

using namespace gnssray;

namespace {

int makeLargeMap(const char* out) {
  SceneRequest scene;
  scene.kind = "large";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  saveMap(map, out);
  std::printf("voxels=%zu\n", map.voxelCount(Layer::Building) + map.voxelCount(Layer::Foliage));
  return 0;
}

int cast(const char* mapPath, const char* raysPath, int repeat) {
  const VoxelMap map = loadMap(mapPath);
  const VoxelRaycaster caster(map);
  std::ifstream in(raysPath, std::ios::binary);
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  std::vector<double> values(n * 7);
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
  if (!in) {
    std::fprintf(stderr, "python_bench_helper: %s: expected %llu rays of 7 float64\n", raysPath,
                 static_cast<unsigned long long>(n));
    return 1;
  }
  std::vector<Ray> rays(n);
  for (std::size_t r = 0; r < n; ++r) {
    const double* v = &values[7 * r];
    rays[r] = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]};
  }
  std::vector<RayStats> stats(n);
  // Best of `repeat`: wall time, and the process's CPU time (the steadier measure of a
  // single-threaded run on a shared machine).
  double best = 1e300, bestCpu = 1e300;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    caster.cast(rays, stats, 1);
    bestCpu = std::min(bestCpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::uint64_t crossed = 0;
  for (const auto& s : stats) {
    crossed += s[Layer::Foliage].voxels + s[Layer::Building].voxels;
  }
  std::printf("rays_per_s=%.1f\ncpu_rays_per_s=%.1f\nvoxels_crossed=%llu\n", static_cast<double>(n) / best,
              static_cast<double>(n) / bestCpu, static_cast<unsigned long long>(crossed));
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::strcmp(argv[1], "large-map") == 0) {
      return makeLargeMap(argv[2]);
    }
    if ((argc == 4 || argc == 5) && std::strcmp(argv[1], "cast") == 0) {
      return cast(argv[2], argv[3], argc == 5 ? std::max(1, std::stoi(argv[4])) : 3);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "python_bench_helper: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: python_bench_helper large-map OUT.gvx | cast MAP.gvx RAYS.bin [REPEAT]\n");
  return 2;
}
