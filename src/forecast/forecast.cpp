#include "gnssray/forecast/forecast.hpp"

#include "gnssray/core/angles.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geoid.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/nav/dop_distribution.hpp"
#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/mesh_rays.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/reception/wall_planes.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

namespace gnssray {

std::vector<GpsTime> timeSeries(GpsTime start, GpsTime end, double stepS, std::size_t maxTimes) {
  if (!(stepS > 0.0)) {
    throw ConfigurationError("the time step must be positive");
  }
  if (end < start) {
    throw ConfigurationError("the end time " + formatIso8601Utc(end) + " is before the start " +
                             formatIso8601Utc(start));
  }
  const auto count = static_cast<std::size_t>(std::floor((end - start) / stepS + 1e-9)) + 1;
  if (count > maxTimes) {
    throw ConfigurationError("the window holds " + std::to_string(count) + " epochs (at most " +
                             std::to_string(maxTimes) + "); use a larger step");
  }
  std::vector<GpsTime> out;
  out.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    out.push_back(start + static_cast<double>(n) * stepS);
  }
  return out;
}

double resolveHeight(const Waypoint& wp, double altitudeM, AltitudeMode mode, const VoxelMap* map) {
  switch (mode) {
  case AltitudeMode::Ellipsoidal: return altitudeM;
  case AltitudeMode::Msl: return altitudeM + GeoidGrid::egm96().undulationM(wp.latDeg, wp.lonDeg);
  case AltitudeMode::Agl: break;
  }
  if (!map || map->terrain.empty()) {
    throw InputError("altitudes above ground need a map with a terrain model (ground points, class 2); use "
                     "--ellipsoidal or --msl, or voxelize a survey with ground points");
  }
  const auto ground = map->terrain.heightAt(wp.latDeg, wp.lonDeg);
  if (!ground) {
    const auto b = map->terrain.boundsLatLon();
    throw InputError("waypoint " + wp.name + " (" + formatFixed(wp.latDeg, 7) + ", " + formatFixed(wp.lonDeg, 7) +
                     ") is outside the map's terrain model (latitude " + formatFixed(b[0], 6) + " to " +
                     formatFixed(b[2], 6) + ", longitude " + formatFixed(b[1], 6) + " to " + formatFixed(b[3], 6) +
                     "); altitudes above ground cannot be resolved there");
  }
  return ground->heightM + altitudeM;
}

Eigen::Vector3d forecastSkyReference(const Plan& plan, const std::vector<double>& altitudesM, AltitudeMode mode,
                                     const VoxelMap* map) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& wp : plan.waypoints) {
    for (const double alt : altitudesM) {
      centre += EnuFrame({wp.latDeg, wp.lonDeg, resolveHeight(wp, alt, mode, map)}).originEcef();
    }
  }
  return centre / static_cast<double>(plan.waypoints.size() * altitudesM.size());
}

namespace {

// The map's outline for plan views: the terrain's extent when there is one, else the box of the
// occupied 8x8x8 bricks in the anchor's ENU frame (at most 7 voxels larger than the voxels'
// own box, and a thousand times cheaper to find than visiting every voxel).
std::vector<std::pair<double, double>> mapFootprint(const VoxelMap& map) {
  double minLat = 0, minLon = 0, maxLat = 0, maxLon = 0;
  if (!map.terrain.empty()) {
    const auto b = map.terrain.boundsLatLon();
    minLat = b[0];
    minLon = b[1];
    maxLat = b[2];
    maxLon = b[3];
  } else {
    const EnuFrame enu(map.anchorGeodetic());
    const Eigen::Matrix3d& rot = enu.ecefToEnuRotation();
    const double brickM = map.frame.voxelSizeM * kBrickSize;
    const Eigen::Vector3d half = rot.cwiseAbs().rowwise().sum() * (brickM / 2);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& layer : map.layers) {
      for (const auto& b : layer.voxels.bricks()) {
        const Eigen::Vector3d c = rot * (Eigen::Vector3d(b.bx + 0.5, b.by + 0.5, b.bz + 0.5) * brickM);
        lo = lo.cwiseMin(c - half);
        hi = hi.cwiseMax(c + half);
      }
    }
    if (!(lo.x() <= hi.x())) {
      return {};
    }
    const Geodetic sw = ecefToGeodetic(enu.toEcef({lo.x(), lo.y(), 0.0}));
    const Geodetic ne = ecefToGeodetic(enu.toEcef({hi.x(), hi.y(), 0.0}));
    minLat = sw.latDeg;
    minLon = sw.lonDeg;
    maxLat = ne.latDeg;
    maxLon = ne.lonDeg;
  }
  return {{minLat, minLon}, {maxLat, minLon}, {maxLat, maxLon}, {minLat, maxLon}};
}

