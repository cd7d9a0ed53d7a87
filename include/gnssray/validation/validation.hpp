#pragma once
// Predictions against what a receiver saw: per epoch the satellites a signal model calls usable
// against those the receiver tracked strongly (C/N0 at or above a threshold, above a receiver
// mask), the count agreement of the NASA study, a per-satellite confusion matrix and C/N0
// residuals; and the calibration of the open-sky C/N0 curve and the ITU-R P.833 constants from
// such observations (docs/validation.md).

#include "gnssray/nav/sky.hpp"
#include "gnssray/obs/observations.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/path_class_model.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/validation/receiver_track.hpp"

#include <array>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

class MeshScene;            // gnssray/mesh/mesh_scene.hpp
class ReflectionFinder;     // gnssray/mesh/mesh_scene.hpp
class WallPlaneReflections; // gnssray/reception/wall_planes.hpp
class TreeCrossings;        // gnssray/reception/tree_crossing.hpp

/// Where the satellites' directions come from.
enum class DirectionSource {
  Orbits,  ///< computed from the orbits at the receiver (light time applied)
  Receiver ///< as the receiver reported them (NMEA GSV, GnssLogger Status): no orbits needed
};

struct ValidationOptions {
  double maskDeg = 15.0;       ///< receiver mask: satellites below it (predicted elevation, deg) are left out
  double thresholdDbHz = 35.0; ///< observed strong when the chosen C/N0 is at or above it (dB-Hz)
  /// Which signal's C/N0 counts: "" the strongest of the satellite, a band digit ("1") the
  /// first signal on that band, or a code ("1C").
  std::string signal;
  std::string systems = "GRECJ"; ///< systems compared (further limited to those the file observes)
  /// Receiver position used when the observations give none per epoch (RINEX header, --lla).
  std::optional<Eigen::Vector3d> receiverEcef;
  DirectionSource directions = DirectionSource::Orbits;
  /// The receiver of each epoch from a trajectory or a route, and its height above the ground.
  ReceiverPlacement placement;
};

/// The receiver at epoch `e`: its own position (its fix, else options.receiverEcef (--lla), else
/// the file's header position) placed by options.placement; nullopt (with why) when none is known.
Placement placeEpochReceiver(const ObservationSet& obs, const ObservationEpoch& e, const ValidationOptions& options);
/// placeEpochReceiver's position alone.
std::optional<Eigen::Vector3d> receiverPosition(const ObservationSet& obs, const ObservationEpoch& e,
                                                const ValidationOptions& options);

/// The satellites of epoch `e` in the directions the receiver reported, as views from
/// `receiverEcef` (m): each satellite of `systems` with an elevation and an azimuth, at a nominal
/// range of 20,000 km (rays to it are cast that far; the direction is the receiver's whole degrees).
/// Satellites without a direction are counted in `withoutDirection`.
std::vector<SatelliteView> receiverViews(const ObservationEpoch& e, const Eigen::Vector3d& receiverEcef,
                                         const std::string& systems, long long* withoutDirection = nullptr);

/// What predicts each satellite besides the signal model: a voxel map, a city model, single-bounce
/// reflections off its facets or off wall planes fitted to the map, and the integrity exclusion of
/// Nagai et al. (a satellite with a reflected path is not usable). Every pointer may be null.
struct ValidationScene {
  const VoxelRaycaster* caster = nullptr;
  const MeshScene* mesh = nullptr;
  const ReflectionFinder* reflections = nullptr;    ///< over the city model's facets
  const WallPlaneReflections* wallPlanes = nullptr; ///< over planes fitted to the map (needs caster)
  /// The trees of the map, for a model that needs them (probabilistic): each ray is judged with the
  /// canopy ratios of the trees it crosses, as `gnssray rays` does.
  const TreeCrossings* trees = nullptr;
  bool integrity = false;
};

