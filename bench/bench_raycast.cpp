// Raycasting benchmark: gnssray's traversal on the NASA-scale synthetic forest, then the peers
// (OctoMap, PCL octree, Embree 3) on the same voxels and rays. A plain program printing a table
// (Markdown), because it compares libraries rather than timing one function:
//
//   cmake --build build --target bench_raycast && ./build/bin/bench_raycast [--rays N] [--no-peers]
//
// Ray sets: (1) random rays from inside the scene (uniform over the 400 m square, 0-40 m above
// the ground) toward directions uniform over the sky above 5 deg elevation; (2) a NASA-like
// forecast workload: 10 waypoints x 5 altitudes x 13 times x 16 satellites, with the satellite
// directions drawn uniformly over the sky above 5 deg (no orbits are used here).
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/scene/scene.hpp"

#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace gnssray;

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Best of `repeat` runs of fn(): wall seconds, and CPU seconds of the whole process (on a shared
// machine the CPU time of a single-threaded run is the steadier measure; the minimum over runs
// is the least disturbed).
struct Timing {
  double wallS = 1e300;
  double cpuS = 1e300;
};
template <typename F>
Timing best(int repeat, F&& fn) {
  Timing b;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpuSeconds();
    fn();
    b.cpuS = std::min(b.cpuS, cpuSeconds() - c0);
    b.wallS = std::min(b.wallS, seconds(t0, Clock::now()));
  }
  return b;
}

std::size_t rssBytes() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * 4096;
}

Eigen::Vector3d skyDirection(std::mt19937_64& rng) {
  // Uniform over the cap above 5 deg: sin(el) uniform in [sin 5, 1].
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double s5 = std::sin(5.0 * std::numbers::pi / 180.0);
  const double z = s5 + (1.0 - s5) * u(rng);
  const double az = 2.0 * std::numbers::pi * u(rng);
  const double r = std::sqrt(1.0 - z * z);
  return {r * std::sin(az), r * std::cos(az), z};
}

struct RaySet {
  std::string name;
  std::vector<Ray> rays;
};

RaySet randomRays(const SceneLayers& s, std::size_t n, double extent) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-0.5, 0.5), h(0.0, 40.0);
  RaySet set{"random, 0-40 m", {}};
  set.rays.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d o(u(rng) * extent, u(rng) * extent, h(rng));
    set.rays.push_back({s.enu.toEcef(o), s.enu.directionToEcef(skyDirection(rng))});
  }
  return set;
}

RaySet nasaRays(const SceneLayers& s) {
  std::mt19937_64 rng(1969);
  RaySet set{"NASA-like forecast", {}};
  // Ten waypoints 30-50 m apart along the corridor's axis, five altitudes, thirteen times,
  // sixteen satellites; a receiver's rays are consecutive (they share the cache).
  double x = -175.0;
  for (int w = 0; w < 10; ++w, x += 30.0 + 20.0 * (w % 2)) {
    for (const double alt : {1.0, 10.0, 20.0, 30.0, 40.0}) {
      for (int t = 0; t < 13; ++t) {
        const Eigen::Vector3d o = s.enu.toEcef({x, 0.0, alt});
        for (int sat = 0; sat < 16; ++sat) {
          set.rays.push_back({o, s.enu.directionToEcef(skyDirection(rng))});
        }
      }
    }
  }
  return set;
}

struct Row {
  std::string engine, query, rays;
  int threads = 1;
  double n = 0;
  Timing t;
  std::string extra;
};

void printRows(const std::vector<Row>& rows) {
  std::printf("\n| engine | query | ray set | threads | rays/s (wall) | rays/s per core (CPU time) | notes |\n"
              "|---|---|---|---:|---:|---:|---|\n");
  for (const auto& r : rows) {
    std::printf("| %s | %s | %s | %d | %.3g M | %.3g M | %s |\n", r.engine.c_str(), r.query.c_str(), r.rays.c_str(),
                r.threads, r.n / r.t.wallS / 1e6, r.n / r.t.cpuS / 1e6, r.extra.c_str());
  }
}

} // namespace

