// gnssray classify: ground, building, vegetation and unclassified from the geometry of the cloud
// alone (docs/classify.md), written as LAS 1.4 with the features as extra bytes.
#include "command.hpp"

#include "gnssray/core/io.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/features/classify.hpp"
#include "gnssray/lidar/las_writer.hpp"
#include "gnssray/lidar/point_cloud.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

namespace gnssray::app {

namespace {

const std::vector<ExtraBytesField>& featureFields() {
  static const std::vector<ExtraBytesField> fields{{"delta", "spherical level u - s"},
                                                   {"u", "unstructuredness l1/l3"},
                                                   {"s", "structuredness"},
                                                   {"linearity", "(l3 - l2) / l3"},
                                                   {"planarity", "(l2 - l1) / l3"},
                                                   {"scattering", "l1 / l3"},
                                                   {"verticality", "1 - |normal z|"},
                                                   {"normal_x", "unit normal, local east"},
                                                   {"normal_y", "unit normal, local north"},
                                                   {"normal_z", "unit normal, local up"},
                                                   {"l1", "smallest eigenvalue (m^2)"},
                                                   {"l2", "middle eigenvalue (m^2)"},
                                                   {"l3", "largest eigenvalue (m^2)"},
                                                   {"nn_offset", "to the neighbours' mean (m)"},
                                                   {"height_above_ground", "above the terrain (m)"}};
  return fields;
}

class ClassifyCommand : public Command {
public:
  ClassifyCommand() : Command("classify") {}
  std::vector<OptionSpec> options() const override {
    std::vector<OptionSpec> o{
        {"output", "FILE", "LAS 1.4 file to write (.las), or LAZ (.laz)", false, 'o'},
        {"crs", "CRS", "CRS of the inputs, overriding the files' own (EPSG:2056, WKT, PROJ string)"},
        {"keep-existing", "", "keep the input's classes other than 0 (never classified) and 1 (unclassified)"},
        {"evaluate", "", "print the voxel-level F1 of the result against the input's own classes"},
        {"eval-voxel", "M", "voxel edge of --evaluate in metres, 0.05 to 10 (default 0.5)"},
        {"voxel-filter", "M", "d_box: one point per cube of this edge, metres, 0 to 1 (default 0.1)"},
        {"knn", "K", "k_nn: neighbours per point, the point included, 3 to 1000 (default 50)"},
        {"outlier", "M", "d_nn: largest offset of a point from its neighbours' mean, metres (default 0.25)"},
        {"tile", "M", "edge of the square search tiles, metres, 0 for one tile (default 50)"},
        {"ground-delta", "D", "delta_ground: ground has delta below this, -1 to 1 (default -0.6)"},
        {"ground-normal", "DEG", "eps: ground normals within this of vertical, degrees (default 10)"},
        {"ground-tolerance", "M",
         "ground lies within this of the terrain surface, metres (default 0.3); of the ground found, "
         "plus half a cell times its slope"},
        {"max-window", "M", "largest morphological window, metres: wider roofs stay ground (default 40)"},
        {"slope", "S", "terrain slope the morphological filter tolerates, m per m (default 0.5)"},
        {"planar-below", "D", "planar points have delta below this (default -0.3)"},
        {"diffuse-above", "D", "diffuse points have delta above this (default 0)"},
        {"planar-max-u", "U", "planar points also have u = l1/l3 below this (default 0.06)"},
        {"diffuse-min-u", "U", "points with u above this are diffuse whatever their delta (default 0.1)"},
        {"building-max-u", "U", "in a building's cells, points with u below this are building (default 0.15)"},
        {"roof-margin", "M",
         "inside a footprint, points within this of the roof round them are building, metres "
         "(default 0.75)"},
        {"terrain-normal", "DEG", "sloped ground: normals within this of vertical, degrees (default 25)"},
        {"slope-margin", "DEG", "sloped ground: normals may lean the terrain's slope plus this, degrees (default 15)"},
        {"ground-near", "M", "within this of the terrain every point is ground, metres (default 0.2)"},
        {"max-step", "M", "terrain growing: largest rise between neighbour cells, m per m (default 1)"},
        {"min-building-height", "M", "buildings reach at least this above the terrain, metres (default 2)"},
        {"min-building-cells", "N", "smallest building in 1 m cells (default 15)"},
        {"heights", "MODE", "z is ellipsoidal, orthometric, or auto from the CRS (default)"},
        threadsSpec(),
        quietSpec()};
    return o;
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().empty()) {
      throw UsageError("no input point clouds");
    }
    const std::string output = args.required("output");
    const std::string extension = output.size() < 4 ? "" : toLower(output.substr(output.size() - 4));
    if (extension != ".las" && extension != ".laz") {
      throw UsageError("-o: LAS (.las) or LAZ (.laz) output, got '" + output + "'");
    }
    if (extension == ".laz" && !lazSupported()) {
      throw UsageError("-o: this gnssray was built without LAZ (GNSSRAY_WITH_LAZ=OFF); write .las");
    }
    requireWritableFile(output);
    ClassifyOptions o;
    o.features.voxelFilterM = args.number("voxel-filter", {0.0, 1.0, "m"}, 0.1);
    o.features.neighbours = static_cast<int>(args.integer("knn", 3, 1000, 50));
    o.features.outlierOffsetM = args.number("outlier", {0.0, 100.0, "m", true}, 0.25);
    o.features.tileSizeM = args.number("tile", {0.0, 100000.0, "m"}, 50.0);
    o.features.threads = threadsOption(args);
    o.groundDelta = args.number("ground-delta", {-1.0, 1.0, ""}, -0.6);
    o.groundNormalDeg = args.number("ground-normal", {0.0, 90.0, "degrees"}, 10.0);
    o.groundToleranceM = args.number("ground-tolerance", {0.0, 100.0, "m", true}, 0.3);
    o.maxWindowM = args.number("max-window", {1.0, 10000.0, "m"}, 40.0);
    o.terrainSlope = args.number("slope", {0.0, 100.0, ""}, 0.5);
    o.planarBelow = args.number("planar-below", {-1.0, 1.0, ""}, -0.3);
    o.diffuseAbove = args.number("diffuse-above", {-1.0, 1.0, ""}, 0.0);
    o.planarMaxU = args.number("planar-max-u", {0.0, 1.0, ""}, 0.06);
    o.diffuseMinU = args.number("diffuse-min-u", {0.0, 1.0, ""}, 0.1);
    o.buildingMaxU = args.number("building-max-u", {0.0, 1.0, ""}, 0.15);
    o.roofMarginM = args.number("roof-margin", {0.0, 100.0, "m", true}, 0.75);
    o.terrainNormalDeg = args.number("terrain-normal", {0.0, 90.0, "degrees"}, 25.0);
    o.slopeNormalMarginDeg = args.number("slope-margin", {0.0, 90.0, "degrees"}, 15.0);
    o.groundNearM = args.number("ground-near", {0.0, 10.0, "m"}, 0.2);
    o.maxStepM = args.number("max-step", {0.0, 100.0, "m", true}, 1.0);
    o.minBuildingHeightM = args.number("min-building-height", {0.0, 1000.0, "m"}, 2.0);
    o.minBuildingCells = static_cast<int>(args.integer("min-building-cells", 1, 1000000, 15));
    CrsOptions crs;
    crs.crsOverride = args.get("crs");
    const std::string heights = args.get("heights", "auto");
    crs.heights = heights == "ellipsoidal"   ? HeightMode::Ellipsoidal
                  : heights == "orthometric" ? HeightMode::Orthometric
                                             : HeightMode::Auto;
    if (heights != "auto" && crs.heights == HeightMode::Auto) {
      throw UsageError("--heights: expected auto, ellipsoidal or orthometric, got '" + heights + "'");
    }
    const bool quiet = args.has("quiet");

