#include "gnssray/forecast/forecast.hpp"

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

ProbabilisticEstimate distributionOf(const ProbabilisticModel& model, const TreeCrossings* trees,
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

} // namespace

ForecastResult runForecast(const ForecastRequest& req, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const ProgressFn& progress) {
  if (req.plan.waypoints.empty() || req.altitudesM.empty() || req.times.empty()) {
    throw ConfigurationError("a forecast needs at least one waypoint, one altitude and one time");
  }
  validateSystems(req.sky.systems);
  // Orbit coverage first: the whole window, with the signal travel time before the first epoch.
  requireCoverage(eph, req.times.front() - (req.sky.lightTime ? 0.2 : 0.0), req.times.back());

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

  const std::size_t nW = req.plan.waypoints.size(), nA = req.altitudesM.size(), nT = req.times.size();
  const std::size_t nP = nW * nA;
  r.heightsM.resize(nP);
  std::vector<Eigen::Vector3d> receivers(nP);
  std::vector<EnuFrame> frames(nP);
  for (std::size_t w = 0; w < nW; ++w) {
    const auto& wp = req.plan.waypoints[w];
    for (std::size_t a = 0; a < nA; ++a) {
      const std::size_t p = r.pointIndex(w, a);
      r.heightsM[p] = resolveHeight(wp, req.altitudesM[a], req.altitudeMode, map);
      frames[p] = EnuFrame({wp.latDeg, wp.lonDeg, r.heightsM[p]});
      receivers[p] = frames[p].originEcef();
    }
  }
  // A part of a split sweep (stream.cpp, gnssray.dask) is given the whole sweep's reference.
  const Eigen::Vector3d centre = req.skyReferenceEcef
                                     ? *req.skyReferenceEcef
                                     : forecastSkyReference(req.plan, req.altitudesM, req.altitudeMode, map);

  const VoxelMap openSky;
  const VoxelRaycaster caster(map ? *map : openSky);
  const int threads = req.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(req.threads);
  tbb::task_arena arena(threads);
  if (map) {
    r.mapDescription = std::to_string(map->voxelCount(Layer::Building)) + " building and " +
                       std::to_string(map->voxelCount(Layer::Foliage)) + " foliage voxels of " +
                       formatFixed(map->frame.voxelSizeM, 2) + " m";
    r.footprintLatLon = mapFootprint(*map);
    if (req.mapPicture) {
      arena.execute([&] {
        r.mapImage = renderMapImage(rasterizeMap(*map, req.mapImage));
        r.mapCloud = decimateMap(*map, req.mapCloud);
      });
    }
  } else {
    r.mapDescription = "no map (open sky)";
  }

  r.estimates.resize(nP * nT);
  // Translucent trees: each satellite's survival probability (prod P_L over the trees of the
  // map's tree_id channel, or the itu source), then the DOP distribution of the estimate. Up to
  // 16 uncertain satellites exactly (65,536 events), beyond that 4,000 Monte Carlo draws.
  const auto* prob = dynamic_cast<const ProbabilisticModel*>(&model);
  std::optional<TreeCrossings> trees;
  if (prob && map && prob->params().source == SurvivalSource::Trees) {
    trees.emplace(*map, caster);
  }
  std::optional<ReflectionFinder> finder;
  if (req.mesh) {
    r.mapDescription += "; city model " + req.mesh->mesh().path.filename().string() + " (" +
                        std::to_string(req.mesh->mesh().triangles.size()) + " triangles" +
                        (req.integrity ? ", integrity: reflected satellites excluded)" : ")");
    if (req.integrity && !req.reflections) {
      finder.emplace(*req.mesh);
    }
  }
  if (req.reflections) {
    r.mapDescription += "; reflections off " + std::to_string(req.reflections->facetMesh().facets.size()) +
                        (req.reflections->facetMesh().format == kWallPlaneFormat ? " voxel wall planes" : " facets") +
                        (req.integrity ? " (integrity: reflected satellites excluded)" : "");
  }
  const ReflectionFinder* reflector =
      req.reflections && req.integrity ? req.reflections : (finder ? &*finder : nullptr);
  DopDistributionOptions distOpts;
  distOpts.dop = req.dop;
  distOpts.minUsable = req.availability.minUsable;
  distOpts.hdopMax = req.availability.hdopMax;
  distOpts.maxExact = 16;
  distOpts.samples = 4000;
  if (prob) {
    r.probabilistic.resize(nP * nT);
  }
  const bool keepSkies = nP * nT <= req.keepSkiesUpTo;
  if (keepSkies) {
    r.skies.resize(nP * nT);
  }
  // The coherent sweep (coherent_sweep.hpp): for grid plans, the shadow of each satellite
  // certifies most rays clear without tracing them; the rest are traced as predictSignals does.
  const bool coherent = req.sweep != SweepMethod::PerRay &&
                        coherentSweepApplies(model, req.mesh != nullptr || reflector != nullptr, map) &&
                        (req.sweep == SweepMethod::Coherent || req.plan.gridColumns > 0);
  const EnuFrame centreFrame(ecefToGeodetic(centre));
  std::optional<TopMap> top;
  std::vector<Eigen::Vector3d> receiversEnu;
  if (coherent) {
    const double cell = req.shadowCellM > 0 ? req.shadowCellM : std::max(map->frame.voxelSizeM, 1.0);
    top.emplace(caster, centreFrame, cell);
    receiversEnu.reserve(nP);
    for (const auto& rx : receivers) {
      receiversEnu.push_back(centreFrame.toEnu(rx));
    }
  }
  r.sweep.coherent = coherent;
  // Open sky (no map) with a deterministic model: every ray crosses nothing, so each satellite
  // gets the model's verdict on an empty RayStats, as predictSignals' traversal of the empty
  // map gives it, without the traversal nor predictSignals' second frame and look angles per
  // receiver (voxel-sum and binary ignore the elevation; the others get predictSignals' own).
  const bool openSkyDirect = !coherent && !map && coherentSweepApplies(model, req.mesh || reflector, &openSky);
  const Eigen::Vector3d noEnu = Eigen::Vector3d::Zero(); // (read only with shadows)
  const CoherentEvaluator evaluator(caster, model, !keepSkies, openSkyDirect);
  // Each system letter's slot in kKnownSystems (kKnownSystems.size() for others).
  std::array<std::uint8_t, 256> slotOf;
  slotOf.fill(static_cast<std::uint8_t>(kKnownSystems.size()));
  for (std::size_t k = 0; k < kKnownSystems.size(); ++k) {
    slotOf[static_cast<unsigned char>(kKnownSystems[k])] = static_cast<std::uint8_t>(k);
  }
  std::atomic<std::uint64_t> nRays{0}, nClear{0}, nFirstHit{0}, nTraced{0};
  const std::size_t slotG = kKnownSystems.size();
  std::uint64_t done = 0;
  for (std::size_t t = 0; t < nT; ++t) {
    const SkySnapshot snapshot(eph, req.times[t], centre, req.sky);
    std::optional<EpochShadows> shadows;
    if (coherent) {
      const auto start = std::chrono::steady_clock::now();
      std::vector<SatelliteView> reference;
      snapshot.viewsFrom(centre, centreFrame, reference);
      arena.execute([&] { shadows.emplace(*top, centre, reference, receivers, receiversEnu); });
      r.sweep.shadowSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      r.sweep.shadowCells += shadows->cells();
    }
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nP, 16), [&](const tbb::blocked_range<std::size_t>& range) {
        std::vector<SatelliteView> views;
        std::vector<Eigen::Vector3d> targets;
        std::vector<LineOfSight> usable;
        std::vector<SatelliteSignal> signals;
        SweepCounters counters;
        for (std::size_t p = range.begin(); p != range.end(); ++p) {
          snapshot.viewsFrom(receivers[p], frames[p], views);
          if (coherent) {
            evaluator.signals(&*shadows, receivers[p], receiversEnu[p], views, signals, counters);
          } else if (openSkyDirect) {
            evaluator.signals(nullptr, receivers[p], noEnu, views, signals, counters);
          } else {
            targets.clear();
            for (const auto& v : views) {
              targets.push_back(v.apparentEcef);
            }
            signals = predictSignals(caster, model, receivers[p], targets);
            counters.rays += views.size();
          }
          if (req.mesh || reflector) {
            applyMeshToSignals(req.mesh, reflector, receivers[p], targets, signals);
          }
          Estimate e;
          e.aboveMask = static_cast<std::uint16_t>(views.size());
          usable.clear();
          std::vector<SatOutcome>* sky = keepSkies ? &r.skies[p * nT + t] : nullptr;
          for (std::size_t n = 0; n < views.size(); ++n) {
            const auto& s = signals[n].signal;
            const std::size_t slot = slotOf[static_cast<unsigned char>(views[n].sat.system)];
            if (slot < slotG) {
              ++e.aboveMaskBySystem[slot];
            }
            switch (s.status) {
            case SignalStatus::Clear: ++e.clear; break;
            case SignalStatus::Attenuated: ++e.attenuated; break;
            case SignalStatus::Blocked: ++e.blocked; break;
            }
            if (s.usable) {
              ++e.usable;
              usable.push_back({views[n].sat.system, views[n].look.azimuthDeg, views[n].look.elevationDeg});
            }
            if (sky) {
              sky->push_back({views[n].sat, static_cast<float>(views[n].look.azimuthDeg),
                              static_cast<float>(views[n].look.elevationDeg), static_cast<std::uint8_t>(s.status),
                              s.usable, static_cast<float>(s.attenuation)});
            }
          }
          if (prob) {
            r.probabilistic[p * nT + t] =
                distributionOf(*prob, trees ? &*trees : nullptr, receivers[p], views, signals, distOpts);
          }
          const Dop d = computeDop(usable, req.dop);
          e.gdop = static_cast<float>(d.gdop);
          e.pdop = static_cast<float>(d.pdop);
          e.hdop = static_cast<float>(d.hdop);
          e.vdop = static_cast<float>(d.vdop);
          e.cls = req.thresholds.classify(e.usable);
          r.estimates[p * nT + t] = e;
        }
        nRays += counters.rays;
        nClear += counters.certifiedClear;
        nFirstHit += counters.firstHitBlocked;
        nTraced += counters.traced;
      });
    });
    done += nP;
    if (progress) {
      progress(done, nP * nT);
    }
  }
  r.sweep.rays = nRays;
  r.sweep.certifiedClear = nClear;
  r.sweep.firstHitBlocked = nFirstHit;
  r.sweep.traced = nTraced;
  return r;
}

} // namespace gnssray
