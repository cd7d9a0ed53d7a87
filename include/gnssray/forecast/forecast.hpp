#pragma once
// The forecast sweep: every (waypoint, altitude, time) of a plan evaluated against the map and
// the orbits, with per-estimate counts, DOP and class, and summaries over the window.

#include "gnssray/core/io.hpp"
#include "gnssray/forecast/coherent_sweep.hpp"
#include "gnssray/forecast/map_cloud.hpp"
#include "gnssray/forecast/map_image.hpp"
#include "gnssray/forecast/plan.hpp"
#include "gnssray/nav/dop.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/time/time.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// Colour class of an estimate by its usable-satellite count, as in the NASA forecast tool:
/// red 0..redMax, yellow ..yellowMax, green ..greenMax, grey above.
enum class ForecastClass : std::uint8_t { Red, Yellow, Green, Grey };
std::string_view forecastClassName(ForecastClass c); ///< "red", "yellow", "green", "grey"

struct ClassThresholds {
  int redMax = 5;    ///< 0-5 usable: red
  int yellowMax = 8; ///< 6-8: yellow
  int greenMax = 11; ///< 9-11: green; 12 and more: grey
  ForecastClass classify(int usable) const {
    return usable <= redMax      ? ForecastClass::Red
           : usable <= yellowMax ? ForecastClass::Yellow
           : usable <= greenMax  ? ForecastClass::Green
                                 : ForecastClass::Grey;
  }
};

/// Per-satellite outcome of one estimate (kept for sky plots when requested).
struct SatOutcome {
  SatId sat;
  float azimuthDeg = 0;
  float elevationDeg = 0;
  std::uint8_t status = 0; ///< 0 clear, 1 attenuated, 2 blocked
  bool usable = false;
  float attenuation = 0; ///< model value: alpha (voxel-sum) or dB (itu-p833)
};

/// One (waypoint, altitude, time).
struct Estimate {
  std::uint16_t aboveMask = 0;
  std::array<std::uint16_t, kKnownSystems.size()> aboveMaskBySystem{}; ///< in kKnownSystems order
  std::uint16_t clear = 0;
  std::uint16_t attenuated = 0;
  std::uint16_t blocked = 0;
  std::uint16_t usable = 0;
  float gdop = std::numeric_limits<float>::quiet_NaN(); ///< of the usable set; NaN when unavailable
  float pdop = std::numeric_limits<float>::quiet_NaN();
  float hdop = std::numeric_limits<float>::quiet_NaN();
  float vdop = std::numeric_limits<float>::quiet_NaN();
  ForecastClass cls = ForecastClass::Red;
};

/// The DOP distribution of one estimate under a probabilistic model (translucent trees): see
/// nav/dop_distribution.hpp. Probabilities and counts are dimensionless; DOP quantiles are
/// infinity when they fall on events without a solution.
struct ProbabilisticEstimate {
  float pFix = 0;
  float expectedUsable = 0;
  float gdopP50 = 0, gdopP90 = 0, hdopP50 = 0, hdopP90 = 0;
  std::array<float, 7> gdopBins{}; ///< < 3, 3-4, 4-5, 5-6, 6-7, 7-8, > 8 (and no solution)
  bool exact = true;               ///< false: Monte Carlo
};

/// Summary over the time window of one (waypoint, altitude).
struct PointSummary {
  int minUsable = 0;
  double meanUsable = 0;
  double fractionAtLeastN = 0;    ///< epochs with usable >= availability.minUsable
  double fractionHdopBelow = 0;   ///< epochs with HDOP < availability.hdopMax (availability)
  std::size_t worstTimeIndex = 0; ///< first epoch with the fewest usable satellites
};

struct AvailabilityCriteria {
  int minUsable = 4;     ///< satellites needed for a fix (N)
  double hdopMax = 10.0; ///< HDOP threshold of availability (paper 003: HDOP < 10)
};

/// Everything a forecast computed, in the order of its inputs. Estimates are indexed
/// [(waypoint * altitudes + altitude) * times + time].
struct ForecastResult {
  Plan plan;
  std::vector<double> altitudesM; ///< as requested, in `altitudeMode`
  AltitudeMode altitudeMode = AltitudeMode::Agl;
  std::vector<GpsTime> times;
  SkyOptions sky;
  std::string modelDescription;
  std::string orbitDescription;
  std::string mapDescription;
  bool approximate = false; ///< nominal orbits were used
  ClassThresholds thresholds;
  AvailabilityCriteria availability;
  /// Ellipsoidal height (m) of each (waypoint, altitude): [waypoint * altitudes + altitude].
  std::vector<double> heightsM;
  std::vector<Estimate> estimates;
  /// Same indexing as estimates; filled only when the model is probabilistic.
  std::vector<ProbabilisticEstimate> probabilistic;
  /// Per-estimate satellites, same indexing as estimates; empty when sky plots were not kept.
  std::vector<std::vector<SatOutcome>> skies;
  /// How the ray verdicts were found (the coherent sweep's counters when it ran).
  SweepStats sweep;
  /// Outline of the map's footprint (latitude, longitude in degrees), for plan views.
  std::vector<std::pair<double, double>> footprintLatLon;
  /// Top-down picture of the map (building and canopy heights over hill-shaded terrain) for the
  /// page's plan view; nullopt without a map.
  std::optional<MapImage> mapImage;
  /// The map's voxels decimated for the page's 3-D view (map_cloud.hpp); nullopt without a map
  /// or without the picture.
  std::optional<MapCloud> mapCloud;

