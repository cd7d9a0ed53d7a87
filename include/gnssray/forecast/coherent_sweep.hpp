#pragma once
// The coherent sweep: the ray verdicts of a grid forecast without tracing most rays, with the
// same numbers as tracing every one (docs/forecast.md, "The coherent sweep").
//
// The rays of one satellite at one epoch are parallel across a grid to within a tiny angle, so
// one backward scan per satellite along its horizontal direction gives, for every column of the
// grid at once, an upper bound of the lowest clear height: a receiver above it sees the
// satellite through empty space, whatever its altitude, and its ray crosses no occupied voxel.
// The bound is conservative by construction (maxima of occupied voxels' boxes over cells widened
// by the directions' spread); rays it cannot certify are traced one by one, exactly as the per-ray
// path does. A certified ray's statistics are therefore exactly zero, the value the traversal
// would return, and the signal model sees the same input either way.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/nav/sky.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

namespace gnssray {

class VoxelRaycaster;
class SignalModel;
struct SatelliteSignal;
struct VoxelMap;

/// How runForecast finds the ray verdicts.
enum class SweepMethod : std::uint8_t {
  Auto,     ///< coherent for grid plans when it applies (coherentSweepApplies), else per ray
  PerRay,   ///< trace every ray (the reference)
  Coherent, ///< coherent whenever it applies, whatever the plan (per ray otherwise)
};

/// What the coherent sweep did (zero for the per-ray path, except `rays`).
struct SweepStats {
  bool coherent = false;             ///< the coherent path ran
  std::uint64_t rays = 0;            ///< receiver-satellite pairs evaluated
  std::uint64_t certifiedClear = 0;  ///< answered by the shadow bound, no traversal
  std::uint64_t firstHitBlocked = 0; ///< a first-hit query on buildings decided the verdict
  std::uint64_t traced = 0;          ///< full per-ray evaluation (predictSignals' way)
  std::uint64_t shadowCells = 0;     ///< cells of the per-satellite shadow scans, summed
  double shadowSeconds = 0.0;        ///< wall time spent building the scans
  /// The views and DOP were shared within the stated tolerance (ForecastRequest::exact, docs/forecast.md).
  bool sharedViews = false;
  std::uint64_t maskExactSolves = 0; ///< shared views solved exactly (near the mask, or too far for the bound)
  std::uint64_t dopExact = 0;        ///< estimates whose DOP computeDop gave on exact angles (ill-conditioned)
};

/// The heights of the occupied space seen from above: on a horizontal grid of an ENU frame, the
/// highest point (m, ENU up) of any occupied voxel whose box meets the cell (boxes are bounded
/// by their ENU axis-aligned box, so a value is never below the truth). -infinity where nothing
/// is.
class TopMap {
public:
  /// @param caster  every layer of the map (its voxels and grid)
  /// @param frame   the ENU frame of the sweep (near the receivers)
  /// @param cellM   cell side (m), > 0
  TopMap(const VoxelRaycaster& caster, const EnuFrame& frame, double cellM);

  const EnuFrame& frame() const { return m_frame; }
  double cellM() const { return m_cell; }
  /// Highest occupied point over the whole map (m, ENU up); -infinity for an empty map.
  double maxTopM() const { return m_maxTop; }
  /// Extent of the cells holding anything (m, ENU east/north): min x, min y, max x, max y.
  const Eigen::Vector4d& extent() const { return m_extent; }
  bool empty() const { return !(m_maxTop > -std::numeric_limits<double>::infinity()); }
  /// The maximum over every cell meeting the closed rectangle [x0, x1] x [y0, y1] (m, ENU).
  float maxOver(double x0, double y0, double x1, double y1) const;

private:
  EnuFrame m_frame;
  double m_cell = 1.0;
  double m_x0 = 0.0, m_y0 = 0.0; ///< ENU of cell (0, 0)'s corner
  std::int64_t m_nx = 0, m_ny = 0;
  std::vector<float> m_top;
  double m_maxTop = -std::numeric_limits<double>::infinity();
  Eigen::Vector4d m_extent = Eigen::Vector4d::Zero();
};

/// The lowest-clear-height bound of one satellite direction over a region of receivers.
class SatelliteShadow {
public:
  /// @param top           the map's heights
  /// @param directionEcef the reference direction toward the satellite (ECEF, any length)
  /// @param receiversEnu  the receivers (ENU of top.frame(), m) the shadow serves
  /// @param spreadRad     bound on the angle between the reference and any receiver's own
  ///                      direction that certify() will accept (rad)
  SatelliteShadow() = default;
  SatelliteShadow(const TopMap& top, const Eigen::Vector3d& directionEcef,
                  const std::vector<Eigen::Vector3d>& receiversEnu, double spreadRad);

  /// True when the ray from `receiverEnu` (ENU m) along `directionEcef` (toward the satellite,
  /// unit length) is certain to cross no occupied voxel. False means "not known": trace it.
  bool certifyClear(const Eigen::Vector3d& receiverEnu, const Eigen::Vector3d& directionUnitEcef) const;