ProbabilisticEstimate distributionOf(const SignalModel& model, const TreeCrossings* trees,
                                     const Eigen::Vector3d& receiver, const std::vector<SatelliteView>& views,
                                     const std::vector<SatelliteSignal>& signals, const DopDistributionOptions& opts) {
  std::vector<LineOfSight> certain;
  std::vector<TranslucentSatellite> uncertain;
  for (std::size_t n = 0; n < views.size(); ++n) {
    double p = signals[n].signal.probability;
    if (trees && p > 0.0 && p < 1.0) {
      const Eigen::Vector3d d = views[n].apparentEcef - receiver;
      const Ray ray{receiver, d, d.norm()};
      p = trees->evaluate(model, ray, signals[n].ray, views[n].look.elevationDeg).probability;
    }
    const LineOfSight los{views[n].sat.system, views[n].look.azimuthDeg, views[n].look.elevationDeg};
    if (p == 1.0) {
      certain.push_back(los);
    } else if (p > 0.0) {
      uncertain.push_back({los, p});
    }
  }
  const DopDistribution d = computeDopDistribution(certain, uncertain, opts);
  ProbabilisticEstimate e;
  e.pFix = static_cast<float>(d.pFix);
  e.expectedUsable = static_cast<float>(d.expectedUsable);
  e.gdopP50 = static_cast<float>(d.gdopP50);
  e.gdopP90 = static_cast<float>(d.gdopP90);
  e.hdopP50 = static_cast<float>(d.hdopP50);
  e.hdopP90 = static_cast<float>(d.hdopP90);
  for (std::size_t b = 0; b < e.gdopBins.size(); ++b) {
    e.gdopBins[b] = static_cast<float>(d.gdopBins[b]);
  }
  e.exact = d.exact;
  return e;
}

// The result's description of its inputs, before any estimate.
ForecastResult describedResult(const ForecastRequest& req, const Ephemeris& eph, const SignalModel& model) {
  ForecastResult r;
  r.plan = req.plan;
  r.altitudesM = req.altitudesM;
  r.altitudeMode = req.altitudeMode;
  r.times = req.times;
  r.sky = req.sky;
  r.modelDescription = model.spec();
  r.orbitDescription = describeOrbits(eph, req.times.front(), req.times.back());
  r.approximate = eph.approximate(req.times.front(), req.times.back());
  r.thresholds = req.thresholds;
  r.availability = req.availability;
  return r;
}

// Every receiver of the sweep (waypoint x altitude, in ForecastResult::pointIndex order): its
// ellipsoidal height in r.heightsM, its ECEF position and its ENU frame.
struct Receivers {
  std::vector<Eigen::Vector3d> ecef;
  std::vector<EnuFrame> frames;
};

Receivers placeReceivers(const ForecastRequest& req, const VoxelMap* map, ForecastResult& r) {
  const std::size_t nW = req.plan.waypoints.size(), nA = req.altitudesM.size();
  Receivers out;
  r.heightsM.resize(nW * nA);
  out.ecef.resize(nW * nA);
  out.frames.resize(nW * nA);
  for (std::size_t w = 0; w < nW; ++w) {
    const auto& wp = req.plan.waypoints[w];
    for (std::size_t a = 0; a < nA; ++a) {
      const std::size_t p = r.pointIndex(w, a);
      r.heightsM[p] = resolveHeight(wp, req.altitudesM[a], req.altitudeMode, map);
      out.frames[p] = EnuFrame({wp.latDeg, wp.lonDeg, r.heightsM[p]});
      out.ecef[p] = out.frames[p].originEcef();
    }
  }
  return out;
}

