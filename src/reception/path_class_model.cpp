// path-class: a C/N0 prediction for a receiver among buildings. The open-sky curve (elevation)
// plus an offset per system, minus a loss by how the signal arrives (the path classes of Nagai et
// al., "Evaluating GNSS Navigation Availability in 3-D Mapped Urban Environments"):
// - LOS: none, but a direct path grazing a building edge loses the knife-edge diffraction loss of
//   ITU-R P.526 (J(v), v from the ray's margin above the edge and the edge's distance);
// - LOS+multipath: a constant loss (the fading of the direct and reflected signals);
// - NLOS-reflected: a reflection loss plus a loss per metre of extra path, or the diffraction
//   loss round the edge when that is smaller;
// - NLOS: the diffraction loss round the edge that blocks, at most the deep-shadow loss;
// foliage on the ray adds the ITU-R P.833 loss of its depth, as itu-p833 does. Every loss and the
// curve are fitted by `gnssray calibrate` (docs/validation.md); usable when the predicted C/N0 is
// at or above the threshold.
#include "gnssray/reception/path_class_model.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include "core/json.hpp"
#include "reception/model_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gnssray {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr char kOffsetSystems[] = "GRECJIS";

std::vector<std::string> pathClassKeys() {
  std::vector<std::string> keys = {
      "threshold",       "cn0-zenith", "cn0-drop",    "cn0-power",  "multipath", "reflected",
      "reflected-per-m", "nlos",       "diffraction", "wavelength", "am",        "gamma"};
  for (const char* c = kOffsetSystems; *c != 0; ++c) {
    keys.push_back(std::string("offset-") + *c);
  }
  return keys;
}

PathClassParams pathClassParams(const ModelParams& p) {
  PathClassParams v;
  const OpenSkyCn0& d = v.openSky;
  v.openSky =
      OpenSkyCn0::curve(p.number("cn0-zenith", d.zenithDbHz(), -kInf, true),
                        p.number("cn0-drop", d.dropDb(), 0.0, false), p.number("cn0-power", d.power(), 0.0, true));
  for (const char* c = kOffsetSystems; *c != 0; ++c) {
    const std::string key = std::string("offset-") + *c;
    if (p.has(key)) {
      v.systemOffsetDb[*c] = p.number(key, 0.0, -kInf, true);
    }
  }
  v.multipathLossDb = p.number("multipath", v.multipathLossDb, -kInf, true);
  v.reflectedLossDb = p.number("reflected", v.reflectedLossDb, -kInf, true);
  v.reflectedLossPerM = p.number("reflected-per-m", v.reflectedLossPerM, 0.0, false);
  v.nlosLossDb = p.number("nlos", v.nlosLossDb, 0.0, false);
  v.diffractionScale = p.number("diffraction", v.diffractionScale, 0.0, false);
  v.wavelengthM = p.number("wavelength", v.wavelengthM, 0.0, true);
  v.maxAttenuationDb = p.number("am", v.maxAttenuationDb, 0.0, true);
  v.gammaDbPerM = p.number("gamma", v.gammaDbPerM, 0.0, true);
  v.thresholdDbHz = p.number("threshold", v.thresholdDbHz, -kInf, true);
  return v;
}

} // namespace

double knifeEdgeLossDb(double v) {
  if (!(v > -0.78)) {
    return 0.0;
  }
  const double x = v - 0.1;
  return 6.9 + 20.0 * std::log10(std::sqrt(x * x + 1.0) + x);
}

PathClassModel::PathClassModel(const PathClassParams& p) : m_p(p) {
  if (!std::isfinite(p.thresholdDbHz) || !(p.wavelengthM > 0) || !(p.maxAttenuationDb > 0) || !(p.gammaDbPerM > 0)) {
    throw ConfigurationError(
        "signal model path-class: expected a finite threshold, wavelength > 0 m, am > 0 dB and gamma > 0 dB/m");
  }
}

std::string PathClassModel::spec() const {
  std::string s = "path-class:threshold=" + specNumber(m_p.thresholdDbHz) +
                  ",cn0-zenith=" + specNumber(m_p.openSky.zenithDbHz()) +
                  ",cn0-drop=" + specNumber(m_p.openSky.dropDb()) + ",cn0-power=" + specNumber(m_p.openSky.power());
  for (const auto& [system, offset] : m_p.systemOffsetDb) {
    s += std::string(",offset-") + system + "=" + specNumber(offset);
  }
  return s + ",multipath=" + specNumber(m_p.multipathLossDb) + ",reflected=" + specNumber(m_p.reflectedLossDb) +
         ",reflected-per-m=" + specNumber(m_p.reflectedLossPerM) + ",nlos=" + specNumber(m_p.nlosLossDb) +
         ",diffraction=" + specNumber(m_p.diffractionScale) + ",wavelength=" + specNumber(m_p.wavelengthM) +
         ",am=" + specNumber(m_p.maxAttenuationDb) + ",gamma=" + specNumber(m_p.gammaDbPerM);
}