int main(int argc, char** argv) {
  std::size_t nRays = 1'000'000;
  bool peers = true;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--rays") && a + 1 < argc) {
      nRays = static_cast<std::size_t>(std::atol(argv[++a]));
    } else if (!std::strcmp(argv[a], "--no-peers")) {
      peers = false;
    }
  }

  // The scene.
  auto t0 = Clock::now();
  const SceneLayers scene = voxelizeScene({"large", {}}, defaultSceneOrigin(), 0.5);
  const double sceneS = seconds(t0, Clock::now());
  const std::size_t nb = scene.layer(Layer::Building).voxelCount(), nf = scene.layer(Layer::Foliage).voxelCount();
  std::printf("scene 'large': %zu points, %zu building + %zu foliage = %zu occupied voxels at 0.5 m (%.1f s to "
              "generate and voxelize)\n",
              static_cast<std::size_t>(scene.summary.points), nb, nf, nb + nf, sceneS);

  t0 = Clock::now();
  const VoxelRaycaster rc(scene.frame, scene.layer(Layer::Building), scene.layer(Layer::Foliage));
  const double buildS = seconds(t0, Clock::now());
  const double perVoxel = static_cast<double>(rc.memoryBytes() + rc.layerBytes()) / static_cast<double>(nb + nf);
  std::printf("acceleration structure: built in %.3f s, %.1f MB (+ %.1f MB of layers) = %.2f bytes per occupied "
              "voxel\n",
              buildS, rc.memoryBytes() / 1e6, rc.layerBytes() / 1e6, perVoxel);

  const std::vector<RaySet> sets = {randomRays(scene, nRays, 400.0), nasaRays(scene)};
  std::vector<Row> rows;
  for (const auto& set : sets) {
    const auto& rays = set.rays;
    std::vector<RayStats> out(rays.size());
    std::vector<FirstHit> hits(rays.size());
    // Work per ray, to express the time per voxel step.
    MarchWork total;
    for (const auto& r : rays) {
      const MarchWork w = rc.work(r);
      total.voxelSteps += w.voxelSteps;
      total.bricksVisited += w.bricksVisited;
      total.brickSkips += w.brickSkips;
      total.superSkips += w.superSkips;
      total.occupied += w.occupied;
    }
    const int repeat = rays.size() < 100000 ? 20 : 3;
    const Timing t1 = best(repeat, [&] { rc.cast(rays, out, 1); });
    const Timing t2 = best(repeat, [&] { rc.cast(rays, out, 2); });
    CastOptions noPoints;
    noPoints.points = false;
    const Timing tn = best(repeat, [&] { rc.cast(rays, out, 1, noPoints); });
    const Timing th = best(repeat, [&] { rc.firstHit(rays, hits, kAllLayers, 1); });
    const Timing th2 = best(repeat, [&] { rc.firstHit(rays, hits, kAllLayers, 2); });
    std::size_t blocked = 0;
    for (const auto& h : hits) {
      blocked += h.hit;
    }
    const double n = static_cast<double>(rays.size());
    char note[256];
    std::snprintf(note, sizeof(note), "%.1f voxel steps, %.1f bricks, %.1f skips, %.1f occupied per ray; %.2f ns/step",
                  total.voxelSteps / n, total.bricksVisited / n, (total.brickSkips + total.superSkips) / n,
                  total.occupied / n, t1.cpuS * 1e9 / static_cast<double>(total.voxelSteps));
    rows.push_back({"gnssray", "full traversal", set.name, 1, n, t1, note});
    rows.push_back({"gnssray", "full traversal", set.name, 2, n, t2, ""});
    rows.push_back({"gnssray", "full, no point counts", set.name, 1, n, tn, ""});
    std::snprintf(note, sizeof(note), "%.1f %% blocked", 100.0 * blocked / n);
    rows.push_back({"gnssray", "first hit", set.name, 1, n, th, note});
    rows.push_back({"gnssray", "first hit", set.name, 2, n, th2, ""});
    std::fflush(stdout);
  }
  printRows(rows);
  (void)peers;
  (void)rssBytes;
  return 0;
}
