// The forecast page of a 10-million-voxel map, for bench/page_bench.py (docs/benchmarks.md,
// "Forecast page"): builds the synthetic "large" scene (more than 11 million occupied 0.5 m
// voxels, as bench_forecast), runs the NASA-size forecast over it (10 waypoints along the central
// clearing x 5 altitudes x 13 times, nominal GPS + GLONASS orbits, voxel-sum) and writes its
// files into OUTDIR. Prints the time the 3-D view's decimation (decimateMap) takes on that map,
// best of 3, and what it kept.
//
// usage: bench_page OUTDIR
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>

using namespace gnssray;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench_page OUTDIR\n");
    return 2;
  }
  std::string load;
  std::ifstream("/proc/loadavg") >> load;
  SceneRequest scene;
  scene.kind = "large";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  const std::size_t voxels = map.voxelCount(Layer::Building) + map.voxelCount(Layer::Foliage);

  double best = 1e300, bestCpu = 1e300; // wall time; CPU time of every thread of the process
  MapCloud cloud;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    cloud = decimateMap(map);
    bestCpu = std::min(bestCpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("map: %zu occupied voxels; 3-D decimation: level %d (cubes of %.1f m), %zu occupied cubes, %zu kept "
              "(%zu building, %zu foliage), %.3f s, %.3f s CPU (best of 3, load average %s)\n",
              voxels, cloud.level, cloud.cubeEdgeM, cloud.occupiedCubes, cloud.keptCubes(), cloud.building.size(),
              cloud.foliage.size(), best, bestCpu, load.c_str());

  const EnuFrame enu(defaultSceneOrigin());
  ForecastRequest req;
  for (int w = 0; w < 10; ++w) {
    const Geodetic g = ecefToGeodetic(enu.toEcef({-36.0 + 8.0 * w, 0.0, 0.0}));
    req.plan.waypoints.push_back({"WP" + std::to_string(w + 1), g.latDeg, g.lonDeg, std::nullopt});
  }
  req.plan.ordered = true;
  req.altitudesM = {0, 10, 20, 30, 40};
  req.altitudeMode = AltitudeMode::Ellipsoidal; // the scene's ground is the ellipsoid
  const GpsTime start = parseIso8601("2026-12-12T14:00:00Z");
  req.times = timeSeries(start, start + 120 * 60.0, 600.0);
  req.sky.systems = "GR";
  const auto eph = loadOrbits({"nominal:GR"});
  const auto model = makeSignalModel("voxel-sum");
  const auto t0 = std::chrono::steady_clock::now();
  const ForecastResult r = runForecast(req, &map, *eph, *model);
  const double sweep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeForecastOutputs(r, argv[1]);
  std::printf("forecast: %zu estimates in %.3f s (map picture and 3-D decimation included); wrote %s/forecast.html\n",
              r.estimates.size(), sweep, argv[1]);
  return 0;
}
