// Calibration from observations: the open-sky C/N0 curve against elevation and the ITU-R P.833
// foliage constants, by nonlinear least squares (Levenberg-Marquardt) with standard errors from
// the covariance s^2 (J^T J)^-1, s^2 = RSS / (n - p).
#include "core/json.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/validation/validation.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>

namespace gnssray {

namespace {

struct LmFit {
  Eigen::VectorXd x;
  Eigen::VectorXd stdError;
  double rss = 0.0;
};

using Residuals = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

Eigen::MatrixXd jacobian(const Residuals& f, const Eigen::VectorXd& x, const Eigen::VectorXd& r0) {
  Eigen::MatrixXd j(r0.size(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xh = x;
    const double h = 1e-7 * std::max(1.0, std::abs(x[k]));
    xh[k] += h;
    j.col(k) = (f(xh) - r0) / h;
  }
  return j;
}

/// Minimises |f(x)|^2 within [lo, hi] (box bounds by clamping each step).
LmFit levenbergMarquardt(const Residuals& f, Eigen::VectorXd x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  Eigen::VectorXd r = f(x);
  double rss = r.squaredNorm();
  double lambda = 1e-3;
  for (int iter = 0; iter < 300; ++iter) {
    const Eigen::MatrixXd j = jacobian(f, x, r);
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = a.ldlt().solve(-g);
      const Eigen::VectorXd xn = (x + step).cwiseMax(lo).cwiseMin(hi);
      const Eigen::VectorXd rn = f(xn);
      const double rssN = rn.squaredNorm();
      if (rssN < rss) {
        const double gain = rss - rssN;
        x = xn;
        r = rn;
        rss = rssN;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (gain < 1e-14 * std::max(1.0, rss)) {
          iter = 1000; // converged
        }
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      break; // no step lowers the sum: a minimum (within the bounds)
    }
  }
  LmFit out;
  out.x = x;
  out.rss = rss;
  const auto n = static_cast<double>(r.size());
  const auto p = static_cast<double>(x.size());
  const Eigen::MatrixXd j = jacobian(f, x, r);
  const Eigen::MatrixXd cov = (j.transpose() * j).inverse() * (rss / std::max(n - p, 1.0));
  out.stdError = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  return out;
}

double openSkyValue(double elevationDeg, double zenith, double drop, double power) {
  const double s = std::sin(std::clamp(elevationDeg, 0.0, 90.0) * std::numbers::pi / 180.0);
  return zenith - drop * std::pow(1.0 - s, power);
}

} // namespace

OpenSkyFit fitOpenSky(const std::vector<std::pair<double, double>>& samples, char system, const std::string& signal) {
  const std::string what = std::string("open-sky fit of ") + system + " S" + signal;
  if (samples.size() < 10) {
    throw ProcessingError(what + ": " + std::to_string(samples.size()) + " samples, at least 10 needed");
  }
  double lo = 90.0;
  double hi = -90.0;
  for (const auto& [el, c] : samples) {
    lo = std::min(lo, el);
    hi = std::max(hi, el);
  }
  if (hi - lo < 20.0) {
    throw ProcessingError(what + ": elevations span " + formatFixed(hi - lo, 1) + " deg, at least 20 needed");
  }
  const Residuals f = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(samples.size()));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      r[static_cast<Eigen::Index>(k)] = openSkyValue(samples[k].first, x[0], x[1], x[2]) - samples[k].second;
    }
    return r;
  };
  const Eigen::Vector3d lower(0.0, 0.0, 0.2);
  const Eigen::Vector3d upper(100.0, 80.0, 5.0);
  LmFit fit = levenbergMarquardt(f, Eigen::Vector3d(48.0, 12.0, 1.0), lower, upper);
  const auto atBound = [](double v, double lo, double hi) { return v <= lo + 1e-6 || v >= hi - 1e-6; };
  OpenSkyFit out;
  out.system = system;
  out.signal = signal;
  if (atBound(fit.x[2], 0.2, 5.0) || !fit.stdError.allFinite()) {
    // The shape is not determined by the data: fit zenith and drop with the power fixed at 1.
    const Residuals f2 = [&](const Eigen::VectorXd& x) { return f(Eigen::Vector3d(x[0], x[1], 1.0)); };
    const LmFit two =
        levenbergMarquardt(f2, Eigen::Vector2d(48.0, 12.0), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(100.0, 80.0));
    fit.x = Eigen::Vector3d(two.x[0], two.x[1], 1.0);
    fit.stdError = Eigen::Vector3d(two.stdError[0], two.stdError[1], 0.0);
    fit.rss = two.rss;
    out.note = "power fixed at 1 (the data do not determine it)";
    if (atBound(two.x[1], 0.0, 80.0)) {
      out.note += "; drop at its bound 0 (C/N0 does not fall toward the horizon)";
      fit.stdError[1] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  out.zenith = {fit.x[0], fit.stdError[0]};
  out.drop = {fit.x[1], fit.stdError[1]};
  out.power = {fit.x[2], fit.stdError[2]};
  out.samples = samples.size();
  out.rmsDb = std::sqrt(fit.rss / static_cast<double>(samples.size()));
  return out;
}

std::vector<OpenSkyFit> fitOpenSkyCurves(const ObservationSet& obs, const Ephemeris& eph,
                                         const ValidationOptions& options, double minElevationDeg) {
  return fitOpenSkyCurves(obs, &eph, options, minElevationDeg);
}

std::vector<OpenSkyFit> fitOpenSkyCurves(const ObservationSet& obs, const Ephemeris* eph,
                                         const ValidationOptions& options, double minElevationDeg) {
  if (options.directions == DirectionSource::Orbits && !eph) {
    throw ConfigurationError("open-sky fit with the directions from the orbits needs orbits");
  }
  std::map<std::pair<char, std::string>, std::vector<std::pair<double, double>>> samples;
  SkyOptions sky;
  sky.elevationMaskDeg = minElevationDeg;
  sky.systems = options.systems;
  for (const auto& e : obs.epochs) {
    const auto rx = receiverPosition(obs, e, options);
    if (!rx) {
      continue;
    }
    const auto views = options.directions == DirectionSource::Orbits ? visibleSatellites(*eph, *rx, e.time, sky)
                                                                     : receiverViews(e, *rx, options.systems);
    for (const auto& v : views) {
      if (v.look.elevationDeg < minElevationDeg) {
        continue;
      }
      if (const auto* o = e.find(v.sat)) {
        for (const auto& s : o->signals) {
          if (signalMatches(v.sat.system, s.code, options.signal)) {
            samples[{v.sat.system, s.code}].push_back({v.look.elevationDeg, s.cn0DbHz});
          }
        }
      }
    }
  }
  std::vector<OpenSkyFit> fits;
  for (const auto& [key, pts] : samples) {
    try {
      fits.push_back(fitOpenSky(pts, key.first, key.second));
    } catch (const ProcessingError&) {
      // too few samples or too little spread for this signal: no curve rather than a bad one
    }
  }
  return fits;
}

FoliageFit fitFoliage(const std::vector<FoliageSample>& samples, const OpenSkyCn0& openSky) {
  if (samples.size() < 10) {
    throw ProcessingError("foliage fit: " + std::to_string(samples.size()) +
                          " samples through foliage, at least 10 needed");
  }
  const Residuals f = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(samples.size()));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      const double loss = x[0] * (1.0 - std::exp(-s.foliageDepthM * x[1] / x[0]));
      r[static_cast<Eigen::Index>(k)] = openSky(s.elevationDeg) - loss - s.cn0DbHz;
    }
    return r;
  };
  const LmFit fit =
      levenbergMarquardt(f, Eigen::Vector2d(20.0, 1.0), Eigen::Vector2d(0.1, 1e-4), Eigen::Vector2d(100.0, 50.0));
  FoliageFit out;
  out.maxAttenuationDb = {fit.x[0], fit.stdError[0]};
  out.gammaDbPerM = {fit.x[1], fit.stdError[1]};
  if (fit.x[0] >= 100.0 - 1e-6 || fit.x[0] <= 0.1 + 1e-6) {
    out.note = "A_m at its bound (" + formatFixed(fit.x[0], 1) +
               " dB): the data do not determine it (the losses do not level off over the depths seen)";
  }
  if (fit.x[1] >= 50.0 - 1e-6 || fit.x[1] <= 1e-4 + 1e-9) {
    out.note += std::string(out.note.empty() ? "" : "; ") + "gamma at its bound (" + formatFixed(fit.x[1], 4) +
                " dB/m): the data do not determine it";
  }
  out.samples = samples.size();
  out.rmsDb = std::sqrt(fit.rss / static_cast<double>(samples.size()));
  return out;
}

