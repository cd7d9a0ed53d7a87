// The sky-map visibility map benchmark (a program printing a Markdown table; docs/benchmarks.md):
// the NASA-size map (the synthetic "large" scene: a forest with buildings, 0.5 m voxels, with
// its terrain from the ground points, built through a LAS file as `gnssray synth large` and
// `gnssray voxelize` do), a visibility map at --cell M (default 2 m) for one epoch, GPS +
// GLONASS, model skymap by default: wall and process CPU time, cells per second, and the voxels the
// sky-map model visits per receiver (every occupied voxel within its radius).
//
// usage: bench_visibility [--cell M] [--threads N] [--model SPEC]
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/las_writer.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/visibility/visibility_map.hpp"
#include "gnssray/voxel/build_map.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>

using namespace gnssray;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one.empty() ? "?" : one;
}

VoxelMap largeScene() {
  const auto las = std::filesystem::temp_directory_path() / "gnssray_bench_visibility.las";
  SceneRequest scene;
  scene.kind = "large";
  LasWriterOptions lo;
  lo.enuOrigin = defaultSceneOrigin();
  {
    LasWriter w(las, lo);
    generateScene(scene, w);
    w.finish();
  }
  CrsOptions crs;
  crs.crsOverride = enuFrameString(defaultSceneOrigin());
  BuildOptions bo;
  auto built = buildMap({openLidarSource(las, SourceRole::Classified, crs)}, bo);
  std::filesystem::remove(las);
  return std::move(built.map);
}

struct Timed {
  VisibilityMap map;
  double wall = 0, cpu = 0;
};

Timed run(const VoxelMap& map, const Ephemeris& eph, const std::string& spec, double cellM, unsigned threads,
          GpsTime t) {
  const auto model = makeSignalModel(spec);
  prepareSignalModel(*model, const_cast<VoxelMap*>(&map));
  VisibilityMapOptions o;
  o.cellM = cellM;
  o.times = {t};
  o.sky.systems = "GR";
  o.threads = threads;
  Timed out;
  const auto start = std::chrono::steady_clock::now();
  const double c0 = cpuSeconds();
  out.map = computeVisibilityMap(map, eph, *model, o);
  out.wall = seconds(start);
  out.cpu = cpuSeconds() - c0;
  return out;
}

} // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  double cellM = 2.0;
  unsigned threads = 0;
  std::string spec = "skymap";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cell") == 0 && i + 1 < argc)
      cellM = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
      threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc)
      spec = argv[++i];
  }
  const auto eph = loadOrbits({"nominal:GR"});
  const GpsTime t = parseIso8601("2026-12-12T00:10:00Z");
  auto t0 = std::chrono::steady_clock::now();
  const VoxelMap map = largeScene();
  std::printf("map: %zu building + %zu foliage voxels of %.2f m, terrain %s, built in %.1f s (load %s)\n",
              map.voxelCount(Layer::Building), map.voxelCount(Layer::Foliage), map.frame.voxelSizeM,
              map.terrain.empty() ? "none" : "from the ground points", seconds(t0), loadAverage().c_str());
  std::printf("\n| case | cells | wall | CPU | cells per CPU-second | load |\n|---|---:|---:|---:|---:|---:|\n");
  const Timed r = run(map, *eph, spec, cellM, threads, t);
  std::printf("| %s, %.1f m cells, one epoch, GPS + GLONASS | %zu | %.2f s | %.2f s | %.1f | %s |\n", spec.c_str(),
              cellM, r.map.cellsInside, r.wall, r.cpu, r.map.cellsInside / r.cpu, loadAverage().c_str());
  return 0;
}
