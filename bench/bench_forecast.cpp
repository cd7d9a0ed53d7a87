// Forecast benchmarks (a program printing a Markdown table; see docs/benchmarks.md):
//  1. the NASA-size forecast: 10 waypoints x 5 altitudes x 13 times, GPS+GLONASS, on a map of
//     more than 11 million occupied 0.5 m voxels (the synthetic "large" scene), after loading the
//     map from its .gvx file;
//  2. with --large, a 100 x 100 grid at 2 m x 5 altitudes x 144 times (24 h every 10 min);
//  3. with --city, the city case of issue 12: a synthetic 1 km x 1 km city (the "large" scene
//     kind at extent 1000 m: building blocks and trees, 1 m voxels), a 1 m grid x 5 altitudes x
//     144 times, swept in 250 m x 250 m tiles (the first four make the quarter km2), each tile
//     timed on its own, with the coherent sweep (coherent_sweep.hpp); --tiles N stops after N
//     tiles (16: the full km2). A 50 m x 50 m sample is also run per ray (the reference, same
//     numbers checked), coherent on the exact path and with shared views (the default, compared
//     with the exact path within its tolerance), and without a map (what the views and DOP alone
//     cost, both ways). --exact runs the tiles on the exact path; --no-sample skips the sample.
// Orbits: the Wuhan MGEX finals of 2019-04-11/12 from ../shared/data when present, else the
// nominal constellations.
//
// usage: bench_forecast [--large] [--city [--tiles N] [--sample-side M] [--no-map-only] [--no-sample] [--exact]]
//        [--threads N] [--model SPEC]
// (--sample-side: the sample's side in metres, 50 by default; smaller for a quick profile;
// --no-map-only: the sample without a map only, then stop: what the views and DOP cost)
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

using namespace gnssray;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// The 1-minute load average (the machine is shared; every figure is printed beside it).
std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one.empty() ? "?" : one;
}

// Process CPU time (s), all threads: with the machine shared, the figure that does not depend on
// what else ran.
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// A grid of `side` x `side` points 1 m apart from the ENU corner (x0, y0) (m).
Plan tileGrid(const EnuFrame& enu, double x0, double y0, int side) {
  const Geodetic sw = ecefToGeodetic(enu.toEcef({x0, y0, 0.0}));
  const Geodetic ne = ecefToGeodetic(enu.toEcef({x0 + side - 1, y0 + side - 1, 0.0}));
  return gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, 1.0);
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// FNV-1a over every field of every estimate (floats by their bits): two binaries that print the
// same digest computed the same estimates.
std::uint64_t digest(const ForecastResult& r) {
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&](const void* p, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      h = (h ^ static_cast<const unsigned char*>(p)[k]) * 1099511628211ull;
    }
  };
  for (const Estimate& e : r.estimates) {
    const std::uint16_t counts[] = {e.aboveMask, e.clear, e.attenuated, e.blocked, e.usable};
    const float dops[] = {e.gdop, e.pdop, e.hdop, e.vdop};
    const auto cls = static_cast<std::uint8_t>(e.cls);
    mix(counts, sizeof counts);
    mix(e.aboveMaskBySystem.data(), sizeof(std::uint16_t) * e.aboveMaskBySystem.size());
    mix(dops, sizeof dops);
    mix(&cls, 1);
  }
  return h;
}

// Shared views against the exact path (docs/forecast.md, "Shared views"): estimates whose
// status counts differ (rays that flipped at a voxel edge or a threshold), whose satellites above
// the mask differ (never, by the proof), and DOP floats that differ (they must be equal or
// adjacent floats: within 1e-9 relative before the rounding to float32).
struct Tolerance {
  std::size_t flips = 0, maskDiffers = 0, dopDiffers = 0, dopBeyond = 0;
  double worstDopRelative = 0.0;
};