/// Named option sets: "mask15-35dbhz", the validation of Dandurand et al. ("Predicting GNSS
/// satellite visibility from dense point clouds"): receiver mask 15 deg, observed strong at
/// C/N0 >= 35 dB-Hz. Throws ConfigurationError naming the accepted presets.
ValidationOptions validationPreset(std::string_view name);

/// One satellite above the mask at one epoch.
struct SatelliteComparison {
  SatId sat;
  double elevationDeg = 0.0; ///< predicted from the orbits (deg)
  double azimuthDeg = 0.0;   ///< predicted (deg from north, clockwise)
  bool predictedUsable = false;
  SignalStatus status = SignalStatus::Clear;
  double attenuation = 0.0;                                       ///< in the model's unit (0 open sky)
  double predictedCn0 = std::numeric_limits<double>::quiet_NaN(); ///< dB-Hz, NaN when the model has none
  std::optional<double> observedCn0;                              ///< dB-Hz, nullopt when not tracked
  bool observedStrong = false;
  /// "LOS", "LOS+multipath", "NLOS-reflected", "NLOS" (Nagai et al.) with a city model or a map;
  /// "" in open sky.
  std::string path;
  double extraPathM = std::numeric_limits<double>::quiet_NaN(); ///< of the shortest reflection (m)
  /// Elevation above (+) or below (-) the city model's skyline at its azimuth (deg) and the distance
  /// to that edge (m), when a model that reads the path asked for them (SkylineEdge); else NaN.
  double edgeMarginDeg = std::numeric_limits<double>::quiet_NaN();
  double edgeDistanceM = std::numeric_limits<double>::quiet_NaN();
  double foliageDepthM = 0.0; ///< foliage on the ray through the map (m)
  /// The model's probability (skymap's q, probabilistic's survival); NaN for deterministic models.
  double probability = std::numeric_limits<double>::quiet_NaN();
};

/// The prediction scored as a classifier of observed strength: the score is the predicted C/N0
/// where the model gives one for every satellite, else its probability where it gives one (skymap's
/// q, probabilistic), else predicted usable (0/1).
struct ClassifierScore {
  std::string score;                                     ///< "predicted C/N0" or "predicted usable"
  double auc = std::numeric_limits<double>::quiet_NaN(); ///< area under the ROC curve (ties count 1/2)
  /// The ROC curve: (false-positive rate, true-positive rate) from (0, 0) to (1, 1), one point per
  /// distinct score.
  std::vector<std::pair<double, double>> roc;
  double balancedAccuracy = std::numeric_limits<double>::quiet_NaN(); ///< (TPR + TNR) / 2 of predicted usable
  long long positives = 0;                                            ///< observed strong
  long long negatives = 0;                                            ///< observed weak or not tracked
};

/// Observed C/N0 of one group of satellites (a path class, predicted usable or not).
struct Cn0Group {
  long long satellites = 0; ///< in the group
  long long tracked = 0;    ///< of them with a C/N0
  double meanCn0DbHz = std::numeric_limits<double>::quiet_NaN();
};

struct EpochComparison {
  GpsTime time;
  Eigen::Vector3d receiverEcef = Eigen::Vector3d::Zero();
  int predicted = 0; ///< satellites predicted usable
  int observed = 0;  ///< satellites observed strong
  std::vector<SatelliteComparison> satellites;
};

/// Confusion of predicted usable (rows) against observed strong (columns), counted over
/// every satellite and epoch.
struct Confusion {
  long long usableStrong = 0;  ///< predicted usable, observed strong
  long long usableWeak = 0;    ///< predicted usable, observed weak or not tracked
  long long blockedStrong = 0; ///< predicted not usable, observed strong
  long long blockedWeak = 0;   ///< predicted not usable, observed weak or not tracked
};