  std::size_t pointIndex(std::size_t waypoint, std::size_t altitude) const {
    return waypoint * altitudesM.size() + altitude;
  }
  std::size_t index(std::size_t waypoint, std::size_t altitude, std::size_t time) const {
    return pointIndex(waypoint, altitude) * times.size() + time;
  }
  const Estimate& at(std::size_t waypoint, std::size_t altitude, std::size_t time) const {
    return estimates[index(waypoint, altitude, time)];
  }
};

class Ephemeris;
class MeshScene;
class ReflectionFinder;
class SignalModel;
struct VoxelMap;

/// What to forecast.
struct ForecastRequest {
  Plan plan;
  std::vector<double> altitudesM = {0, 10, 20, 30, 40};
  AltitudeMode altitudeMode = AltitudeMode::Agl;
  std::vector<GpsTime> times;
  SkyOptions sky;
  DopOptions dop;
  ClassThresholds thresholds;
  AvailabilityCriteria availability;
  /// Keep each estimate's satellites (sky plots in the HTML) when the forecast has at most this
  /// many estimates.
  std::size_t keepSkiesUpTo = 50'000;
  /// The map picture of the page (pixel size and its cap on the long side).
  MapRasterOptions mapImage;
  /// The 3-D view's decimation (most cubes, terrain samples).
  MapCloudOptions mapCloud;
  unsigned threads = 0; ///< 0: every core
  /// A city model blocking rays beside (or instead of) the voxel map: a satellite whose direct
  /// path meets a triangle is blocked and unusable. Must outlive the call; nullptr for none.
  const MeshScene* mesh = nullptr;
  /// With a mesh: the integrity mode of Nagai et al., a satellite with a single-bounce specular
  /// reflection off a wall of the mesh is unusable too (its DOP contribution is dropped).
  bool integrity = false;
  /// Reflections off facets other than the mesh's own (wall planes fitted to the voxel map,
  /// WallPlaneReflections): with `integrity`, this finder decides (its occluders: the voxel
  /// buildings and the mesh if given) which satellites are blocked or reflected, instead of one
  /// over the mesh. Works without a mesh. Must outlive the call; nullptr for none.
  const ReflectionFinder* reflections = nullptr;
  /// ECEF (m) of the reference receiver of each epoch's satellite snapshot (SkySnapshot); nullopt:
  /// the centre of the plan's receivers. A caller that splits one sweep into parts (gnssray.dask,
  /// streamForecast's blocks) gives every part the centre of the whole, so that the parts equal
  /// the whole bit for bit.
  std::optional<Eigen::Vector3d> skyReferenceEcef;
  /// Render the map's picture and 3-D cubes for the HTML page (ForecastResult::mapImage and
  /// mapCloud); off for callers that only want the numbers.
  bool mapPicture = true;
  /// Per-ray or coherent verdicts (same numbers either way; coherent_sweep.hpp). Auto uses the
  /// coherent sweep for grid plans when coherentSweepApplies.
  SweepMethod sweep = SweepMethod::Auto;
  /// Cell side (m) of the coherent sweep's top map and shadow scans; 0: the voxel size, at least
  /// 1 m. Smaller cells certify more rays and cost more per epoch.
  double shadowCellM = 0.0;
  /// Keep every receiver's own light time, look angles and computeDop (bit-identical to the
  /// per-ray reference). False: grid plans whose rays the coherent sweep (or the open sky) judges
  /// share each satellite's solve across receivers within a proven tolerance
  /// (SkySnapshot::sharedViewsFrom: directions within kSharedDirectionBoundRad, the mask
  /// decision exact; computeDopShared: DOP within kSharedDopRelative); other plans and models
  /// are exact either way. docs/forecast.md, "Shared views".
  bool exact = false;
};

/// Times start, start + step, ... up to end inclusive. Throws ConfigurationError for a non-positive step,
/// an end before the start or more than maxTimes epochs.
std::vector<GpsTime> timeSeries(GpsTime start, GpsTime end, double stepS, std::size_t maxTimes = 1'000'000);

/// Ellipsoidal height (m) of an altitude at a waypoint: AGL adds the map's terrain height
/// (InputError naming the waypoint when it lies outside the terrain, or when the map has no
/// terrain), MSL adds the EGM96 undulation, ellipsoidal is the altitude itself.
double resolveHeight(const Waypoint& wp, double altitudeM, AltitudeMode mode, const VoxelMap* map);

/// The receiver a forecast takes each epoch's satellite snapshot from when
/// ForecastRequest::skyReferenceEcef is not given: the mean ECEF (m) of the receivers of every
/// waypoint and altitude (waypoint by waypoint, altitudes in order, so that the callers that split
/// a sweep and runForecast sum it the same way). Throws what resolveHeight throws.
Eigen::Vector3d forecastSkyReference(const Plan& plan, const std::vector<double>& altitudesM, AltitudeMode mode,
                                     const VoxelMap* map);

/// Runs the sweep. `map` may be null (open sky: nothing blocks). Deterministic whatever the
/// thread count. Orbit coverage is checked for the whole window before any work. Progress is
/// reported in estimates.
ForecastResult runForecast(const ForecastRequest& request, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const ProgressFn& progress = {});

/// Summaries per (waypoint, altitude), indexed like heightsM.
std::vector<PointSummary> summarize(const ForecastResult& result);

/// Along an ordered plan: for each altitude, the first waypoint (in path order) where the fix is
/// lost at any epoch (usable < minUsable or HDOP not below hdopMax), with that epoch; nullopt
/// when the fix holds everywhere.
struct FixLoss {
  std::size_t waypoint = 0;
  std::size_t time = 0;
};
std::vector<std::optional<FixLoss>> firstFixLoss(const ForecastResult& result);

/// True when an estimate meets the availability criteria (a fix with HDOP below the threshold).
bool hasFix(const Estimate& e, const AvailabilityCriteria& criteria);

} // namespace gnssray