// The map's description and outline, the city model and the reflections in the description.
// For the page, the map picture and the 3-D cubes are started in `pictures` (they read only the
// map and write only r.mapImage and r.mapCloud), to be waited for after the sweep.
void describeScene(const ForecastRequest& req, const VoxelMap* map, tbb::task_arena& arena, tbb::task_group& pictures,
                   ForecastResult& r) {
  if (map) {
    r.mapDescription = std::to_string(map->voxelCount(Layer::Building)) + " building and " +
                       std::to_string(map->voxelCount(Layer::Foliage)) + " foliage voxels of " +
                       formatFixed(map->frame.voxelSizeM, 2) + " m";
    r.footprintLatLon = mapFootprint(*map);
    if (req.mapPicture) {
      arena.execute([&] {
        pictures.run([&req, map, &r] { r.mapImage = renderMapImage(rasterizeMap(*map, req.mapImage)); });
        pictures.run([&req, map, &r] { r.mapCloud = decimateMap(*map, req.mapCloud); });
      });
    }
  } else {
    r.mapDescription = "no map (open sky)";
  }
  if (req.mesh) {
    r.mapDescription += "; city model " + req.mesh->mesh().path.filename().string() + " (" +
                        std::to_string(req.mesh->mesh().triangles.size()) + " triangles" +
                        (req.integrity ? ", integrity: reflected satellites excluded)" : ")");
  }
  if (req.reflections) {
    r.mapDescription += "; reflections off " + std::to_string(req.reflections->facetMesh().facets.size()) +
                        (req.reflections->facetMesh().format == kWallPlaneFormat ? " voxel wall planes" : " facets") +
                        (req.integrity ? " (integrity: reflected satellites excluded)" : "");
  }
}

// How the rays of the sweep are judged, decided once: the coherent sweep with its top map, the
// direct open-sky verdicts, or predictSignals per receiver; trees, reflections and the DOP
// distribution of models with survival probabilities.
struct SweepPlan {
  const VoxelMap* map = nullptr;
  const VoxelRaycaster* caster = nullptr;
  const SignalModel* model = nullptr;
  const MeshScene* mesh = nullptr;
  const ReflectionFinder* reflector = nullptr;
  std::optional<ReflectionFinder> ownFinder; // integrity over the mesh without other facets
  std::optional<TreeCrossings> trees;
  bool survival = false; // a DOP distribution per estimate
  DopDistributionOptions distribution;
  bool keepSkies = false;
  bool coherent = false;
  bool openSkyDirect = false;
  bool sharedViews = false;
  std::optional<TopMap> top;
  std::vector<Eigen::Vector3d> receiversEnu; // in the centre's frame (coherent only)
  std::array<std::uint8_t, 256> slotOf{};    // each system letter's slot in kKnownSystems
};

void planSweep(const ForecastRequest& req, const VoxelMap* map, const VoxelRaycaster& caster, const SignalModel& model,
               const Receivers& rx, const EnuFrame& centreFrame, std::size_t estimates, SweepPlan& s) {
  s.map = map;
  s.caster = &caster;
  s.model = &model;
  s.mesh = req.mesh;
  if (req.mesh && req.integrity && !req.reflections) {
    s.ownFinder.emplace(*req.mesh);
  }
  s.reflector = req.reflections && req.integrity ? req.reflections : (s.ownFinder ? &*s.ownFinder : nullptr);
  // Models with survival probabilities (translucent trees): each satellite's probability (prod
  // P_L over the trees of the map's tree_id channel, or the itu source), then the DOP
  // distribution of the estimate. Up to 16 uncertain satellites exactly (65,536 events), beyond
  // that 4,000 Monte Carlo draws.
  s.survival = model.probabilityKind() == ProbabilityKind::Survival;
  if (s.survival && map && model.needsTrees()) {
    s.trees.emplace(*map, caster);
  }
  s.distribution.dop = req.dop;
  s.distribution.minUsable = req.availability.minUsable;
  s.distribution.hdopMax = req.availability.hdopMax;
  s.distribution.maxExact = 16;
  s.distribution.samples = 4000;
  s.keepSkies = estimates <= req.keepSkiesUpTo;
  const bool withMesh = req.mesh != nullptr || s.reflector != nullptr;
  // The coherent sweep (coherent_sweep.hpp): for grid plans, the shadow of each satellite
  // certifies most rays clear without tracing them; the rest are traced as predictSignals does.
  s.coherent = req.sweep != SweepMethod::PerRay && coherentSweepApplies(model, withMesh, map) &&
               (req.sweep == SweepMethod::Coherent || req.plan.gridColumns > 0);
  if (s.coherent) {
    const double cell = req.shadowCellM > 0 ? req.shadowCellM : std::max(map->frame.voxelSizeM, 1.0);
    s.top.emplace(caster, centreFrame, cell);
    s.receiversEnu.reserve(rx.ecef.size());
    for (const auto& p : rx.ecef) {
      s.receiversEnu.push_back(centreFrame.toEnu(p));
    }
  }
  // Open sky (no map) with a per-ray model: every ray crosses nothing, so each satellite gets the
  // model's verdict on an empty RayStats, as predictSignals' traversal of the empty map gives it,
  // without the traversal nor predictSignals' second frame and look angles per receiver (models
  // that ignore the elevation skip it; the others get predictSignals' own).
  const VoxelMap openSky;
  s.openSkyDirect = !s.coherent && !map && coherentSweepApplies(model, withMesh, &openSky);
  // Shared views (sky.hpp, dop.hpp) for grid sweeps whose rays are judged one by one from their
  // directions alone; the probabilistic and mesh paths read the exact angles.
  s.sharedViews = !req.exact && req.plan.gridColumns > 0 && (s.coherent || s.openSkyDirect) && !s.survival;
  s.slotOf.fill(static_cast<std::uint8_t>(kKnownSystems.size()));
  for (std::size_t k = 0; k < kKnownSystems.size(); ++k) {
    s.slotOf[static_cast<unsigned char>(kKnownSystems[k])] = static_cast<std::uint8_t>(k);
  }
}

