#include "gnssray/reception/probabilistic_model.hpp"

#include "gnssray/core/error.hpp"

#include "reception/model_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gnssray {

namespace {

bool unitInterval(double v) { return v >= 0.0 && v <= 1.0; }

} // namespace

double standardNormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

ProbabilisticModel::ProbabilisticModel(const ProbabilisticParams& p) : m_p(p), m_itu(p.itu) {
  if (!unitInterval(p.pThin) || !unitInterval(p.pDense) || !unitInterval(p.ratio)) {
    throw ConfigurationError("signal model probabilistic: p_thin, p_dense and ratio must lie in [0, 1] (got " +
                             specNumber(p.pThin) + ", " + specNumber(p.pDense) + ", " + specNumber(p.ratio) + ")");
  }
  if (!(p.sigmaDb > 0.0) || !std::isfinite(p.sigmaDb)) {
    throw ConfigurationError("signal model probabilistic: sigma must be a finite number > 0 dB");
  }
}

std::string_view ProbabilisticModel::attenuationUnit() const {
  return m_p.source == SurvivalSource::Itu ? "dB" : "P-lost";
}

std::string ProbabilisticModel::spec() const {
  if (m_p.source == SurvivalSource::Trees) {
    return "probabilistic:p_thin=" + specNumber(m_p.pThin) + ",p_dense=" + specNumber(m_p.pDense) +
           ",ratio=" + specNumber(m_p.ratio);
  }
  // The itu-p833 model's own spec after its name carries A_m, gamma, threshold and the C/N0 curve.
  const std::string itu = m_itu.spec();
  return "probabilistic:source=itu,sigma=" + specNumber(m_p.sigmaDb) + "," + itu.substr(itu.find(':') + 1);
}

double ProbabilisticModel::treeProbability(double canopyRatio) const {
  return canopyRatio <= m_p.ratio ? m_p.pThin : m_p.pDense;
}

double ProbabilisticModel::ituProbability(double foliageDepthM, double elevationDeg) const {
  const double margin = m_p.itu.openSky(elevationDeg) - m_itu.foliageLossDb(foliageDepthM) - m_p.itu.thresholdDbHz;
  return standardNormalCdf(margin / m_p.sigmaDb);
}

SignalResult ProbabilisticModel::evaluate(const RayStats& ray, double elevationDeg) const {
  return evaluateTrees(ray, elevationDeg, {});
}

SignalResult ProbabilisticModel::evaluateTrees(const RayStats& ray, double elevationDeg,
                                               std::span<const double> treeProbabilities) const {
  SignalResult r;
  const bool itu = m_p.source == SurvivalSource::Itu;
  // Lost behind a building, or below the horizon (behind the ground: the terrain is not a
  // raycast layer, so the horizon stands for it).
  if (ray[Layer::Building].voxels > 0 || elevationDeg < 0.0) {
    r.status = SignalStatus::Blocked;
    r.probability = 0.0;
    r.attenuation = itu ? std::numeric_limits<double>::infinity() : 1.0;
    r.usable = false;
    return r;
  }
  const double depth = ray[Layer::Foliage].lengthM;
  if (ray[Layer::Foliage].voxels == 0) {
    r.status = SignalStatus::Clear;
    r.probability = 1.0; // behind nothing: kept, whatever the C/N0 margin
  } else {
    r.status = SignalStatus::Attenuated;
    if (itu) {
      r.probability = ituProbability(depth, elevationDeg);
    } else if (treeProbabilities.empty()) {
      r.probability = m_p.pDense;
    } else {
      double p = 1.0;
      for (const double t : treeProbabilities) {
        p *= t;
      }
      r.probability = p;
    }
  }
  if (itu) {
    r.attenuation = m_itu.foliageLossDb(depth);
    r.cn0DbHz = m_p.itu.openSky(elevationDeg) - r.attenuation;
  } else {
    r.attenuation = 1.0 - r.probability;
  }
  r.usable = r.probability >= 0.5;
  return r;
}

SignalResult ProbabilisticModel::evaluateCrossedTrees(const RayStats& ray, double elevationDeg,
                                                      std::span<const double> canopyRatios) const {
  std::vector<double> p;
  p.reserve(canopyRatios.size());
  for (const double r : canopyRatios) {
    p.push_back(treeProbability(r));
  }
  return evaluateTrees(ray, elevationDeg, p);
}

SignalModelKind probabilisticKind() {
  return {"probabilistic",
          "buildings block; foliage keeps a satellite with a probability (translucent trees, Lohani and Kumar)",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const auto itu = ituKeys();
            auto keys = itu;
            keys.insert(keys.end(), {"source", "p_thin", "p_dense", "ratio", "sigma"});
            const ModelParams p("probabilistic", params, keys);
            ProbabilisticParams v;
            const std::string source = p.has("source") ? p.text("source") : "trees";
            if (source != "trees" && source != "itu") {
              throw ConfigurationError("signal model probabilistic: source must be trees or itu, got '" + source + "'");
            }
            v.source = source == "itu" ? SurvivalSource::Itu : SurvivalSource::Trees;
            const bool ituOnly =
                p.has("sigma") || std::any_of(itu.begin(), itu.end(), [&](const std::string& k) { return p.has(k); });
            const bool treeOnly = p.has("p_thin") || p.has("p_dense") || p.has("ratio");
            if ((v.source == SurvivalSource::Trees && ituOnly) || (v.source == SurvivalSource::Itu && treeOnly)) {
              throw ConfigurationError(
                  "signal model probabilistic: p_thin, p_dense and ratio belong to source=trees; sigma "
                  "and the itu-p833 keys to source=itu");
            }
            v.pThin = p.number("p_thin", v.pThin, 0.0, false);
            v.pDense = p.number("p_dense", v.pDense, 0.0, false);
            v.ratio = p.number("ratio", v.ratio, 0.0, false);
            v.sigmaDb = p.number("sigma", v.sigmaDb, 0.0, true);
            v.itu = ituParams(p);
            return std::make_unique<ProbabilisticModel>(v);
          }};
}

} // namespace gnssray
