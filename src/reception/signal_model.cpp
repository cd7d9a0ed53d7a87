#include "gnssray/reception/signal_model.hpp"

#include "core/json.hpp"
#include "gnssray/core/io.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/reception/probabilistic_model.hpp"
#include "gnssray/reception/skymap_model.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>

namespace gnssray {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Shortest text that reads back to the same double, independent of the locale.
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return {buf, r.ptr};
}

// "key=value,key=value" after the model name, each key at most once.
class SpecParams {
public:
  SpecParams(std::string model, std::string_view text, const std::vector<std::string>& keys)
      : m_model(std::move(model)) {
    if (text.empty()) {
      return;
    }
    for (auto part : split(text, ',')) {
      part = trim(part);
      const auto eq = part.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        throw ConfigurationError("signal model " + m_model + ": expected key=value, got '" + std::string(part) + "'");
      }
      const std::string key(trim(part.substr(0, eq)));
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        throw ConfigurationError(
            "signal model " + m_model + ": unknown parameter '" + key + "'" +
            (keys.empty() ? std::string(" (it takes none)") : " (expected one of: " + join(keys) + ")"));
      }
      if (!m_values.emplace(key, std::string(trim(part.substr(eq + 1)))).second) {
        throw ConfigurationError("signal model " + m_model + ": parameter '" + key + "' given twice");
      }
    }
  }
  bool has(const std::string& key) const { return m_values.count(key) != 0; }
  /// Takes every value of `other` whose key this one lacks (explicit values win over a file's).
  void inherit(const SpecParams& other) { m_values.insert(other.m_values.begin(), other.m_values.end()); }
  std::string text(const std::string& key) const { return m_values.at(key); }
  /// The number under key, or `fallback`; `lo` is an exclusive (open) or inclusive lower bound.
  double number(const std::string& key, double fallback, double lo, bool openLo) const {
    if (!has(key)) {
      return fallback;
    }
    const auto v = parseDouble(m_values.at(key));
    if (!v || !std::isfinite(*v) || (openLo ? !(*v > lo) : !(*v >= lo))) {
      throw ConfigurationError("signal model " + m_model + ": " + key + ": expected a number " +
                               (openLo ? "> " : ">= ") + shortest(lo) + ", got '" + m_values.at(key) + "'");
    }
    return *v;
  }

private:
  std::string m_model;
  std::map<std::string, std::string> m_values;
};

std::vector<std::string> ituKeys() {
  return {"preset", "am", "gamma", "threshold", "cn0-zenith", "cn0-drop", "cn0-power", "cn0-table"};
}

// The itu-p833 parameters (shared by itu-p833 and probabilistic:source=itu).
ItuP833Params ituParams(const SpecParams& p) {
  ItuP833Params v;
  if (p.has("preset")) {
    v.preset = p.text("preset");
  }
  const auto& presets = ituP833Presets();
  const auto it =
      std::find_if(presets.begin(), presets.end(), [&](const ItuPreset& pr) { return pr.name == v.preset; });
  if (it == presets.end()) {
    throw ConfigurationError("signal model itu-p833: unknown preset '" + v.preset +
                             "' (expected one of: " + join(presets, ", ", &ItuPreset::name) + ")");
  }
  v.maxAttenuationDb = p.number("am", it->maxAttenuationDb, 0.0, true);
  v.gammaDbPerM = p.number("gamma", it->gammaDbPerM, 0.0, true);
  v.thresholdDbHz = p.number("threshold", v.thresholdDbHz, -kInf, true);
  const bool curveKeys = p.has("cn0-zenith") || p.has("cn0-drop") || p.has("cn0-power");
  if (p.has("cn0-table")) {
    if (curveKeys) {
      throw ConfigurationError(
          "signal model itu-p833: give either cn0-table or the cn0-zenith/cn0-drop/cn0-power curve");
    }
    v.openSky = OpenSkyCn0::parseTable(p.text("cn0-table"));
  } else {
    const OpenSkyCn0 d;
    v.openSky =
        OpenSkyCn0::curve(p.number("cn0-zenith", d.zenithDbHz(), -kInf, true),
                          p.number("cn0-drop", d.dropDb(), 0.0, false), p.number("cn0-power", d.power(), 0.0, true));
  }
  return v;
}

} // namespace

