// Prediction against observation, epoch by epoch: which satellites the model calls usable at
// the receiver, which the receiver tracked strongly, and how the counts and C/N0 compare.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/reception/mesh_rays.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/reception/wall_planes.hpp"
#include "gnssray/validation/validation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

namespace gnssray {

ValidationOptions validationPreset(std::string_view name) {
  if (name == "mask15-35dbhz") {
    ValidationOptions o;
    o.maskDeg = 15.0;
    o.thresholdDbHz = 35.0;
    return o;
  }
  throw ConfigurationError("unknown validation preset '" + std::string(name) + "' (expected mask15-35dbhz)");
}

namespace {

/// Systems compared: those asked for that the file observes at least once.
std::string observedSystems(const ObservationSet& obs, const std::string& wanted) {
  std::set<char> seen;
  for (const auto& e : obs.epochs) {
    for (const auto& s : e.satellites) {
      if (!s.signals.empty()) {
        seen.insert(s.sat.system);
      }
    }
  }
  std::string out;
  for (char c : wanted) {
    if (seen.count(c)) {
      out += c;
    }
  }
  return out;
}

std::optional<double> chosenCn0(const SatelliteObservation& s, const std::string& signal) {
  return signal.empty() ? s.strongestCn0() : s.cn0(signal);
}

} // namespace

double apparentElevationDeg(double elevationDeg) {
  if (!(elevationDeg >= -1.0)) {
    return elevationDeg;
  }
  const double h = elevationDeg;
  const double refractionArcmin = 1.02 / std::tan((h + 10.3 / (h + 5.11)) * std::numbers::pi / 180.0);
  return h + refractionArcmin / 60.0;
}

Placement placeEpochReceiver(const ObservationSet& obs, const ObservationEpoch& e, const ValidationOptions& o) {
  std::optional<Eigen::Vector3d> own;
  if (e.fix) {
    own = geodeticToEcef(*e.fix);
  } else if (o.receiverEcef) {
    own = o.receiverEcef;
  } else {
    own = obs.positionEcef;
  }
  return placeReceiver(o.placement, e.time, own);
}

std::optional<Eigen::Vector3d> receiverPosition(const ObservationSet& obs, const ObservationEpoch& e,
                                                const ValidationOptions& o) {
  return placeEpochReceiver(obs, e, o).ecef;
}

std::vector<SatelliteView> receiverViews(const ObservationEpoch& e, const Eigen::Vector3d& receiverEcef,
                                         const std::string& systems, long long* withoutDirection) {
  constexpr double kNominalRangeM = 2.0e7;
  const EnuFrame frame(ecefToGeodetic(receiverEcef));
  std::vector<SatelliteView> out;
  for (const auto& s : e.satellites) {
    if (systems.find(s.sat.system) == std::string::npos) {
      continue;
    }
    if (!s.elevationDeg || !s.azimuthDeg || std::abs(*s.elevationDeg) > 90.0) {
      if (withoutDirection) {
        ++*withoutDirection;
      }
      continue;
    }
    SatelliteView v;
    v.sat = s.sat;
    v.look.azimuthDeg = *s.azimuthDeg;
    v.look.elevationDeg = *s.elevationDeg;
    v.look.rangeM = kNominalRangeM;
    v.ecefAtT = receiverEcef + kNominalRangeM * frame.directionToEcef(enuUnitVector(*s.azimuthDeg, *s.elevationDeg));
    v.apparentEcef = v.ecefAtT;
    out.push_back(v);
  }
  return out;
}

namespace {

/// The rays of one epoch with every prediction of the scene, and each one's path class.
struct EpochPrediction {
  std::vector<SatelliteRay> rays;
  std::vector<MeshSatellite> mesh; ///< per ray when a city model or wall planes judged it
};

EpochPrediction predictEpoch(const std::vector<SatelliteView>& above, const Eigen::Vector3d& rx,
                             const SignalModel& model, const ValidationScene& scene) {
  EpochPrediction p;
  p.rays = scene.caster ? castSatelliteRays(*scene.caster, model, rx, above) : unobstructedSatelliteRays(model, above);
  if (scene.trees && model.needsTrees()) {
    for (auto& r : p.rays) {
      const Eigen::Vector3d d = r.view.apparentEcef - rx;
      r.signal = scene.trees->evaluate(model, {rx, d, d.norm()}, r.ray, r.view.look.elevationDeg);
    }
  }
  if (scene.wallPlanes) {
    p.mesh = applyReflections(p.rays, scene.wallPlanes->finder(), scene.mesh, rx, scene.integrity, model);
  } else if (scene.mesh) {
    p.mesh = applyMesh(p.rays, *scene.mesh, scene.reflections, rx, scene.integrity, model);
  } else if (model.readsPath()) {
    for (auto& r : p.rays) {
      PathContext ctx;
      ctx.verdict = r.ray[Layer::Building].voxels > 0 ? PathContext::Verdict::Nlos : PathContext::Verdict::Los;
      ctx.system = r.view.sat.system;
      r.signal = model.evaluatePath(r.ray, r.view.look.elevationDeg, ctx);
    }
  }
  return p;
}

std::string pathName(const SatelliteRay& ray, const MeshSatellite* mesh, bool reflectionsSearched) {
  if (mesh && reflectionsSearched) {
    return pathVerdictName(mesh->path.verdict);
  }
  const bool blocked = (mesh && mesh->meshBlocked) || ray.ray[Layer::Building].voxels > 0;
  return blocked ? "NLOS" : "LOS";
}

/// Counts the tracked satellites the comparison leaves out (below the horizon or the mask, not in
/// the orbits, of a system not compared).
void countLeftOut(const ObservationEpoch& e, const std::vector<SatelliteView>& views, const ValidationOptions& options,
                  ValidationResult& r) {
  for (const auto& s : e.satellites) {
    if (r.systems.find(s.sat.system) == std::string::npos) {
      ++r.skipped["system not compared (--systems, or no C/N0 of it in the file)"];
      continue;
    }
    const auto it = std::find_if(views.begin(), views.end(), [&](const SatelliteView& v) { return v.sat == s.sat; });
    if (it == views.end()) {
      if (options.directions == DirectionSource::Orbits) {
        ++r.skipped["not in the orbits"];
        r.trackedNotInOrbits += s.signals.empty() ? 0 : 1;
      }
      continue;
    }
    if (it->look.elevationDeg >= options.maskDeg) {
      continue; // compared
    }
    const bool tracked = !s.signals.empty();
    if (apparentElevationDeg(it->look.elevationDeg) < 0.0) {
      ++r.skipped["below the horizon"];
      r.trackedBelowHorizon += tracked ? 1 : 0;
    } else {
      ++r.skipped["below the mask"];
      r.trackedBelowMask += tracked ? 1 : 0;
    }
  }
}

SatelliteComparison compareSatellite(const SatelliteView& view, const SatelliteRay* ray, const MeshSatellite* mesh,
                                     const SignalModel* model, const ValidationScene& scene, const ObservationEpoch& e,
                                     const ValidationOptions& options) {
  SatelliteComparison c;
  c.sat = view.sat;
  c.elevationDeg = view.look.elevationDeg;
  c.azimuthDeg = view.look.azimuthDeg;
  if (ray) {
    c.predictedUsable = ray->signal.usable;
    c.status = ray->signal.status;
    c.attenuation = ray->signal.attenuation;
    c.predictedCn0 = ray->signal.cn0DbHz;
    c.path = pathName(*ray, mesh, scene.reflections != nullptr || scene.wallPlanes != nullptr);
    if (mesh && mesh->path.reflected) {
      c.extraPathM = mesh->path.extraPathM;
    }
    if (mesh) {
      c.edgeMarginDeg = mesh->edge.marginDeg;
      c.edgeDistanceM = mesh->edge.distanceM;
    }
    c.foliageDepthM = ray->ray[Layer::Foliage].lengthM;
    c.probability = ray->signal.probability;
  } else {
    c.predictedUsable = true;
    if (model) {
      c.predictedCn0 = model->evaluate(RayStats{}, c.elevationDeg).cn0DbHz;
    }
  }
  if (const auto* o = e.find(c.sat)) {
    c.observedCn0 = chosenCn0(*o, options.signal);
  }
  c.observedStrong = c.observedCn0 && *c.observedCn0 >= options.thresholdDbHz;
  return c;
}

/// The epoch's views: from the orbits (every satellite, for the below-horizon check) or as the
/// receiver reported them.
std::vector<SatelliteView> epochViews(const ObservationEpoch& e, const Eigen::Vector3d& rx, const Ephemeris* eph,
                                      const SkyOptions& sky, const ValidationOptions& options, ValidationResult& r) {
  if (options.directions == DirectionSource::Orbits) {
    return visibleSatellites(*eph, rx, e.time, sky);
  }
  long long withoutDirection = 0;
  auto views = receiverViews(e, rx, r.systems, &withoutDirection);
  if (withoutDirection > 0) {
    r.skipped["no direction from the receiver (elevation or azimuth missing)"] += withoutDirection;
  }
  return views;
}

void compareEpoch(const ObservationSet& obs, const ObservationEpoch& e, const Ephemeris* eph, const SignalModel* model,
                  const ValidationScene& scene, const ValidationOptions& options, const SkyOptions& sky,
                  ValidationResult& r, std::vector<double>& residuals) {
  r.satellitesReported += static_cast<long long>(e.satellites.size());
  if (e.satellites.empty()) {
    ++r.epochsWithoutSatellites; // an NMEA fix without GSV: nothing observed to compare
    return;
  }
  const Placement place = placeEpochReceiver(obs, e, options);
  if (!place.ecef) {
    ++r.epochsWithoutPosition;
    ++r.skippedEpochs[place.skipReason];
    r.skipped["in an epoch left out: " + place.skipReason] += static_cast<long long>(e.satellites.size());
    return;
  }
  const Eigen::Vector3d rx = *place.ecef;
  const auto views = epochViews(e, rx, eph, sky, options, r);
  std::vector<SatelliteView> above;
  for (const auto& v : views) {
    if (v.look.elevationDeg >= options.maskDeg) {
      above.push_back(v);
    }
  }
  const bool predicts = scene.caster || scene.mesh;
  const EpochPrediction prediction = predicts ? predictEpoch(above, rx, *model, scene) : EpochPrediction{};
  EpochComparison ec;
  ec.time = e.time;
  ec.receiverEcef = rx;
  for (std::size_t k = 0; k < above.size(); ++k) {
    const SatelliteRay* ray = predicts ? &prediction.rays[k] : nullptr;
    const MeshSatellite* mesh = k < prediction.mesh.size() ? &prediction.mesh[k] : nullptr;
    const SatelliteComparison c = compareSatellite(above[k], ray, mesh, model, scene, e, options);
    ec.predicted += c.predictedUsable ? 1 : 0;
    ec.observed += c.observedStrong ? 1 : 0;
    auto& cell = c.predictedUsable ? (c.observedStrong ? r.confusion.usableStrong : r.confusion.usableWeak)
                                   : (c.observedStrong ? r.confusion.blockedStrong : r.confusion.blockedWeak);
    ++cell;
    if (c.observedCn0 && std::isfinite(c.predictedCn0)) {
      residuals.push_back(*c.observedCn0 - c.predictedCn0);
    }
    ec.satellites.push_back(c);
  }
  r.satellitesScored += static_cast<long long>(ec.satellites.size());
  countLeftOut(e, views, options, r);
  r.epochs.push_back(std::move(ec));
}

void addToGroup(Cn0Group& g, const SatelliteComparison& c) {
  ++g.satellites;
  if (c.observedCn0) {
    const double n = static_cast<double>(g.tracked);
    g.meanCn0DbHz = g.tracked == 0 ? *c.observedCn0 : (g.meanCn0DbHz * n + *c.observedCn0) / (n + 1.0);
    ++g.tracked;
  }
}

/// The count agreement, the residuals, the classifier scores and the C/N0 of each group.
void summarize(ValidationResult& r, const std::vector<double>& residuals) {
  std::array<long long, 4> within{};
  double sumDiff = 0.0;
  std::vector<double> scores;
  std::vector<bool> strong, predicted;
  bool allCn0 = true;
  bool allProbability = true;
  for (const auto& ec : r.epochs) {
    const int d = std::abs(ec.observed - ec.predicted);
    sumDiff += ec.observed - ec.predicted;
    within[0] += d == 0;
    within[1] += d <= 1;
    within[2] += d <= 2;
    within[3] += d <= 4;
    for (const auto& c : ec.satellites) {
      allCn0 = allCn0 && std::isfinite(c.predictedCn0);
      allProbability = allProbability && std::isfinite(c.probability);
      strong.push_back(c.observedStrong);
      predicted.push_back(c.predictedUsable);
      addToGroup(c.predictedUsable ? r.predictedUsableGroup : r.predictedBlockedGroup, c);
      if (!c.path.empty()) {
        addToGroup(r.byPath[c.path], c);
      }
    }
  }
  for (const auto& ec : r.epochs) {
    for (const auto& c : ec.satellites) {
      scores.push_back(allCn0 ? c.predictedCn0 : allProbability ? c.probability : (c.predictedUsable ? 1.0 : 0.0));
    }
  }
  r.classifier = scoreClassifier(scores, strong, predicted,
                                 allCn0           ? "predicted C/N0"
                                 : allProbability ? "predicted probability"
                                                  : "predicted usable");
  const auto n = static_cast<double>(r.epochs.size());
  for (std::size_t k = 0; k < 4; ++k) {
    r.agreement[k] = static_cast<double>(within[k]) / n;
  }
  r.meanDifference = sumDiff / n;
  r.residualCount = static_cast<long long>(residuals.size());
  if (!residuals.empty()) {
    double s = 0.0;
    double s2 = 0.0;
    for (double x : residuals) {
      s += x;
      s2 += x * x;
    }
    r.residualMeanDb = s / static_cast<double>(residuals.size());
    r.residualRmsDb = std::sqrt(s2 / static_cast<double>(residuals.size()));
  }
}

} // namespace

ClassifierScore scoreClassifier(const std::vector<double>& scores, const std::vector<bool>& strong,
                                const std::vector<bool>& predicted, const std::string& scoreName) {
  ClassifierScore out;
  out.score = scoreName;
  std::vector<std::size_t> order(scores.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    order[k] = k;
    (strong[k] ? out.positives : out.negatives) += 1;
  }
  if (out.positives == 0 || out.negatives == 0) {
    return out; // one class only: no curve
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  const auto P = static_cast<double>(out.positives);
  const auto N = static_cast<double>(out.negatives);
  out.roc.emplace_back(0.0, 0.0);
  double tp = 0.0, fp = 0.0, area = 0.0;
  for (std::size_t k = 0; k < order.size();) {
    std::size_t end = k;
    // Equal scores step together (a diagonal segment: ties count 1/2).
    while (end < order.size() && scores[order[end]] == scores[order[k]]) {
      (strong[order[end]] ? tp : fp) += 1.0;
      ++end;
    }
    const auto& [x0, y0] = out.roc.back();
    const double x1 = fp / N, y1 = tp / P;
    area += (x1 - x0) * (y0 + y1) / 2.0;
    out.roc.emplace_back(x1, y1);
    k = end;
  }
  out.auc = area;
  double tpu = 0.0, tnu = 0.0;
  for (std::size_t k = 0; k < scores.size(); ++k) {
    tpu += strong[k] && predicted[k] ? 1.0 : 0.0;
    tnu += !strong[k] && !predicted[k] ? 1.0 : 0.0;
  }
  out.balancedAccuracy = (tpu / P + tnu / N) / 2.0;
  return out;
}

ValidationResult validateObservations(const ObservationSet& obs, const Ephemeris& eph, const SignalModel* model,
                                      const VoxelRaycaster* caster, const ValidationOptions& options,
                                      const MeshScene* mesh) {
  ValidationScene scene;
  scene.caster = caster;
  scene.mesh = mesh;
  return validateObservations(obs, &eph, model, scene, options);
}

ValidationResult validateObservations(const ObservationSet& obs, const Ephemeris* eph, const SignalModel* model,
                                      const ValidationScene& scene, const ValidationOptions& options) {
  if ((scene.caster || scene.mesh) && !model) {
    throw ConfigurationError("validation with a map or a city model needs a signal model");
  }
  if (scene.wallPlanes && !scene.caster) {
    throw ConfigurationError("validation with wall planes needs the map they were fitted to");
  }
  if (options.directions == DirectionSource::Orbits && !eph) {
    throw ConfigurationError("validation with the directions from the orbits needs orbits");
  }
  validateSystems(options.systems);
  validateSignalSelector(options.signal);
  ValidationResult r;
  r.source = obs.source;
  r.options = options;
  r.directions = options.directions;
  r.model = scene.caster ? model->spec() : (model ? "open-sky, " + model->spec() : "open-sky");
  if (scene.mesh) {
    r.model += "; city model " + scene.mesh->mesh().path.filename().string();
  }
  r.model += scene.reflections || scene.wallPlanes ? "; reflections" : "";
  r.model += scene.integrity ? "; integrity" : "";
  r.systems = observedSystems(obs, options.systems);
  if (r.systems.empty()) {
    throw ProcessingError(obs.source + ": no tracked satellite of the systems " + options.systems);
  }
  if (eph && options.directions == DirectionSource::Orbits && !obs.epochs.empty()) {
    requireCoverage(*eph, obs.epochs.front().time, obs.epochs.back().time);
  }
  for (const auto& [why, n] : obs.counts.skippedReports) {
    r.skipped["read: " + why] += static_cast<long long>(n);
  }
  SkyOptions sky;
  sky.elevationMaskDeg = -90.0; // every satellite: the below-horizon check needs them all
  sky.systems = r.systems;
  std::vector<double> residuals;
  for (const auto& e : obs.epochs) {
    compareEpoch(obs, e, eph, model, scene, options, sky, r, residuals);
  }
  if (r.epochs.empty()) {
    throw ProcessingError(obs.source + ": no epoch with a receiver position (give --lla, --trajectory or --route, "
                                       "or a file with a header position or fixes)");
  }
  summarize(r, residuals);
  return r;
}

namespace {
std::string num(double v, int decimals) { return std::isfinite(v) ? formatFixed(v, decimals) : std::string(); }
} // namespace

std::string formatValidationEpochsCsv(const ValidationResult& r) {
  std::ostringstream out;
  out << "time_utc,predicted,observed,difference\n";
  for (const auto& e : r.epochs) {
    out << formatIso8601Utc(e.time, 3) << "," << e.predicted << "," << e.observed << "," << (e.observed - e.predicted)
        << "\n";
  }
  return out.str();
}

std::string formatValidationSatellitesCsv(const ValidationResult& r) {
  std::ostringstream out;
  out << "time_utc,sat,el_deg,az_deg,predicted_usable,status,attenuation,predicted_cn0_dbhz,observed_cn0_dbhz,"
         "observed_strong,path,extra_path_m\n";
  for (const auto& e : r.epochs) {
    const std::string t = formatIso8601Utc(e.time, 3);
    for (const auto& s : e.satellites) {
      out << t << "," << s.sat.str() << "," << formatFixed(s.elevationDeg, 3) << "," << formatFixed(s.azimuthDeg, 3)
          << "," << (s.predictedUsable ? 1 : 0) << "," << signalStatusName(s.status) << ","
          << (std::isinf(s.attenuation) ? std::string("inf") : num(s.attenuation, 3)) << "," << num(s.predictedCn0, 3)
          << "," << (s.observedCn0 ? formatFixed(*s.observedCn0, 3) : std::string()) << ","
          << (s.observedStrong ? 1 : 0) << "," << s.path << "," << num(s.extraPathM, 3) << "\n";
    }
  }
  return out.str();
}

std::string formatValidationSummaryCsv(const ValidationResult& r) {
  std::ostringstream out;
  out << "key,value\n"
      << "source," << r.source << "\n"
      << "model," << '"' << r.model << '"' << "\n"
      << "systems," << r.systems << "\n"
      << "mask_deg," << formatFixed(r.options.maskDeg, 1) << "\n"
      << "threshold_dbhz," << formatFixed(r.options.thresholdDbHz, 1) << "\n"
      << "epochs," << r.epochs.size() << "\n"
      << "share_exact," << formatFixed(r.agreement[0], 4) << "\n"
      << "share_within_1," << formatFixed(r.agreement[1], 4) << "\n"
      << "share_within_2," << formatFixed(r.agreement[2], 4) << "\n"
      << "share_within_4," << formatFixed(r.agreement[3], 4) << "\n"
      << "mean_difference," << formatFixed(r.meanDifference, 3) << "\n"
      << "usable_strong," << r.confusion.usableStrong << "\n"
      << "usable_weak," << r.confusion.usableWeak << "\n"
      << "blocked_strong," << r.confusion.blockedStrong << "\n"
      << "blocked_weak," << r.confusion.blockedWeak << "\n"
      << "tracked_below_horizon," << r.trackedBelowHorizon << "\n"
      << "tracked_below_mask," << r.trackedBelowMask << "\n"
      << "tracked_not_in_orbits," << r.trackedNotInOrbits << "\n"
      << "epochs_without_position," << r.epochsWithoutPosition << "\n"
      << "epochs_without_satellites," << r.epochsWithoutSatellites << "\n"
      << "residual_count," << r.residualCount << "\n"
      << "residual_mean_db," << formatFixed(r.residualMeanDb, 3) << "\n"
      << "residual_rms_db," << formatFixed(r.residualRmsDb, 3) << "\n"
      << "directions," << (r.directions == DirectionSource::Orbits ? "orbits" : "receiver") << "\n"
      << "satellites_reported," << r.satellitesReported << "\n"
      << "satellites_scored," << r.satellitesScored << "\n"
      << "classifier_score," << r.classifier.score << "\n"
      << "observed_strong," << r.classifier.positives << "\n"
      << "observed_weak," << r.classifier.negatives << "\n"
      << "auc," << num(r.classifier.auc, 4) << "\n"
      << "balanced_accuracy," << num(r.classifier.balancedAccuracy, 4) << "\n";
  const auto group = [&](const std::string& name, const Cn0Group& g) {
    out << "satellites_" << name << "," << g.satellites << "\n"
        << "mean_cn0_dbhz_" << name << "," << num(g.meanCn0DbHz, 3) << "\n";
  };
  group("predicted_usable", r.predictedUsableGroup);
  group("predicted_not_usable", r.predictedBlockedGroup);
  for (const auto& [path, g] : r.byPath) {
    std::string key = path;
    std::replace(key.begin(), key.end(), '+', '_');
    std::replace(key.begin(), key.end(), '-', '_');
    group(key, g);
  }
  for (const auto& [why, n] : r.skippedEpochs) {
    out << '"' << "epochs skipped: " << why << '"' << "," << n << "\n";
  }
  for (const auto& [why, n] : r.skipped) {
    out << '"' << "satellites skipped: " << why << '"' << "," << n << "\n";
  }
  return out.str();
}

} // namespace gnssray
