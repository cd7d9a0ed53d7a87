// gnssray forecast: waypoints x altitudes x times against a map and the orbits, written as
// CSV, GeoJSON, KML, a self-contained HTML page and, for grids, GeoTIFF rasters.
#include "command.hpp"
#include "mesh_options.hpp"
#include "progress.hpp"
#include "terrain_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/output.hpp"
#include "gnssray/forecast/stream.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/raster/geotiff.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

namespace gnssray::app {

namespace {

class ForecastCommand : public Command {
public:
  ForecastCommand() : Command("forecast") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    o.push_back(
        {"map", "MAP.gvx", "voxel map from gnssray voxelize (omit for open sky; then not --agl, unless --dem)"});
    o.push_back({"plan", "FILE", "waypoints: .csv, .geojson/.json or .kml (WGS84 degrees)"});
    o.push_back(
        {"grid", "BOX", "a grid instead of waypoints: MINLAT,MINLON,MAXLAT,MAXLON (degrees),SPACING_M (metres)"});
    o.push_back({"densify", "M", "insert points every M metres along the path, above 0 and at most 100000"});
    o.push_back({"altitudes", "LIST",
                 "0,10,20 or START:STOP:STEP in metres, each from -1000 to 100000, in the --agl/--ellipsoidal/--msl "
                 "reference (default 0:40:10)"});
    o.push_back({"agl", "", "altitudes above the map's terrain model (default)"});
    o.push_back({"ellipsoidal", "", "altitudes above the WGS84 ellipsoid"});
    o.push_back({"msl", "", "altitudes above the EGM96 geoid"});
    add(o, timeWindowOptions("10min"));
    o.push_back({"times", "LIST", "explicit epochs instead of --start/--end/--step, read as --start", true});
    add(o, skyOptionSpecs("GR, as in the NASA study"));
    o.push_back(modelOptionSpec("voxel-sum"));
    o.push_back({"mesh", "FILE",
                 "city model (CityJSON or OBJ) or footprints (KML, GeoPackage, ...) blocking rays, alone or with --map "
                 "(docs/mesh.md)"});
    add(o, meshOptionSpecs("mesh-"));
    add(o, demOptionSpecs());
    add(o, canopyOptionSpecs());
    o.push_back({"integrity", "",
                 "with --mesh: satellites with a single-bounce reflected path off a wall are unusable (Nagai et al.)"});
    add(o, wallPlaneOptionSpecs());
    o.push_back({"classes", "R,Y,G", "class thresholds on the usable count, increasing (default 5,8,11)"});
    o.push_back({"min-usable", "N", "satellites needed for a fix, 1 to 100 (default 4)"});
    o.push_back({"hdop-max", "H", "availability threshold: HDOP below H, above 0 and at most 1000 (default 10)"});
    o.push_back({"weighted", "", "elevation-weighted DOP"});
    o.push_back({"exact", "",
                 "every receiver's own light time, look angles and DOP, bit-identical to the per-ray reference (a grid "
                 "otherwise shares each satellite's solve within 2e-14 rad and DOP within 1e-9, docs/forecast.md)"});
    o.push_back({"stream-above", "N",
                 "above N estimates the sweep runs in blocks and streams its rows to the files, memory bounded; "
                 "no forecast.html then (default 5000000, 0: always stream)"});
    o.push_back({"stream-block", "N",
                 "estimates per streamed block, rounded down to whole waypoints, at least one "
                 "(default 1000000: about 40 MB held)"});
    o.push_back({"raster-crs", "EPSG:N",
                 "CRS of a grid's GeoTIFFs, e.g. EPSG:32610 (default: WGS 84 / UTM zone of the grid's centre)"});
    o.push_back({"raster-epochs", "", "with --grid: also usable_ALTm.tif, the usable count of each epoch as a band"});
    o.push_back(threadsSpec());
    o.push_back({"output", "OUTDIR", "output folder", false, 'o'});
    o.push_back(quietSpec());
    return o;
  }

