// Prediction against observation, epoch by epoch: which satellites the model calls usable at
// the receiver, which the receiver tracked strongly, and how the counts and C/N0 compare.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/reception/mesh_rays.hpp"
#include "gnssray/reception/sky_rays.hpp"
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

std::optional<Eigen::Vector3d> receiverPosition(const ObservationSet& obs, const ObservationEpoch& e,
                                                const ValidationOptions& o) {
  if (e.fix) {
    return geodeticToEcef(*e.fix);
  }
  if (o.receiverEcef) {
    return o.receiverEcef;
  }
  return obs.positionEcef;
}

ValidationResult validateObservations(const ObservationSet& obs, const Ephemeris& eph, const SignalModel* model,
                                      const VoxelRaycaster* caster, const ValidationOptions& options,
                                      const MeshScene* mesh) {
  if ((caster || mesh) && !model) {
    throw ConfigurationError("validation with a map or a city model needs a signal model");
  }
  validateSystems(options.systems);
  ValidationResult r;
  r.source = obs.source;
  r.options = options;
  r.model = caster ? model->spec() : (model ? "open-sky, " + model->spec() : "open-sky");
  if (mesh) {
    r.model += "; city model " + mesh->mesh().path.filename().string();
  }
  r.systems = observedSystems(obs, options.systems);
  if (r.systems.empty()) {
    throw ProcessingError(obs.source + ": no tracked satellite of the systems " + options.systems);
  }
  if (!obs.epochs.empty()) {
    requireCoverage(eph, obs.epochs.front().time, obs.epochs.back().time);
  }
  SkyOptions sky;
  sky.elevationMaskDeg = -90.0; // every satellite: the below-horizon check needs them all
  sky.systems = r.systems;
  std::vector<double> residuals;
  for (const auto& e : obs.epochs) {
    if (e.satellites.empty()) {
      ++r.epochsWithoutSatellites; // an NMEA fix without GSV: nothing observed to compare
      continue;
    }
    const auto rx = receiverPosition(obs, e, options);
    if (!rx) {
      ++r.epochsWithoutPosition;
      continue;
    }
    const auto views = visibleSatellites(eph, *rx, e.time, sky);
    std::vector<SatelliteView> above;
    for (const auto& v : views) {
      if (v.look.elevationDeg >= options.maskDeg) {
        above.push_back(v);
      }
    }
    std::vector<SatelliteRay> rays;
    if (caster) {
      rays = castSatelliteRays(*caster, *model, *rx, above);
    } else if (mesh) {
      rays = unobstructedSatelliteRays(*model, above);
    }
    if (mesh) {
      applyMesh(rays, *mesh, nullptr, *rx, false, *model);
    }
    EpochComparison ec;
    ec.time = e.time;
    ec.receiverEcef = *rx;
    for (std::size_t k = 0; k < above.size(); ++k) {
      SatelliteComparison c;
      c.sat = above[k].sat;
      c.elevationDeg = above[k].look.elevationDeg;
      c.azimuthDeg = above[k].look.azimuthDeg;
      if (caster || mesh) {
        c.predictedUsable = rays[k].signal.usable;
        c.status = rays[k].signal.status;
        c.attenuation = rays[k].signal.attenuation;
        c.predictedCn0 = rays[k].signal.cn0DbHz;
      } else {
        c.predictedUsable = true;
        if (model) {
          const auto res = model->evaluate(RayStats{}, c.elevationDeg);
          c.predictedCn0 = res.cn0DbHz;
        }
      }
      if (const auto* o = e.find(c.sat)) {
        c.observedCn0 = chosenCn0(*o, options.signal);
      }
      c.observedStrong = c.observedCn0 && *c.observedCn0 >= options.thresholdDbHz;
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
    for (const auto& s : e.satellites) {
      if (s.signals.empty() || r.systems.find(s.sat.system) == std::string::npos) {
        continue;
      }
      const auto it = std::find_if(views.begin(), views.end(), [&](const SatelliteView& v) { return v.sat == s.sat; });
      if (it == views.end()) {
        ++r.trackedNotInOrbits;
      } else if (apparentElevationDeg(it->look.elevationDeg) < 0.0) {
        ++r.trackedBelowHorizon;
      } else if (it->look.elevationDeg < options.maskDeg) {
        ++r.trackedBelowMask;
      }
    }
    r.epochs.push_back(std::move(ec));
  }
  if (r.epochs.empty()) {
    throw ProcessingError(obs.source +
                          ": no epoch with a receiver position (give --lla, or a file with a header position or GGA)");
  }
  std::array<long long, 4> within{};
  double sumDiff = 0.0;
  for (const auto& ec : r.epochs) {
    const int d = std::abs(ec.observed - ec.predicted);
    sumDiff += ec.observed - ec.predicted;
    within[0] += d == 0;
    within[1] += d <= 1;
    within[2] += d <= 2;
    within[3] += d <= 4;
  }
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
         "observed_strong\n";
  for (const auto& e : r.epochs) {
    const std::string t = formatIso8601Utc(e.time, 3);
    for (const auto& s : e.satellites) {
      out << t << "," << s.sat.str() << "," << formatFixed(s.elevationDeg, 3) << "," << formatFixed(s.azimuthDeg, 3)
          << "," << (s.predictedUsable ? 1 : 0) << "," << signalStatusName(s.status) << ","
          << (std::isinf(s.attenuation) ? std::string("inf") : num(s.attenuation, 3)) << "," << num(s.predictedCn0, 3)
          << "," << (s.observedCn0 ? formatFixed(*s.observedCn0, 3) : std::string()) << ","
          << (s.observedStrong ? 1 : 0) << "\n";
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
      << "residual_rms_db," << formatFixed(r.residualRmsDb, 3) << "\n";
  return out.str();
}

} // namespace gnssray