    std::vector<std::filesystem::path> paths(args.positional().begin(), args.positional().end());
    const auto t0 = std::chrono::steady_clock::now();
    const ClassifiedFiles files = classifyFiles(paths, crs, o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t n = 1; n < files.infos.size() && crs.crsOverride.empty(); ++n) {
      if (files.infos[n].crsWkt != files.infos.front().crsWkt) {
        throw UsageError("inputs " + paths.front().string() + " and " + paths[n].string() +
                         " have different CRSs; classify them separately or give --crs");
      }
    }
    const Classification& result = files.result;
    const std::vector<Eigen::Vector3d>& enu = files.enu;
    std::vector<std::uint8_t> existing;
    for (const auto& p : files.points) {
      existing.push_back(p.classification);
    }
    if (!quiet && files.alreadyClassified > 0) {
      std::cerr << "gnssray classify: note: " << files.alreadyClassified << " of " << existing.size()
                << " input points already have a class other than 0/1; "
                << (args.has("keep-existing") ? "kept (--keep-existing)" : "replaced (--keep-existing keeps them)")
                << "\n";
    }
    std::vector<std::uint8_t> classes = result.classes;
    if (args.has("keep-existing")) {
      for (std::size_t n = 0; n < classes.size(); ++n) {
        classes[n] = existing[n] > 1 ? existing[n] : classes[n];
      }
    }
    write(output, files, crs, classes);