  int run(const Args& args) override {
    const auto started = std::chrono::steady_clock::now();
    const std::string outDir = outputFolderOption(args).string();
    ForecastRequest req = requestOf(args);
    const RasterOptions rasters = rasterOptions(args, req);
    const auto model = makeSignalModel(args.get("model", "voxel-sum"));
    const auto eph = orbitsOption(args);
    Scene scene;
    openScene(args, req, *model, scene);
    const auto streamAbove = static_cast<std::uint64_t>(args.integer("stream-above", 0, 1'000'000'000'000, 5'000'000));
    const std::uint64_t total = std::uint64_t{req.plan.waypoints.size()} * req.altitudesM.size() * req.times.size();
    const Run run{args, req, scene, *eph, *model, outDir, rasters, started};
    if (total > streamAbove) {
      // Too many estimates to hold (about 40 bytes each, more with skies) and to show in one page:
      // the same rows, streamed block by block (docs/forecast.md).
      return streamed(run, streamAbove);
    }
    return inMemory(run);
  }

private:
  /// What a forecast sees besides the orbits: the map (with --dem and --canopy applied), the city
  /// model and the reflections off the map's walls.
  struct Scene {
    std::optional<VoxelMap> map;
    std::optional<CityMesh> mesh;
    std::unique_ptr<MeshScene> meshScene;
    std::unique_ptr<VoxelRaycaster> planeCaster; // --wall-planes: reflections off the map's building voxels
    std::unique_ptr<WallPlaneReflections> wallPlanes;
    const VoxelMap* mapPtr() const { return map ? &*map : nullptr; }
  };

