// gnssray synth: a synthetic classified lidar scene with known geometry, written as LAS 1.2 in a
// local ENU frame (for tests, demonstrations and benchmarks).
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/scene/las_writer.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/voxel/voxel_layer.hpp"

#include <algorithm>
#include <iostream>
#include <optional>
#include <set>

namespace gnssray::app {

namespace {

// Sends every batch to two sinks (the LAS file and, on request, a voxelizer).
class Tee : public PointSink {
public:
  Tee(PointSink& a, PointSink* b) : m_a(a), m_b(b) {}
  void add(std::span<const ScenePoint> points) override {
    m_a.add(points);
    if (m_b) {
      m_b->add(points);
    }
  }

private:
  PointSink& m_a;
  PointSink* m_b;
};

// Options common to every kind (the rest are the kinds' own parameters).
const std::set<std::string>& generalOptions() {
  static const std::set<std::string> names = {"output",    "origin", "spacing",      "ground-spacing",
                                              "no-ground", "seed",   "point-format", "voxels"};
  return names;
}

} // namespace

class SynthCommand : public Command {
public:
  SynthCommand() : Command("synth") {}
  bool takesPositional() const override { return true; }

  std::vector<OptionSpec> options() const override {
    std::vector<OptionSpec> out = {
        {"output", "FILE", "LAS file to write", false, 'o'},
        {"origin", "LAT,LON,H",
         "ENU origin, degrees and metres above the WGS84 ellipsoid, optionally as enu:LAT,LON,H (default " +
             enuFrameString(defaultSceneOrigin()) + ", NASA Langley)"},
        {"spacing", "M",
         "sample lattice spacing of solids in metres, above 0 and at most 10; at most half the voxel size you will "
         "use (0.25)"},
        {"ground-spacing", "M", "spacing of the ground points (class 2) in metres, above 0 and at most 10 (0.5)"},
        {"no-ground", "", "leave out the ground points"},
        {"seed", "N", "seed for tree placement and foliage thinning, 0 to 4294967295 (1)"},
        {"point-format", "1|3", "LAS point format: 1, or 3 with RGB by class (1)"},
        {"voxels", "SIZE",
         "also voxelize at this voxel size in metres (0.05 to 10, as voxelize) and print the occupied voxels per "
         "layer"},
    };
    // Every kind's parameters, once each, with the kinds they belong to.
    std::vector<std::pair<std::string, std::string>> params;
    for (const auto& kind : sceneKinds()) {
      for (const auto& p : kind.params) {
        auto it = std::find_if(params.begin(), params.end(), [&](const auto& e) { return e.first == p.name; });
        if (it == params.end()) {
          params.emplace_back(p.name, kind.name);
        } else {
          it->second += ", " + kind.name;
        }
      }
    }
    for (const auto& [name, kinds] : params) {
      out.push_back({name, "VALUE", "scene parameter (" + kinds + "); see below"});
    }
    return out;
  }

  std::string details() const override {
    std::string out = "kinds and their parameters (defaults):\n";
    for (const auto& kind : sceneKinds()) {
      out += "  " + kind.name + ": " + kind.summary + "\n";
      for (const auto& p : kind.params) {
        std::string left =
            "    --" + p.name + " " + formatFixed(p.value, p.value == static_cast<long>(p.value) ? 0 : 3);
        left.resize(std::max<std::size_t>(left.size() + 1, 30), ' ');
        out += left + p.help + "\n";
      }
    }
    return out + "\n" + Command::details();
  }

  int run(const Args& args) override {
    if (args.positional().size() != 1) {
      throw UsageError("expected one scene kind (" + join(sceneKinds(), ", ", &SceneKind::name) + ")");
    }
    SceneRequest req;
    req.kind = args.positional().front();
    const SceneKind* kind = &sceneKind(req.kind);
    for (const auto& entry : args.m_values) {
      const std::string& option = entry.first; // not a structured binding: the lambda below uses it
      if (generalOptions().count(option)) {
        continue;
      }
      const bool ours =
          std::any_of(kind->params.begin(), kind->params.end(), [&](const SceneParam& p) { return p.name == option; });
      if (!ours) {
        throw UsageError("--" + option + " is not a parameter of " + kind->name +
                         " (its parameters: " + join(kind->params, ", ", &SceneParam::name) + ")");
      }
      req.params[option] = args.number(option, 0.0);
    }
    const std::string output = outputFileOption(args);
    const Geodetic origin = args.has("origin") ? parseEnuFrameString(args.get("origin")) : defaultSceneOrigin();
    req.spacingM = args.number("spacing", {0.0, 10.0, "m", true}, req.spacingM);
    req.groundSpacingM = args.number("ground-spacing", {0.0, 10.0, "m", true}, req.groundSpacingM);
    req.ground = !args.has("no-ground");
    req.seed = static_cast<std::uint64_t>(args.integer("seed", 0, 4294967295LL, 1));
    LasWriterOptions las;
    const double format = args.number("point-format", 1.0);
    if (format != 1.0 && format != 3.0) {
      throw UsageError("--point-format: expected 1 or 3, got '" + args.get("point-format") + "'");
    }
    las.pointFormat = static_cast<std::uint8_t>(format);
    las.enuOrigin = origin;
    std::optional<SceneVoxelizer> voxelizer;
    double voxelSize = 0.0;
    if (args.has("voxels")) {
      voxelSize = args.number("voxels", {0.05, 10.0, "m"}, 0.0);
      if (voxelSize < 2.0 * req.spacingM) {
        std::cerr << "gnssray synth: warning: sample spacing " << formatFixed(req.spacingM, 3)
                  << " m is more than half the voxel size; voxels on surfaces may be missed\n";
      }
      voxelizer.emplace(origin, sceneGrid(origin, voxelSize));
    }

    LasWriter writer(output, las);
    Tee tee(writer, voxelizer ? &*voxelizer : nullptr);
    const SceneSummary s = generateScene(req, tee);
    writer.finish();

    std::cout << "wrote " << output << ": " << s.points << " points (";
    bool first = true;
    for (const auto& [cls, n] : s.perClass) {
      std::cout << (first ? "" : ", ") << "class " << static_cast<int>(cls) << ": " << n;
      first = false;
    }
    std::cout << ") in frame " << enuFrameString(origin) << "\n";
    std::cout << "extent (m, east north up): " << formatFixed(s.minEnu.x(), 2) << " .. " << formatFixed(s.maxEnu.x(), 2)
              << ", " << formatFixed(s.minEnu.y(), 2) << " .. " << formatFixed(s.maxEnu.y(), 2) << ", "
              << formatFixed(s.minEnu.z(), 2) << " .. " << formatFixed(s.maxEnu.z(), 2) << "\n";
    if (voxelizer) {
      VoxelMap voxels;
      voxels.layers = voxelizer->build();
      std::cout << "occupied voxels at " << formatFixed(voxelSize, 3) << " m: building "
                << voxels.voxelCount(Layer::Building) << ", foliage " << voxels.voxelCount(Layer::Foliage) << "\n";
    }
    return 0;
  }
};

namespace {
const Registrar<SynthCommand> registrar;
} // namespace

} // namespace gnssray::app
