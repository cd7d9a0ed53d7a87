// gnssray rays and gnssray skyplot: rays from one receiver to every satellite through the map.
#include "command.hpp"
#include "mesh_options.hpp"
#include "terrain_options.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/mesh_rays.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/reception/wall_planes.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <iostream>
#include <optional>

namespace gnssray::app {

namespace {

std::vector<OptionSpec> rayOptions() {
  auto o = orbitOptions();
  o.push_back({"map", "MAP.gvx", "voxel map from gnssray voxelize (optional with --mesh)"});
  add(o, receiverOptions(true));
  add(o, skyOptionSpecs("all: " + std::string(kKnownSystems)));
  o.push_back(modelOptionSpec("voxel-sum"));
  o.push_back({"mesh", "FILE",
               "city model (CityJSON or OBJ) or footprints (KML, GeoPackage, ...) blocking rays, alone or with --map"});
  add(o, meshOptionSpecs("mesh-"));
  add(o, demOptionSpecs());
  add(o, canopyOptionSpecs());
  o.push_back({"reflections", "",
               "with --mesh: single-bounce specular reflections off walls (LOS+multipath, "
               "NLOS-reflected)"});
  o.push_back({"integrity", "",
               "with --mesh: satellites with a reflected path are unusable (Nagai et al.); implies "
               "--reflections"});
  add(o, wallPlaneOptionSpecs());
  return o;
}

// Everything rays and skyplot share: the map, its raycaster, the satellites above the mask, the
// model, the rays. Filled in place: the raycaster points into the map's layers.
struct RayJob {
  std::optional<VoxelMap> map;
  std::optional<CityMesh> mesh;
  std::unique_ptr<MeshScene> scene;
  std::unique_ptr<ReflectionFinder> reflections;
  std::unique_ptr<WallPlaneReflections> wallPlanes; ///< --wall-planes: the facets instead of the mesh's
  std::vector<MeshSatellite> meshSats;
  std::unique_ptr<VoxelRaycaster> caster;
  std::unique_ptr<Ephemeris> eph;
  OrbitUse orbits; ///< what the outputs say about the orbits at t
  std::unique_ptr<SignalModel> model;
  GpsTime t;
  Geodetic rx;
  SkyOptions sky;
  std::vector<SatelliteRay> rays;
};

void runRays(const Args& args, RayJob& job) {
  job.t = instantOption(args);
  job.rx = receiverOption(args);
  job.sky = skyOptions(args, std::string(kKnownSystems));
  job.model = makeSignalModel(args.get("model", "voxel-sum"));
  const bool planes = wallPlanesRequested(args);
  if (!args.has("mesh") && !planes && (args.has("reflections") || args.has("integrity"))) {
    throw UsageError("--reflections and --integrity need --mesh FILE (a city model) or --map with --wall-planes");
  }
  if (args.has("map") || (!args.has("mesh") && !args.has("canopy"))) job.map = loadMap(args.required("map"));
  constexpr double kRasterMarginM = 300.0; // the canopy the rays cross within a few hundred metres
  applyTerrainRasters(args, job.map, boxAround({job.rx}, kRasterMarginM), args.has("output") ? "skyplot" : "rays",
                      args.has("quiet"));
  if (args.has("mesh")) {
    job.mesh = loadMesh(args.get("mesh"), meshOptions(args, "mesh-"));
    job.scene = std::make_unique<MeshScene>(*job.mesh);
    if (!planes && (args.has("reflections") || args.has("integrity"))) {
      job.reflections = std::make_unique<ReflectionFinder>(*job.scene);
    }
  }
  job.eph = orbitsOption(args);
  job.orbits = orbitUse(*job.eph, job.t, job.t);
  const Eigen::Vector3d rxEcef = geodeticToEcef(job.rx);
  const auto views = visibleSatellites(*job.eph, rxEcef, job.t, job.sky);
  if (job.map) {
    prepareModel(*job.model, &*job.map, args.has("output") ? "skyplot" : "rays");
    job.caster = std::make_unique<VoxelRaycaster>(*job.map);
    job.rays = castSatelliteRays(*job.caster, *job.model, rxEcef, views);
    if (job.model->needsTrees()) {
      const TreeCrossings trees(*job.map, *job.caster); // the trees each ray crosses
      for (auto& r : job.rays) {
        const Eigen::Vector3d d = r.view.apparentEcef - rxEcef;
        r.signal = trees.evaluate(*job.model, {rxEcef, d, d.norm()}, r.ray, r.view.look.elevationDeg);
      }
    }
  } else {
    job.rays = unobstructedSatelliteRays(*job.model, views);
  }
  if (planes) {
    job.wallPlanes =
        std::make_unique<WallPlaneReflections>(*job.map, *job.caster, job.scene.get(), wallPlaneOptions(args));
    if (job.mesh) job.wallPlanes->setPath(job.mesh->path); // the "mesh" of the JSON output
    job.meshSats = applyReflections(job.rays, job.wallPlanes->finder(), job.scene.get(), rxEcef, args.has("integrity"),
                                    *job.model);
  } else if (job.scene) {
    job.meshSats = applyMesh(job.rays, *job.scene, job.reflections.get(), rxEcef, args.has("integrity"), *job.model);
  }
}

/// The model whose facets reflected: the voxel planes with --wall-planes, else the mesh.
const CityMesh* facetModel(const RayJob& job) {
  if (job.wallPlanes) return &job.wallPlanes->planes();
  return job.mesh ? &*job.mesh : nullptr;
}

/// The mesh part of the table: per satellite what blocked it and the path verdict, then the DOP.
std::string meshTable(const RayJob& job) {
  std::string out;
  if (job.mesh)
    out += "\nmesh " + job.mesh->path.string() + " (" + std::to_string(job.mesh->triangles.size()) + " triangles)";
  if (job.wallPlanes) {
    const auto& st = job.wallPlanes->stats();
    out += std::string(job.mesh ? "; reflections" : "\nreflections") + " off " + std::to_string(st.planes) +
           " wall planes fitted to " + std::to_string(st.buildingVoxels) + " building voxels (facet plane:N)";
  }
  out += "\n  sat   blocked_by  path            extra_m   facet\n";
  const CityMesh& facets = *facetModel(job);
  for (std::size_t i = 0; i < job.rays.size(); ++i) {
    const auto& m = job.meshSats[i];
    std::string by = blockedBy(job.rays[i], m);
    if (by.empty()) by = "-";
    std::string verdict = pathVerdictName(m.path.verdict);
    by.resize(std::max<std::size_t>(by.size(), 11), ' ');
    verdict.resize(std::max<std::size_t>(verdict.size(), 15), ' ');
    out += "  " + job.rays[i].view.sat.str() + "   " + by + " " + verdict + " " +
           (m.path.reflected ? formatFixed(m.path.extraPathM, 3) + "  " + facetLabel(facets, m.path.facet) : "-") +
           "\n";
  }
  const Dop dop = usableDop(job.rays);
  out += "usable satellites " + std::to_string(dop.satellites) + ", HDOP " +
         (dop.available ? formatFixed(dop.hdop, 2) : std::string("n/a")) + "\n";
  return out;
}

class RaysCommand : public Command {
public:
  RaysCommand() : Command("rays") {}
  std::vector<OptionSpec> options() const override {
    auto o = rayOptions();
    o.push_back(formatSpec({"table", "csv", "json"}));
    return o;
  }
  int run(const Args& args) override {
    const auto format = formatOption(args, {"table", "csv", "json"});
    RayJob job;
    runRays(args, job);
    if (format == "csv") {
      const CityMesh* facets = facetModel(job);
      std::cout << (facets ? formatMeshRaysCsv(job.rays, job.meshSats, *job.model, *facets, job.rx)
                           : formatRaysCsv(job.rays, *job.model));
    } else if (format == "json") {
      const CityMesh* facets = facetModel(job);
      std::cout << (facets ? formatMeshRaysJson(job.rays, job.meshSats, *job.model, *facets, job.t, job.rx,
                                                job.orbits.description, job.orbits.approximate)
                           : formatRaysJson(job.rays, *job.model, job.t, job.rx, job.orbits.description,
                                            job.orbits.approximate));
    } else {
      std::cout << formatRaysTable(job.rays, *job.model, job.t, job.rx, job.orbits.description, job.orbits.approximate);
      if (facetModel(job)) std::cout << meshTable(job);
    }
    return 0;
  }
};

class SkyplotCommand : public Command {
public:
  SkyplotCommand() : Command("skyplot") {}
  std::vector<OptionSpec> options() const override {
    auto o = rayOptions();
    o.push_back({"output", "FILE", "sky.svg, sky.png or sky.pdf", false, 'o'});
    o.push_back({"size", "PX", "width in pixels, 200 to 8000 (PDF: points; default 720); the height is 1.2 x width"});
    return o;
  }
  int run(const Args& args) override {
    const std::filesystem::path out = args.required("output");
    const auto ext = out.extension().string();
    auto format = SkyPlotFormat::Svg;
    if (ext == ".png") {
      format = SkyPlotFormat::Png;
    } else if (ext == ".pdf") {
      format = SkyPlotFormat::Pdf;
    } else if (ext != ".svg") {
      throw UsageError("-o: expected a file ending in .svg, .png or .pdf, got '" + out.string() + "'");
    }
    args.integer("size", 200, 8000, 720); // checked here so a bad size is reported before any file is read
    requireWritableFile(out);
    RayJob job;
    runRays(args, job);
    SkyPlotInput in;
    if (job.caster) {
      in.raster = skyRaster(*job.caster, EnuFrame(job.rx));
    } else {
      in.raster.buildingDepthM.assign(SkyRaster::kAzCells * SkyRaster::kElCells, 0.0F);
      in.raster.foliageDepthM.assign(SkyRaster::kAzCells * SkyRaster::kElCells, 0.0F);
    }
    if (job.scene) addMeshToSkyRaster(in.raster, *job.scene, geodeticToEcef(job.rx));
    in.satellites = job.rays;
    in.maskDeg = job.sky.elevationMaskDeg;
    in.title = formatIso8601Utc(job.t) + "  " + formatFixed(job.rx.latDeg, 6) + ", " + formatFixed(job.rx.lonDeg, 6) +
               ", h " + formatFixed(job.rx.heightM, 1) + " m";
    in.subtitle = job.orbits.description + (job.orbits.approximate ? " [APPROXIMATE]" : "") + "; " + job.model->spec();
    writeFileAtomic(out, renderSkyPlot(in, format, static_cast<int>(args.number("size", 720))));
    int usable = 0;
    for (const auto& r : job.rays) {
      usable += r.signal.usable ? 1 : 0;
    }
    std::cout << "wrote " << out.string() << ": " << job.rays.size() << " satellites above the mask, " << usable
              << " usable\n";
    return 0;
  }
};

const Registrar<RaysCommand> kRays;
const Registrar<SkyplotCommand> kSkyplot;

} // namespace
} // namespace gnssray::app
