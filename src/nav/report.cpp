#include "gnssray/nav/report.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include "core/json.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gnssray {

namespace {

std::string dopText(double v) { return std::isnan(v) ? "NaN" : formatFixed(v, 3); }

std::string contextLine(const ReportContext& ctx) {
  std::string s = "receiver " + formatFixed(ctx.receiver.latDeg, 7) + ", " + formatFixed(ctx.receiver.lonDeg, 7) +
                  ", " + formatFixed(ctx.receiver.heightM, 2) +
                  " m (WGS84 ellipsoidal); orbits: " + ctx.orbitDescription + "; mask " +
                  formatFixed(ctx.sky.elevationMaskDeg, 1) + " deg; light time " + (ctx.sky.lightTime ? "on" : "off");
  if (ctx.approximate) {
    const std::string why = orbitApproximateReason(ctx.orbitDescription);
    s += "; APPROXIMATE (" + (why == "nominal constellation" ? why + ", not real orbits" : why) + ")";
  }
  return s;
}

// The members every report starts with (after its time), in this order.
void contextJson(Json& j, const ReportContext& ctx) {
  j["receiver_lla"] = Json::array(
      {jsonRounded(ctx.receiver.latDeg, 8), jsonRounded(ctx.receiver.lonDeg, 8), jsonRounded(ctx.receiver.heightM, 3)});
  j["orbits"] = ctx.orbitDescription;
  j["approximate"] = ctx.approximate;
  j["mask_deg"] = jsonRounded(ctx.sky.elevationMaskDeg, 3);
  j["systems"] = ctx.sky.systems;
  j["light_time"] = ctx.sky.lightTime;
}

} // namespace

std::string formatSatsCsv(const std::vector<SatelliteView>& sats) {
  std::string out = "sat,x_m,y_m,z_m,az_deg,el_deg,range_m\n";
  for (const auto& s : sats) {
    out += s.sat.str() + "," + formatFixed(s.ecefAtT.x(), 3) + "," + formatFixed(s.ecefAtT.y(), 3) + "," +
           formatFixed(s.ecefAtT.z(), 3) + "," + formatFixed(s.look.azimuthDeg, 4) + "," +
           formatFixed(s.look.elevationDeg, 4) + "," + formatFixed(s.look.rangeM, 3) + "\n";
  }
  return out;
}

std::string formatSatsJson(const std::vector<SatelliteView>& sats, GpsTime t, const ReportContext& ctx) {
  Json j = {{"time_utc", formatIso8601Utc(t, 3)},
            {"time_gpst", {{"week", t.week()}, {"seconds_of_week", jsonRounded(t.secondsOfWeek(), 3)}}}};
  contextJson(j, ctx);
  Json& out = j["satellites"] = Json::array();
  for (const auto& s : sats) {
    out.push_back({{"sat", s.sat.str()},
                   {"system", systemName(s.sat.system)},
                   {"ecef_m", Json::array({jsonRounded(s.ecefAtT.x(), 3), jsonRounded(s.ecefAtT.y(), 3),
                                           jsonRounded(s.ecefAtT.z(), 3)})},
                   {"az_deg", jsonRounded(s.look.azimuthDeg, 4)},
                   {"el_deg", jsonRounded(s.look.elevationDeg, 4)},
                   {"range_m", jsonRounded(s.look.rangeM, 3)},
                   {"light_time_s", jsonRounded(s.lightTimeS, 9)}});
  }
  return jsonText(j, 2);
}

std::string formatSatsTable(const std::vector<SatelliteView>& sats, GpsTime t, const ReportContext& ctx) {
  std::ostringstream out;
  out << formatIso8601Utc(t, 3) << " (" << formatGpst(t, 3) << ")\n" << contextLine(ctx) << "\n";
  out << sats.size() << " satellites above the mask\n\n";
  out << "sat     az_deg   el_deg        range_km\n";
  for (const auto& s : sats) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%-5s %8s %8s %15s\n", s.sat.str().c_str(),
                  formatFixed(s.look.azimuthDeg, 2).c_str(), formatFixed(s.look.elevationDeg, 2).c_str(),
                  formatFixed(s.look.rangeM / 1000.0, 3).c_str());
    out << buf;
  }
  return out.str();
}