std::string_view signalStatusName(SignalStatus status) {
  switch (status) {
  case SignalStatus::Clear: return "clear";
  case SignalStatus::Attenuated: return "attenuated";
  case SignalStatus::Blocked: return "blocked";
  }
  return "?";
}

std::string_view alphaColourName(AlphaColour colour) {
  switch (colour) {
  case AlphaColour::Grey: return "grey";
  case AlphaColour::Yellow: return "yellow";
  case AlphaColour::Orange: return "orange";
  case AlphaColour::Red: return "red";
  }
  return "?";
}

SignalResult SignalModel::evaluateHit(bool, double) const {
  throw ProcessingError("signal model " + std::string(name()) + " needs full ray statistics, not a first hit");
}

std::vector<SignalResult> SignalModel::evaluateSky(const Eigen::Vector3d&, std::span<const Eigen::Vector3d>) const {
  throw ProcessingError("signal model " + std::string(name()) + " judges one ray at a time, not a whole sky");
}

// ---- voxel-sum

VoxelSumModel::VoxelSumModel(const VoxelSumParams& p) : m_p(p) {
  if (p.alphaBuilding < 0 || p.alphaFoliage < 0 || !(p.yellow > 0) || p.orange < p.yellow || p.red < p.orange ||
      !(p.usableBelow > 0)) {
    throw ConfigurationError(
        "signal model voxel-sum: expected ab >= 0, af >= 0, 0 < yellow <= orange <= red, usable > 0");
  }
}

std::string VoxelSumModel::spec() const {
  return "voxel-sum:ab=" + shortest(m_p.alphaBuilding) + ",af=" + shortest(m_p.alphaFoliage) +
         ",yellow=" + shortest(m_p.yellow) + ",orange=" + shortest(m_p.orange) + ",red=" + shortest(m_p.red) +
         ",usable=" + shortest(m_p.usableBelow);
}

double VoxelSumModel::alpha(const RayStats& ray) const {
  return m_p.alphaBuilding * ray[Layer::Building].voxels + m_p.alphaFoliage * ray[Layer::Foliage].voxels;
}

AlphaColour VoxelSumModel::colour(double a) const {
  return a >= m_p.red      ? AlphaColour::Red
         : a >= m_p.orange ? AlphaColour::Orange
         : a >= m_p.yellow ? AlphaColour::Yellow
                           : AlphaColour::Grey;
}

SignalResult VoxelSumModel::evaluate(const RayStats& ray, double) const {
  SignalResult r;
  r.attenuation = alpha(ray);
  const AlphaColour c = colour(r.attenuation);
  r.status = c == AlphaColour::Red    ? SignalStatus::Blocked
             : c == AlphaColour::Grey ? SignalStatus::Clear
                                      : SignalStatus::Attenuated;
  r.usable = r.attenuation < m_p.usableBelow;
  return r;
}

// ---- itu-p833

OpenSkyCn0 OpenSkyCn0::curve(double zenithDbHz, double dropDb, double power) {
  if (!std::isfinite(zenithDbHz) || !(dropDb >= 0) || !(power > 0)) {
    throw ConfigurationError("open-sky C/N0: expected a finite zenith value, drop >= 0 dB and power > 0");
  }
  OpenSkyCn0 c;
  c.m_zenith = zenithDbHz;
  c.m_drop = dropDb;
  c.m_power = power;
  return c;
}

OpenSkyCn0 OpenSkyCn0::table(std::vector<std::pair<double, double>> rows) {
  if (rows.empty()) {
    throw ConfigurationError("open-sky C/N0 table: expected at least one elevation:dB-Hz pair");
  }
  for (std::size_t n = 0; n < rows.size(); ++n) {
    const auto [el, db] = rows[n];
    if (!(el >= -90 && el <= 90) || !std::isfinite(db)) {
      throw ConfigurationError("open-sky C/N0 table: row " + std::to_string(n + 1) +
                               ": expected an elevation in [-90, 90] deg and a finite dB-Hz value");
    }
    if (n > 0 && !(el > rows[n - 1].first)) {
      throw ConfigurationError("open-sky C/N0 table: elevations must increase (row " + std::to_string(n + 1) + ")");
    }
  }
  OpenSkyCn0 c;
  c.m_table = std::move(rows);
  return c;
}