Tolerance compareWithinTolerance(const ForecastResult& exact, const ForecastResult& shared) {
  Tolerance t;
  for (std::size_t n = 0; n < exact.estimates.size() && n < shared.estimates.size(); ++n) {
    const Estimate& a = exact.estimates[n];
    const Estimate& b = shared.estimates[n];
    t.maskDiffers += a.aboveMask != b.aboveMask || a.aboveMaskBySystem != b.aboveMaskBySystem;
    if (a.clear != b.clear || a.attenuated != b.attenuated || a.blocked != b.blocked || a.usable != b.usable) {
      ++t.flips;
      continue;
    }
    for (auto [x, y] : {std::pair{a.gdop, b.gdop}, {a.pdop, b.pdop}, {a.hdop, b.hdop}, {a.vdop, b.vdop}}) {
      if (sameBits(x, y)) continue;
      ++t.dopDiffers;
      t.dopBeyond += std::nextafter(x, y) != y;
      t.worstDopRelative = std::max(t.worstDopRelative, std::abs(static_cast<double>(x) - y) / std::abs(x));
    }
  }
  return t;
}

bool sameEstimates(const ForecastResult& a, const ForecastResult& b) {
  if (a.estimates.size() != b.estimates.size()) return false;
  for (std::size_t n = 0; n < a.estimates.size(); ++n) {
    const Estimate& x = a.estimates[n];
    const Estimate& y = b.estimates[n];
    if (x.aboveMask != y.aboveMask || x.aboveMaskBySystem != y.aboveMaskBySystem || x.clear != y.clear ||
        x.attenuated != y.attenuated || x.blocked != y.blocked || x.usable != y.usable || x.cls != y.cls ||
        !sameBits(x.gdop, y.gdop) || !sameBits(x.pdop, y.pdop) || !sameBits(x.hdop, y.hdop) ||
        !sameBits(x.vdop, y.vdop))
      return false;
  }
  return true;
}

// The city case: see the file comment.
struct CityOptions {
  int tiles = 4;
  int sampleSide = 50;
  bool noMapOnly = false;
  bool sample = true;
  bool exact = false; // the tiles on the exact path
};