  struct Run {
    const Args& args;
    const ForecastRequest& req;
    const Scene& scene;
    const Ephemeris& eph;
    const SignalModel& model;
    const std::string& outDir;
    const RasterOptions& rasters;
    std::chrono::steady_clock::time_point started;
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); }
  };

  /// The request of the options, every option checked before any file is opened (except the
  /// plan, read last), so usage errors come first.
  static ForecastRequest requestOf(const Args& args) {
    ForecastRequest req;
    if (args.has("plan") == args.has("grid")) {
      throw UsageError("give exactly one of --plan FILE and --grid MINLAT,MINLON,MAXLAT,MAXLON,SPACING_M");
    }
    const double densifyM = args.number("densify", {0.0, 100000.0, "m", true}, 0.0);
    req.altitudesM = parseAltitudes(args.get("altitudes", "0:40:10"));
    for (const double h : req.altitudesM) {
      if (!(h >= -1000.0 && h <= 100000.0)) {
        throw UsageError("--altitudes: expected heights from -1000 to 100000 m, got " + formatFixed(h, 3) + " in '" +
                         args.get("altitudes") + "'");
      }
    }
    const int modes = (args.has("agl") ? 1 : 0) + (args.has("ellipsoidal") ? 1 : 0) + (args.has("msl") ? 1 : 0);
    if (modes > 1) {
      throw UsageError("give at most one of --agl, --ellipsoidal and --msl");
    }
    req.altitudeMode = args.has("ellipsoidal") ? AltitudeMode::Ellipsoidal
                       : args.has("msl")       ? AltitudeMode::Msl
                                               : AltitudeMode::Agl;
    req.times = timesOf(args);
    req.sky = skyOptions(args, "GR");
    req.dop.elevationWeighting = args.has("weighted");
    req.exact = args.has("exact");
    if (args.has("classes")) {
      req.thresholds = classesOf(args.get("classes"));
    }
    req.availability.minUsable = static_cast<int>(args.integer("min-usable", 1, 100, 4));
    req.availability.hdopMax = args.number("hdop-max", {0.0, 1000.0, "", true}, 10.0);
    req.threads = threadsOption(args);
    req.plan = args.has("plan") ? loadPlan(args.get("plan")) : parseGridPlan(args.get("grid"));
    if (args.has("densify")) {
      req.plan = densify(req.plan, densifyM);
    }
    return req;
  }

  /// --times, or --start/--end/--step, read in --time-scale.
  static std::vector<GpsTime> timesOf(const Args& args) {
    const auto scale = timeScaleOption(args);
    if (!args.has("times")) {
      const auto window = timeWindowOption(args, "10min");
      return timeSeries(window.start, window.end, window.stepS);
    }
    if (args.has("start") || args.has("end")) {
      throw UsageError("give either --times or --start/--end/--step, not both");
    }
    std::vector<GpsTime> times;
    for (const auto& t : args.all("times")) {
      times.push_back(parseIso8601(t, scale));
    }
    return times;
  }

  /// --classes RED_MAX,YELLOW_MAX,GREEN_MAX.
  static ClassThresholds classesOf(const std::string& classes) {
    const auto parts = split(classes, ','); // views into `classes`
    std::vector<long long> v;
    for (auto p : parts) {
      const auto n = parseInt(p);
      if (!n) break;
      v.push_back(*n);
    }
    if (v.size() != 3 || parts.size() != 3 || !(v[0] >= 0 && v[0] < v[1] && v[1] < v[2])) {
      throw UsageError("--classes: expected three increasing counts RED_MAX,YELLOW_MAX,GREEN_MAX such as 5,8,11");
    }
    return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2])};
  }

  /// The map, the terrain rasters, the model prepared for them, the city model and the wall planes.
  void openScene(const Args& args, ForecastRequest& req, SignalModel& model, Scene& s) const {
    if (args.has("map")) {
      s.map = loadMap(args.get("map"));
    }
    // --dem and --canopy cover the receivers and the rays' first few hundred metres.
    std::vector<Geodetic> receivers;
    for (const auto& wp : req.plan.waypoints)
      receivers.push_back({wp.latDeg, wp.lonDeg, 0.0});
    constexpr double kRasterMarginM = 300.0;
    applyTerrainRasters(args, s.map, boxAround(receivers, kRasterMarginM), name(), args.has("quiet"));
    prepareModel(model, s.map ? &*s.map : nullptr, name(), args.has("quiet"));
    const bool planes = wallPlanesRequested(args);
    if (args.has("integrity") && !args.has("mesh") && !planes) {
      throw UsageError("--integrity needs --mesh FILE (a city model) or --map with --wall-planes");
    }
    if (planes && !args.has("integrity"))
      throw UsageError("--wall-planes: forecast uses reflections with --integrity only");
    if (args.has("mesh")) {
      s.mesh = loadMesh(args.get("mesh"), meshOptions(args, "mesh-"));
      s.meshScene = std::make_unique<MeshScene>(*s.mesh);
      req.mesh = s.meshScene.get();
      req.integrity = args.has("integrity");
    }
    if (planes) {
      s.planeCaster = std::make_unique<VoxelRaycaster>(*s.map);
      s.wallPlanes =
          std::make_unique<WallPlaneReflections>(*s.map, *s.planeCaster, s.meshScene.get(), wallPlaneOptions(args));
      req.reflections = &s.wallPlanes->finder();
      req.integrity = true;
    }
  }

  static int streamed(const Run& r, std::uint64_t streamAbove) {
    const bool quiet = r.args.has("quiet");
    StreamStats stats;
    {
      ProgressBar bar("forecast", "estimates", !quiet);
      StreamOptions streamOptions;
      streamOptions.blockEstimates = static_cast<std::size_t>(
          r.args.integer("stream-block", 1, 1'000'000'000, static_cast<long long>(streamOptions.blockEstimates)));
      streamOptions.rasters = r.rasters;
      stats = streamForecast(r.req, r.scene.mapPtr(), r.eph, r.model, r.outDir, streamOptions, bar.callback());
      bar.finish();
    }
    std::cout << "forecast: " << stats.estimates << " estimates in " << stats.blocks << " blocks of "
              << stats.waypointsPerBlock << " waypoints, streamed in " << formatFixed(r.seconds(), 2) << " s\n"
              << "orbits: " << stats.orbitDescription << (stats.approximate ? "  [APPROXIMATE]" : "") << "\n"
              << "map: " << stats.mapDescription << "\nmodel: " << stats.modelDescription << "\n"
              << "wrote " << writtenText(r.outDir, stats.written) << " (" << stats.bytesWritten
              << " bytes); no forecast.html above --stream-above " << streamAbove << " estimates\n";
    printRasters(r.rasters, r.req, r.outDir);
    printRemoved(stats.removedStale, r.outDir, quiet);
    return 0;
  }

  static int inMemory(const Run& r) {
    const bool quiet = r.args.has("quiet");
    ForecastResult result;
    {
      ProgressBar bar("forecast", "estimates", !quiet);
      result = runForecast(r.req, r.scene.mapPtr(), r.eph, r.model, bar.callback());
      bar.finish();
    }
    const ForecastOutputReport written = writeForecastOutputs(result, r.outDir, r.rasters);
    std::cout << "forecast: " << result.plan.waypoints.size() << " waypoints x " << result.altitudesM.size()
              << " altitudes (" << altitudeModeName(result.altitudeMode) << ") x " << result.times.size()
              << " times = " << result.estimates.size() << " estimates in " << formatFixed(r.seconds(), 2) << " s\n";
    std::cout << "orbits: " << result.orbitDescription << (result.approximate ? "  [APPROXIMATE]" : "") << "\n";
    std::cout << "map: " << result.mapDescription << "\nmodel: " << result.modelDescription << "\n";
    if (result.plan.ordered) {
      const auto loss = firstFixLoss(result);
      for (std::size_t a = 0; a < loss.size(); ++a) {
        std::cout << "  " << formatFixed(result.altitudesM[a], 1) << " m: ";
        if (loss[a]) {
          std::cout << "fix first lost at " << result.plan.waypoints[loss[a]->waypoint].name << " ("
                    << formatIso8601Utc(result.times[loss[a]->time]) << ")\n";
        } else {
          std::cout << "fix held at every waypoint and time\n";
        }
      }
    }
    std::cout << "wrote " << writtenText(r.outDir, written.written) << "\n";
    printRasters(r.rasters, r.req, r.outDir);
    printRemoved(written.removedStale, r.outDir, quiet);
    std::cout << "open " << r.outDir << "/forecast.html in a browser\n";
    return 0;
  }

  /// The raster options, checked before any file is read: --raster-crs must name a CRS GDAL
  /// knows, and both options need a grid.
  static RasterOptions rasterOptions(const Args& args, const ForecastRequest& req) {
    RasterOptions o;
    o.epochs = args.has("raster-epochs");
    if (req.plan.gridColumns <= 0) {
      if (args.has("raster-crs") || o.epochs) {
        throw UsageError("--raster-crs and --raster-epochs need --grid (rasters are written for grid plans only)");
      }
      return o;
    }
    try {
      if (args.has("raster-crs")) {
        o.epsg = parseEpsgCode(args.get("raster-crs"));
      }
      forecastRasterEpsg(req.plan, o);
      forecastRasterNames(req.altitudesM, o.epochs);
    } catch (const ConfigurationError& e) {
      throw UsageError(std::string(args.has("raster-crs") ? "--raster-crs: " : "") + e.what());
    }
    return o;
  }

  static void printRasters(const RasterOptions& o, const ForecastRequest& req, const std::string& outDir) {
    if (req.plan.gridColumns <= 0) {
      return;
    }
    const int epsg = forecastRasterEpsg(req.plan, o);
    std::cout << "rasters (" << req.plan.gridColumns << " x " << req.plan.gridRows << " px, EPSG:" << epsg << " "
              << crsName(epsg) << "):";
    for (const auto& name : forecastRasterNames(req.altitudesM, o.epochs)) {
      std::cout << " " << outDir << "/" << name;
    }
    std::cout << "\n";
  }

  /// "OUTDIR/forecast.csv, summary.csv, ..." for the documents written (printRasters lists the
  /// rasters).
  static std::string writtenText(const std::string& outDir, const std::vector<std::string>& files) {
    std::string out;
    for (const auto& f : files) {
      if (f.size() > 4 && f.substr(f.size() - 4) == ".tif") {
        continue;
      }
      out += out.empty() ? outDir + "/" + f : ", " + f;
    }
    return out;
  }

  /// The files of an earlier forecast the run removed from OUTDIR, so that none is taken for one
  /// of its results (not with --quiet).
  static void printRemoved(const std::vector<std::string>& removed, const std::string& outDir, bool quiet) {
    if (quiet || removed.empty()) {
      return;
    }
    std::cout << "removed from " << outDir << " the files of an earlier forecast that this one does not write:";
    for (const auto& name : removed) {
      std::cout << " " << name;
    }
    std::cout << "\n";
  }
};

const Registrar<ForecastCommand> kRegister;

} // namespace
} // namespace gnssray::app
