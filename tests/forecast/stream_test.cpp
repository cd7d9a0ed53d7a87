// The streamed forecast against the in-memory one: the same request written by
// writeForecastOutputs(runForecast(...)) and by streamForecast() with blocks of one, two and
// three waypoints (the last block short) must give byte-identical files; the truth is the
// in-memory writer, whose formats output_test.cpp checks independently. Tolerance: none (bytes).
#include "gnssray/core/io.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/forecast/stream.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "support/analytic_ephemeris.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace gnssray;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

} // namespace

TEST(ForecastStream, EqualsInMemoryOutputsWhateverTheBlock) {
  SceneRequest scene;
  scene.kind = "wall";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  test::AnalyticEphemeris eph;
  int prn = 1;
  for (double az = 0; az < 360; az += 30) {
    for (double el : {8.0, 20.0, 45.0, 75.0}) {
      eph.inertial[{prn % 2 ? 'G' : 'R', prn}] = layers.enu.toEcef(20200e3 * enuUnitVector(az + el, el));
      ++prn;
    }
  }
  ForecastRequest req;
  // Waypoints spread over 60 km, near the wall and far outside the map. (The blocks get the whole
  // plan's snapshot reference; a block's own mean receiver was tried too and gave the same
  // printed digits here, so this test does not prove that part, only the files' equality.)
  for (const auto& [name, e, n] : {std::tuple{"near", 0.0, 3.0},
                                   {"mid, quoted", 0.0, 15.0},
                                   {"far", 80.0, 80.0},
                                   {"behind", 0.0, -4.0},
                                   {"west", -80.0, -60.0},
                                   {"far east", 30000.0, 20000.0},
                                   {"far west", -30000.0, -25000.0}}) {
    const Geodetic g = ecefToGeodetic(layers.enu.toEcef({e, n, 0.0}));
    req.plan.waypoints.push_back({name, g.latDeg, g.lonDeg, std::nullopt});
  }
  req.altitudesM = {1.5, 6.0, 30.0};
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  req.times = {GpsTime::fromSeconds(100.0), GpsTime::fromSeconds(3700.0), GpsTime::fromSeconds(9000.0)};
  req.sky.systems = "GR";

  for (const char* spec : {"voxel-sum", "itu-p833"}) {
    const auto model = makeSignalModel(spec);
    model->attachMap(&map);
    test::TempDir dir;
    const ForecastResult inMemory = runForecast(req, &map, eph, *model);
    writeForecastOutputs(inMemory, dir.path() / "memory");
    for (const std::size_t block : {9u, 18u, 27u, 1000u}) {
      const auto out = dir.path() / ("stream" + std::to_string(block));
      // An older run's page in the folder would show another forecast beside the new files.
      const bool stalePage = block == 18u;
      if (stalePage) {
        std::filesystem::create_directories(out);
        writeFileAtomic(out / "forecast.html", "<html>an older forecast</html>");
      }
      StreamOptions opts;
      opts.blockEstimates = block;
      std::uint64_t lastDone = 0;
      const StreamStats stats =
          streamForecast(req, &map, eph, *model, out, opts, [&](std::uint64_t d, std::uint64_t t) {
            EXPECT_EQ(t, 63u);
            EXPECT_GE(d, lastDone);
            lastDone = d;
          });
      EXPECT_EQ(lastDone, 63u);
      EXPECT_EQ(stats.estimates, 63u);
      EXPECT_EQ(stats.waypointsPerBlock, std::min<std::size_t>(7, block / 9));
      EXPECT_EQ(stats.removedStale, stalePage ? std::vector<std::string>{"forecast.html"} : std::vector<std::string>{});
      EXPECT_EQ(stats.orbitDescription, inMemory.orbitDescription);
      EXPECT_EQ(stats.approximate, inMemory.approximate);
      EXPECT_EQ(stats.mapDescription, inMemory.mapDescription);
      EXPECT_EQ(stats.modelDescription, inMemory.modelDescription);
      for (const char* file : {"forecast.csv", "summary.csv", "forecast.geojson", "forecast.kml"}) {
        EXPECT_EQ(slurp(out / file), slurp(dir.path() / "memory" / file)) << spec << " block " << block << " " << file;
      }
      // No page, and no temporary file left behind.
      std::size_t files = 0;
      for (const auto& entry : std::filesystem::directory_iterator(out)) {
        (void)entry;
        ++files;
      }
      EXPECT_EQ(files, 4u);
    }
  }
}