// The sample of the city case (see the file comment), five ways.
void runSample(const Ephemeris& eph, const SignalModel& model, const ForecastRequest& base, const VoxelMap& map,
               const EnuFrame& enu, const CityOptions& o) {
  const int sampleSide = o.sampleSide;
  const bool noMapOnly = o.noMapOnly;
  // A 50 m sample five ways: no map (views + DOP only) exact and shared, per ray (the reference), coherent exact
  // and coherent with shared views (the default for grids).
  {
    ForecastRequest req = base;
    req.plan = tileGrid(enu, -250.0, 180.0, sampleSide);
    std::printf("| %d m x %d m sample (%d points) | estimates | wall | CPU | us CPU per estimate | load |\n"
                "|---|---|---|---|---|---|\n",
                sampleSide, sampleSide, sampleSide * sampleSide);
    std::string digests;
    const auto hex = [](std::uint64_t v) {
      char buf[20];
      std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
      return std::string(buf);
    };
    const auto timed = [&](const char* label, const VoxelMap* m, SweepMethod method, bool exact) {
      req.sweep = method;
      req.exact = exact;
      const double c0 = cpuSeconds();
      const auto w0 = std::chrono::steady_clock::now();
      ForecastResult r = runForecast(req, m, eph, model);
      const double wall = seconds(w0), cpu = cpuSeconds() - c0;
      std::printf("| %s | %zu | %.2f s | %.2f s | %.2f | %s |\n", label, r.estimates.size(), wall, cpu,
                  1e6 * cpu / static_cast<double>(r.estimates.size()), loadAverage().c_str());
      digests += std::string(digests.empty() ? "" : ", ") + label + " " + hex(digest(r));
      return r;
    };
    const auto tolerance = [](const char* what, const ForecastResult& exact, const ForecastResult& shared) {
      const Tolerance t = compareWithinTolerance(exact, shared);
      std::printf("%s: shared against exact over %zu estimates: %zu with another status count (%.2e of them), %zu "
                  "with another count above the mask, %zu DOP floats differ (%zu not adjacent; largest relative "
                  "difference %.2e)\n",
                  what, exact.estimates.size(), t.flips, static_cast<double>(t.flips) / exact.estimates.size(),
                  t.maskDiffers, t.dopDiffers, t.dopBeyond, t.worstDopRelative);
    };
    const ForecastResult openExact =
        timed("no map, exact (views, counts, DOP only)", nullptr, SweepMethod::PerRay, true);
    const ForecastResult openShared = timed("no map, shared views", nullptr, SweepMethod::PerRay, false);
    if (noMapOnly) {
      std::printf("\nsample digests (FNV-1a of every estimate): %s\n\n", digests.c_str());
      tolerance("no map", openExact, openShared);
      return;
    }
    const ForecastResult ref = timed("per ray (reference)", &map, SweepMethod::PerRay, true);
    const ForecastResult coh = timed("coherent, exact", &map, SweepMethod::Coherent, true);
    const ForecastResult shared =
        timed("coherent, shared views (the default for grids)", &map, SweepMethod::Coherent, false);
    std::printf("\nsample digests (FNV-1a of every estimate): %s\n", digests.c_str());
    std::printf("\nsample: coherent (exact) and per-ray estimates %s\n",
                sameEstimates(ref, coh) ? "identical (every field, floats by their bits)" : "DIFFER");
    tolerance("no map", openExact, openShared);
    tolerance("coherent", coh, shared);
    std::printf("shared views solved exactly: %llu; DOPs on exact angles: %llu of %zu estimates\n\n",
                static_cast<unsigned long long>(shared.sweep.maskExactSolves),
                static_cast<unsigned long long>(shared.sweep.dopExact), shared.estimates.size());
  }
}