std::vector<FoliageSample> foliageSamples(const ObservationSet& obs, const Ephemeris& eph, const VoxelRaycaster& caster,
                                          const ValidationOptions& options, char system, const std::string& signal) {
  std::vector<FoliageSample> out;
  SkyOptions sky;
  sky.elevationMaskDeg = options.maskDeg;
  sky.systems = std::string(1, system);
  const VoxelSumModel model; // any model: castSatelliteRays keeps full ray statistics
  for (const auto& e : obs.epochs) {
    const auto rx = receiverPosition(obs, e, options);
    if (!rx) {
      continue;
    }
    const auto views = visibleSatellites(eph, *rx, e.time, sky);
    for (const auto& ray : castSatelliteRays(caster, model, *rx, views)) {
      const auto* o = e.find(ray.view.sat);
      const auto cn0 = o ? o->cn0(signal) : std::nullopt;
      if (cn0 && ray.ray[Layer::Building].voxels == 0 && ray.ray[Layer::Foliage].lengthM > 0.0) {
        out.push_back({ray.view.look.elevationDeg, ray.ray[Layer::Foliage].lengthM, *cn0});
      }
    }
  }
  return out;
}

VoxelSumFit fitVoxelSum(const std::vector<std::pair<double, bool>>& samples, double usableBelow) {
  if (samples.size() < 20) {
    throw ProcessingError("voxel-sum fit: " + std::to_string(samples.size()) + " samples, at least 20 needed");
  }
  double strongMax = -1.0;
  double weakMin = 1e300;
  for (const auto& [n, strong] : samples) {
    if (strong) {
      strongMax = std::max(strongMax, n);
    } else {
      weakMin = std::min(weakMin, n);
    }
  }
  if (!(strongMax > weakMin)) {
    throw ProcessingError("voxel-sum fit: strong and weak signals are separated by the foliage voxel count (no "
                          "overlap), so the 50 % point is not determined");
  }
  Eigen::Vector2d beta(0.0, 0.0);
  Eigen::Matrix2d info = Eigen::Matrix2d::Identity();
  for (int iter = 0; iter < 100; ++iter) {
    Eigen::Vector2d grad = Eigen::Vector2d::Zero();
    info.setZero();
    for (const auto& [n, strong] : samples) {
      const Eigen::Vector2d x(1.0, n);
      const double p = 1.0 / (1.0 + std::exp(-beta.dot(x)));
      grad += (static_cast<double>(strong) - p) * x;
      info += p * (1.0 - p) * x * x.transpose();
    }
    const Eigen::Vector2d step = info.ldlt().solve(grad);
    beta += step;
    if (step.norm() < 1e-10 * (1.0 + beta.norm())) {
      break;
    }
  }
  const Eigen::Matrix2d cov = info.inverse();
  VoxelSumFit out;
  out.usableBelow = usableBelow;
  out.samples = samples.size();
  const double a = beta[0];
  const double b = beta[1];
  out.slope = {b, std::sqrt(cov(1, 1))};
  const double n50 = -a / b;
  // Delta method: gradient of -a/b is (-1/b, a/b^2).
  const Eigen::Vector2d g(-1.0 / b, a / (b * b));
  const double seN = std::sqrt(g.dot(cov * g));
  out.n50 = {n50, seN};
  out.alphaFoliage = {usableBelow / n50, usableBelow * seN / (n50 * n50)};
  return out;
}