    std::cout << "points:      " << enu.size() << " read, " << result.features.points.size() << " after the "
              << formatFixed(o.features.voxelFilterM, 2) << " m filter, " << result.features.outliers
              << " outliers (d_nn " << formatFixed(o.features.outlierOffsetM, 2) << " m)\n";
    std::cout << "classes:     ground " << result.counts[0] << ", building " << result.counts[1] << ", vegetation "
              << result.counts[2] << ", other " << result.counts[3] << "\n";
    std::cout << "time:        " << formatFixed(seconds, 2) << " s reading, features and classification ("
              << formatFixed(static_cast<double>(enu.size()) / seconds / 1e6, 2) << " M points/s)\n";
    if (args.has("evaluate")) {
      const double voxel = args.number("eval-voxel", {0.05, 10.0, "m"}, 0.5);
      // A survey that labels no low or medium vegetation (3, 4) leaves those points in class 1;
      // such predictions are compared as unclassified, so the conventions match.
      std::array<bool, 256> used{};
      for (const auto c : existing) {
        used[c] = true;
      }
      std::vector<std::uint8_t> compared = classes;
      std::string mapped;
      for (const std::uint8_t v : {std::uint8_t{3}, std::uint8_t{4}}) {
        if (!used[v]) {
          std::replace(compared.begin(), compared.end(), v, std::uint8_t{1});
          mapped += (mapped.empty() ? "" : " and ") + std::to_string(v);
        }
      }
      if (!mapped.empty()) {
        std::cout << "note:        the input has no class " << mapped << "; predicted " << mapped
                  << " compared as unclassified (1)\n";
      }
      const VoxelAgreement a = voxelAgreement(enu, existing, compared, voxel);
      std::cout << "agreement with the input's classes (" << formatFixed(voxel, 2) << " m voxels, " << a.voxels
                << "):\n";
      const std::pair<const char*, const GroupAgreement*> rows[] = {
          {"ground", &a.ground}, {"building", &a.building}, {"vegetation", &a.vegetation}};
      for (const auto& [label, g] : rows) {
        std::cout << "  " << label << ": truth " << g->truthVoxels << ", predicted " << g->predictedVoxels << ", both "
                  << g->bothVoxels << ", precision " << formatFixed(g->precision, 3) << ", recall "
                  << formatFixed(g->recall, 3) << ", F1 " << formatFixed(g->f1, 3) << "\n";
      }
    }
    std::cout << "wrote:       " << output << "\n";
    return 0;
  }

private:
  static void write(const std::string& output, const ClassifiedFiles& files, const CrsOptions& crs,
                    const std::vector<std::uint8_t>& classes) {
    const Classification& result = files.result;
    LasFileOptions w;
    w.compressed = toLower(output.substr(output.size() - 4)) == ".laz";
    w.crsWkt = crsDefinitionToWkt(crs.crsOverride.empty() ? files.infos.front().crsWkt : crs.crsOverride);
    w.extraFloats = featureFields();
    w.systemIdentifier = "gnssray classify";
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    double largest = 0.0;
    for (const auto& p : files.points) {
      lo = lo.cwiseMin(Eigen::Vector3d(p.x, p.y, p.z));
      largest = std::max({largest, std::abs(p.x), std::abs(p.y)});
    }
    // Degrees need finer steps than metres or feet.
    w.scale = largest <= 360.0 ? Eigen::Vector3d(1e-7, 1e-7, 0.001) : Eigen::Vector3d::Constant(0.001);
    w.offset = lo.array().floor().matrix();
    LasFileWriter writer(output, w);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::size_t fields = w.extraFloats.size();
    // In blocks, so memory holds one block of records beside the points.
    constexpr std::size_t kBlock = 1U << 18;
    std::vector<LidarPoint> points;
    std::vector<float> extras;
    for (std::size_t first = 0; first < files.points.size(); first += kBlock) {
      const std::size_t count = std::min(kBlock, files.points.size() - first);
      points.assign(files.points.begin() + static_cast<std::ptrdiff_t>(first),
                    files.points.begin() + static_cast<std::ptrdiff_t>(first + count));
      extras.resize(count * fields);
      for (std::size_t i = 0; i < count; ++i) {
        const std::size_t n = first + i;
        const PointFeatures& f = result.features.features[result.features.representative[n]];
        const float v[] = {f.delta,      f.u,           f.s,          f.linearity,  f.planarity,
                           f.scattering, f.verticality, f.normal.x(), f.normal.y(), f.normal.z(),
                           f.l1,         f.l2,          f.l3};
        float* e = extras.data() + i * fields;
        for (std::size_t m = 0; m < 13; ++m) {
          e[m] = f.shaped ? v[m] : nan;
        }
        e[13] = f.offsetM;
        e[14] = result.heightAboveGroundM[n];
        points[i].classification = classes[n];
      }
      writer.add(points, extras);
    }
    writer.finish();
  }
};

const Registrar<ClassifyCommand> registrar;

} // namespace

} // namespace gnssray::app
