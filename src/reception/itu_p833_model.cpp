// itu-p833: buildings block; foliage attenuates by the ITU-R P.833 loss A_m (1 - exp(-D gamma /
// A_m)) of the foliage depth D, as Moore et al. apply it; predicted C/N0 = open-sky C/N0(el) - A.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/reception/signal_model.hpp"

#include "core/json.hpp"
#include "reception/model_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace gnssray {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

} // namespace

std::vector<std::string> ituKeys() {
  return {"preset", "am", "gamma", "threshold", "cn0-zenith", "cn0-drop", "cn0-power", "cn0-table"};
}

// The itu-p833 parameters (shared by itu-p833 and probabilistic:source=itu).
ItuP833Params ituParams(const ModelParams& p) {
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
    out += (out.empty() ? "" : ";") + specNumber(el) + ":" + specNumber(db);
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
  std::string s = "itu-p833:preset=" + m_p.preset + ",am=" + specNumber(m_p.maxAttenuationDb) +
                  ",gamma=" + specNumber(m_p.gammaDbPerM) + ",threshold=" + specNumber(m_p.thresholdDbHz);
  if (m_p.openSky.isTable()) {
    return s + ",cn0-table=" + m_p.openSky.tableText();
  }
  return s + ",cn0-zenith=" + specNumber(m_p.openSky.zenithDbHz()) + ",cn0-drop=" + specNumber(m_p.openSky.dropDb()) +
         ",cn0-power=" + specNumber(m_p.openSky.power());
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

SignalModelKind ituP833Kind() {
  return {"itu-p833", "buildings block; foliage loss of ITU-R P.833 over the foliage depth; predicted C/N0",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const std::vector<std::string> keys = ituKeys();
            std::vector<std::string> keysAndFile = keys;
            keysAndFile.push_back("params");
            ModelParams p("itu-p833", params, keysAndFile);
            if (p.has("params")) {
              // A parameter file from gnssray calibrate: its "model_spec" gives the values not given here.
              const std::string path = p.text("params");
              // (a file whose model_spec is another model's keeps the itu-p833 spec as itu_p833_spec)
              const Json doc = parseJson(readTextFile(path), path);
              const char* key = doc.contains("itu_p833_spec") ? "itu_p833_spec" : "model_spec";
              const std::string fileSpec =
                  doc.contains(key) && doc[key].is_string() ? doc[key].get<std::string>() : std::string();
              if (fileSpec.rfind("itu-p833:", 0) != 0) {
                throw InputError(path, 0,
                                 "expected a gnssray calibrate parameter file with an itu-p833 \"model_spec\"");
              }
              p.inherit(ModelParams("itu-p833 (params file " + path + ")", fileSpec.substr(9), keys));
            }
            return std::make_unique<ItuP833Model>(ituParams(p));
          }};
}

} // namespace gnssray