double PathClassModel::openSkyDbHz(double elevationDeg, char system) const {
  const auto it = m_p.systemOffsetDb.find(system);
  return m_p.openSky(elevationDeg) + (it == m_p.systemOffsetDb.end() ? 0.0 : it->second);
}

double PathClassModel::diffractionLossDb(const PathContext& path) const {
  if (!std::isfinite(path.edgeMarginDeg) || !std::isfinite(path.edgeDistanceM)) {
    return kInf; // no edge known: deep shadow for a blocked path, nothing for a clear one
  }
  // Fresnel-Kirchhoff parameter of an edge at distance d from the receiver (the satellite at
  // infinity): v = h sqrt(2 / (lambda d)) with the clearance h = -d tan(margin).
  const double d = std::max(path.edgeDistanceM, 0.1);
  const double h = -d * std::tan(path.edgeMarginDeg * std::numbers::pi / 180.0);
  return m_p.diffractionScale * knifeEdgeLossDb(h * std::sqrt(2.0 / (m_p.wavelengthM * d)));
}

double PathClassModel::pathLossDb(const PathContext& path) const {
  const double diffraction = diffractionLossDb(path);
  switch (path.verdict) {
  case PathContext::Verdict::Los: return std::isfinite(diffraction) ? diffraction : 0.0;
  case PathContext::Verdict::LosMultipath:
    return m_p.multipathLossDb + (std::isfinite(diffraction) ? diffraction : 0.0);
  case PathContext::Verdict::NlosReflected: {
    const double extra = std::isfinite(path.extraPathM) ? path.extraPathM : 0.0;
    return std::min({m_p.reflectedLossDb + m_p.reflectedLossPerM * extra, diffraction, m_p.nlosLossDb});
  }
  case PathContext::Verdict::Nlos: return std::min(diffraction, m_p.nlosLossDb);
  }
  return 0.0;
}

SignalResult PathClassModel::evaluate(const RayStats& ray, double elevationDeg) const {
  PathContext path;
  path.verdict = ray[Layer::Building].voxels > 0 ? PathContext::Verdict::Nlos : PathContext::Verdict::Los;
  return evaluatePath(ray, elevationDeg, path);
}

SignalResult PathClassModel::evaluatePath(const RayStats& ray, double elevationDeg, const PathContext& path) const {
  const bool blocked = path.verdict == PathContext::Verdict::Nlos ||
                       path.verdict == PathContext::Verdict::NlosReflected || ray[Layer::Building].voxels > 0;
  PathContext effective = path;
  if (ray[Layer::Building].voxels > 0 && !blocked) {
    effective.verdict = PathContext::Verdict::Nlos;
  }
  const double depth = ray[Layer::Foliage].lengthM;
  const double foliage = m_p.maxAttenuationDb * (1.0 - std::exp(-depth * m_p.gammaDbPerM / m_p.maxAttenuationDb));
  SignalResult r;
  r.attenuation = pathLossDb(effective) + foliage;
  r.status = blocked ? SignalStatus::Blocked : r.attenuation > 0.0 ? SignalStatus::Attenuated : SignalStatus::Clear;
  r.cn0DbHz = openSkyDbHz(elevationDeg, path.system) - r.attenuation;
  r.usable = r.cn0DbHz >= m_p.thresholdDbHz;
  return r;
}

SignalModelKind pathClassKind() {
  return {"path-class",
          "C/N0 for a receiver among buildings: open-sky curve minus a loss per path class (LOS, multipath, "
          "reflected, diffraction round an edge, foliage), fitted by calibrate",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const std::vector<std::string> keys = pathClassKeys();
            std::vector<std::string> keysAndFile = keys;
            keysAndFile.push_back("params");
            ModelParams p("path-class", params, keysAndFile);
            if (p.has("params")) {
              // A parameter file from gnssray calibrate: its "model_spec" gives the values not given here.
              const std::string path = p.text("params");
              const std::string fileSpec = modelSpecOfFile(path);
              if (fileSpec.rfind("path-class:", 0) != 0) {
                throw InputError(path, 0,
                                 "expected a gnssray calibrate parameter file with a path-class \"model_spec\"");
              }
              p.inherit(ModelParams("path-class (params file " + path + ")", fileSpec.substr(11), keys));
            }
            return std::make_unique<PathClassModel>(pathClassParams(p));
          }};
}

} // namespace gnssray