// The statuses of one receiver's satellites at one epoch counted (DOP and class are the
// caller's): the indices of the usable ones in `usable`, and the receiver's sky when the page
// keeps it (angles(n): azimuth and elevation of satellite n, degrees).
template <typename View, typename Angles>
Estimate countStatuses(const SweepPlan& s, const std::vector<View>& views, const std::vector<SatelliteSignal>& signals,
                       std::vector<std::size_t>& usable, std::vector<SatOutcome>* sky, const Angles& angles) {
  Estimate e;
  e.aboveMask = static_cast<std::uint16_t>(views.size());
  usable.clear();
  for (std::size_t n = 0; n < views.size(); ++n) {
    const auto& sig = signals[n].signal;
    const std::size_t slot = s.slotOf[static_cast<unsigned char>(views[n].sat.system)];
    if (slot < kKnownSystems.size()) {
      ++e.aboveMaskBySystem[slot];
    }
    switch (sig.status) {
    case SignalStatus::Clear: ++e.clear; break;
    case SignalStatus::Attenuated: ++e.attenuated; break;
    case SignalStatus::Blocked: ++e.blocked; break;
    }
    if (sig.usable) {
      ++e.usable;
      usable.push_back(n);
    }
    if (sky) {
      const auto [az, el] = angles(n);
      sky->push_back({views[n].sat, static_cast<float>(az), static_cast<float>(el),
                      static_cast<std::uint8_t>(sig.status), sig.usable, static_cast<float>(sig.attenuation)});
    }
  }
  return e;
}

void setDop(Estimate& e, const Dop& d, const ClassThresholds& thresholds) {
  e.gdop = static_cast<float>(d.gdop);
  e.pdop = static_cast<float>(d.pdop);
  e.hdop = static_cast<float>(d.hdop);
  e.vdop = static_cast<float>(d.vdop);
  e.cls = thresholds.classify(e.usable);
}

// The satellites of one receiver at one epoch counted and their DOP: the estimate, and the
// receiver's sky when the page keeps it.
Estimate countEstimate(const SweepPlan& s, const ClassThresholds& thresholds, const DopOptions& dopOptions,
                       const std::vector<SatelliteView>& views, const std::vector<SatelliteSignal>& signals,
                       std::vector<std::size_t>& usable, std::vector<LineOfSight>& lines,
                       std::vector<SatOutcome>* sky) {
  Estimate e = countStatuses(s, views, signals, usable, sky, [&](std::size_t n) {
    return std::pair{views[n].look.azimuthDeg, views[n].look.elevationDeg};
  });
  lines.clear();
  for (const std::size_t n : usable) {
    lines.push_back({views[n].sat.system, views[n].look.azimuthDeg, views[n].look.elevationDeg});
  }
  setDop(e, computeDop(lines, dopOptions), thresholds);
  return e;
}

// Scratch space of the shared path's counting, reused across receivers.
struct SharedScratch {
  std::vector<std::size_t> usable;
  std::vector<UnitLineOfSight> units;
  std::vector<LineOfSight> lines;
};

