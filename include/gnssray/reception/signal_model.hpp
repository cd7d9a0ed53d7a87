#pragma once
// Signal models: from what a ray crossed (RayStats) and the satellite's elevation to a status
// (clear, attenuated, blocked), an attenuation, and whether the signal is usable. Selected by a
// spec string "name:key=value,key=value" (docs/signal-models.md lists every parameter and its
// source):
//   voxel-sum  alpha = alpha_b * building voxels + alpha_f * foliage voxels (Moore et al., NASA)
//   itu-p833   buildings block; foliage loss A = A_m (1 - exp(-D gamma / A_m)) dB over the
//              foliage depth D (ITU-R P.833), predicted C/N0 = open-sky C/N0(el) - A
//   binary     any occupied voxel blocks (the point-cloud baseline of Maier and Kleiner)
//   probabilistic  buildings block, foliage keeps a satellite with a probability (translucent
//              trees, Lohani and Kumar; probabilistic_model.hpp)
//   skymap     the sky-map reduction of Dandurand et al. over the map voxels around the receiver,
//              judged for the whole sky at once (skymap_model.hpp)

#include "gnssray/raycast/raycaster.hpp"

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gnssray {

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
  /// Gives a model the map it will judge (skymap reads its voxels, delta channels and terrain;
  /// the others ignore it). nullptr: no map, an open sky. The map must outlive the model's use.
  virtual void attachMap(const VoxelMap* map) { (void)map; }
};

/// Builds a model from "name" or "name:key=value,...". Throws ConfigurationError naming the model and
/// what was expected for an unknown name, an unknown or repeated key, or a bad value.
std::unique_ptr<SignalModel> makeSignalModel(std::string_view spec);
/// "voxel-sum", "itu-p833", "binary", "probabilistic", "skymap".
std::vector<std::string> signalModelNames();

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