TEST(ForecastStream, ChosenFilesOnlyAndNothingOnError) {
  test::AnalyticEphemeris eph;
  eph.inertial[{'G', 1}] = Eigen::Vector3d(0, 0, 26000e3);
  ForecastRequest req;
  req.plan.waypoints = {{"A", 45.0, 7.0, std::nullopt}, {"B", 45.001, 7.0, std::nullopt}};
  req.altitudesM = {0.0};
  req.altitudeMode = AltitudeMode::Agl; // no map: refused by the first block, before any row
  req.times = {GpsTime::fromSeconds(100.0)};
  const auto model = makeSignalModel("binary");
  test::TempDir dir;
  EXPECT_THROW(streamForecast(req, nullptr, eph, *model, dir.path() / "out"), InputError);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path() / "out"));
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  StreamOptions opts;
  opts.outputs = {"csv", "summary", "rasters"};
  streamForecast(req, nullptr, eph, *model, dir.path() / "out", opts);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "forecast.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "summary.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "forecast.kml"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "forecast.geojson"));
  // Into the folder of a run with every file: its KML and GeoJSON would pass for this run's.
  const auto full = dir.path() / "full";
  EXPECT_TRUE(streamForecast(req, nullptr, eph, *model, full).removedStale.empty());
  writeFileAtomic(full / "forecast.kml.txt", "not a forecast output");
  EXPECT_EQ(streamForecast(req, nullptr, eph, *model, full, opts).removedStale,
            (std::vector<std::string>{"forecast.geojson", "forecast.kml"}));
  EXPECT_FALSE(std::filesystem::exists(full / "forecast.kml"));
  EXPECT_FALSE(std::filesystem::exists(full / "forecast.geojson"));
  EXPECT_TRUE(std::filesystem::exists(full / "forecast.csv"));
  EXPECT_TRUE(std::filesystem::exists(full / "forecast.kml.txt"));
}

// The GeoTIFFs of a grid: streamed with blocks of 1, 5 (blocks ending inside a grid row) and 7
// waypoints (whole rows), byte-identical to the in-memory writer's; the CLI test
// check_forecast_rasters.py checks the in-memory rasters against summary.csv. Tolerance: none.
TEST(ForecastStream, GridRastersEqualInMemoryWhateverTheBlock) {
  SceneRequest scene;
  scene.kind = "wall";
  auto layers = voxelizeScene(scene, defaultSceneOrigin(), 0.5);
  VoxelMap map;
  map.frame = layers.frame;
  map.layers = std::move(layers.layers);
  test::AnalyticEphemeris eph;
  int prn = 1;
  for (double az = 0; az < 360; az += 40) {
    for (double el : {10.0, 35.0, 70.0}) {
      eph.inertial[{'G', prn++}] = layers.enu.toEcef(20200e3 * enuUnitVector(az + el, el));
    }
  }
  // 7 columns x 4 rows every 6 m around the wall, reaching beyond the map's voxels.
  const Geodetic sw = ecefToGeodetic(layers.enu.toEcef({-18.0, -6.0, 0.0}));
  const Geodetic ne = ecefToGeodetic(layers.enu.toEcef({18.1, 12.1, 0.0}));
  ForecastRequest req;
  req.plan = gridPlan(sw.latDeg, sw.lonDeg, ne.latDeg, ne.lonDeg, 6.0);
  ASSERT_EQ(req.plan.gridColumns, 7);
  ASSERT_EQ(req.plan.gridRows, 4);
  req.altitudesM = {1.5, 8.0};
  req.altitudeMode = AltitudeMode::Ellipsoidal;
  req.times = {GpsTime::fromSeconds(100.0), GpsTime::fromSeconds(1900.0), GpsTime::fromSeconds(3700.0)};
  req.sky.systems = "G";
  const auto model = makeSignalModel("voxel-sum");
  model->attachMap(&map);
  RasterOptions rasters;
  rasters.epochs = true;
  test::TempDir dir;
  writeForecastOutputs(runForecast(req, &map, eph, *model), dir.path() / "memory", rasters);
  const auto names = forecastRasterNames(req.altitudesM, true);
  ASSERT_EQ(names,
            (std::vector<std::string>{"summary_1.5m.tif", "usable_1.5m.tif", "summary_8m.tif", "usable_8m.tif"}));
  for (const std::size_t waypoints : {1u, 5u, 7u}) {
    const auto out = dir.path() / ("stream" + std::to_string(waypoints));
    StreamOptions opts;
    opts.blockEstimates = waypoints * 6; // 2 altitudes x 3 times per waypoint
    opts.rasters = rasters;
    const StreamStats stats = streamForecast(req, &map, eph, *model, out, opts);
    EXPECT_EQ(stats.waypointsPerBlock, waypoints);
    for (const auto& name : names) {
      const std::string streamed = slurp(out / name);
      EXPECT_GT(streamed.size(), 28u * 4u) << name; // at least the Float32 pixels of one band
      EXPECT_EQ(streamed, slurp(dir.path() / "memory" / name)) << "blocks of " << waypoints << " " << name;
    }
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(out)) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
      ++files;
    }
    EXPECT_EQ(files, 4u + names.size());
  }
  // Rasters off: none written.
  StreamOptions none;
  none.rasters.write = false;
  streamForecast(req, &map, eph, *model, dir.path() / "none", none);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "none" / "summary_1.5m.tif"));
  // Into a folder with the rasters of the same grid: they would pass for this run's.
  const StreamStats again = streamForecast(req, &map, eph, *model, dir.path() / "stream7", none);
  EXPECT_EQ(again.removedStale,
            (std::vector<std::string>{"summary_1.5m.tif", "summary_8m.tif", "usable_1.5m.tif", "usable_8m.tif"}));
  for (const auto& name : names) {
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "stream7" / name)) << name;
  }
}