std::vector<std::pair<double, bool>> voxelSumSamples(const ObservationSet& obs, const Ephemeris& eph,
                                                     const VoxelRaycaster& caster, const ValidationOptions& options) {
  const VoxelSumModel model;
  std::vector<std::pair<double, bool>> out;
  const auto r = validateObservations(obs, eph, &model, &caster, options);
  SkyOptions sky;
  sky.elevationMaskDeg = options.maskDeg;
  sky.systems = r.systems;
  for (const auto& e : r.epochs) {
    const auto all = visibleSatellites(eph, e.receiverEcef, e.time, sky);
    for (const auto& ray : castSatelliteRays(caster, model, e.receiverEcef, all)) {
      if (ray.ray[Layer::Building].voxels != 0) {
        continue;
      }
      const auto it = std::find_if(e.satellites.begin(), e.satellites.end(),
                                   [&](const SatelliteComparison& c) { return c.sat == ray.view.sat; });
      if (it != e.satellites.end()) {
        out.push_back({static_cast<double>(ray.ray[Layer::Foliage].voxels), it->observedStrong});
      }
    }
  }
  return out;
}

namespace {

/// A parameter of the path-class fit: its spec key, where it lives and its bounds.
struct FreeParameter {
  std::string key;
  double* value;
  double lo, hi;
};

std::vector<FreeParameter> pathClassParameters(PathClassParams& p, double& zenith, double& drop, double& power,
                                               const std::map<std::string, std::size_t>& byPath,
                                               const std::map<char, std::size_t>& bySystem,
                                               std::vector<std::string>& fixed) {
  std::vector<FreeParameter> free = {
      {"cn0-zenith", &zenith, 0.0, 100.0}, {"cn0-drop", &drop, 0.0, 80.0}, {"cn0-power", &power, 0.2, 5.0}};
  char reference = 0;
  std::size_t most = 0;
  for (const auto& [system, n] : bySystem) {
    if (n > most) {
      most = n;
      reference = system;
    }
  }
  for (const auto& [system, n] : bySystem) {
    p.systemOffsetDb[system] = system == reference ? 0.0 : p.systemOffsetDb[system];
    if (system != reference && n >= 10) {
      free.push_back({std::string("offset-") + system, &p.systemOffsetDb[system], -30.0, 30.0});
    }
  }
  const auto count = [&](const char* path) {
    const auto it = byPath.find(path);
    return it == byPath.end() ? std::size_t{0} : it->second;
  };
  const auto maybe = [&](const char* path, FreeParameter f) {
    (count(path) >= 10 ? free.push_back(f) : fixed.push_back(f.key));
  };
  maybe("LOS+multipath", {"multipath", &p.multipathLossDb, 0.0, 60.0});
  maybe("NLOS-reflected", {"reflected", &p.reflectedLossDb, 0.0, 60.0});
  maybe("NLOS-reflected", {"reflected-per-m", &p.reflectedLossPerM, 0.0, 2.0});
  maybe("NLOS", {"nlos", &p.nlosLossDb, 0.0, 60.0});
  maybe("NLOS", {"diffraction", &p.diffractionScale, 0.0, 10.0});
  return free;
}

struct PathSample {
  double elevationDeg;
  PathContext path;
  RayStats ray;
  double cn0;
};

} // namespace

