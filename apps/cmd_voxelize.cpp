// gnssray voxelize: lidar point clouds -> a voxel map (.gvx) with building and foliage layers
// and a terrain model.
#include "command.hpp"
#include "progress.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/survey/survey.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>

namespace gnssray::app {

namespace {

// ASPRS LAS 1.4 class names, for the per-class summary.
std::string className(unsigned c) {
  static const char* const kNames[] = {
      "never classified",     "unclassified",    "ground",         "low vegetation",
      "medium vegetation",    "high vegetation", "building",       "low noise",
      "model key / reserved", "water",           "rail",           "road surface",
      "overlap / reserved",   "wire guard",      "wire conductor", "transmission tower",
      "wire connector",       "bridge deck",     "high noise"};
  return c < std::size(kNames) ? kNames[c] : "user defined";
}

// "8G", "512M", "1.5GiB", "100000000": bytes, binary multiples.
std::uint64_t parseBytes(const std::string& text) {
  std::string t(trim(text));
  double scale = 1.0;
  auto strip = [&](const std::string& suffix) {
    if (t.size() > suffix.size() && std::equal(suffix.rbegin(), suffix.rend(), t.rbegin(), [](char a, char b) {
          return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
        })) {
      t.resize(t.size() - suffix.size());
      return true;
    }
    return false;
  };
  if (!strip("ib")) {
    strip("b");
  }
  const std::string units = "kmgt";
  if (!t.empty()) {
    const auto u = units.find(static_cast<char>(std::tolower(static_cast<unsigned char>(t.back()))));
    if (u != std::string::npos) {
      for (std::size_t n = 0; n <= u; ++n) {
        scale *= 1024.0;
      }
      t.pop_back();
    }
  }
  const auto v = parseDouble(t);
  if (!v || !(*v > 0.0) || *v * scale > 1.8e19) {
    throw UsageError("--max-memory: expected a size such as 8G, 512M or 1000000000 (bytes), got '" + text + "'");
  }
  return static_cast<std::uint64_t>(*v * scale);
}

std::string mib(std::uint64_t bytes) { return formatFixed(static_cast<double>(bytes) / (1024.0 * 1024.0), 1) + " MiB"; }

class VoxelizeCommand : public Command {
public:
  VoxelizeCommand() : Command("voxelize") {}
  std::vector<OptionSpec> options() const override {
    return {
        {"output", "FILE", "map file to write (.gvx)", false, 'o'},
        {"voxel", "M", "voxel edge in metres, 0.05 to 10 (default 0.5)"},
        {"crs", "CRS", "CRS of the inputs, overriding the files' own"},
        {"heights", "MODE", "z is ellipsoidal (WGS84), orthometric (geoid), or auto from the CRS (default)"},
        {"class-map", "TEXT", "class to layer table, e.g. \"building=6,17 foliage=3-5 ground=2\""},
        {"buildings", "FILE", "files whose points all go to the building layer", true},
        {"foliage", "FILE", "files whose points all go to the foliage layer", true},
        {"terrain-res", "M", "terrain cell edge in metres, 0.1 to 100 (default 1)"},
        {"max-memory", "SIZE", "memory budget in bytes, K/M/G/T binary multiples, e.g. 8G (default: MemAvailable)"},
        threadsSpec(),
        {"classify", "", "classify unlabelled points (classes 0 and 1) from their geometry first (docs/classify.md)"},
        {"classify-all", "", "classify every point from its geometry, replacing the file's classes"},
        {"keep-outliers", "", "keep isolated point clusters (default: reported and left out; docs/voxelize.md)"},
        quietSpec(),
    };
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    const std::string output = outputFileOption(args);
    BuildOptions opt;
    opt.voxelSizeM = args.number("voxel", {0.05, 10.0, "m"}, 0.5);
    opt.terrainCellM = args.number("terrain-res", {0.1, 100.0, "m"}, 1.0);
    if (args.has("class-map")) {
      opt.classMap = ClassMap::parse(args.get("class-map"));
    }
    if (args.has("max-memory")) {
      opt.maxMemoryBytes = parseBytes(args.get("max-memory"));
    }
    opt.threads = threadsOption(args);
    opt.keepOutliers = args.has("keep-outliers");
    CrsOptions crs;
    crs.crsOverride = args.get("crs");
    const std::string heights = args.get("heights", "auto");
    if (heights == "ellipsoidal") {
      crs.heights = HeightMode::Ellipsoidal;
    } else if (heights == "orthometric") {
      crs.heights = HeightMode::Orthometric;
    } else if (heights != "auto") {
      throw UsageError("--heights: expected auto, ellipsoidal or orthometric, got '" + heights + "'");
    }
    std::vector<SurveyInput> inputs;
    for (const auto& f : args.positional()) {
      inputs.push_back({f, SourceRole::Classified});
    }
    for (const auto& f : args.all("buildings")) {
      inputs.push_back({f, SourceRole::Building});
    }
    for (const auto& f : args.all("foliage")) {
      inputs.push_back({f, SourceRole::Foliage});
    }
    if (inputs.empty()) {
      throw UsageError("no input point clouds (give INPUT files, or --buildings and --foliage files)");
    }
    SurveyOptions survey;
    survey.crs = crs;
    survey.reclassify = args.has("classify-all") ? Reclassify::All
                        : args.has("classify")   ? Reclassify::Unlabelled
                                                 : Reclassify::None;
    ProgressBar bar("voxelize", "points", !args.has("quiet"));
    opt.progress = bar.callback();
    survey.build = opt;
    SurveyMap result = buildSurveyMap(inputs, survey);
    for (const auto& note : result.notes) {
      std::cerr << "gnssray voxelize: note: " << note << "\n";
    }
    saveMap(result.build.map, output);
    bar.finish();
    print(result.build, output);
    return 0;
  }

private:
  static void print(const BuildResult& r, const std::string& output) {
    const auto& s = r.summary;
    auto& out = std::cout;
    for (const auto& w : s.warnings) {
      std::cerr << "gnssray voxelize: warning: " << w << "\n";
    }
    out << "points read: " << s.pointsRead << " from " << r.map.provenance.sources.size() << " file"
        << (r.map.provenance.sources.size() == 1 ? "" : "s") << "\n";
    for (const auto& src : r.map.provenance.sources) {
      out << "input:       " << src.path << " (" << src.format << ", " << src.role << ", " << src.pointsRead
          << " points)\n             " << src.crsDescription << "\n";
    }
    out << "per class:\n";
    for (unsigned c = 0; c < 256; ++c) {
      if (s.pointsPerClass[c] == 0) {
        continue;
      }
      std::string label = "  " + std::to_string(c) + " " + className(c);
      label.resize(std::max<std::size_t>(label.size() + 1, 26), ' ');
      out << label << s.pointsPerClass[c] << "\n";
    }
    out << "kept:        building " << s.pointsPerLayer[0] << ", foliage " << s.pointsPerLayer[1] << ", ground "
        << s.groundPoints << ", ignored " << s.ignoredPoints << " points\n";
    out << "voxels:      building " << s.voxelsPerLayer[0] << ", foliage " << s.voxelsPerLayer[1] << " ("
        << formatFixed(r.map.frame.voxelSizeM, 3) << " m)\n";
    if (s.pointExtent) {
      const auto& e = *s.pointExtent;
      out << "extent:      lat " << formatFixed(e.minLatDeg, 7) << " .. " << formatFixed(e.maxLatDeg, 7) << ", lon "
          << formatFixed(e.minLonDeg, 7) << " .. " << formatFixed(e.maxLonDeg, 7) << ", h "
          << formatFixed(e.minHeightM, 2) << " .. " << formatFixed(e.maxHeightM, 2) << " m (ellipsoidal)\n";
    }
    out << "anchor:      ECEF (" << formatFixed(s.anchorEcef.x(), 3) << ", " << formatFixed(s.anchorEcef.y(), 3) << ", "
        << formatFixed(s.anchorEcef.z(), 3) << ") m = lat " << formatFixed(s.anchor.latDeg, 7) << " lon "
        << formatFixed(s.anchor.lonDeg, 7) << " h " << formatFixed(s.anchor.heightM, 2) << " m\n";
    for (const auto& o : s.outliers) {
      out << "outliers:    " << o.points << " point" << (o.points == 1 ? "" : "s") << " at lat "
          << formatFixed(o.centre.latDeg, 7) << " lon " << formatFixed(o.centre.lonDeg, 7) << " h "
          << formatFixed(o.centre.heightM, 2) << " m, " << formatFixed(o.distanceM / 1000.0, 2)
          << " km from the survey, " << (s.outlierPoints ? "left out" : "kept (--keep-outliers)") << "\n";
    }
    out << "terrain:     " << s.terrainCells << " cells, " << s.terrainMeasuredCells << " measured\n";
    out << "time:        " << formatFixed(s.seconds, 2) << " s on " << s.threads << " thread"
        << (s.threads == 1 ? "" : "s") << ", peak memory " << mib(s.peakRssBytes) << " (estimate "
        << mib(s.estimate.bytes) << ")\n";
    out << "wrote:       " << output << "\n";
  }
};

const Registrar<VoxelizeCommand> registrar;

} // namespace

} // namespace gnssray::app
