// gnssray availability: maps of the share of a window with HDOP < --hdop-max over a grid beside
// a city model, without and with the integrity exclusion of reflected satellites (Nagai et al.).
#include "command.hpp"
#include "mesh_options.hpp"
#include "progress.hpp"
#include "terrain_options.hpp"

#include "gnssray/availability/availability.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/time/time.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

namespace gnssray::app {

namespace {

std::vector<double> numbers(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<double> out;
  for (auto part : split(text, ',')) {
    const auto v = parseDouble(part);
    if (!v || !std::isfinite(*v)) break;
    out.push_back(*v);
  }
  if (out.size() != count) {
    throw UsageError("--" + option + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + text +
                     "'");
  }
  return out;
}

class AvailabilityCommand : public Command {
public:
  AvailabilityCommand() : Command("availability") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    o.push_back({"mesh", "FILE", "city model (CityJSON or OBJ) or footprints (KML, GeoPackage, ...)"});
    add(o, meshOptionSpecs("mesh-"));
    add(o, demOptionSpecs());
    o.push_back({"start", "TIME", "first epoch (ISO 8601; read in --time-scale)"});
    o.push_back({"duration", "DURATION", "window length, e.g. 24h (default), 1h"});
    o.push_back({"step", "DURATION", "epoch spacing, e.g. 2min (default)"});
    o.push_back({"bbox", "S,W,N,E", "grid extent: south, west, north, east (degrees, WGS84)"});
    o.push_back({"grid", "ROWSxCOLS", "grid points, e.g. 100x100 (default 20x20)"});
    o.push_back({"height-agl", "M", "receiver height above the ground (m, default 1.5)"});
    o.push_back({"hdop-max", "X", "available when HDOP is below this (default 10)"});
    o.push_back({"min-usable", "N", "and at least this many usable satellites (default 4)"});
    o.push_back({"mask", "DEG", "elevation mask (degrees, default 5)"});
    o.push_back({"systems", "LETTERS", "one system set (default GREC)"});
    o.push_back({"compare", "A,B", "two system sets computed in one run, e.g. G,GREC, with their difference"});
    o.push_back({"map", "MAP.gvx", "with --wall-planes: voxel map whose building voxels give the reflecting walls"});
    add(o, wallPlaneOptionSpecs());
    o.push_back({"reflect-range", "M", "walls farther than this from the receiver do not reflect (m, default 300)"});
    o.push_back({"output", "PREFIX", "writes PREFIX.tif, PREFIX.csv, PREFIX.png", false, 'o'});
    o.push_back(threadsSpec());
    o.push_back(quietSpec());
    return o;
  }
  int run(const Args& args) override {
    const std::string prefix = outputPrefixOption(args, {".tif", ".csv", ".png"});
    AvailabilityGrid grid;
    const auto box = numbers("bbox", args.required("bbox"), 4);
    grid.southDeg = box[0];
    grid.westDeg = box[1];
    grid.northDeg = box[2];
    grid.eastDeg = box[3];
    if (!(grid.southDeg <= grid.northDeg && grid.westDeg <= grid.eastDeg && grid.southDeg >= -90 &&
          grid.northDeg <= 90 && grid.westDeg >= -180 && grid.eastDeg <= 180)) {
      throw UsageError("--bbox: expected S,W,N,E with S <= N, W <= E, within -90..90 and -180..180 degrees");
    }
    const std::string gridText = args.get("grid", "20x20");
    const auto x = gridText.find('x');
    const auto rows = x == std::string::npos ? std::nullopt : parseInt(gridText.substr(0, x));
    const auto cols = x == std::string::npos ? std::nullopt : parseInt(gridText.substr(x + 1));
    if (!rows || !cols || *rows < 1 || *cols < 1 || *rows > 10000 || *cols > 10000) {
      throw UsageError("--grid: expected ROWSxCOLS with 1 to 10000 each, e.g. 100x100, got '" + gridText + "'");
    }
    grid.rows = static_cast<int>(*rows);
    grid.cols = static_cast<int>(*cols);
    grid.heightAboveGroundM = args.number("height-agl", {0.0, 1000.0, "m"}, 1.5);
    AvailabilityOptions opt;
    opt.durationS = args.duration("duration", {0.0, 30 * 86400.0, "s"}, "24h");
    opt.stepS = args.duration("step", {0.0, 86400.0, "s", true}, "2min");
    opt.hdopMax = args.number("hdop-max", {0.0, 1000.0, "", true}, 10.0);
    opt.minUsable = static_cast<int>(args.integer("min-usable", 1, 100, 4));
    opt.maskDeg = args.number("mask", {-5.0, 90.0, "degrees"}, 5.0);
    opt.threads = threadsOption(args);
    if (args.has("compare") && args.has("systems")) throw UsageError("--compare and --systems exclude each other");
    if (args.has("compare")) {
      opt.systemSets.clear();
      const std::string compare = args.get("compare"); // split() views into it: keep it alive
      for (auto part : split(compare, ','))
        opt.systemSets.emplace_back(trim(part));
      if (opt.systemSets.size() != 2) throw UsageError("--compare: expected two system sets such as G,GREC");
    } else {
      opt.systemSets = {args.get("systems", "GREC")};
    }
    opt.start = parseIso8601(args.required("start"), timeScaleOption(args));
    ReflectionOptions refl;
    refl.maxDistanceM = args.number("reflect-range", {1.0, 5000.0, "m"}, 300.0);
    const bool planes = wallPlanesRequested(args);
    if (args.has("map") && !planes) throw UsageError("--map: availability reads a map only for --wall-planes");
    const CityMesh mesh = loadMesh(args.required("mesh"), meshOptions(args, "mesh-"));
    // --dem: the ground of the grid points with no mesh surface below them.
    const LatLonBox area = LatLonBox{grid.southDeg, grid.westDeg, grid.northDeg, grid.eastDeg}.grown(50.0);
    std::optional<TerrainModel> demTerrain;
    if (const auto dem = demOption(args, area, name(), args.has("quiet"))) {
      demTerrain = terrainFromDem(*dem, mesh.frame.originGeodetic(), demTerrainCellM(*dem), area, opt.threads);
      opt.terrain = &*demTerrain;
    }
    const auto eph = orbitsOption(args);
    const MeshScene scene(mesh);
    // --wall-planes: the walls come from the map's building voxels (the mesh still gives the
    // ground and blocks, and the voxels and the mesh occlude the reflection search).
    std::optional<VoxelMap> map;
    std::unique_ptr<VoxelRaycaster> caster;
    std::unique_ptr<WallPlaneReflections> wallPlanes;
    if (planes) {
      map = loadMap(args.get("map"));
      caster = std::make_unique<VoxelRaycaster>(*map);
      wallPlanes = std::make_unique<WallPlaneReflections>(*map, *caster, &scene, wallPlaneOptions(args), refl);
    }
    const ReflectionFinder meshFinder(scene, refl);
    const ReflectionFinder& finder = wallPlanes ? wallPlanes->finder() : meshFinder;
    ProgressBar bar("availability", "points", !args.has("quiet"));
    const AvailabilityResult result = computeAvailability(*eph, scene, finder, grid, opt, bar.callback());
    bar.finish();
    const std::string csv = availabilityCsv(result);
    const int cellPx = std::clamp(600 / std::max(grid.rows, grid.cols), 1, 32); // about 600 px across
    const std::string png = availabilityPng(result, opt.systemSets.size() == 2 ? 3 : 1, cellPx);
    writeAvailabilityGeoTiff(prefix + ".tif", result);
    writeFileAtomic(prefix + ".csv", csv);
    writeFileAtomic(prefix + ".png", png);
    printOrbitsLine(*eph, opt.start, opt.start + opt.durationS);
    std::cout << "wrote " << prefix << ".tif, .csv, .png: " << grid.rows << " x " << grid.cols << " points, "
              << result.epochs << " epochs, bands";
    for (const auto& b : result.bands)
      std::cout << " " << b.name;
    std::cout << "\n";
    return 0;
  }
};

const Registrar<AvailabilityCommand> registrar;

} // namespace

} // namespace gnssray::app