void runCity(const Ephemeris& eph, const SignalModel& model, unsigned threads, const CityOptions& o, GpsTime start) {
  const int tiles = o.tiles;
  const bool noMapOnly = o.noMapOnly;
  auto t0 = std::chrono::steady_clock::now();
  SceneRequest scene;
  scene.kind = "large";
  scene.params = {{"extent", 1000.0},     {"buildings", 300.0},   {"building-height", 40.0},
                  {"tree-spacing", 15.0}, {"clearing-width", 20}, {"clearing-length", 200}};
  scene.spacingM = 0.5;
  scene.ground = false;
  VoxelMap map;
  if (!noMapOnly) { // (the no-map sample alone needs no scene)
    auto layers = voxelizeScene(scene, defaultSceneOrigin(), 1.0);
    map.frame = layers.frame;
    map.layers = std::move(layers.layers);
  }
  const EnuFrame enu(defaultSceneOrigin());
  if (!noMapOnly)
    std::printf("\ncity: synthetic scene 'large' at extent 1000 m (300 building blocks of 20 m x 30 m up to 40 m, "
                "trees every 15 m), 1 m voxels: %zu building + %zu foliage voxels, generated in %.1f s\n",
                map.voxelCount(Layer::Building), map.voxelCount(Layer::Foliage), seconds(t0));
  std::printf("model %s, orbits %s, GPS + GLONASS, mask 5 deg, 5 altitudes (0-40 m) x 144 times (24 h / 10 min), "
              "%u threads requested\n\n",
              model.spec().c_str(), eph.description().c_str(), threads);
  ForecastRequest base;
  base.altitudesM = {0, 10, 20, 30, 40};
  base.altitudeMode = AltitudeMode::Ellipsoidal;
  base.times = timeSeries(start, start + 143 * 600.0, 600.0);
  base.sky.systems = "GR";
  base.threads = threads;

  if (o.sample || noMapOnly) {
    runSample(eph, model, base, map, enu, o);
  }
  if (noMapOnly) {
    return;
  }

  // Tiles of 250 m: the quarter km2 (x -500..0, y 0..500) first, then the rest of the km2.
  std::vector<std::pair<double, double>> corners;
  for (double y : {0.0, 250.0})
    for (double x : {-500.0, -250.0})
      corners.push_back({x, y});
  for (double y : {-500.0, -250.0, 0.0, 250.0})
    for (double x : {-500.0, -250.0, 0.0, 250.0})
      if (!(x < 0 && y >= 0)) corners.push_back({x, y});
  std::printf("| tile | corner (m) | estimates | rays | certified clear | first-hit blocked | traced | "
              "shadow scans | wall | CPU | cumulative km2 | cumulative wall | cumulative CPU | load |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double total = 0.0, totalCpu = 0.0;
  std::size_t totalEstimates = 0;
  for (int n = 0; n < tiles && n < static_cast<int>(corners.size()); ++n) {
    ForecastRequest req = base;
    req.exact = o.exact;
    req.plan = tileGrid(enu, corners[n].first, corners[n].second, 250);
    t0 = std::chrono::steady_clock::now();
    const double c0 = cpuSeconds();
    const ForecastResult r = runForecast(req, &map, eph, model);
    const double s = seconds(t0), cpu = cpuSeconds() - c0;
    total += s;
    totalCpu += cpu;
    totalEstimates += r.estimates.size();
    const auto pct = [&](std::uint64_t k) {
      return 100.0 * static_cast<double>(k) / static_cast<double>(r.sweep.rays);
    };
    std::printf("| %d | %.0f, %.0f | %zu | %llu | %.1f %% | %.1f %% | %.1f %% | %.1f s | %.1f s | %.1f s | %.4f | "
                "%.1f s | %.1f s | %s |\n",
                n + 1, corners[n].first, corners[n].second, r.estimates.size(),
                static_cast<unsigned long long>(r.sweep.rays), pct(r.sweep.certifiedClear),
                pct(r.sweep.firstHitBlocked), pct(r.sweep.traced), r.sweep.shadowSeconds, s, cpu, (n + 1) / 16.0, total,
                totalCpu, loadAverage().c_str());
    std::fflush(stdout);
  }
  std::printf("\ncity: %zu estimates in %.1f s wall, %.1f s CPU (%.0f estimates/s wall, %.0f per CPU-second)\n",
              totalEstimates, total, totalCpu, totalEstimates / total, totalEstimates / totalCpu);
}

} // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0); // rows appear as they are measured
  bool large = false;
  bool city = false;
  CityOptions cityOptions;
  unsigned threads = 0;
  std::string modelSpec = "voxel-sum";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--large") == 0)
      large = true;
    else if (std::strcmp(argv[i], "--city") == 0)
      city = true;
    else if (std::strcmp(argv[i], "--tiles") == 0 && i + 1 < argc)
      cityOptions.tiles = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--sample-side") == 0 && i + 1 < argc)
      cityOptions.sampleSide = std::clamp(std::atoi(argv[++i]), 2, 250);
    else if (std::strcmp(argv[i], "--no-map-only") == 0)
      cityOptions.noMapOnly = true;
    else if (std::strcmp(argv[i], "--no-sample") == 0)
      cityOptions.sample = false;
    else if (std::strcmp(argv[i], "--exact") == 0)
      cityOptions.exact = true;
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
  if (city) {
    const auto model = makeSignalModel(modelSpec);
    runCity(*eph, *model, threads, cityOptions,
            orbitFiles.size() == 2 ? parseIso8601("2019-04-11T00:10:00Z") : parseIso8601("2026-12-12T00:10:00Z"));
    return 0;
  }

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
  if (const long trees = prepareSignalModel(*model, &map).treesSegmented; trees >= 0) {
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
