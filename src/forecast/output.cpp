#include "gnssray/forecast/output.hpp"
#include "gnssray/forecast/writers.hpp"

#include "forecast/output_parts.hpp"

#include "core/json.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geoid.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace gnssray {

namespace {

std::string num(double v, int decimals) { return std::isfinite(v) ? formatFixed(v, decimals) : "NaN"; }
/// A DOP quantile: "inf" when it falls on events without a solution.
std::string quantileText(double v) { return std::isinf(v) ? "inf" : num(v, 3); }

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) {
    return s;
  }
  std::string out = "\"";
  for (char c : s) {
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}

std::vector<char> requestedSystems(const ForecastResult& r) {
  std::vector<char> out;
  for (char c : kKnownSystems) {
    if (r.sky.systems.find(c) != std::string::npos) {
      out.push_back(c);
    }
  }
  return out;
}

std::size_t systemSlot(char c) { return kKnownSystems.find(c); }

} // namespace

std::string forecastCsvHeader(const ForecastResult& r) {
  const auto systems = requestedSystems(r);
  std::string out = "waypoint,lat_deg,lon_deg,alt_m,height_m,time,n_above_mask,n_clear,n_attenuated,n_blocked,n_usable,"
                    "gdop,pdop,hdop,vdop,class";
  for (char c : systems) {
    out += std::string(",n_above_") + c;
  }
  const bool prob = !r.probabilistic.empty();
  if (prob) {
    out += ",p_fix,e_usable,gdop_p50,gdop_p90,hdop_p50,hdop_p90,p_gdop_lt3,p_gdop_3_4,p_gdop_4_5,p_gdop_5_6,"
           "p_gdop_6_7,p_gdop_7_8,p_gdop_gt8";
  }
  out += "\n";
  return out;
}

std::string forecastCsvRows(const ForecastResult& r) {
  const auto systems = requestedSystems(r);
  const bool prob = !r.probabilistic.empty();
  std::string out;
  std::vector<std::string> timeText;
  for (const auto& t : r.times) {
    timeText.push_back(formatIso8601Utc(t));
  }
  for (std::size_t w = 0; w < r.plan.waypoints.size(); ++w) {
    const auto& wp = r.plan.waypoints[w];
    const std::string head =
        csvField(wp.name) + "," + formatFixed(wp.latDeg, 8) + "," + formatFixed(wp.lonDeg, 8) + ",";
    for (std::size_t a = 0; a < r.altitudesM.size(); ++a) {
      const std::string alt =
          formatFixed(r.altitudesM[a], 2) + "," + formatFixed(r.heightsM[r.pointIndex(w, a)], 3) + ",";
      for (std::size_t t = 0; t < r.times.size(); ++t) {
        const Estimate& e = r.at(w, a, t);
        out += head + alt + timeText[t] + "," + std::to_string(e.aboveMask) + "," + std::to_string(e.clear) + "," +
               std::to_string(e.attenuated) + "," + std::to_string(e.blocked) + "," + std::to_string(e.usable) + "," +
               num(e.gdop, 3) + "," + num(e.pdop, 3) + "," + num(e.hdop, 3) + "," + num(e.vdop, 3) + "," +
               std::string(forecastClassName(e.cls));
        for (char c : systems) {
          out += "," + std::to_string(e.aboveMaskBySystem[systemSlot(c)]);
        }
        if (prob) {
          const auto& q = r.probabilistic[r.pointIndex(w, a) * r.times.size() + t];
          out += "," + formatFixed(q.pFix, 4) + "," + formatFixed(q.expectedUsable, 3) + "," + quantileText(q.gdopP50) +
                 "," + quantileText(q.gdopP90) + "," + quantileText(q.hdopP50) + "," + quantileText(q.hdopP90);
          for (const float b : q.gdopBins) {
            out += "," + formatFixed(b, 4);
          }
        }
        out += "\n";
      }
    }
  }
  return out;
}

std::string forecastCsv(const ForecastResult& r) { return forecastCsvHeader(r) + forecastCsvRows(r); }

std::string summaryCsvHeader(const ForecastResult& r) {
  const auto n = std::to_string(r.availability.minUsable);
  const auto h = formatFixed(r.availability.hdopMax, 1);
  return "waypoint,lat_deg,lon_deg,alt_m,height_m,min_usable,mean_usable,frac_usable_ge_" + n + ",frac_hdop_lt_" + h +
         ",worst_time\n";
}