struct ValidationResult {
  std::string source;  ///< the observation file
  std::string model;   ///< model spec, or "open-sky" without a map
  std::string systems; ///< systems compared
  ValidationOptions options;
  std::vector<EpochComparison> epochs;
  Confusion confusion;
  /// Share of epochs whose count difference |observed - predicted| is 0, <= 1, <= 2, <= 4.
  std::array<double, 4> agreement{};
  double meanDifference = 0.0; ///< mean of observed - predicted counts
  /// Tracked satellites the orbits put below the horizon at their epoch: below 0 deg after
  /// atmospheric refraction (apparentElevationDeg), which lifts a ray by about half a degree at
  /// the horizon, so a receiver may rightly track a satellite slightly below the geometric one.
  /// Each one is a disagreement between orbits, time tags and receiver.
  long long trackedBelowHorizon = 0;
  long long trackedNotInOrbits = 0; ///< tracked satellites the orbit source has no state for
  long long trackedBelowMask = 0;   ///< tracked at 0 <= el < mask (left out of the counts)
  long long epochsWithoutPosition = 0;
  long long epochsWithoutSatellites = 0; ///< epochs with no satellite report (NMEA fixes without GSV), left out
  /// C/N0 residuals observed - predicted (dB) where both exist: count, mean, RMS.
  long long residualCount = 0;
  double residualMeanDb = 0.0;
  double residualRmsDb = 0.0;
  DirectionSource directions = DirectionSource::Orbits;
  ClassifierScore classifier;
  std::map<std::string, Cn0Group> byPath; ///< per path class (empty in open sky)
  Cn0Group predictedUsableGroup, predictedBlockedGroup;
  long long satellitesReported = 0; ///< satellites the file reports (every epoch)
  long long satellitesScored = 0;   ///< of them compared (above the mask, with a position and direction)
  /// Satellites or epochs not scored, by reason (with the reader's skipped reports).
  std::map<std::string, long long> skipped;
  std::map<std::string, long long> skippedEpochs; ///< epochs left out, by reason
};

/// The elevation (deg) a ray from a satellite at geometric elevation `elevationDeg` (deg) arrives
/// at after refraction in a standard atmosphere (10 deg C, 1010 hPa): Saemundsson's formula,
/// R = 1.02 / tan(h + 10.3 / (h + 5.11)) arcmin for true elevation h in degrees, applied from
/// -1 deg up (below, where it is no longer meant to hold, the elevation is returned unchanged).
/// It is the optical refraction; the L-band refraction near the horizon is of the same size.
double apparentElevationDeg(double elevationDeg);

/// Compares observations with predictions. Without a raycaster every satellite above the mask
/// is predicted clear (open sky); its predicted C/N0 then comes from `model` when that is
/// itu-p833 (its open-sky curve), else stays NaN. With one, each ray is cast through the map
/// and `model` decides. With a city model `mesh` (alone or with the map), a satellite whose direct
/// path meets the mesh is predicted blocked, as `gnssray rays --mesh` does (applyMesh); the other
/// satellites keep the map's (or the open sky's) verdict. Epochs outside the orbit coverage are an
/// error (ProcessingError).
ValidationResult validateObservations(const ObservationSet& obs, const Ephemeris& eph, const SignalModel* model,
                                      const VoxelRaycaster* caster, const ValidationOptions& options,
                                      const MeshScene* mesh = nullptr);
/// The same with every prediction `gnssray forecast` makes (ValidationScene); `eph` may be null with
/// DirectionSource::Receiver. With a model that reads the path class (path-class), each
/// satellite's C/N0 follows its path (applyMesh). Throws ConfigurationError for orbits missing with
/// DirectionSource::Orbits and for wall planes without a map.
ValidationResult validateObservations(const ObservationSet& obs, const Ephemeris* eph, const SignalModel* model,
                                      const ValidationScene& scene, const ValidationOptions& options);

/// The ROC curve, its AUC (Mann-Whitney, ties 1/2) and the balanced accuracy of `predicted` for
/// scores (higher means more likely strong), labels `strong` and binary predictions.
ClassifierScore scoreClassifier(const std::vector<double>& scores, const std::vector<bool>& strong,
                                const std::vector<bool>& predicted, const std::string& scoreName);