  std::size_t cells() const { return m_bound.size(); }

private:
  const TopMap* m_top = nullptr;
  Eigen::Vector3d m_dirEcef = Eigen::Vector3d::UnitZ(); ///< unit reference direction
  Eigen::Vector2d m_u = Eigen::Vector2d::UnitY();       ///< horizontal unit direction (ENU)
  Eigen::Vector2d m_v = Eigen::Vector2d::UnitX();       ///< perpendicular: (u.y, -u.x)
  double m_spread = 0.0;
  double m_marginM = 0.0; ///< vertical margin (m) covering the spread along the scanned length
  double m_cell = 1.0;
  double m_c0 = 0.0, m_s0 = 0.0; ///< cross-track and along-track origin of line 0, sample 0
  std::int64_t m_lines = 0, m_samples = 0;
  bool m_usable = false;      ///< false: the direction is too flat for a bound; certify nothing
  std::vector<float> m_bound; ///< [line * samples + sample]: lowest-clear-height bound (m, ENU up)
  double m_topAbove = 0.0;    ///< receivers above this height (m) are clear without lookup
};

/// The shadows of one epoch: one per satellite seen above the mask from the reference receiver,
/// and the per-receiver evaluation that uses them.
class EpochShadows {
public:
  /// @param top            the map's heights (must outlive this)
  /// @param referenceEcef  the receiver the reference directions are taken from (ECEF, m)
  /// @param referenceViews the satellites seen from it (SkySnapshot::viewsFrom)
  /// @param receiversEcef  every receiver served (ECEF, m)
  /// @param receiversEnu   the same in top.frame() (m)
  EpochShadows(const TopMap& top, const Eigen::Vector3d& referenceEcef,
               const std::vector<SatelliteView>& referenceViews, const std::vector<Eigen::Vector3d>& receiversEcef,
               const std::vector<Eigen::Vector3d>& receiversEnu);
  /// The shadow of a satellite, nullptr when it was not above the mask at the reference.
  const SatelliteShadow* find(const SatId& sat) const;
  std::size_t cells() const;

private:
  std::vector<std::pair<SatId, SatelliteShadow>> m_shadows; ///< sorted by SatId
};

/// Counters of one evaluation, summed into SweepStats.
struct SweepCounters {
  std::uint64_t rays = 0, certifiedClear = 0, firstHitBlocked = 0, traced = 0;
};

/// The signals of one receiver's views, equal to predictSignals(caster, model, receiverEcef,
/// apparent positions of views) in every field the forecast reads (status, usable; and, for
/// traced rays, every field): certified rays get the model's verdict on an empty RayStats, the
/// others are traced as predictSignals traces them. With `allowFirstHit`, a model whose verdict
/// is fixed by any building voxel (SignalModel::blockedByAnyBuildingVoxel) asks a first-hit query on the buildings
/// first; such a ray keeps an empty RayStats and the model's attenuation on one building voxel.
/// Without `shadows` (null) nothing is certified: every ray is traced.
void coherentSignals(const VoxelRaycaster& caster, const SignalModel& model, const EpochShadows* shadows,
                     const Eigen::Vector3d& receiverEcef, const Eigen::Vector3d& receiverEnu,
                     const std::vector<SatelliteView>& views, bool allowFirstHit, std::vector<SatelliteSignal>& out,
                     SweepCounters& counters);

/// coherentSignals with what it asks of the model (dynamic casts) found once for a whole sweep
/// instead of once per receiver; the same signals. With `openSky` (the caster's map holds no
/// voxel, so every ray crosses nothing) no ray is traced: each gets the model's verdict on an
/// empty RayStats, as a traced ray would, and is counted as certified clear.
class CoherentEvaluator {
public:
  CoherentEvaluator(const VoxelRaycaster& caster, const SignalModel& model, bool allowFirstHit, bool openSky = false);
  void signals(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef, const Eigen::Vector3d& receiverEnu,
               const std::vector<SatelliteView>& views, std::vector<SatelliteSignal>& out,
               SweepCounters& counters) const;
  /// The same for the shared views of a grid sweep (SkySnapshot::sharedViewsFrom): each ray goes
  /// from the receiver to the view's apparent position and is judged exactly as above; a model
  /// that reads the elevation gets the one of the view's unit vector (asin of its up component,
  /// within kSharedDirectionBoundRad of the exact one). Azimuths are left 0.
  void signals(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef, const Eigen::Vector3d& receiverEnu,
               const std::vector<SharedView>& views, std::vector<SatelliteSignal>& out, SweepCounters& counters) const;

private:
  // One ray judged: certified by the shadow, a first hit, or traced; `s` holds its angles.
  void judge(const EpochShadows* shadows, const Eigen::Vector3d& receiverEcef, const Eigen::Vector3d& receiverEnu,
             const SatId& sat, const Eigen::Vector3d& apparentEcef, SatelliteSignal& s, SweepCounters& counters) const;

  const VoxelRaycaster* m_caster;
  const SignalModel* m_model;
  unsigned m_hitMask = 0;       ///< the model's firstHitMask (a LayerMask)
  bool m_needsElevation = true; ///< the model reads the elevation (not voxel-sum or binary)
  bool m_buildingHit = false;   ///< first-hit query on the buildings first (see coherentSignals)
  bool m_openSky = false;
};

/// Whether the coherent sweep can stand in for the per-ray path: a model whose verdicts are per
/// ray (SignalModel::verdictPerRay), no city mesh, a map.
bool coherentSweepApplies(const SignalModel& model, bool hasMesh, const VoxelMap* map);

} // namespace gnssray