OpenSkyCn0 OpenSkyCn0::parseTable(std::string_view text) {
  std::vector<std::pair<double, double>> rows;
  for (auto row : split(text, ';')) {
    row = trim(row);
    const auto colon = row.find(':');
    const auto el = colon == std::string_view::npos ? std::nullopt : parseDouble(row.substr(0, colon));
    const auto db = colon == std::string_view::npos ? std::nullopt : parseDouble(row.substr(colon + 1));
    if (!el || !db) {
      throw ConfigurationError("open-sky C/N0 table: expected EL:DBHZ;EL:DBHZ;... (deg:dB-Hz), got '" +
                               std::string(row) + "'");
    }
    rows.emplace_back(*el, *db);
  }
  return table(std::move(rows));
}

double OpenSkyCn0::operator()(double elevationDeg) const {
  if (m_table.empty()) {
    const double s = std::sin(std::clamp(elevationDeg, 0.0, 90.0) * std::numbers::pi / 180.0);
    return m_zenith - m_drop * std::pow(1.0 - s, m_power);
  }
  if (elevationDeg <= m_table.front().first) {
    return m_table.front().second;
  }
  if (elevationDeg >= m_table.back().first) {
    return m_table.back().second;
  }
  const auto hi = std::upper_bound(m_table.begin(), m_table.end(), elevationDeg,
                                   [](double e, const std::pair<double, double>& r) { return e < r.first; });
  const auto lo = hi - 1;
  const double f = (elevationDeg - lo->first) / (hi->first - lo->first);
  return lo->second + f * (hi->second - lo->second);
}

std::string OpenSkyCn0::tableText() const {
  std::string out;
  for (const auto& [el, db] : m_table) {
    out += (out.empty() ? "" : ";") + shortest(el) + ":" + shortest(db);
  }
  return out;
}

const std::vector<ItuPreset>& ituP833Presets() {
  static const std::vector<ItuPreset> presets = {
      {"gnss-l1", 35.0, 3.0, "fitted to GPS L1 C/N0 vs raycast foliage depth (Moore et al., NASA): A_m 33-35 dB"},
      {"gnss-l2", 31.0, 3.0, "fitted to GPS L2 C/N0 (Moore et al.): A_m 30-31 dB"},
      {"itu-cw-1.5ghz", 26.5, 0.315, "ITU-R P.833 continuous wave near 1.5 GHz, as read by Moore et al."},
      {"itu-cw-1.2ghz", 24.5, 0.246, "ITU-R P.833 continuous wave near 1.2 GHz, as read by Moore et al."},
  };
  return presets;
}

ItuP833Model::ItuP833Model(const ItuP833Params& p) : m_p(p) {
  if (!(p.maxAttenuationDb > 0) || !(p.gammaDbPerM > 0) || !std::isfinite(p.thresholdDbHz)) {
    throw ConfigurationError("signal model itu-p833: expected am > 0 dB, gamma > 0 dB/m and a finite threshold");
  }
}

double ItuP833Model::foliageLossDb(double depthM) const {
  return m_p.maxAttenuationDb * (1.0 - std::exp(-depthM * m_p.gammaDbPerM / m_p.maxAttenuationDb));
}

std::string ItuP833Model::spec() const {
  std::string s = "itu-p833:preset=" + m_p.preset + ",am=" + shortest(m_p.maxAttenuationDb) +
                  ",gamma=" + shortest(m_p.gammaDbPerM) + ",threshold=" + shortest(m_p.thresholdDbHz);
  if (m_p.openSky.isTable()) {
    return s + ",cn0-table=" + m_p.openSky.tableText();
  }
  return s + ",cn0-zenith=" + shortest(m_p.openSky.zenithDbHz()) + ",cn0-drop=" + shortest(m_p.openSky.dropDb()) +
         ",cn0-power=" + shortest(m_p.openSky.power());
}

