// The signal-model interface's defaults, the registry of model kinds, and the functions every
// front end runs models through (makeSignalModel, prepareSignalModel, predictSignals).
#include "gnssray/reception/signal_model.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/trees.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include "core/json.hpp"
#include "reception/model_kinds.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <mutex>

namespace gnssray {

std::string specNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return {buf, r.ptr};
}

ModelParams::ModelParams(std::string model, std::string_view text, const std::vector<std::string>& keys)
    : m_model(std::move(model)) {
  if (text.empty()) {
    return;
  }
  for (auto part : split(text, ',')) {
    part = trim(part);
    const auto eq = part.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      throw ConfigurationError("signal model " + m_model + ": expected key=value, got '" + std::string(part) + "'");
    }
    const std::string key(trim(part.substr(0, eq)));
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      throw ConfigurationError(
          "signal model " + m_model + ": unknown parameter '" + key + "'" +
          (keys.empty() ? std::string(" (it takes none)") : " (expected one of: " + join(keys) + ")"));
    }
    if (!m_values.emplace(key, std::string(trim(part.substr(eq + 1)))).second) {
      throw ConfigurationError("signal model " + m_model + ": parameter '" + key + "' given twice");
    }
  }
}

void ModelParams::inherit(const ModelParams& other) { m_values.insert(other.m_values.begin(), other.m_values.end()); }

double ModelParams::number(const std::string& key, double fallback, double lo, bool openLo) const {
  if (!has(key)) {
    return fallback;
  }
  const auto v = parseDouble(m_values.at(key));
  if (!v || !std::isfinite(*v) || (openLo ? !(*v > lo) : !(*v >= lo))) {
    throw ConfigurationError("signal model " + m_model + ": " + key + ": expected a number " + (openLo ? "> " : ">= ") +
                             specNumber(lo) + ", got '" + m_values.at(key) + "'");
  }
  return *v;
}

bool ModelParams::choice(const std::string& key, const std::string& yes, const std::string& no, bool fallback) const {
  if (!has(key)) {
    return fallback;
  }
  if (text(key) != yes && text(key) != no) {
    throw ConfigurationError("signal model " + m_model + ": " + key + ": expected " + yes + " or " + no + ", got '" +
                             text(key) + "'");
  }
  return text(key) == yes;
}

std::string_view signalStatusName(SignalStatus status) {
  switch (status) {
  case SignalStatus::Clear: return "clear";
  case SignalStatus::Attenuated: return "attenuated";
  case SignalStatus::Blocked: return "blocked";
  }
  return "?";
}

SignalResult SignalModel::evaluateHit(bool, double) const {
  throw ProcessingError("signal model " + std::string(name()) + " needs full ray statistics, not a first hit");
}

std::vector<SignalResult> SignalModel::evaluateSky(const Eigen::Vector3d&, std::span<const Eigen::Vector3d>) const {
  throw ProcessingError("signal model " + std::string(name()) + " judges one ray at a time, not a whole sky");
}

SignalResult SignalModel::evaluatePath(const RayStats& ray, double elevationDeg, const PathContext&) const {
  return evaluate(ray, elevationDeg);
}

SignalResult SignalModel::evaluateCrossedTrees(const RayStats& ray, double elevationDeg,
                                               std::span<const double>) const {
  return evaluate(ray, elevationDeg);
}

// ---- the registry

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<SignalModelKind> added; // registerSignalModel's, in order
};

Registry& registry() {
  static Registry r;
  return r;
}

const std::vector<SignalModelKind>& libraryKinds() {
  static const std::vector<SignalModelKind> kinds = {
#define GNSSRAY_SIGNAL_MODEL(kindFunction) kindFunction(),
#include "reception/models.def"
#undef GNSSRAY_SIGNAL_MODEL
  };
  return kinds;
}

} // namespace

std::vector<SignalModelKind> signalModelKinds() {
  std::vector<SignalModelKind> out = libraryKinds();
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  out.insert(out.end(), r.added.begin(), r.added.end());
  return out;
}

void registerSignalModel(SignalModelKind kind) {
  if (trim(kind.name).empty() || kind.name.find_first_of(":, ") != std::string::npos || !kind.make) {
    throw ConfigurationError("a signal model kind needs a name without ':', ',' or spaces, and a factory");
  }
  const auto names = signalModelNames();
  if (std::find(names.begin(), names.end(), kind.name) != names.end()) {
    throw ConfigurationError("signal model " + kind.name + " is already registered");
  }
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  r.added.push_back(std::move(kind));
}