std::string summaryCsvRows(const ForecastResult& r) {
  const auto sums = summarize(r);
  std::string out;
  for (std::size_t w = 0; w < r.plan.waypoints.size(); ++w) {
    const auto& wp = r.plan.waypoints[w];
    for (std::size_t a = 0; a < r.altitudesM.size(); ++a) {
      const auto& s = sums[r.pointIndex(w, a)];
      out += csvField(wp.name) + "," + formatFixed(wp.latDeg, 8) + "," + formatFixed(wp.lonDeg, 8) + "," +
             formatFixed(r.altitudesM[a], 2) + "," + formatFixed(r.heightsM[r.pointIndex(w, a)], 3) + "," +
             std::to_string(s.minUsable) + "," + formatFixed(s.meanUsable, 3) + "," +
             formatFixed(s.fractionAtLeastN, 4) + "," + formatFixed(s.fractionHdopBelow, 4) + "," +
             (r.times.empty() ? std::string() : formatIso8601Utc(r.times[s.worstTimeIndex])) + "\n";
    }
  }
  return out;
}

std::string summaryCsv(const ForecastResult& r) { return summaryCsvHeader(r) + summaryCsvRows(r); }

namespace {

/// Calls `each` with the feature of every (waypoint, altitude) in order, one at a time (a feature
/// holds its whole time series: a block's features together would hold every estimate again).
template <class Each>
void forEachGeoJsonFeature(const ForecastResult& r, Each each) {
  const auto sums = summarize(r);
  for (std::size_t i = 0; i < r.plan.waypoints.size(); ++i) {
    const auto& wp = r.plan.waypoints[i];
    for (std::size_t a = 0; a < r.altitudesM.size(); ++a) {
      const std::size_t p = r.pointIndex(i, a);
      Json props = {{"waypoint", wp.name},
                    {"alt_m", jsonRounded(r.altitudesM[a], 2)},
                    {"height_m", jsonRounded(r.heightsM[p], 3)},
                    {"min_usable", sums[p].minUsable},
                    {"mean_usable", jsonRounded(sums[p].meanUsable, 3)},
                    {"availability", jsonRounded(sums[p].fractionHdopBelow, 4)}};
      const auto series = [&](const char* key, auto get) {
        Json& s = props[key] = Json::array();
        for (std::size_t t = 0; t < r.times.size(); ++t) {
          s.push_back(get(r.at(i, a, t)));
        }
      };
      series("n_usable", [](const Estimate& e) { return static_cast<int>(e.usable); });
      series("n_above_mask", [](const Estimate& e) { return static_cast<int>(e.aboveMask); });
      series("n_blocked", [](const Estimate& e) { return static_cast<int>(e.blocked); });
      series("hdop", [](const Estimate& e) { return jsonRounded(static_cast<double>(e.hdop), 3); });
      series("class", [](const Estimate& e) { return forecastClassName(e.cls); });
      Json coords = {jsonRounded(wp.lonDeg, 8), jsonRounded(wp.latDeg, 8), jsonRounded(r.heightsM[p], 3)};
      each(Json{{"type", "Feature"},
                {"geometry", {{"type", "Point"}, {"coordinates", std::move(coords)}}},
                {"properties", std::move(props)}});
    }
  }
}

Json geoJsonFeatures(const ForecastResult& r) {
  Json features = Json::array();
  forEachGeoJsonFeature(r, [&](Json&& f) { features.push_back(std::move(f)); });
  return features;
}

Json geoJsonDocument(const ForecastResult& r, Json features) {
  Json times = Json::array();
  for (const auto& t : r.times) {
    times.push_back(formatIso8601Utc(t));
  }
  return {{"type", "FeatureCollection"},
          {"properties",
           {{"orbits", r.orbitDescription},
            {"approximate", r.approximate},
            {"model", r.modelDescription},
            {"map", r.mapDescription},
            {"altitude_mode", altitudeModeName(r.altitudeMode)},
            {"times", std::move(times)}}},
          {"features", std::move(features)}};
}

} // namespace

std::string forecastGeoJson(const ForecastResult& r) { return jsonText(geoJsonDocument(r, geoJsonFeatures(r))); }

std::pair<std::string, std::string> forecastGeoJsonEnvelope(const ForecastResult& r) {
  // The document ends with its (last) member "features" and a line feed; an empty array there
  // splits it.
  const std::string doc = jsonText(geoJsonDocument(r, Json::array()));
  const std::string tail = "]}\n";
  if (doc.size() < tail.size() + 1 || doc.compare(doc.size() - tail.size() - 1, tail.size() + 1, "[" + tail) != 0) {
    throw ProcessingError("the GeoJSON envelope does not end with its feature array");
  }
  return {doc.substr(0, doc.size() - tail.size()), tail};
}

