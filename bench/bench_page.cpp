// The forecast page of a 10-million-voxel map, for bench/page_bench.py (docs/benchmarks.md,
// "Forecast page"): builds the synthetic "large" scene (more than 11 million occupied 0.5 m
// voxels, as bench_forecast), runs the NASA-size forecast over it (10 waypoints along the central
// clearing x 5 altitudes x 13 times, nominal GPS + GLONASS orbits, voxel-sum) and writes its
// files into OUTDIR. Prints the time the 3-D view's decimation (decimateMap) takes on that map,
// best of 3, and what it kept, and the map picture's (rasterizeMap, renderMapImage), best of 5.
//
// usage: bench_page OUTDIR [MAP.gvx]   (with a map: its picture and its terrain query timed too)
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/forecast/map_image.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>

using namespace gnssray;

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: bench_page OUTDIR [MAP.gvx]\n");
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

  // The map picture: rasterizeMap and its PNG, best of 5 each.
  const auto bestOf5 = [](auto&& fn) {
    double t = 1e300;
    for (int rep = 0; rep < 5; ++rep) {
      const auto a = std::chrono::steady_clock::now();
      fn();
      t = std::min(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
    return t;
  };
  MapRaster raster;
  const double rasterize = bestOf5([&] { raster = rasterizeMap(map); });
  MapImage image;
  const double render = bestOf5([&] { image = renderMapImage(raster); });
  if (argc == 3) {
    // A map with a terrain (the scene's voxels have none): the picture of it, and the terrain
    // under its pixels queried point by point (as rasterizeMap did before) and as one grid.
    const VoxelMap withTerrain = loadMap(argv[2]);
    MapRaster r;
    const double rasterized = bestOf5([&] { r = rasterizeMap(withTerrain); });
    const TerrainModel& t = withTerrain.terrain;
    std::vector<double> byPoint(std::size_t{r.width} * r.height), byGrid;
    const double points = bestOf5([&] {
      for (std::uint32_t row = 0; row < r.height; ++row) {
        for (std::uint32_t col = 0; col < r.width; ++col) {
          const auto g = t.heightAtEnu(r.westM + (col + 0.5) * r.pixelSizeM, r.northM - (row + 0.5) * r.pixelSizeM);
          byPoint[r.index(col, row)] = g ? g->heightM : std::nan("");
        }
      }
    });
    const double grid =
        bestOf5([&] { byGrid = t.heightsAtEnuGrid(r.westM, r.northM, r.pixelSizeM, r.width, r.height); });
    const bool same = std::equal(byPoint.begin(), byPoint.end(), byGrid.begin(), byGrid.end(),
                                 [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); });
    std::printf("%s: rasterizeMap %.3f s (%u x %u px); terrain under the pixels: heightAtEnu per pixel %.3f s, "
                "heightsAtEnuGrid %.3f s, %s (best of 5)\n",
                argv[2], rasterized, r.width, r.height, points, grid, same ? "identical" : "DIFFERENT");
  }
  std::printf("map picture: rasterizeMap %.3f s, renderMapImage %.3f s (%u x %u px, %zu PNG bytes; best of 5)\n",
              rasterize, render, image.width, image.height, image.png.size());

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