/// Per-epoch CSV: time_utc,predicted,observed,difference
std::string formatValidationEpochsCsv(const ValidationResult& r);
/// Per-satellite CSV: time_utc,sat,el_deg,az_deg,predicted_usable,status,attenuation,predicted_cn0_dbhz,
/// observed_cn0_dbhz,observed_strong
std::string formatValidationSatellitesCsv(const ValidationResult& r);
/// Summary CSV (key,value): epochs, exact, within_1, within_2, within_4, confusion counts, residuals.
std::string formatValidationSummaryCsv(const ValidationResult& r);
/// A self-contained HTML page (inline SVG and script, no network): summary, confusion matrix,
/// counts over time, C/N0 against elevation with the predicted curve.
std::string renderValidationHtml(const ValidationResult& r, const OpenSkyCn0* curve);

// ---- calibration -----------------------------------------------------------------------------

/// A fitted parameter with its standard error (from the covariance s^2 (J^T J)^-1).
struct Estimate {
  double value = 0.0;
  double stdError = 0.0;
};

/// c(el) = zenith - drop * (1 - sin el)^power (dB-Hz), the curve of OpenSkyCn0::curve.
struct OpenSkyFit {
  char system = 'G';
  std::string signal; ///< RINEX code, e.g. "1C"
  Estimate zenith;    ///< dB-Hz
  Estimate drop;      ///< dB
  Estimate power;     ///< dimensionless; standard error 0 when fixed (see note)
  std::string note;   ///< "" or why a parameter was fixed or sits at a bound
  std::size_t samples = 0;
  double rmsDb = 0.0;
  OpenSkyCn0 curve() const { return OpenSkyCn0::curve(zenith.value, drop.value, power.value); }
};

/// One observed C/N0 with what its ray crossed, for the foliage fit.
struct FoliageSample {
  double elevationDeg = 0.0;
  double foliageDepthM = 0.0;
  double cn0DbHz = 0.0;
};

struct FoliageFit {
  Estimate maxAttenuationDb; ///< A_m (dB)
  Estimate gammaDbPerM;      ///< gamma (dB/m)
  std::string note;          ///< "" or which parameter ended at its bound (not determined by the data)
  std::size_t samples = 0;
  double rmsDb = 0.0;
};

/// Least-squares open-sky curve from (elevation deg, C/N0 dB-Hz) samples (Levenberg-Marquardt,
/// power bounded to [0.2, 5]; when it ends at a bound or its covariance is singular, the power is
/// fixed at 1 and only zenith and drop are fitted, which `note` says). Throws ProcessingError with fewer than 10
/// samples or no elevation spread (less than 20 deg).
OpenSkyFit fitOpenSky(const std::vector<std::pair<double, double>>& samples, char system, const std::string& signal);

/// Per system and signal, the open-sky curve from every tracked satellite above `minElevationDeg`
/// (elevation from the orbits at the receiver). Pairs with too few samples are left out.
std::vector<OpenSkyFit> fitOpenSkyCurves(const ObservationSet& obs, const Ephemeris& eph,
                                         const ValidationOptions& options, double minElevationDeg);
/// The same with the directions of options.directions (`eph` may be null with the receiver's).
std::vector<OpenSkyFit> fitOpenSkyCurves(const ObservationSet& obs, const Ephemeris* eph,
                                         const ValidationOptions& options, double minElevationDeg);

/// A_m and gamma of C/N0 = openSky(el) - A_m (1 - exp(-D gamma / A_m)) from samples of rays
/// that cross foliage and no building (Levenberg-Marquardt). Throws ProcessingError with fewer
/// than 10 samples.
FoliageFit fitFoliage(const std::vector<FoliageSample>& samples, const OpenSkyCn0& openSky);