PathClassFit fitPathClass(const ValidationResult& run, const PathClassParams& start) {
  std::vector<PathSample> samples;
  PathClassFit out;
  std::map<char, std::size_t> bySystem;
  for (const auto& e : run.epochs) {
    for (const auto& c : e.satellites) {
      if (!c.observedCn0 || c.path.empty()) {
        continue;
      }
      PathSample s{c.elevationDeg, {}, {}, *c.observedCn0};
      s.path.verdict = c.path == "LOS"              ? PathContext::Verdict::Los
                       : c.path == "LOS+multipath"  ? PathContext::Verdict::LosMultipath
                       : c.path == "NLOS-reflected" ? PathContext::Verdict::NlosReflected
                                                    : PathContext::Verdict::Nlos;
      s.path.extraPathM = c.extraPathM;
      s.path.edgeMarginDeg = c.edgeMarginDeg;
      s.path.edgeDistanceM = c.edgeDistanceM;
      s.path.system = c.sat.system;
      s.ray[Layer::Foliage].lengthM = c.foliageDepthM;
      samples.push_back(s);
      ++out.samplesByPath[c.path];
      ++bySystem[c.sat.system];
    }
  }
  if (samples.size() < 30) {
    throw ProcessingError("path-class fit: " + std::to_string(samples.size()) +
                          " tracked satellites with a path class, at least 30 needed");
  }
  PathClassParams p = start;
  double zenith = p.openSky.zenithDbHz(), drop = p.openSky.dropDb(), power = p.openSky.power();
  const auto free = pathClassParameters(p, zenith, drop, power, out.samplesByPath, bySystem, out.fixed);
  const auto n = static_cast<Eigen::Index>(free.size());
  const auto apply = [&](const Eigen::VectorXd& x) {
    for (Eigen::Index k = 0; k < n; ++k) {
      *free[static_cast<std::size_t>(k)].value = x[k];
    }
    p.openSky = OpenSkyCn0::curve(zenith, drop, power);
    return PathClassModel(p);
  };
  const Residuals f = [&](const Eigen::VectorXd& x) {
    const PathClassModel model = apply(x);
    Eigen::VectorXd r(static_cast<Eigen::Index>(samples.size()));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      r[static_cast<Eigen::Index>(k)] = model.evaluatePath(s.ray, s.elevationDeg, s.path).cn0DbHz - s.cn0;
    }
    return r;
  };
  Eigen::VectorXd x0(n), lo(n), hi(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& fp = free[static_cast<std::size_t>(k)];
    x0[k] = std::clamp(*fp.value, fp.lo, fp.hi);
    lo[k] = fp.lo;
    hi[k] = fp.hi;
  }
  LmFit fit = levenbergMarquardt(f, x0, lo, hi);
  // A parameter that ends at a bound leaves J^T J singular (its column vanishes there): the
  // covariance is that of the others, the bound ones listed as fixed.
  // So does one no residual depends on at the fit (a reflection loss above the deep-shadow cap).
  const Eigen::VectorXd r = f(fit.x);
  const Eigen::MatrixXd j = jacobian(f, fit.x, r);
  std::vector<Eigen::Index> inside;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::string& key = free[static_cast<std::size_t>(k)].key;
    if (fit.x[k] <= lo[k] + 1e-6 || fit.x[k] >= hi[k] - 1e-6) {
      out.fixed.push_back(key + " (at its bound)");
    } else if (j.col(k).norm() < 1e-9) {
      out.fixed.push_back(key + " (no prediction depends on it)");
    } else {
      inside.push_back(k);
    }
  }
  Eigen::MatrixXd ji(j.rows(), static_cast<Eigen::Index>(inside.size()));
  for (std::size_t c = 0; c < inside.size(); ++c) {
    ji.col(static_cast<Eigen::Index>(c)) = j.col(inside[c]);
  }
  const double dof = std::max(static_cast<double>(r.size()) - static_cast<double>(inside.size()), 1.0);
  const Eigen::MatrixXd cov = (ji.transpose() * ji).inverse() * (fit.rss / dof);
  fit.stdError.setConstant(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t c = 0; c < inside.size(); ++c) {
    fit.stdError[inside[c]] = std::sqrt(std::max(cov(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)), 0.0));
  }
  out.params = apply(fit.x).params();
  for (Eigen::Index k = 0; k < n; ++k) {
    out.estimates[free[static_cast<std::size_t>(k)].key] = {fit.x[k], fit.stdError[k]};
  }
  out.samples = samples.size();
  out.rmsDb = std::sqrt(fit.rss / static_cast<double>(samples.size()));
  out.spec = PathClassModel(out.params).spec();
  return out;
}

