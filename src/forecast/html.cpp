#include "gnssray/forecast/output.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include "gnssray/core/text.hpp"

#include "core/json.hpp"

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

// The 3-D view's cubes and height field (map_cloud.hpp), packed little-endian and base64-coded.
Json cloudJson(const MapCloud& c) {
  Json matrix = Json::array();
  for (double v : c.matrix) {
    matrix.push_back(jsonRounded(v, 9)); // nm: no visible drift across 32,767 cubes
  }
  Json cloud = {{"cubes", base64(packCubes(c))},
                {"building", c.building.size()},
                {"foliage", c.foliage.size()},
                {"level", c.level},
                {"cube_m", jsonRounded(c.cubeEdgeM, 3)},
                {"voxel_m", jsonRounded(c.voxelSizeM, 3)},
                {"map_voxels", c.mapVoxels},
                {"occupied", c.occupiedCubes},
                {"max_cubes", c.maxCubes},
                {"matrix", matrix},
                {"origin", Json::array({jsonRounded(c.origin.latDeg, 9), jsonRounded(c.origin.lonDeg, 9),
                                        jsonRounded(c.origin.heightM, 3)})}};
  if (!c.terrainUpM.empty()) {
    cloud["terrain"] = {{"columns", c.terrainColumns},
                        {"rows", c.terrainRows},
                        {"west_m", jsonRounded(c.terrainWestM, 3)},
                        {"south_m", jsonRounded(c.terrainSouthM, 3)},
                        {"step_m", jsonRounded(c.terrainStepM, 3)},
                        {"up", base64(packTerrain(c))}};
  }
  return cloud;
}
} // namespace

std::string forecastHtml(const ForecastResult& r) {
  Json doc = Json::object();
  doc["meta"] = {{"orbits", r.orbitDescription},
                 {"approximate", r.approximate},
                 {"approximate_reason", r.approximate ? orbitApproximateReason(r.orbitDescription) : std::string()},
                 {"model", r.modelDescription},
                 {"map", r.mapDescription},
                 {"altitude_mode", altitudeModeName(r.altitudeMode)},
                 {"systems", r.sky.systems},
                 {"thresholds",
                  {{"red_max", r.thresholds.redMax},
                   {"yellow_max", r.thresholds.yellowMax},
                   {"green_max", r.thresholds.greenMax}}},
                 {"availability",
                  {{"min_usable", r.availability.minUsable}, {"hdop_max", jsonRounded(r.availability.hdopMax, 2)}}}};
  double latSum = 0, lonSum = 0;
  Json& waypoints = doc["waypoints"] = Json::array();
  for (const auto& wp : r.plan.waypoints) {
    waypoints.push_back(Json::array({wp.name, jsonRounded(wp.latDeg, 8), jsonRounded(wp.lonDeg, 8)}));
    latSum += wp.latDeg;
    lonSum += wp.lonDeg;
  }
  const double n = std::max<double>(1.0, static_cast<double>(r.plan.waypoints.size()));
  doc["center"] = Json::array({jsonRounded(latSum / n, 8), jsonRounded(lonSum / n, 8)});
  doc["ordered"] = r.plan.ordered;
  const auto numbers = [&](const char* key, const auto& values, int decimals) {
    Json& a = doc[key] = Json::array();
    for (double v : values) {
      a.push_back(jsonRounded(v, decimals));
    }
  };
  numbers("altitudes", r.altitudesM, 2);
  numbers("heights", r.heightsM, 2);
  Json& times = doc["times"] = Json::array();
  for (const auto& t : r.times) {
    times.push_back(formatIso8601Utc(t));
  }
  Json& footprint = doc["footprint"] = Json::array();
  for (const auto& [lat, lon] : r.footprintLatLon) {
    footprint.push_back(Json::array({jsonRounded(lat, 8), jsonRounded(lon, 8)}));
  }
  if (r.mapImage && !r.mapImage->png.empty()) {
    const MapImage& m = *r.mapImage;
    Json corners = Json::array();
    for (const auto& [lat, lon] : m.cornersLatLon) {
      corners.push_back(Json::array({jsonRounded(lat, 9), jsonRounded(lon, 9)}));
    }
    const auto ramp = [](const ColourRamp& c) {
      Json stops = Json::array();
      for (const auto& [f, hex] : c.stops) {
        stops.push_back(Json::array({jsonRounded(f, 3), hex}));
      }
      return Json{{"max_m", jsonRounded(c.maxM, 2)}, {"stops", stops}};
    };
    doc["map_image"] = {{"png", "data:image/png;base64," + base64(m.png)},
                        {"width", m.width},
                        {"height", m.height},
                        {"pixel_m", jsonRounded(m.pixelSizeM, 4)},
                        {"origin", Json::array({jsonRounded(m.origin.latDeg, 9), jsonRounded(m.origin.lonDeg, 9),
                                                jsonRounded(m.origin.heightM, 3)})},
                        {"west_m", jsonRounded(m.westM, 3)},
                        {"north_m", jsonRounded(m.northM, 3)},
                        {"corners", corners},
                        {"building", ramp(m.building)},
                        {"canopy", ramp(m.canopy)}};
  }
  if (r.mapCloud) {
    doc["cloud"] = cloudJson(*r.mapCloud);
  }
  doc["grid"] = Json::array({r.plan.gridColumns, r.plan.gridRows});
  // Availability per (waypoint, altitude) as summary.csv's frac_hdop_lt column.
  Json& availability = doc["availability"] = Json::array();
  for (const auto& s : summarize(r)) {
    availability.push_back(jsonRounded(s.fractionHdopBelow, 4));
  }
  Json& usable = doc["usable"] = Json::array();
  for (const auto& e : r.estimates) {
    usable.push_back(static_cast<int>(e.usable));
  }
  if (r.estimates.size() <= kMaxEstimatesWithHdop) {
    Json& hdop = doc["hdop"] = Json::array();
    for (const auto& e : r.estimates) {
      hdop.push_back(jsonRounded(static_cast<double>(e.hdop), 2));
    }
  }
  if (!r.probabilistic.empty() && r.estimates.size() <= kMaxEstimatesWithHdop) {
    // P(fix) as forecast.csv's p_fix column.
    Json& pFix = doc["p_fix"] = Json::array();
    for (const auto& q : r.probabilistic) {
      pFix.push_back(jsonRounded(static_cast<double>(q.pFix), 4));
    }
  }
  std::size_t skySats = 0;
  for (const auto& s : r.skies) {
    skySats += s.size();
  }
  if (!r.skies.empty() && skySats <= kMaxSatellitesWithSky) {
    Json& skies = doc["skies"] = Json::array();
    for (const auto& sky : r.skies) {
      Json& one = skies.emplace_back(Json::array());
      for (const auto& s : sky) {
        one.push_back(Json::array({s.sat.str(), jsonRounded(static_cast<double>(s.azimuthDeg), 1),
                                   jsonRounded(static_cast<double>(s.elevationDeg), 1), static_cast<int>(s.status),
                                   s.usable ? 1 : 0}));
      }
    }
  }
  Json& fixLoss = doc["fix_loss"] = Json::array();
  for (const auto& loss : firstFixLoss(r)) {
    fixLoss.push_back(loss ? Json::array({static_cast<unsigned long long>(loss->waypoint),
                                          static_cast<unsigned long long>(loss->time)})
                           : Json(nullptr));
  }
  std::string data = jsonText(doc);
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
