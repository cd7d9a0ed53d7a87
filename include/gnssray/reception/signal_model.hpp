#pragma once
// Signal models: from what a ray crossed (RayStats) and the satellite's elevation to a status
// (clear, attenuated, blocked), an attenuation, and whether the signal is usable. Selected by a
// spec string "name:key=value,key=value" through one registry (signalModelKinds(): each kind's
// name, summary and factory; `gnssray help` and docs/signal-models.md list them with every
// parameter and its source). The library's own kinds are listed once, in src/reception/models.def.
// This header holds the interface, the registry and the three ray-by-ray models (voxel-sum,
// itu-p833, binary); probabilistic_model.hpp and skymap_model.hpp hold the other two.

#include "gnssray/raycast/raycaster.hpp"

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gnssray {

struct VoxelMap;

enum class SignalStatus : std::uint8_t { Clear, Attenuated, Blocked };
std::string_view signalStatusName(SignalStatus status); ///< "clear", "attenuated", "blocked"

/// A model's verdict on one satellite.
struct SignalResult {
  SignalStatus status = SignalStatus::Clear;
  double attenuation = 0.0; ///< in the model's attenuationUnit(); infinity when blocked (itu-p833)
  bool usable = true;
  double cn0DbHz = std::numeric_limits<double>::quiet_NaN(); ///< predicted C/N0 (itu-p833), else NaN
  /// Probability that the satellite is received (probabilistic model, dimensionless in [0, 1]);
  /// NaN for the deterministic models.
  double probability = std::numeric_limits<double>::quiet_NaN();
};

/// What SignalResult::probability means for a model.
enum class ProbabilityKind : std::uint8_t {
  None,             ///< deterministic: probability is NaN
  ReceivedFraction, ///< the expected fraction of the signal received (skymap's q); outputs show it
  Survival,         ///< the probability that the satellite is received, independently of the others
                    ///< (probabilistic): forecasts and dop-distribution combine them into a DOP distribution
};

class OpenSkyCn0;

/// How a satellite's signal reaches the receiver according to a city model, for the models that
/// read it (SignalModel::readsPath): the single-bounce verdict of Nagai et al. and the geometry
/// near the edge of the building that blocks (or nearly blocks) the direct path.
struct PathContext {
  enum class Verdict : std::uint8_t { Los, LosMultipath, NlosReflected, Nlos };
  Verdict verdict = Verdict::Los;
  /// Extra length (m) of the shortest reflected path over the direct one; NaN without one.
  double extraPathM = std::numeric_limits<double>::quiet_NaN();
  /// The satellite's elevation minus the elevation of the city model's skyline at its azimuth
  /// (degrees): positive above the skyline (clear by that much), negative in the shadow; NaN when
  /// not known (no city model).
  double edgeMarginDeg = std::numeric_limits<double>::quiet_NaN();
  /// Distance (m) from the receiver to that skyline edge along the ray; NaN when not known.
  double edgeDistanceM = std::numeric_limits<double>::quiet_NaN();
  char system = 0; ///< the satellite's system letter (G, R, E, C, J, I, S); 0 when not known
};

/// A signal model. The code that runs one (sweeps, tree segmentation, reports, front ends) asks
/// it what it can do and what it needs through this interface, never its concrete type, so a new
/// model gets every sweep, command and binding by implementing it (docs/architecture.md).
class SignalModel {
public:
  virtual ~SignalModel() = default;
  virtual std::string_view name() const = 0;
  /// "alpha" (voxel-sum), "dB" (itu-p833), "blocked" (binary: 0 or 1).
  virtual std::string_view attenuationUnit() const = 0;
  /// The full spec with every parameter; makeSignalModel(spec()) rebuilds the same model.
  virtual std::string spec() const = 0;
  /// @param ray           what the ray from the receiver to the satellite crossed
  /// @param elevationDeg  the satellite's elevation at the receiver (deg above the horizon)
  virtual SignalResult evaluate(const RayStats& ray, double elevationDeg) const = 0;

  // What the model can do: sweeps and reports ask these.

  /// Whether evaluate() reads its elevation argument; when false a sweep may skip computing it.
  virtual bool usesElevation() const { return true; }
  /// What SignalResult::probability means (None for deterministic models).
  virtual ProbabilityKind probabilityKind() const { return ProbabilityKind::None; }
  /// Whether each verdict is a function of its ray's RayStats and elevation alone and carries no
  /// probability: the coherent sweep (forecast/coherent_sweep.hpp) may then certify rays clear
  /// from a satellite's shadow and decide the rest by first hits and traversals. False for models
  /// that judge the whole sky, need tree identities or give probabilities.
  virtual bool verdictPerRay() const {
    return !judgesSky() && !needsTrees() && probabilityKind() == ProbabilityKind::None;
  }
  /// The coherent sweep's shortcut: true when one building voxel on a ray makes it blocked and
  /// unusable whatever else it crosses, so a first hit of the building layer decides it.
  virtual bool blockedByAnyBuildingVoxel() const { return false; }
  /// When not 0, the result depends only on whether the ray hits these layers at all, so a
  /// first-hit query (VoxelRaycaster::firstHit) can stand in for full statistics.
  virtual LayerMask firstHitMask() const { return 0; }
  /// Evaluates from a first hit (only meaningful when firstHitMask() != 0).
  virtual SignalResult evaluateHit(bool hit, double elevationDeg) const;
  /// True for a model that judges a receiver's whole sky from the map around it (skymap): then
  /// predictSignals and castSatelliteRays take each satellite's verdict from evaluateSky.
  virtual bool judgesSky() const { return false; }
  /// The verdicts of all satellites (ECEF, m) seen from one receiver (ECEF, m), in their order
  /// (only meaningful when judgesSky()).
  virtual std::vector<SignalResult> evaluateSky(const Eigen::Vector3d& receiverEcef,
                                                std::span<const Eigen::Vector3d> satellitesEcef) const;
  /// The open-sky C/N0 curve the model predicts from (itu-p833), for reports that draw it;
  /// nullptr when the model predicts no C/N0.
  virtual const OpenSkyCn0* openSkyCn0() const { return nullptr; }
  /// Whether the verdict depends on the path class a city model gives (path-class): then the code
  /// that applies a city model (applyMesh) calls evaluatePath with the PathContext of each ray.
  virtual bool readsPath() const { return false; }
  /// The verdict with what a city model says of the path (only called when readsPath()); the
  /// default ignores it.
  virtual SignalResult evaluatePath(const RayStats& ray, double elevationDeg, const PathContext& path) const;

  // What the model needs from the map: prepareSignalModel provides it.

  /// Whether the verdict depends on which trees a ray crosses (probabilistic, source trees): the
  /// foliage layer then needs its tree_id channel (segmented when missing), and
  /// evaluateCrossedTrees is called with the canopy ratio of each tree crossed.
  virtual bool needsTrees() const { return false; }
  /// The verdict with the canopy ratios (dimensionless, in [0, 1]) of the distinct trees the ray
  /// crosses; only called when needsTrees(). The default ignores the trees.
  virtual SignalResult evaluateCrossedTrees(const RayStats& ray, double elevationDeg,
                                            std::span<const double> canopyRatios) const;
  /// Map channels the model reads where the map has them, each with what it does without (for
  /// reports): skymap {"delta", "..."}.
  virtual std::vector<std::pair<std::string, std::string>> channelsRead() const { return {}; }
  /// Gives a model the map it will judge (skymap reads its voxels, delta channels and terrain;
  /// the others ignore it). nullptr: no map, an open sky. The map must outlive the model's use.
  virtual void attachMap(const VoxelMap* map) { (void)map; }
};

// ---- the registry: every model by name ---------------------------------------------------------

/// The "key=value,key=value" parameters after a model's name, each key at most once, checked
/// against the keys the model takes. Errors name the model and the key.
class ModelParams {
public:
  /// Throws ConfigurationError for a malformed pair, a key not in `keys` or one given twice.
  ModelParams(std::string model, std::string_view text, const std::vector<std::string>& keys);
  bool has(const std::string& key) const { return m_values.count(key) != 0; }
  /// Takes every value of `other` whose key this one lacks (explicit values win over a file's).
  void inherit(const ModelParams& other);
  /// The text under `key` (which must be present).
  const std::string& text(const std::string& key) const { return m_values.at(key); }
  /// The number under `key`, or `fallback`; `lo` is an exclusive (openLo) or inclusive lower
  /// bound. Throws ConfigurationError naming the model, the key and the bound.
  double number(const std::string& key, double fallback, double lo, bool openLo) const;
  /// `key` as one of two words (yes / no), or `fallback` when absent.
  bool choice(const std::string& key, const std::string& yes, const std::string& no, bool fallback) const;
  const std::string& model() const { return m_model; }

private:
  std::string m_model;
  std::map<std::string, std::string> m_values;
};

/// Shortest text that reads back to the same double, independent of the locale (for spec()).
std::string specNumber(double v);

/// One kind of signal model: its name, a one-line summary for help texts (its source cited by
/// author), and its factory from the parameter text after "name:" (empty for none).
struct SignalModelKind {
  std::string name;
  std::string summary;
  std::function<std::unique_ptr<SignalModel>(std::string_view params)> make;
};

/// Every kind, in the order help lists them: the library's own (src/reception/models.def), then
/// those registered by registerSignalModel.
std::vector<SignalModelKind> signalModelKinds();
/// Adds a kind defined outside the library (by an application, a plugin, a test); from then on
/// makeSignalModel and every command and binding know it. Throws ConfigurationError for an empty
/// name or one already taken.
void registerSignalModel(SignalModelKind kind);

/// Builds a model from "name" or "name:key=value,...", or from a parameter file of `gnssray
/// calibrate` given by its path alone (its "model_spec" names the model and its values). Throws
/// ConfigurationError naming the model and what was expected for an unknown name, an unknown or
/// repeated key, or a bad value; InputError for a parameter file without a model_spec.
std::unique_ptr<SignalModel> makeSignalModel(std::string_view spec);
/// The "model_spec" of a gnssray calibrate parameter file (JSON). Throws InputError naming the file
/// when it is no JSON or holds no model_spec string.
std::string modelSpecOfFile(const std::string& path);
/// The names of signalModelKinds(), in order ("voxel-sum", "itu-p833", "binary", ...).
std::vector<std::string> signalModelNames();

/// What prepareSignalModel did, for front ends to report.
struct ModelPreparation {
  long treesSegmented = -1;       ///< trees segmented into the map's foliage layer; -1: none needed
  std::vector<std::string> notes; ///< channels the model reads that the map lacks, and what it does instead
};

/// Makes a model ready for a map, the one way every front end (the commands, Python, library
/// users) does it: when the model needs trees and the foliage layer has no tree_id channel, the
/// trees are segmented (segmentTrees defaults) and their channels added to `map`; the channels
/// the model reads that a layer lacks are noted; then the map is attached (nullptr: an open sky).
/// Call it before the model evaluates anything. The map must outlive the model's use.
ModelPreparation prepareSignalModel(SignalModel& model, VoxelMap* map);

// ---- voxel-sum -------------------------------------------------------------------------------

enum class AlphaColour : std::uint8_t { Grey, Yellow, Orange, Red };
std::string_view alphaColourName(AlphaColour colour); ///< "grey", "yellow", "orange", "red"

struct VoxelSumParams {
  double alphaBuilding = 1.0; ///< per occupied building voxel ("ab")
  double alphaFoliage = 0.1;  ///< per occupied foliage voxel ("af")
  double yellow = 0.1;        ///< alpha from which a ray is yellow (attenuated)
  double orange = 0.4;        ///< alpha from which it is orange (the paper's text says 0.5)
  double red = 1.0;           ///< alpha from which it is red (blocked)
  double usableBelow = 0.1;   ///< usable when alpha < this ("usable")
};

class VoxelSumModel final : public SignalModel {
public:
  explicit VoxelSumModel(const VoxelSumParams& params = {});
  std::string_view name() const override { return "voxel-sum"; }
  std::string_view attenuationUnit() const override { return "alpha"; }
  std::string spec() const override;
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  bool usesElevation() const override { return false; }
  /// alpha = ab * building + af * foliage with af >= 0: one building voxel gives alpha >= ab.
  bool blockedByAnyBuildingVoxel() const override {
    return m_p.alphaBuilding >= m_p.red && m_p.alphaBuilding >= m_p.usableBelow;
  }
  double alpha(const RayStats& ray) const;
  AlphaColour colour(double alpha) const;
  const VoxelSumParams& params() const { return m_p; }

private:
  VoxelSumParams m_p;
};

// ---- itu-p833 --------------------------------------------------------------------------------

/// Open-sky C/N0 (dB-Hz) as a function of elevation: the curve
/// c(el) = zenith - drop * (1 - sin el)^power, or a table (elevation deg, dB-Hz) interpolated
/// linearly and held constant beyond its ends. A planning default, not a receiver model.
class OpenSkyCn0 {
public:
  /// Defaults: 48 dB-Hz at zenith, 12 dB less toward the horizon, linear in (1 - sin el).
  OpenSkyCn0() = default;
  static OpenSkyCn0 curve(double zenithDbHz, double dropDb, double power);
  /// Throws ConfigurationError when empty, unsorted, repeated or outside [-90, 90] deg.
  static OpenSkyCn0 table(std::vector<std::pair<double, double>> elevationDegToDbHz);
  /// "EL:DBHZ;EL:DBHZ;..." e.g. "5:37;30:44;90:48". Throws ConfigurationError.
  static OpenSkyCn0 parseTable(std::string_view text);
  double operator()(double elevationDeg) const;
  bool isTable() const { return !m_table.empty(); }
  double zenithDbHz() const { return m_zenith; }
  double dropDb() const { return m_drop; }
  double power() const { return m_power; }
  /// The table as "EL:DBHZ;..." (empty for the curve).
  std::string tableText() const;

private:
  double m_zenith = 48.0;
  double m_drop = 12.0;
  double m_power = 1.0;
  std::vector<std::pair<double, double>> m_table;
};

/// Foliage constants of one band.
struct ItuPreset {
  std::string name;
  double maxAttenuationDb; ///< A_m
  double gammaDbPerM;      ///< specific attenuation gamma
  std::string source;
};
/// gnss-l1, gnss-l2 (fitted to GNSS C/N0 by Moore et al.), itu-cw-1.5ghz, itu-cw-1.2ghz
/// (continuous-wave values read from ITU-R P.833 as quoted by Moore et al.).
const std::vector<ItuPreset>& ituP833Presets();

struct ItuP833Params {
  std::string preset = "gnss-l1";
  double maxAttenuationDb = 35.0; ///< A_m ("am")
  double gammaDbPerM = 3.0;       ///< gamma ("gamma")
  double thresholdDbHz = 35.0;    ///< usable when predicted C/N0 >= this ("threshold")
  OpenSkyCn0 openSky;
};

class ItuP833Model final : public SignalModel {
public:
  explicit ItuP833Model(const ItuP833Params& params = {});
  std::string_view name() const override { return "itu-p833"; }
  std::string_view attenuationUnit() const override { return "dB"; }
  std::string spec() const override;
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  bool blockedByAnyBuildingVoxel() const override { return true; }
  const OpenSkyCn0* openSkyCn0() const override { return &m_p.openSky; }
  /// A_m (1 - exp(-D gamma / A_m)) for a foliage depth D (m).
  double foliageLossDb(double depthM) const;
  const ItuP833Params& params() const { return m_p; }

private:
  ItuP833Params m_p;
};

// ---- binary ----------------------------------------------------------------------------------

class BinaryModel final : public SignalModel {
public:
  std::string_view name() const override { return "binary"; }
  std::string_view attenuationUnit() const override { return "blocked"; }
  std::string spec() const override { return "binary"; }
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  bool usesElevation() const override { return false; }
  bool blockedByAnyBuildingVoxel() const override { return true; }
  LayerMask firstHitMask() const override { return kAllLayers; }
  SignalResult evaluateHit(bool hit, double elevationDeg) const override;
};

// ---- per satellite ---------------------------------------------------------------------------

/// One satellite seen from a receiver.
struct SatelliteSignal {
  double azimuthDeg = 0.0;
  double elevationDeg = 0.0;
  RayStats ray; ///< without point counts; empty when the model needed only a first hit
  SignalResult signal;
};

/// Casts a ray from a receiver to each satellite (ECEF positions, m; the segment ends at the
/// satellite) and evaluates the model; uses first-hit queries when the model allows.
/// Elevation masks are the caller's business: every satellite given is evaluated.
std::vector<SatelliteSignal> predictSignals(const VoxelRaycaster& raycaster, const SignalModel& model,
                                            const Eigen::Vector3d& receiverEcef,
                                            std::span<const Eigen::Vector3d> satellitesEcef);

} // namespace gnssray