std::vector<LineOfSight> linesOfSight(const std::vector<SatelliteView>& sats) {
  std::vector<LineOfSight> out;
  out.reserve(sats.size());
  for (const auto& s : sats) {
    out.push_back({s.sat.system, s.look.azimuthDeg, s.look.elevationDeg});
  }
  return out;
}

std::vector<DopEpoch> dopSeries(const Ephemeris& eph, const Eigen::Vector3d& receiverEcef, GpsTime start, GpsTime end,
                                double stepS, const SkyOptions& sky, const DopOptions& dop) {
  if (!(stepS > 0.0)) {
    throw ConfigurationError("the time step must be positive");
  }
  if (end < start) {
    throw ConfigurationError("the end time " + formatIso8601Utc(end) + " is before the start " +
                             formatIso8601Utc(start));
  }
  const double span = end - start;
  const auto count = static_cast<std::size_t>(std::floor(span / stepS + 1e-9)) + 1;
  if (count > 10'000'000) {
    throw ConfigurationError("the window holds " + std::to_string(count) + " epochs; use a larger step");
  }
  requireCoverage(eph, start, end);
  std::vector<DopEpoch> out;
  out.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const GpsTime t = start + static_cast<double>(n) * stepS;
    const auto views = visibleSatellites(eph, receiverEcef, t, sky);
    out.push_back({t, computeDop(linesOfSight(views), dop)});
  }
  return out;
}

std::string formatDopCsv(const std::vector<DopEpoch>& series) {
  std::string out = "time,n_sats,gdop,pdop,hdop,vdop,tdop\n";
  for (const auto& e : series) {
    out += formatIso8601Utc(e.time) + "," + std::to_string(e.dop.satellites) + "," + dopText(e.dop.gdop) + "," +
           dopText(e.dop.pdop) + "," + dopText(e.dop.hdop) + "," + dopText(e.dop.vdop) + "," + dopText(e.dop.tdop) +
           "\n";
  }
  return out;
}

std::string formatDopJson(const std::vector<DopEpoch>& series, const ReportContext& ctx) {
  Json j = Json::object();
  contextJson(j, ctx);
  Json& epochs = j["epochs"] = Json::array();
  for (const auto& e : series) {
    Json o = {{"time", formatIso8601Utc(e.time)},
              {"n_sats", e.dop.satellites},
              {"clocks", e.dop.clocks},
              {"available", e.dop.available}};
    for (auto [k, v] : {std::pair{"gdop", e.dop.gdop},
                        {"pdop", e.dop.pdop},
                        {"hdop", e.dop.hdop},
                        {"vdop", e.dop.vdop},
                        {"tdop", e.dop.tdop},
                        {"edop", e.dop.edop},
                        {"ndop", e.dop.ndop}}) {
      o[k] = jsonRounded(v, 3);
    }
    epochs.push_back(std::move(o));
  }
  return jsonText(j, 2);
}

std::string formatDopTable(const std::vector<DopEpoch>& series, const ReportContext& ctx) {
  std::ostringstream out;
  out << contextLine(ctx) << "\n\ntime (UTC)            sats   GDOP   PDOP   HDOP   VDOP   TDOP\n";
  for (const auto& e : series) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%-21s %4d %6s %6s %6s %6s %6s\n", formatIso8601Utc(e.time).c_str(),
                  e.dop.satellites, dopText(e.dop.gdop).c_str(), dopText(e.dop.pdop).c_str(),
                  dopText(e.dop.hdop).c_str(), dopText(e.dop.vdop).c_str(), dopText(e.dop.tdop).c_str());
    out << buf;
  }
  return out.str();
}

} // namespace gnssray