/// The samples for fitFoliage: tracked satellites of `system`/`signal` whose ray from the
/// receiver crosses foliage and no building.
std::vector<FoliageSample> foliageSamples(const ObservationSet& obs, const Ephemeris& eph, const VoxelRaycaster& caster,
                                          const ValidationOptions& options, char system, const std::string& signal);

/// The voxel-sum foliage weight from whether signals through foliage were strong: a logistic
/// regression P(strong) = 1 / (1 + exp(-(a + b n))) on the number n of foliage voxels a ray
/// crosses (rays without building voxels), whose 50 % point n50 = -a / b is where alpha_f n
/// reaches the usable threshold, so alpha_f = usableBelow / n50.
struct VoxelSumFit {
  Estimate n50;          ///< foliage voxels at which half the signals are strong
  Estimate slope;        ///< b (per voxel; negative when more foliage means weaker)
  Estimate alphaFoliage; ///< usableBelow / n50 (delta method for its standard error)
  double usableBelow = 0.1;
  std::size_t samples = 0;
};

/// Fits VoxelSumFit by Newton-Raphson on the log-likelihood; standard errors from the inverse
/// Fisher information. Throws ProcessingError with fewer than 20 samples, or when strong and
/// weak signals do not overlap in n (the 50 % point is then not determined).
VoxelSumFit fitVoxelSum(const std::vector<std::pair<double, bool>>& foliageVoxelsAndStrong, double usableBelow);

/// The samples for fitVoxelSum: (foliage voxels, observed strong) of every satellite above the
/// mask whose ray crosses no building voxel, strong as in ValidationOptions.
std::vector<std::pair<double, bool>> voxelSumSamples(const ObservationSet& obs, const Ephemeris& eph,
                                                     const VoxelRaycaster& caster, const ValidationOptions& options);

/// The path-class C/N0 model (PathClassModel) fitted to what a receiver saw among buildings.
struct PathClassFit {
  PathClassParams params; ///< fitted values; the others as started
  /// Estimates by the model's spec key: cn0-zenith, cn0-drop, cn0-power, offset-E..., multipath,
  /// reflected, reflected-per-m, diffraction, nlos.
  std::map<std::string, Estimate> estimates;
  std::vector<std::string> fixed; ///< keys the data do not determine (no sample of their class), kept
  std::size_t samples = 0;
  std::map<std::string, std::size_t> samplesByPath;
  double rmsDb = 0.0;
  std::string spec; ///< PathClassModel(params).spec()
};

/// Fits the path-class model to the tracked satellites of a validation run with that model (so each
/// satellite has its path class, extra path and skyline edge): predicted C/N0 = zenith - drop (1 -
/// sin el)^power + offset(system) - loss(path), by Levenberg-Marquardt over every tracked satellite
/// (residual: predicted - observed C/N0, dB), standard errors from s^2 (J^T J)^-1. The system with
/// the most samples has offset 0; a loss whose class has fewer than 10 samples keeps its start value
/// (listed in `fixed`); bounds: zenith 0-100 dB-Hz, drop 0-80 dB, power 0.2-5, offsets +-30 dB,
/// losses 0-60 dB, 0-2 dB per metre of extra path, diffraction scale 0-10. Throws ProcessingError
/// with fewer than 30 tracked satellites.
PathClassFit fitPathClass(const ValidationResult& run, const PathClassParams& start = {});

/// The parameter file: JSON with every fit, its standard errors, and the itu-p833 model spec
/// built from the first open-sky fit and the foliage fit (when given). With a path-class fit, its
/// spec is the file's model_spec (the itu-p833 one then stays as itu_p833_spec).
std::string formatCalibrationJson(const std::vector<OpenSkyFit>& openSky, const std::optional<FoliageFit>& foliage,
                                  const std::string& source, double thresholdDbHz,
                                  const std::optional<VoxelSumFit>& voxelSum = std::nullopt,
                                  const std::optional<PathClassFit>& pathClass = std::nullopt);

} // namespace gnssray
