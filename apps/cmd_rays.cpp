// gnssray rays and gnssray skyplot: rays from one receiver to every satellite through the map.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

std::vector<OptionSpec> rayOptions() {
  auto o = orbitOptions();
  o.push_back({"map", "MAP.gvx", "voxel map from gnssray voxelize"});
  add(o, receiverOptions(true));
  add(o, skyOptionSpecs("all: GRECJIS"));
  o.push_back({"model", "SPEC", "signal model: voxel-sum (default), itu-p833[:...], binary, probabilistic[:...]"});
  return o;
}

// Everything rays and skyplot share: the map, its raycaster, the satellites above the mask, the
// model, the rays. Filled in place: the raycaster points into the map's layers.
struct RayJob {
  VoxelMap map;
  std::unique_ptr<VoxelRaycaster> caster;
  std::unique_ptr<Ephemeris> eph;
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
  job.map = loadMap(args.required("map"));
  job.eph = orbitsOption(args);
  const Eigen::Vector3d rxEcef = geodeticToEcef(job.rx);
  const auto views = visibleSatellites(*job.eph, rxEcef, job.t, job.sky);
  segmentTreesIfNeeded(*job.model, job.map); // probabilistic model: trees from the foliage layer
  job.caster = std::make_unique<VoxelRaycaster>(job.map);
  job.rays = castSatelliteRays(*job.caster, *job.model, rxEcef, views);
  if (const auto* pm = dynamic_cast<const ProbabilisticModel*>(job.model.get());
      pm != nullptr && pm->params().source == SurvivalSource::Trees) {
    const TreeCrossings trees(job.map, *job.caster); // prod P_L over the trees each ray crosses
    for (auto& r : job.rays) {
      const Eigen::Vector3d d = r.view.apparentEcef - rxEcef;
      r.signal = trees.evaluate(*pm, {rxEcef, d, d.norm()}, r.ray, r.view.look.elevationDeg);
    }
  }
}

class RaysCommand : public Command {
public:
  std::string name() const override { return "rays"; }
  std::string summary() const override { return "what each satellite's ray crosses in the map, and its signal"; }
  std::string usage() const override {
    return "--map MAP.gvx --orbits F...|nominal --at TIME --lla LAT,LON,H [--mask 5] [--model SPEC] "
           "[--format table|csv|json]";
  }
  std::string details() const override {
    return "CSV columns: sat,az_deg,el_deg,building_voxels,foliage_voxels,building_depth_m,foliage_depth_m,alpha,\n"
           "atten_db,status,usable. Depths are path lengths (m) through occupied voxels; alpha is the voxel-sum\n"
           "sum; atten_db the model's loss in dB (empty for models without one). See docs/raycast.md.\n";
  }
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
      std::cout << formatRaysCsv(job.rays, *job.model);
    } else if (format == "json") {
      std::cout << formatRaysJson(job.rays, *job.model, job.t, job.rx, job.eph->description(), job.eph->approximate());
    } else {
      std::cout << formatRaysTable(job.rays, *job.model, job.t, job.rx, job.eph->description(), job.eph->approximate());
    }
    return 0;
  }
};

class SkyplotCommand : public Command {
public:
  std::string name() const override { return "skyplot"; }
  std::string summary() const override { return "polar sky plot of satellites and map obstruction (SVG, PNG or PDF)"; }
  std::string usage() const override {
    return "--map MAP.gvx --orbits F...|nominal --at TIME --lla LAT,LON,H [--model SPEC] -o sky.svg|sky.png|sky.pdf";
  }
  std::string details() const override {
    return "North up, east right, elevation rings every 15 deg, the mask dashed. The obstruction of each layer\n"
           "is a ray per 1 deg x 1 deg sky cell: buildings grey to black, foliage light to dark green by depth.\n"
           "Satellites are coloured clear (blue), attenuated (orange), blocked (red); usable ones ringed black.\n";
  }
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
    RayJob job;
    runRays(args, job);
    SkyPlotInput in;
    in.raster = skyRaster(*job.caster, EnuFrame(job.rx));
    in.satellites = job.rays;
    in.maskDeg = job.sky.elevationMaskDeg;
    in.title = formatIso8601Utc(job.t) + "  " + formatFixed(job.rx.latDeg, 6) + ", " + formatFixed(job.rx.lonDeg, 6) +
               ", h " + formatFixed(job.rx.heightM, 1) + " m";
    in.subtitle = job.eph->description() + (job.eph->approximate() ? " [APPROXIMATE]" : "") + "; " + job.model->spec();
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