std::string formatCalibrationJson(const std::vector<OpenSkyFit>& openSky, const std::optional<FoliageFit>& foliage,
                                  const std::string& source, double thresholdDbHz,
                                  const std::optional<VoxelSumFit>& voxelSum,
                                  const std::optional<PathClassFit>& pathClass) {
  const auto est = [](const Estimate& e, int decimals) {
    Json j = Json::object();
    j["value"] = jsonRounded(e.value, decimals);
    j["std_error"] = jsonRounded(e.stdError, decimals);
    return j;
  };
  Json doc = Json::object();
  doc["source"] = source;
  doc["open_sky_form"] = "cn0(el) = zenith - drop * (1 - sin el)^power  [dB-Hz]";
  Json curves = Json::array();
  for (const auto& f : openSky) {
    Json c = Json::object();
    c["system"] = std::string(1, f.system);
    c["signal"] = "S" + f.signal;
    c["zenith_dbhz"] = est(f.zenith, 3);
    c["drop_db"] = est(f.drop, 3);
    c["power"] = est(f.power, 4);
    c["samples"] = f.samples;
    c["rms_db"] = jsonRounded(f.rmsDb, 3);
    if (!f.note.empty()) {
      c["note"] = f.note;
    }
    curves.push_back(c);
  }
  doc["open_sky"] = curves;
  std::string spec = "itu-p833:";
  if (foliage) {
    Json j = Json::object();
    j["am_db"] = est(foliage->maxAttenuationDb, 4);
    j["gamma_db_per_m"] = est(foliage->gammaDbPerM, 4);
    j["samples"] = foliage->samples;
    j["rms_db"] = jsonRounded(foliage->rmsDb, 3);
    if (!foliage->note.empty()) {
      j["note"] = foliage->note;
    }
    doc["itu_p833"] = j;
    spec += "am=" + formatFixed(foliage->maxAttenuationDb.value, 4) +
            ",gamma=" + formatFixed(foliage->gammaDbPerM.value, 4) + ",";
  }
  spec += "threshold=" + formatFixed(thresholdDbHz, 1);
  if (!openSky.empty()) {
    // The curve of the spec: GPS on band 1 when fitted, else the first.
    const auto gps = std::find_if(openSky.begin(), openSky.end(),
                                  [](const OpenSkyFit& f) { return f.system == 'G' && f.signal.starts_with("1"); });
    const OpenSkyFit& c = gps != openSky.end() ? *gps : openSky.front();
    spec += ",cn0-zenith=" + formatFixed(c.zenith.value, 3) + ",cn0-drop=" + formatFixed(c.drop.value, 3) +
            ",cn0-power=" + formatFixed(c.power.value, 4);
    doc["model_spec_curve"] = std::string(1, c.system) + " S" + c.signal;
  }
  doc["model_spec"] = spec;
  if (voxelSum) {
    Json v = Json::object();
    v["n50_foliage_voxels"] = est(voxelSum->n50, 3);
    v["slope_per_voxel"] = est(voxelSum->slope, 4);
    v["alpha_foliage"] = est(voxelSum->alphaFoliage, 5);
    v["usable_below"] = jsonRounded(voxelSum->usableBelow, 3);
    v["samples"] = voxelSum->samples;
    doc["voxel_sum"] = v;
    doc["voxel_sum_spec"] = "voxel-sum:af=" + formatFixed(voxelSum->alphaFoliage.value, 5) +
                            ",usable=" + formatFixed(voxelSum->usableBelow, 3);
  }
  if (pathClass) {
    Json j = Json::object();
    j["form"] = "cn0 = zenith - drop * (1 - sin el)^power + offset(system) - loss(path)  [dB-Hz]";
    Json e = Json::object();
    for (const auto& [key, v] : pathClass->estimates) {
      e[key] = est(v, 4);
    }
    j["estimates"] = e;
    j["fixed"] = pathClass->fixed;
    Json byPath = Json::object();
    for (const auto& [path, n] : pathClass->samplesByPath) {
      byPath[path] = n;
    }
    j["samples_by_path"] = byPath;
    j["samples"] = pathClass->samples;
    j["rms_db"] = jsonRounded(pathClass->rmsDb, 3);
    doc["path_class"] = j;
    doc["itu_p833_spec"] = doc["model_spec"];
    doc["model_spec"] = pathClass->spec;
  }
  return jsonText(doc, 2);
}

} // namespace gnssray