SignalResult ItuP833Model::evaluate(const RayStats& ray, double elevationDeg) const {
  SignalResult r;
  if (ray[Layer::Building].voxels > 0) {
    r.status = SignalStatus::Blocked;
    r.attenuation = kInf;
    r.usable = false;
    r.cn0DbHz = kNaN;
    return r;
  }
  const double depth = ray[Layer::Foliage].lengthM;
  r.attenuation = foliageLossDb(depth);
  r.status = depth > 0.0 ? SignalStatus::Attenuated : SignalStatus::Clear;
  r.cn0DbHz = m_p.openSky(elevationDeg) - r.attenuation;
  r.usable = r.cn0DbHz >= m_p.thresholdDbHz;
  return r;
}

// ---- binary

SignalResult BinaryModel::evaluate(const RayStats& ray, double elevationDeg) const {
  return evaluateHit(ray[Layer::Building].voxels + ray[Layer::Foliage].voxels > 0, elevationDeg);
}

SignalResult BinaryModel::evaluateHit(bool hit, double) const {
  SignalResult r;
  r.status = hit ? SignalStatus::Blocked : SignalStatus::Clear;
  r.attenuation = hit ? 1.0 : 0.0;
  r.usable = !hit;
  return r;
}

// ---- selection

std::vector<std::string> signalModelNames() { return {"voxel-sum", "itu-p833", "binary", "probabilistic", "skymap"}; }

std::unique_ptr<SignalModel> makeSignalModel(std::string_view spec) {
  spec = trim(spec);
  const auto colon = spec.find(':');
  const std::string name(trim(spec.substr(0, colon)));
  const std::string_view rest = colon == std::string_view::npos ? std::string_view{} : trim(spec.substr(colon + 1));
  if (colon != std::string_view::npos && rest.empty()) {
    throw ConfigurationError("signal model " + name + ": expected key=value after ':'");
  }
  if (name == "voxel-sum") {
    const SpecParams p(name, rest, {"ab", "af", "yellow", "orange", "red", "usable"});
    VoxelSumParams v;
    v.alphaBuilding = p.number("ab", v.alphaBuilding, 0.0, false);
    v.alphaFoliage = p.number("af", v.alphaFoliage, 0.0, false);
    v.yellow = p.number("yellow", v.yellow, 0.0, true);
    v.orange = p.number("orange", v.orange, 0.0, true);
    v.red = p.number("red", v.red, 0.0, true);
    v.usableBelow = p.number("usable", v.usableBelow, 0.0, true);
    return std::make_unique<VoxelSumModel>(v);
  }
  if (name == "itu-p833") {
    const std::vector<std::string> keys = ituKeys();
    std::vector<std::string> keysAndFile = keys;
    keysAndFile.push_back("params");
    SpecParams p(name, rest, keysAndFile);
    if (p.has("params")) {
      // A parameter file from gnssray calibrate: its "model_spec" gives the values not given here.
      const std::string path = p.text("params");
      const Json doc = parseJson(readTextFile(path), path);
      const std::string fileSpec = doc.contains("model_spec") && doc["model_spec"].is_string()
                                       ? doc["model_spec"].get<std::string>()
                                       : std::string();
      if (fileSpec.rfind("itu-p833:", 0) != 0) {
        throw InputError(path, 0, "expected a gnssray calibrate parameter file with an itu-p833 \"model_spec\"");
      }
      p.inherit(SpecParams(name + " (params file " + path + ")", fileSpec.substr(9), keys));
    }
    return std::make_unique<ItuP833Model>(ituParams(p));
  }
  if (name == "probabilistic") {
    const auto itu = ituKeys();
    auto keys = itu;
    keys.insert(keys.end(), {"source", "p_thin", "p_dense", "ratio", "sigma"});
    const SpecParams p(name, rest, keys);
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
      throw ConfigurationError("signal model probabilistic: p_thin, p_dense and ratio belong to source=trees; sigma "
                               "and the itu-p833 keys to source=itu");
    }
    v.pThin = p.number("p_thin", v.pThin, 0.0, false);
    v.pDense = p.number("p_dense", v.pDense, 0.0, false);
    v.ratio = p.number("ratio", v.ratio, 0.0, false);
    v.sigmaDb = p.number("sigma", v.sigmaDb, 0.0, true);
    v.itu = ituParams(p);
    return std::make_unique<ProbabilisticModel>(v);
  }
  if (name == "binary") {
    const SpecParams p(name, rest, {});
    return std::make_unique<BinaryModel>();
  }
  if (name == "skymap") {
    const SpecParams p(name, rest,
                       {"sigma", "alpha", "beta", "gamma", "m_occ", "cell_el", "cell_az", "mask", "radius", "frame",
                        "binary", "usable"});
    SkyMapModelParams v;
    SkyMapParams& s = v.sky;
    s.sigmaDeg = p.number("sigma", s.sigmaDeg, 0.0, true);
    s.alpha = p.number("alpha", s.alpha, -kInf, true);
    s.beta = p.number("beta", s.beta, -kInf, true);
    s.gamma = p.number("gamma", s.gamma, 0.0, false);
    const double mOcc = p.number("m_occ", s.mOcc, 0.0, false);
    if (mOcc != std::floor(mOcc) || mOcc > 1e9) {
      throw ConfigurationError("signal model skymap: m_occ: expected a whole number of voxels, got '" +
                               p.text("m_occ") + "'");
    }
    s.mOcc = static_cast<int>(mOcc);
    s.cellElevationDeg = p.number("cell_el", s.cellElevationDeg, 0.0, true);
    s.cellAzimuthDeg = p.number("cell_az", s.cellAzimuthDeg, 0.0, true);
    s.maskDeg = p.number("mask", s.maskDeg, -90.0, false);
    v.radiusM = p.number("radius", v.radiusM, 0.0, true);
    v.usable = p.number("usable", v.usable, 0.0, true);
    const auto choice = [&](const std::string& key, const std::string& yes, const std::string& no, bool fallback) {
      if (!p.has(key)) {
        return fallback;
      }
      if (p.text(key) != yes && p.text(key) != no) {
        throw ConfigurationError("signal model skymap: " + key + ": expected " + yes + " or " + no + ", got '" +
                                 p.text(key) + "'");
      }
      return p.text(key) == yes;
    };
    v.alignToGround = choice("frame", "normal", "vertical", v.alignToGround);
    s.binary = choice("binary", "1", "0", s.binary);
    return std::make_unique<SkyMapModel>(v);
  }
  throw ConfigurationError("unknown signal model '" + name +
                           "' (expected one of: voxel-sum, itu-p833, binary, probabilistic, skymap)");
}