std::string forecastGeoJsonFeatures(const ForecastResult& r) {
  std::string out;
  forEachGeoJsonFeature(r, [&](Json&& f) {
    if (!out.empty()) {
      out += ',';
    }
    std::string one = jsonText(f);
    one.pop_back(); // jsonText ends every document with a line feed
    out += one;
  });
  return out;
}

std::string forecastKmlHeader(const ForecastResult& r) {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
                    "<Document>\n<name>gnssray forecast</name>\n";
  out += "<description>" + xmlEscape(r.orbitDescription + "; " + r.modelDescription) +
         (r.approximate ? " (APPROXIMATE: " + orbitApproximateReason(r.orbitDescription) + ")" : "") +
         "</description>\n";
  // KML colours are aabbggrr.
  const std::pair<const char*, const char*> styles[] = {
      {"red", "ff2827d6"}, {"yellow", "ff00ddff"}, {"green", "ff2ca02c"}, {"grey", "ff8c8c8c"}};
  for (const auto& [name, colour] : styles) {
    out += std::string("<Style id=\"") + name + "\"><IconStyle><color>" + colour +
           "</color><scale>0.8</scale><Icon><href>http://maps.google.com/mapfiles/kml/shapes/shaded_dot.png</href>"
           "</Icon></IconStyle><LineStyle><color>" +
           colour + "</color><width>2</width></LineStyle></Style>\n";
  }
  return out;
}

std::string forecastKmlFolders(const ForecastResult& r) {
  std::string out;
  const double step = r.times.size() > 1 ? r.times[1] - r.times[0] : 0.0;
  for (std::size_t w = 0; w < r.plan.waypoints.size(); ++w) {
    const auto& wp = r.plan.waypoints[w];
    double undulation = 0.0;
    try {
      undulation = GeoidGrid::egm96().undulationM(wp.latDeg, wp.lonDeg);
    } catch (const Error&) {
      undulation = 0.0; // without the grid, heights are written as ellipsoidal (documented)
    }
    for (std::size_t a = 0; a < r.altitudesM.size(); ++a) {
      const double msl = r.heightsM[r.pointIndex(w, a)] - undulation;
      out += "<Folder><name>" + xmlEscape(wp.name) + " " + formatFixed(r.altitudesM[a], 1) + " m " +
             std::string(altitudeModeName(r.altitudeMode)) + "</name>\n";
      for (std::size_t t = 0; t < r.times.size(); ++t) {
        const Estimate& e = r.at(w, a, t);
        out += "<Placemark><name>" + std::to_string(e.usable) + "</name>";
        if (step > 0) {
          out += "<TimeSpan><begin>" + formatIso8601Utc(r.times[t]) + "</begin><end>" +
                 formatIso8601Utc(r.times[t] + step) + "</end></TimeSpan>";
        } else {
          out += "<TimeStamp><when>" + formatIso8601Utc(r.times[t]) + "</when></TimeStamp>";
        }
        out += "<styleUrl>#" + std::string(forecastClassName(e.cls)) + "</styleUrl><description>" +
               std::to_string(e.usable) + " usable of " + std::to_string(e.aboveMask) + " above the mask, HDOP " +
               num(e.hdop, 2) +
               "</description><Point><extrude>1</extrude><altitudeMode>absolute</altitudeMode>"
               "<coordinates>" +
               formatFixed(wp.lonDeg, 8) + "," + formatFixed(wp.latDeg, 8) + "," + formatFixed(msl, 2) +
               "</coordinates></Point></Placemark>\n";
      }
      out += "</Folder>\n";
    }
  }
  return out;
}

std::string forecastKmlFooter() { return "</Document>\n</kml>\n"; }

std::string forecastKml(const ForecastResult& r) {
  return forecastKmlHeader(r) + forecastKmlFolders(r) + forecastKmlFooter();
}

ForecastOutputReport writeForecastOutputs(const ForecastResult& r, const std::filesystem::path& outDir,
                                          const RasterOptions& rasters) {
  std::vector<const ForecastOutputKind*> kinds;
  for (const auto& k : forecastOutputKinds()) {
    kinds.push_back(&k);
  }
  const ForecastOutputTarget target{outDir, &r.plan, r.altitudesM, rasters};
  return writeOutputs(kinds, target, [&](const auto& add) { add(r); });
}

} // namespace gnssray
