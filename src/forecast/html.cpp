#include "gnssray/core/json.hpp"
#include "gnssray/forecast/output.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace gnssray {

namespace detail {
extern const std::string_view kViewerHtml;
}

namespace {
// Beyond these sizes the page leaves out per-estimate HDOP and per-satellite sky data, which
// would make it too heavy for a browser; the CSV and GeoJSON still hold everything.
constexpr std::size_t kMaxEstimatesWithHdop = 2'000'000;
constexpr std::size_t kMaxSatellitesWithSky = 400'000;
} // namespace

std::string forecastHtml(const ForecastResult& r) {
  JsonWriter w(0);
  w.beginObject();
  w.key("meta").beginObject();
  w.key("orbits").value(r.orbitDescription).key("approximate").value(r.approximate);
  w.key("model").value(r.modelDescription).key("map").value(r.mapDescription);
  w.key("altitude_mode").value(altitudeModeName(r.altitudeMode)).key("systems").value(r.sky.systems);
  w.key("thresholds").beginObject().key("red_max").value(r.thresholds.redMax);
  w.key("yellow_max").value(r.thresholds.yellowMax).key("green_max").value(r.thresholds.greenMax).endObject();
  w.endObject();
  double latSum = 0, lonSum = 0;
  w.key("waypoints").beginArray();
  for (const auto& wp : r.plan.waypoints) {
    w.beginArray().value(wp.name).value(wp.latDeg, 8).value(wp.lonDeg, 8).endArray();
    latSum += wp.latDeg;
    lonSum += wp.lonDeg;
  }
  w.endArray();
  const double n = std::max<double>(1.0, static_cast<double>(r.plan.waypoints.size()));
  w.key("center").beginArray().value(latSum / n, 8).value(lonSum / n, 8).endArray();
  w.key("ordered").value(r.plan.ordered);
  w.key("altitudes").beginArray();
  for (double a : r.altitudesM) {
    w.value(a, 2);
  }
  w.endArray();
  w.key("heights").beginArray();
  for (double h : r.heightsM) {
    w.value(h, 2);
  }
  w.endArray();
  w.key("times").beginArray();
  for (const auto& t : r.times) {
    w.value(formatIso8601Utc(t));
  }
  w.endArray();
  w.key("footprint").beginArray();
  for (const auto& [lat, lon] : r.footprintLatLon) {
    w.beginArray().value(lat, 8).value(lon, 8).endArray();
  }
  w.endArray();
  w.key("usable").beginArray();
  for (const auto& e : r.estimates) {
    w.value(static_cast<int>(e.usable));
  }
  w.endArray();
  if (r.estimates.size() <= kMaxEstimatesWithHdop) {
    w.key("hdop").beginArray();
    for (const auto& e : r.estimates) {
      w.value(static_cast<double>(e.hdop), 2);
    }
    w.endArray();
  }
  std::size_t skySats = 0;
  for (const auto& s : r.skies) {
    skySats += s.size();
  }
  if (!r.skies.empty() && skySats <= kMaxSatellitesWithSky) {
    w.key("skies").beginArray();
    for (const auto& sky : r.skies) {
      w.beginArray();
      for (const auto& s : sky) {
        w.beginArray().value(s.sat.str()).value(static_cast<double>(s.azimuthDeg), 1);
        w.value(static_cast<double>(s.elevationDeg), 1).value(static_cast<int>(s.status)).value(s.usable ? 1 : 0);
        w.endArray();
      }
      w.endArray();
    }
    w.endArray();
  }
  w.key("fix_loss").beginArray();
  for (const auto& loss : firstFixLoss(r)) {
    if (loss) {
      w.beginArray().value(static_cast<unsigned long long>(loss->waypoint));
      w.value(static_cast<unsigned long long>(loss->time)).endArray();
    } else {
      w.null();
    }
  }
  w.endArray();
  w.endObject();
  std::string data = w.str();
  // Inside a <script> element "</" would end it early.
  for (std::size_t pos = data.find("</"); pos != std::string::npos; pos = data.find("</", pos + 3)) {
    data.replace(pos, 2, "<\\/");
  }
  std::string page(detail::kViewerHtml);
  const std::string marker = "/*GNSSRAY_DATA*/";
  page.replace(page.find(marker), marker.size(), data);
  return page;
}

} // namespace gnssray
