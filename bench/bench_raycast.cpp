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
#include "peers/raycast_peers.hpp"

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
#include <span>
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

// The peers on the union of the layers, against gnssray on the same union (a voxel in both
// layers is one voxel here), over the first `limit` rays of each set. Each peer is built once.
void comparePeers(const SceneLayers& scene, const std::vector<RaySet>& sets, std::size_t limit) {
  VoxelLayerBuilder ub;
  for (const Layer l : {Layer::Building, Layer::Foliage}) {
    scene.layer(l).forEach([&](const VoxelIndex& v, std::uint16_t c) { ub.add(v, c); });
  }
  const VoxelLayer un = ub.build();
  const VoxelLayer none;
  const auto t0 = Clock::now();
  const VoxelRaycaster rc(scene.frame, un, none);
  const double ourBuildS = seconds(t0, Clock::now());
  const IndexBox& b = rc.bounds();
  const std::array<std::int32_t, 3> c0 = {(b.min.i + b.max.i) / 2, (b.min.j + b.max.j) / 2, (b.min.k + b.max.k) / 2};
  bench::PeerVoxels pv;
  pv.voxelSizeM = scene.frame.voxelSizeM;
  pv.voxels.reserve(un.voxelCount());
  un.forEach([&](const VoxelIndex& v, std::uint16_t) { pv.voxels.push_back({v.i - c0[0], v.j - c0[1], v.k - c0[2]}); });
  pv.min = {b.min.i - c0[0], b.min.j - c0[1], b.min.k - c0[2]};
  pv.max = {b.max.i - c0[0], b.max.j - c0[1], b.max.k - c0[2]};

  // Per set: the rays in the peers' frame, and gnssray's answers and speed.
  struct Prepared {
    std::string name;
    std::span<const Ray> rays;
    std::vector<bench::PeerRay> local;
    std::vector<FirstHit> hits;
    std::vector<std::uint32_t> counts;
    Timing hit, cast;
  };
  std::vector<Prepared> prepared;
  for (const auto& set : sets) {
    Prepared p;
    const std::size_t n = std::min(limit, set.rays.size());
    p.name = set.name + " (" + std::to_string(n) + ")";
    p.rays = std::span<const Ray>(set.rays.data(), n);
    p.local.resize(n);
    p.hits.resize(n);
    p.counts.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const GridRay g(scene.frame, p.rays[k]);
      const Eigen::Vector3d o = g.originGrid() - Eigen::Vector3d(c0[0], c0[1], c0[2]);
      const RayInterval iv = g.clip(b);
      // A ray that misses the box gets a tiny range (OctoMap reads 0 as "unlimited").
      p.local[k] = {o * scene.frame.voxelSizeM, g.directionUnit(), iv.crossed() ? iv.hi : 1e-6};
      p.counts[k] = rc.cast(p.rays[k], {kAllLayers, false})[Layer::Building].voxels;
    }
    std::vector<RayStats> stats(n);
    p.hit = best(3, [&] { rc.firstHit(p.rays, p.hits, kAllLayers, 1); });
    p.cast = best(3, [&] { rc.cast(p.rays, stats, 1, {kAllLayers, false}); });
    prepared.push_back(std::move(p));
  }

  std::printf("\nPeers, one thread, on the union of the layers (%zu occupied voxels):\n\n", pv.voxels.size());
  std::printf("| engine | build (s) | memory (MB) | bytes/voxel | ray set | first hit: query | rays/s | same voxel | "
              "any-hit rays/s | same blocked | traversal: query | rays/s | same count |\n"
              "|---|---:|---:|---:|---|---|---:|---:|---:|---:|---|---:|---:|\n");
  const double mem = static_cast<double>(rc.memoryBytes() + rc.layerBytes());
  for (const auto& p : prepared) {
    const double n = static_cast<double>(p.rays.size());
    std::printf("| gnssray | %.3f | %.1f | %.2f | %s | firstHit | %.3g M | - | %.3g M | - | cast, no point counts | "
                "%.3g M | - |\n",
                ourBuildS, mem / 1e6, mem / static_cast<double>(pv.voxels.size()), p.name.c_str(), n / p.hit.cpuS / 1e6,
                n / p.hit.cpuS / 1e6, n / p.cast.cpuS / 1e6);
  }
  std::fflush(stdout);

  std::vector<std::string> notes;
  using Make = std::unique_ptr<bench::Peer> (*)();
  for (const Make make :
       {&bench::makeOctomapPeer, &bench::makePclPeer, &bench::makeEmbreeBoxPeer, &bench::makeEmbreeMeshPeer}) {
    auto peer = make();
    const auto tb = Clock::now();
    const std::size_t bytes = peer->build(pv);
    const double buildS = seconds(tb, Clock::now());
    for (const auto& p : prepared) {
      const std::size_t n = p.rays.size();
      std::size_t sameVoxel = 0, sameBlocked = 0, sameOccl = 0, sameCount = 0;
      std::vector<bench::PeerHit> hits(n);
      const Timing th = best(1, [&] {
        for (std::size_t k = 0; k < n; ++k) {
          hits[k] = peer->firstHit(p.local[k]);
        }
      });
      for (std::size_t k = 0; k < n; ++k) {
        sameBlocked += hits[k].hit == p.hits[k].hit;
        const VoxelIndex v{hits[k].voxel[0] + c0[0], hits[k].voxel[1] + c0[1], hits[k].voxel[2] + c0[2]};
        sameVoxel += hits[k].hit == p.hits[k].hit && (!hits[k].hit || v == p.hits[k].voxel);
      }
      char buf[8][64];
      std::snprintf(buf[0], 64, "%.3g M", n / th.cpuS / 1e6);
      std::snprintf(buf[1], 64, "%.2f %%%s", 100.0 * (peer->comparesVoxel() ? sameVoxel : sameBlocked) / n,
                    peer->comparesVoxel() ? "" : " (blocked)");
      std::snprintf(buf[2], 64, "-");
      std::snprintf(buf[3], 64, "-");
      if (peer->occluded(p.local[0]) >= 0) {
        std::vector<int> o(n);
        const Timing to = best(1, [&] {
          for (std::size_t k = 0; k < n; ++k) {
            o[k] = peer->occluded(p.local[k]);
          }
        });
        for (std::size_t k = 0; k < n; ++k) {
          sameOccl += (o[k] == 1) == p.hits[k].hit;
        }
        std::snprintf(buf[2], 64, "%.3g M", n / to.cpuS / 1e6);
        std::snprintf(buf[3], 64, "%.2f %%", 100.0 * sameOccl / n);
      }
      std::snprintf(buf[4], 64, "-");
      std::snprintf(buf[5], 64, "-");
      if (peer->countOccupied(p.local[0]) >= 0) {
        std::vector<long long> cnt(n);
        const Timing tt = best(1, [&] {
          for (std::size_t k = 0; k < n; ++k) {
            cnt[k] = peer->countOccupied(p.local[k]);
          }
        });
        for (std::size_t k = 0; k < n; ++k) {
          sameCount += cnt[k] == static_cast<long long>(p.counts[k]);
        }
        std::snprintf(buf[4], 64, "%.3g M", n / tt.cpuS / 1e6);
        std::snprintf(buf[5], 64, "%.2f %%", 100.0 * sameCount / n);
      }
      std::printf("| %s | %.2f | %.1f | %.1f | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", peer->name().c_str(),
                  buildS, bytes / 1e6, static_cast<double>(bytes) / static_cast<double>(pv.voxels.size()),
                  p.name.c_str(), peer->firstHitQuery().c_str(), buf[0], buf[1], buf[2], buf[3],
                  peer->traversalQuery().c_str(), buf[4], buf[5]);
      std::fflush(stdout);
    }
    if (!peer->notes().empty()) {
      notes.push_back(peer->name() + ": " + peer->notes());
    }
  }
  std::printf("\n");
  for (const auto& n : notes) {
    std::printf("- %s\n", n.c_str());
  }
}

} // namespace

int main(int argc, char** argv) {
  std::size_t nRays = 1'000'000;
  std::size_t peerRays = 100'000;
  bool peers = true;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--rays") && a + 1 < argc) {
      nRays = static_cast<std::size_t>(std::atol(argv[++a]));
    } else if (!std::strcmp(argv[a], "--peer-rays") && a + 1 < argc) {
      peerRays = static_cast<std::size_t>(std::atol(argv[++a]));
    } else if (!std::strcmp(argv[a], "--no-peers")) {
      peers = false;
    } else {
      std::fprintf(stderr, "usage: bench_raycast [--rays N] [--peer-rays N] [--no-peers]\n");
      return 2;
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
  std::fflush(stdout);
  if (peers) {
    comparePeers(scene, sets, peerRays);
  }
  return 0;
}
