// Forecast benchmarks (a program printing a Markdown table; see docs/benchmarks.md):
//  1. the NASA-size forecast: 10 waypoints x 5 altitudes x 13 times, GPS+GLONASS, on a map of
//     more than 11 million occupied 0.5 m voxels (the synthetic "large" scene), after loading the
//     map from its .gvx file;
//  2. with --large, a 100 x 100 grid at 2 m x 5 altitudes x 144 times (24 h every 10 min).
// Orbits: the Wuhan MGEX finals of 2019-04-11/12 from ../shared/data when present, else the
// nominal constellations.
//
// usage: bench_forecast [--large] [--threads N] [--model SPEC]
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

using namespace gnssray;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

} // namespace

int main(int argc, char** argv) {
  bool large = false;
  unsigned threads = 0;
  std::string modelSpec = "voxel-sum";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--large") == 0)
      large = true;
    else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
      threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc)
      modelSpec = argv[++i];
  }
  const std::filesystem::path shared = std::filesystem::path(GNSSRAY_SOURCE_DIR) / "../shared/data/orbits";
  std::vector<std::string> orbitFiles;
  for (const char* f : {"WUM0MGXFIN_20191010000_01D_15M_ORB.SP3", "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3"}) {
    if (std::filesystem::exists(shared / f)) orbitFiles.push_back((shared / f).string());
  }
  if (orbitFiles.size() != 2) orbitFiles = {"nominal:GR"};
  const auto eph = loadOrbits(orbitFiles);

  auto t0 = std::chrono::steady_clock::now();
  SceneRequest scene;
  scene.kind = "large";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap built;
  built.frame = layers.frame;
  built.layers = std::move(layers.layers);
  const double buildS = seconds(t0);
  const auto path = std::filesystem::temp_directory_path() / "gnssray_bench_forecast.gvx";
  saveMap(built, path);
  const std::size_t voxels = built.layer(Layer::Building).voxelCount() + built.layer(Layer::Foliage).voxelCount();
  built = VoxelMap{};
  t0 = std::chrono::steady_clock::now();
  VoxelMap map = loadMap(path);
  const double loadS = seconds(t0);
  const auto model = makeSignalModel(modelSpec);
  t0 = std::chrono::steady_clock::now();
  if (const long trees = segmentTreesIfNeeded(*model, map); trees >= 0) {
    std::printf("trees: %ld segmented from the foliage layer in %.2f s (map preparation, before the timings)\n", trees,
                seconds(t0));
  }
  const auto fileBytes = std::filesystem::file_size(path);
  std::filesystem::remove(path);

  t0 = std::chrono::steady_clock::now();
  {
    const VoxelRaycaster caster(map.frame, map.layer(Layer::Building), map.layer(Layer::Foliage));
    std::printf("raycaster acceleration structure over the map: built in %.3f s, %.2f bytes per occupied voxel\n",
                seconds(t0), static_cast<double>(caster.memoryBytes() + caster.layerBytes()) / voxels);
  }
  const EnuFrame enu(defaultSceneOrigin());
  std::printf("model: %s\n", model->spec().c_str());
  std::printf("machine: %u hardware threads; orbits: %s\n\n", std::thread::hardware_concurrency(),
              eph->description().c_str());
  std::printf("| case | estimates | rays (sats above mask) | wall time | estimates/s |\n|---|---|---|---|---|\n");
  std::printf("| synthetic large scene: %zu occupied voxels, generated and voxelized in %.1f s; .gvx %.1f MiB loaded "
              "in %.3f s | | | | |\n",
              voxels, buildS, static_cast<double>(fileBytes) / (1 << 20), loadS);

  const auto run = [&](const char* label, ForecastRequest req) {
    req.threads = threads;
    req.sky.systems = "GR";
    double best = 1e300;
    ForecastResult r;
    const int repeats = req.plan.waypoints.size() * req.times.size() > 100000 ? 1 : 5;
    for (int rep = 0; rep < repeats; ++rep) {
      model->attachMap(&map); // skymap: its per-receiver cache starts empty in every repeat
      const auto start = std::chrono::steady_clock::now();
      r = runForecast(req, &map, *eph, *model);
      best = std::min(best, seconds(start));
    }
    std::size_t rays = 0;
    for (const auto& e : r.estimates)
      rays += e.aboveMask;
    std::printf("| %s | %zu | %zu | %.3f s | %.0f |\n", label, r.estimates.size(), rays, best,
                static_cast<double>(r.estimates.size()) / best);
  };

  const GpsTime start =
      orbitFiles.size() == 2 ? parseIso8601("2019-04-11T14:00:00Z") : parseIso8601("2026-12-12T14:00:00Z");
  ForecastRequest nasa;
  for (int w = 0; w < 10; ++w) {
    // Along the scene's central clearing, like the NASA pipeline corridor.
    const Geodetic g = ecefToGeodetic(enu.toEcef({-36.0 + 8.0 * w, 0.0, 0.0}));
    nasa.plan.waypoints.push_back({"WP" + std::to_string(w + 1), g.latDeg, g.lonDeg, std::nullopt});
  }
  nasa.altitudesM = {0, 10, 20, 30, 40};
  nasa.altitudeMode = AltitudeMode::Ellipsoidal; // the scene's ground is the ellipsoid
  nasa.times = timeSeries(start, start + 120 * 60.0, 600.0);
  run("NASA size: 10 waypoints x 5 altitudes x 13 times", nasa);

  if (large) {
    ForecastRequest grid = nasa;
    const Geodetic sw = ecefToGeodetic(enu.toEcef({-99.0, -99.0, 0.0}));
    const Geodetic ne = ecefToGeodetic(enu.toEcef({99.0, 99.0, 0.0}));
    grid.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, 2.0);
    grid.times = timeSeries(start, start + 143 * 600.0, 600.0);
    char label[128];
    std::snprintf(label, sizeof label, "grid %d x %d at 2 m x 5 altitudes x 144 times", grid.plan.gridColumns,
                  grid.plan.gridRows);
    run(label, grid);
  }
  return 0;
}