// countEstimate for shared views: the DOP from their unit vectors (computeDopShared), or, where
// the geometry is too ill-conditioned for its bound, computeDop on the exact views of the usable
// satellites (the exact path's DOP for that set, bit for bit); sky angles from the unit vectors.
Estimate countSharedEstimate(const SweepPlan& s, const ForecastRequest& req, const SkySnapshot& snapshot,
                             const Eigen::Vector3d& receiverEcef, const EnuFrame& frame,
                             const std::vector<SharedView>& views, const std::vector<SatelliteSignal>& signals,
                             SharedScratch& scratch, std::vector<SatOutcome>* sky, std::uint64_t& dopExact) {
  Estimate e = countStatuses(s, views, signals, scratch.usable, sky, [&](std::size_t n) {
    const Eigen::Vector3d& u = views[n].unitEnu;
    double az = std::atan2(u.x(), u.y()) * kDegPerRad;
    az = az < 0.0 ? az + 360.0 : az;
    return std::pair{az >= 360.0 ? az - 360.0 : az, std::asin(std::clamp(u.z(), -1.0, 1.0)) * kDegPerRad};
  });
  scratch.units.clear();
  for (const std::size_t n : scratch.usable) {
    scratch.units.push_back({views[n].sat.system, views[n].unitEnu});
  }
  if (const auto d = computeDopShared(scratch.units, kSharedDirectionBoundRad, req.dop)) {
    setDop(e, *d, req.thresholds);
    return e;
  }
  ++dopExact;
  scratch.lines.clear();
  for (const std::size_t n : scratch.usable) {
    const LookAngles look = snapshot.exactView(views[n].entry, receiverEcef, frame).look;
    scratch.lines.push_back({views[n].sat.system, look.azimuthDeg, look.elevationDeg});
  }
  setDop(e, computeDop(scratch.lines, req.dop), req.thresholds);
  return e;
}

// One epoch of the sweep over every receiver, on the arena's threads.
void sweepEpoch(const ForecastRequest& req, const SweepPlan& s, const CoherentEvaluator& evaluator,
                const SkySnapshot& snapshot, const EpochShadows* shadows, const Receivers& rx, std::size_t t,
                ForecastResult& r, std::atomic<std::uint64_t> (&counts)[6]) {
  const std::size_t nP = rx.ecef.size(), nT = req.times.size();
  const Eigen::Vector3d noEnu = Eigen::Vector3d::Zero(); // (read only with shadows)
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nP, 16), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<SatelliteView> views;
    std::vector<SharedView> shared;
    std::vector<Eigen::Vector3d> targets;
    std::vector<std::size_t> usable;
    std::vector<LineOfSight> lines;
    SharedScratch scratch;
    std::vector<SatelliteSignal> signals;
    SweepCounters counters;
    std::size_t exactSolves = 0;
    std::uint64_t dopExact = 0;
    for (std::size_t p = range.begin(); p != range.end(); ++p) {
      std::vector<SatOutcome>* sky = s.keepSkies ? &r.skies[p * nT + t] : nullptr;
      if (s.sharedViews) {
        snapshot.sharedViewsFrom(rx.ecef[p], rx.frames[p], shared, &exactSolves);
        evaluator.signals(shadows, rx.ecef[p], s.coherent ? s.receiversEnu[p] : noEnu, shared, signals, counters);
        r.estimates[p * nT + t] =
            countSharedEstimate(s, req, snapshot, rx.ecef[p], rx.frames[p], shared, signals, scratch, sky, dopExact);
        continue;
      }
      snapshot.viewsFrom(rx.ecef[p], rx.frames[p], views);
      if (s.coherent) {
        evaluator.signals(shadows, rx.ecef[p], s.receiversEnu[p], views, signals, counters);
      } else if (s.openSkyDirect) {
        evaluator.signals(nullptr, rx.ecef[p], noEnu, views, signals, counters);
      } else {
        targets.clear();
        for (const auto& v : views) {
          targets.push_back(v.apparentEcef);
        }
        signals = predictSignals(*s.caster, *s.model, rx.ecef[p], targets);
        counters.rays += views.size();
      }
      if (s.mesh || s.reflector) {
        applyMeshToSignals(s.mesh, s.reflector, rx.ecef[p], targets, signals, *s.model);
      }
      r.estimates[p * nT + t] = countEstimate(s, req.thresholds, req.dop, views, signals, usable, lines, sky);
      if (s.survival) {
        r.probabilistic[p * nT + t] =
            distributionOf(*s.model, s.trees ? &*s.trees : nullptr, rx.ecef[p], views, signals, s.distribution);
      }
    }
    counts[0] += counters.rays;
    counts[1] += counters.certifiedClear;
    counts[2] += counters.firstHitBlocked;
    counts[3] += counters.traced;
    counts[4] += exactSolves;
    counts[5] += dopExact;
  });
}

} // namespace