std::vector<std::string> signalModelNames() {
  std::vector<std::string> out;
  for (const auto& k : signalModelKinds()) {
    out.push_back(k.name);
  }
  return out;
}

namespace {
// Whether `path` names a regular file; a text that cannot be a path (too long, a bad name) is not
// one, never an exception.
bool isRegularFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
} // namespace

std::unique_ptr<SignalModel> makeSignalModel(std::string_view spec) {
  spec = trim(spec);
  const auto colon = spec.find(':');
  const std::string name(trim(spec.substr(0, colon)));
  const std::string_view rest = colon == std::string_view::npos ? std::string_view{} : trim(spec.substr(colon + 1));
  if (colon != std::string_view::npos && rest.empty()) {
    throw ConfigurationError("signal model " + name + ": expected key=value after ':'");
  }
  const auto kinds = signalModelKinds();
  const auto it = std::find_if(kinds.begin(), kinds.end(), [&](const SignalModelKind& k) { return k.name == name; });
  if (it == kinds.end() && colon == std::string_view::npos && isRegularFile(std::string(spec))) {
    // A parameter file of gnssray calibrate as it is: the model and values its model_spec names.
    const std::string fileSpec = modelSpecOfFile(std::string(spec));
    if (isRegularFile(std::string(trim(fileSpec.substr(0, fileSpec.find(':')))))) {
      throw InputError(std::string(spec), 0, "model_spec names another file; expected a model spec");
    }
    return makeSignalModel(fileSpec);
  }
  if (it == kinds.end()) {
    throw ConfigurationError("unknown signal model '" + name + "' (expected one of: " + join(signalModelNames()) + ")");
  }
  return it->make(rest);
}

std::string modelSpecOfFile(const std::string& path) {
  const Json doc = parseJson(readTextFile(path), path);
  if (!doc.is_object() || !doc.contains("model_spec") || !doc["model_spec"].is_string()) {
    throw InputError(path, 0, "expected a gnssray calibrate parameter file (JSON) with a \"model_spec\" string");
  }
  return doc["model_spec"].get<std::string>();
}

ModelPreparation prepareSignalModel(SignalModel& model, VoxelMap* map) {
  ModelPreparation out;
  if (map != nullptr) {
    const MapLayer* foliage = map->find("foliage");
    if (model.needsTrees() && foliage != nullptr && foliage->channel("tree_id") == nullptr) {
      const auto seg = segmentTrees(*map);
      addTreeChannels(*map, seg);
      out.treesSegmented = static_cast<long>(seg.trees.size());
    }
    for (const auto& [channel, without] : model.channelsRead()) {
      for (const MapLayer& layer : map->layers) {
        if (layer.channel(channel) == nullptr) {
          out.notes.push_back("signal model " + std::string(model.name()) + ": layer " + layer.name + " has no " +
                              channel + " channel; " + without);
        }
      }
    }
  }
  model.attachMap(map);
  return out;
}

std::vector<SatelliteSignal> predictSignals(const VoxelRaycaster& raycaster, const SignalModel& model,
                                            const Eigen::Vector3d& receiverEcef,
                                            std::span<const Eigen::Vector3d> satellitesEcef) {
  const EnuFrame enu(ecefToGeodetic(receiverEcef));
  std::vector<SatelliteSignal> out;
  out.reserve(satellitesEcef.size());
  const LayerMask hitMask = model.firstHitMask();
  std::vector<SignalResult> sky;
  if (model.judgesSky()) {
    sky = model.evaluateSky(receiverEcef, satellitesEcef); // no ray is cast: the model reads the map itself
  }
  for (const auto& sat : satellitesEcef) {
    const LookAngles look = lookAngles(enu, sat);
    SatelliteSignal s;
    s.azimuthDeg = look.azimuthDeg;
    s.elevationDeg = look.elevationDeg;
    const Eigen::Vector3d d = sat - receiverEcef;
    const Ray ray{receiverEcef, d, d.norm()};
    if (!sky.empty()) {
      s.signal = sky[out.size()];
    } else if (hitMask != 0) {
      s.signal = model.evaluateHit(raycaster.firstHit(ray, hitMask).hit, look.elevationDeg);
    } else {
      s.ray = raycaster.cast(ray, {kAllLayers, false}); // no model reads point counts
      s.signal = model.evaluate(s.ray, look.elevationDeg);
    }
    out.push_back(s);
  }
  return out;
}

} // namespace gnssray
