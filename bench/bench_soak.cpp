// Soak: a streamed forecast of many estimates (default 10^8: a square grid x 5 altitudes x 288
// times, 24 h every 5 min) over the synthetic street canyon, with the resident memory sampled
// from /proc/self/status every 2 s. Prints VmRSS at one minute and at the end, and the growth of
// the peak (VmHWM) from one minute to the end (issue 16: below 5 %).
//
// usage: bench_soak [--estimates N] [--threads N] [--block N] [--out DIR] [--csv] [--kml] [--keep]
//   --estimates  target size; the grid side is rounded so that the total is at least N
//   --block      estimates held at once (StreamOptions::blockEstimates, default 1,000,000)
//   --out        output folder (default: a folder under the temp directory, removed at the end
//                unless --keep)
//   --csv/--kml  also write forecast.csv (about 150 bytes per estimate) / forecast.kml (about
//                500); summary.csv and forecast.geojson are always written
// Orbits: the nominal GPS + GLONASS constellations (no files needed).
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/stream.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

using namespace gnssray;

namespace {

/// VmRSS and VmHWM of this process (kB), from /proc/self/status.
std::pair<long, long> memoryKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  long rss = -1, hwm = -1;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      rss = std::atol(line.c_str() + 6);
    } else if (line.rfind("VmHWM:", 0) == 0) {
      hwm = std::atol(line.c_str() + 6);
    }
  }
  return {rss, hwm};
}

struct Sample {
  double seconds;
  long rssKb;
  long hwmKb;
  std::uint64_t done;
};

} // namespace

int main(int argc, char** argv) {
  double target = 1e8;
  unsigned threads = 0;
  std::size_t blockEstimates = 1'000'000;
  std::filesystem::path out;
  bool keep = false;
  StreamOptions opts;
  opts.outputs = {"summary", "geojson", "rasters"};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--estimates") == 0 && i + 1 < argc)
      target = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
      threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--block") == 0 && i + 1 < argc)
      blockEstimates = static_cast<std::size_t>(std::atof(argv[++i]));
    else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc)
      out = argv[++i];
    else if (std::strcmp(argv[i], "--csv") == 0)
      opts.outputs.push_back("csv");
    else if (std::strcmp(argv[i], "--kml") == 0)
      opts.outputs.push_back("kml");
    else if (std::strcmp(argv[i], "--keep") == 0)
      keep = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  opts.blockEstimates = blockEstimates;
  const bool tempOut = out.empty();
  if (tempOut) {
    out = std::filesystem::temp_directory_path() / ("gnssray_bench_soak_" + std::to_string(::getpid()));
  }

  SceneRequest scene;
  scene.kind = "canyon";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  const auto model = makeSignalModel("voxel-sum");
  model->attachMap(&map);
  const auto eph = loadOrbits({"nominal:GR"});

  ForecastRequest req;
  req.altitudesM = {1.5, 5, 10, 20, 40};
  req.altitudeMode = AltitudeMode::Ellipsoidal; // the scene's ground is the ellipsoid
  const GpsTime start = parseIso8601("2026-12-12T00:00:00Z");
  req.times = timeSeries(start, start + 287 * 300.0, 300.0);
  req.sky.systems = "GR";
  req.threads = threads;
  const double perWaypoint = static_cast<double>(req.altitudesM.size() * req.times.size());
  const int side = static_cast<int>(std::ceil(std::sqrt(target / perWaypoint)));
  // The grid covers 120 m x 120 m about the scene origin (the canyon and the open ground around it).
  const double spacing = 120.0 / std::max(1, side - 1);
  const Geodetic sw = ecefToGeodetic(layers.enu.toEcef({-60.0, -60.0, 0.0}));
  const Geodetic ne = ecefToGeodetic(layers.enu.toEcef({60.0 + spacing / 2, 60.0 + spacing / 2, 0.0}));
  req.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, spacing);
  const std::uint64_t total =
      static_cast<std::uint64_t>(req.plan.waypoints.size()) * req.altitudesM.size() * req.times.size();
  std::printf("soak: grid %d x %d (%zu waypoints) x %zu altitudes x %zu times = %llu estimates; block %zu; "
              "map %zu occupied voxels; %u hardware threads; out %s\n",
              req.plan.gridColumns, req.plan.gridRows, req.plan.waypoints.size(), req.altitudesM.size(),
              req.times.size(), static_cast<unsigned long long>(total), blockEstimates,
              map.voxelCount(Layer::Building) + map.voxelCount(Layer::Foliage), std::thread::hardware_concurrency(),
              out.c_str());
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  const auto now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::atomic<std::uint64_t> done{0};
  std::vector<Sample> samples;
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false;
  std::thread sampler([&] {
    std::unique_lock lock(mutex);
    double nextPrint = 30.0;
    while (!finished) {
      const auto [rss, hwm] = memoryKb();
      samples.push_back({now(), rss, hwm, done.load()});
      if (samples.back().seconds >= nextPrint) {
        std::printf("  %7.0f s  %5.1f %%  VmRSS %ld kB  VmHWM %ld kB\n", samples.back().seconds,
                    100.0 * static_cast<double>(samples.back().done) / static_cast<double>(total), rss, hwm);
        std::fflush(stdout);
        nextPrint += 60.0;
      }
      cv.wait_for(lock, std::chrono::seconds(2));
    }
  });
  const StreamStats stats =
      streamForecast(req, &map, *eph, *model, out, opts, [&](std::uint64_t d, std::uint64_t) { done.store(d); });
  {
    std::lock_guard lock(mutex);
    finished = true;
    const auto [rss, hwm] = memoryKb();
    samples.push_back({now(), rss, hwm, done.load()});
  }
  cv.notify_all();
  sampler.join();
  const double wall = samples.back().seconds;

  long rssAt60 = -1, hwmAt60 = -1, peakAfter60 = -1;
  for (const auto& s : samples) {
    if (s.seconds >= 60.0) {
      if (rssAt60 < 0) {
        rssAt60 = s.rssKb;
        hwmAt60 = s.hwmKb;
      }
      peakAfter60 = std::max(peakAfter60, s.rssKb);
    }
  }
  std::printf("done: %llu estimates in %zu blocks of %zu waypoints, %.1f s wall, %.0f estimates/s, %.2f GB written\n",
              static_cast<unsigned long long>(stats.estimates), stats.blocks, stats.waypointsPerBlock, wall,
              static_cast<double>(stats.estimates) / wall, static_cast<double>(stats.bytesWritten) / 1e9);
  std::printf("VmRSS at the end %ld kB, VmHWM (peak of the whole run) %ld kB\n", samples.back().rssKb,
              samples.back().hwmKb);
  if (rssAt60 > 0) {
    // The RSS swings with each block (computed, written, freed): the flatness criterion compares
    // peaks, the peak of the first minute (VmHWM then) with the peak of the whole run.
    std::printf("VmRSS at 1 min %ld kB, highest sampled after 1 min %ld kB; VmHWM at 1 min %ld kB, at the end %ld kB: "
                "peak growth after the first minute %.2f %% (target < 5 %%)\n",
                rssAt60, peakAfter60, hwmAt60, samples.back().hwmKb,
                100.0 * static_cast<double>(samples.back().hwmKb - hwmAt60) / static_cast<double>(hwmAt60));
  } else {
    std::printf("the run took less than a minute: no figure after the first minute\n");
  }
  if (tempOut && !keep) {
    std::filesystem::remove_all(out);
  }
  return 0;
}