ForecastResult runForecast(const ForecastRequest& req, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const ProgressFn& progress) {
  if (req.plan.waypoints.empty() || req.altitudesM.empty() || req.times.empty()) {
    throw ConfigurationError("a forecast needs at least one waypoint, one altitude and one time");
  }
  validateSystems(req.sky.systems);
  // Orbit coverage first: the whole window, with the signal travel time before the first epoch.
  requireCoverage(eph, req.times.front() - (req.sky.lightTime ? 0.2 : 0.0), req.times.back());

  ForecastResult r = describedResult(req, eph, model);
  const Receivers rx = placeReceivers(req, map, r);
  const std::size_t nP = rx.ecef.size(), nT = req.times.size();
  // A part of a split sweep (stream.cpp, gnssray.dask) is given the whole sweep's reference.
  const Eigen::Vector3d centre = req.skyReferenceEcef
                                     ? *req.skyReferenceEcef
                                     : forecastSkyReference(req.plan, req.altitudesM, req.altitudeMode, map);

  const int threads = req.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(req.threads);
  tbb::task_arena arena(threads);
  // The pictures are drawn on the workers while this thread builds the caster and the sweep runs.
  tbb::task_group pictures;
  // Should the sweep throw, they are cancelled and waited for inside the arena (outside it, an
  // arena of one thread has none to run them).
  struct WaitForPictures {
    tbb::task_arena& arena;
    tbb::task_group& group;
    ~WaitForPictures() {
      arena.execute([&] {
        group.cancel();
        try {
          group.wait();
        } catch (...) { // the sweep's own error is the one that propagates
        }
      });
    }
  } waitForPictures{arena, pictures};
  describeScene(req, map, arena, pictures, r);
  const VoxelMap openSky;
  const VoxelRaycaster caster(map ? *map : openSky);

  r.estimates.resize(nP * nT);
  const EnuFrame centreFrame(ecefToGeodetic(centre));
  SweepPlan s;
  planSweep(req, map, caster, model, rx, centreFrame, nP * nT, s);
  if (s.survival) {
    r.probabilistic.resize(nP * nT);
  }
  if (s.keepSkies) {
    r.skies.resize(nP * nT);
  }
  r.sweep.coherent = s.coherent;
  const CoherentEvaluator evaluator(caster, model, !s.keepSkies, s.openSkyDirect);
  // rays, certified clear, first hit, traced, shared views solved exactly, DOPs on exact angles
  std::atomic<std::uint64_t> counts[6] = {0, 0, 0, 0, 0, 0};
  std::uint64_t done = 0;
  for (std::size_t t = 0; t < nT; ++t) {
    const SkySnapshot snapshot(eph, req.times[t], centre, req.sky);
    std::optional<EpochShadows> shadows;
    if (s.coherent) {
      const auto start = std::chrono::steady_clock::now();
      std::vector<SatelliteView> reference;
      snapshot.viewsFrom(centre, centreFrame, reference);
      arena.execute([&] { shadows.emplace(*s.top, centre, reference, rx.ecef, s.receiversEnu); });
      r.sweep.shadowSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      r.sweep.shadowCells += shadows->cells();
    }
    arena.execute([&] { sweepEpoch(req, s, evaluator, snapshot, shadows ? &*shadows : nullptr, rx, t, r, counts); });
    done += nP;
    if (progress) {
      progress(done, nP * nT);
    }
  }
  arena.execute([&] { pictures.wait(); });
  r.sweep.rays = counts[0];
  r.sweep.certifiedClear = counts[1];
  r.sweep.firstHitBlocked = counts[2];
  r.sweep.traced = counts[3];
  r.sweep.sharedViews = s.sharedViews;
  r.sweep.maskExactSolves = counts[4];
  r.sweep.dopExact = counts[5];
  return r;
}

} // namespace gnssray
