// gnssray visibility-map: per terrain cell of a map, at a receiver height, the satellites the
// signal model keeps (v_hat and the usable count) at a time or averaged over a window, as a
// GeoTIFF in the UTM zone of the map's centre, a PNG with a colour scale, and CSV.
#include "command.hpp"
#include "mesh_options.hpp"
#include "progress.hpp"
#include "terrain_options.hpp"

#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/visibility/visibility_map.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

namespace gnssray::app {

namespace {

class VisibilityMapCommand : public Command {
public:
  VisibilityMapCommand() : Command("visibility-map") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    o.push_back({"map", "MAP.gvx", "voxel map with a terrain model (gnssray voxelize)"});
    o.push_back({"mesh", "FILE",
                 "city model (CityJSON or OBJ) or footprints (KML, GeoPackage, ...) blocking rays beside the map's "
                 "voxels"});
    add(o, meshOptionSpecs("mesh-"));
    add(o, demOptionSpecs());
    add(o, canopyOptionSpecs());
    o.push_back({"at", "TIME", "one epoch (ISO 8601; read in --time-scale)"});
    add(o, timeWindowOptions("10min"));
    add(o, skyOptionSpecs("all: " + std::string(kKnownSystems)));
    o.push_back(modelOptionSpec("skymap"));
    o.push_back({"height-agl", "M", "receiver height above the terrain (m, default 1.5)"});
    o.push_back({"cell", "M", "grid cell edge in UTM (m; default the terrain's cell size)"});
    o.push_back({"output", "PREFIX", "writes PREFIX.tif, PREFIX.csv, PREFIX.png", false, 'o'});
    o.push_back(threadsSpec());
    o.push_back(quietSpec());
    return o;
  }
  int run(const Args& args) override {
    const std::string prefix = outputPrefixOption(args, {".tif", ".csv", ".png"});
    VisibilityMapOptions opt;
    opt.heightAboveGroundM = args.number("height-agl", {-100.0, 10000.0, "m"}, 1.5);
    opt.cellM = args.number("cell", {0.01, 10000.0, "m"}, 0.0);
    opt.sky = skyOptions(args, std::string(kKnownSystems));
    opt.threads = threadsOption(args);
    if (args.has("at") == (args.has("start") || args.has("end"))) {
      throw UsageError("give either --at TIME or --start TIME --end TIME");
    }
    if (args.has("at")) {
      opt.times = {instantOption(args)};
    } else {
      const TimeWindow w = timeWindowOption(args, "10min");
      opt.times = timeSeries(w.start, w.end, w.stepS, 100'000);
    }
    auto model = makeSignalModel(args.get("model", "skymap"));
    std::optional<VoxelMap> loaded = loadMap(args.required("map"));
    if (args.has("dem") || args.has("canopy")) {
      // The rasters over the map's extent: the visibility grid covers its terrain.
      const auto b = loaded->geodeticBounds();
      if (!b) throw UsageError("--dem/--canopy: the map is empty, so it has no extent to cover");
      applyTerrainRasters(args, loaded, {b->minLatDeg, b->minLonDeg, b->maxLatDeg, b->maxLonDeg}, name(),
                          args.has("quiet"));
    }
    VoxelMap& map = *loaded;
    prepareModel(*model, &map, name(), args.has("quiet"));
    const auto eph = orbitsOption(args);
    std::optional<CityMesh> mesh;
    std::unique_ptr<MeshScene> scene;
    if (args.has("mesh")) {
      mesh = loadMesh(args.get("mesh"), meshOptions(args, "mesh-"));
      scene = std::make_unique<MeshScene>(*mesh);
      opt.mesh = scene.get();
    }
    ProgressBar bar("visibility-map", "epochs", !args.has("quiet"));
    const VisibilityMap result = computeVisibilityMap(map, *eph, *model, opt, bar.callback());
    bar.finish();
    const auto& r = result.raster;
    const std::string csv = visibilityMapCsv(result);
    const std::string png = visibilityMapPng(result, std::clamp(600 / std::max(r.rows, r.cols), 1, 32));
    writeGeoTiff(prefix + ".tif", r);
    writeFileAtomic(prefix + ".csv", csv);
    writeFileAtomic(prefix + ".png", png);
    std::cout << "wrote " << prefix << ".tif, .csv, .png: " << r.cols << " x " << r.rows << " cells of "
              << formatFixed(r.pixelX, 2) << " m (EPSG:" << r.epsg << "), " << result.cellsInside << " on the terrain, "
              << result.epochs << " epoch" << (result.epochs == 1 ? "" : "s") << ", model " << result.modelSpec << "\n";
    printOrbitsLine(*eph, opt.times.front(), opt.times.back());
    return 0;
  }
};

const Registrar<VisibilityMapCommand> registrar;

} // namespace

} // namespace gnssray::app