std::vector<SatelliteSignal> predictSignals(const VoxelRaycaster& raycaster, const SignalModel& model,
                                            const Eigen::Vector3d& receiverEcef,
                                            std::span<const Eigen::Vector3d> satellitesEcef) {
  const EnuFrame enu(ecefToGeodetic(receiverEcef));
  std::vector<SatelliteSignal> out;
  out.reserve(satellitesEcef.size());
  const LayerMask hitMask = model.firstHitMask();
  std::vector<SignalResult> sky;
  if (model.judgesSky()) {
    sky = model.evaluateSky(receiverEcef, satellitesEcef); // no ray is cast: the model reads the map itself
  }
  for (const auto& sat : satellitesEcef) {
    const LookAngles look = lookAngles(enu, sat);
    SatelliteSignal s;
    s.azimuthDeg = look.azimuthDeg;
    s.elevationDeg = look.elevationDeg;
    const Eigen::Vector3d d = sat - receiverEcef;
    const Ray ray{receiverEcef, d, d.norm()};
    if (!sky.empty()) {
      s.signal = sky[out.size()];
    } else if (hitMask != 0) {
      s.signal = model.evaluateHit(raycaster.firstHit(ray, hitMask).hit, look.elevationDeg);
    } else {
      s.ray = raycaster.cast(ray, {kAllLayers, false}); // no model reads point counts
      s.signal = model.evaluate(s.ray, look.elevationDeg);
    }
    out.push_back(s);
  }
  return out;
}

} // namespace gnssray
