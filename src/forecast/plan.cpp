#include "gnssray/forecast/plan.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include "core/json.hpp"

#include <GeographicLib/Geodesic.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace gnssray {

namespace {

// `where` names the record when there is no line ("feature 2 (/features/1/geometry/coordinates): ").
void checkLatLon(double lat, double lon, const std::string& file, std::uint64_t line, const std::string& where = "") {
  if (!(lat >= -90.0 && lat <= 90.0) || !(lon >= -180.0 && lon <= 360.0)) {
    throw InputError(file, line,
                     where + "latitude " + formatFixed(lat, 6) + " / longitude " + formatFixed(lon, 6) +
                         " out of range; expected degrees, latitude in [-90, 90], longitude in [-180, 360]");
  }
}

Plan loadCsv(const std::filesystem::path& path) {
  const std::string text = readTextFile(path);
  const std::string file = path.string();
  Plan plan;
  plan.source = file;
  int latCol = 0, lonCol = 1, altCol = -1, nameCol = -1;
  bool headerSeen = false;
  std::uint64_t lineNo = 0;
  for (auto lineView : split(text, '\n')) {
    ++lineNo;
    const auto line = trim(lineView);
    if (line.empty() || line.front() == '#') {
      continue;
    }
    const auto fields = split(line, ',');
    if (!headerSeen && plan.waypoints.empty() && !parseDouble(fields[0])) {
      // A header line: columns by name.
      headerSeen = true;
      latCol = lonCol = altCol = nameCol = -1;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const auto f = toLower(trim(fields[i]));
        if (f == "lat" || f == "latitude" || f == "lat_deg")
          latCol = static_cast<int>(i);
        else if (f == "lon" || f == "lng" || f == "longitude" || f == "lon_deg")
          lonCol = static_cast<int>(i);
        else if (f == "alt" || f == "altitude" || f == "alt_m" || f == "height")
          altCol = static_cast<int>(i);
        else if (f == "name" || f == "id" || f == "waypoint")
          nameCol = static_cast<int>(i);
      }
      if (latCol < 0 || lonCol < 0) {
        throw InputError(file, lineNo,
                         "CSV header must name the columns lat and lon (found '" + printable(line) + "')");
      }
      continue;
    }
    const auto field = [&](int col) -> std::string_view {
      return col >= 0 && static_cast<std::size_t>(col) < fields.size() ? trim(fields[static_cast<std::size_t>(col)])
                                                                       : std::string_view();
    };
    const auto lat = parseDouble(field(latCol));
    const auto lon = parseDouble(field(lonCol));
    if (!lat || !lon) {
      throw InputError(file, lineNo,
                       "expected lat,lon[,alt][,name] with numeric latitude and longitude, got '" + printable(line) +
                           "'");
    }
    checkLatLon(*lat, *lon, file, lineNo);
    Waypoint wp;
    wp.latDeg = *lat;
    wp.lonDeg = *lon;
    if (headerSeen) {
      if (altCol >= 0 && !field(altCol).empty()) {
        const auto alt = parseDouble(field(altCol));
        if (!alt) {
          throw InputError(file, lineNo, "altitude '" + printable(field(altCol)) + "' is not a number");
        }
        wp.altM = *alt;
      }
      wp.name = std::string(field(nameCol));
    } else {
      // No header: lat,lon then an optional numeric altitude and an optional name.
      std::size_t next = 2;
      if (fields.size() > next) {
        if (const auto alt = parseDouble(fields[next])) {
          wp.altM = *alt;
          ++next;
        }
      }
      if (fields.size() > next) {
        wp.name = std::string(trim(fields[next]));
      }
    }
    if (wp.name.empty()) {
      wp.name = "WP" + std::to_string(plan.waypoints.size() + 1);
    }
    plan.waypoints.push_back(std::move(wp));
  }
  return plan;
}

// Errors about the content of a parsed GeoJSON plan name the value by its JSON Pointer (RFC 6901,
// "/features/1/geometry"), after the human-readable `where` ("feature 2"): nlohmann's DOM keeps no
// line numbers.
struct GeoJsonSource {
  std::string file;

  static std::string at(const std::string& where, const std::string& pointer) {
    if (where.empty()) {
      return pointer.empty() ? "" : pointer + ": ";
    }
    return where + (pointer.empty() ? "" : " (" + pointer + ")") + ": ";
  }
  [[noreturn]] void fail(const std::string& where, const std::string& pointer, const std::string& what) const {
    throw InputError(file, 0, at(where, pointer) + what);
  }
};

const Json* member(const Json& object, const char* key) {
  if (!object.is_object()) {
    return nullptr;
  }
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

Waypoint positionToWaypoint(const Json& pos, const GeoJsonSource& src, const std::string& pointer,
                            const std::string& where) {
  if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number()) {
    src.fail(where, pointer, "expected a position [lon, lat] or [lon, lat, alt]");
  }
  Waypoint wp;
  wp.lonDeg = pos[0].get<double>();
  wp.latDeg = pos[1].get<double>();
  if (pos.size() > 2 && pos[2].is_number()) {
    wp.altM = pos[2].get<double>();
  }
  checkLatLon(wp.latDeg, wp.lonDeg, src.file, 0, GeoJsonSource::at(where, pointer));
  return wp;
}

Plan loadGeoJson(const std::filesystem::path& path) {
  const GeoJsonSource src{path.string()};
  const Json doc = parseJson(readTextFile(path), src.file);
  Plan plan;
  plan.source = src.file;
  std::vector<std::pair<const Json*, std::string>> features; // with their JSON Pointers
  const Json* type = member(doc, "type");
  if (!type || !type->is_string()) {
    src.fail("", "", "GeoJSON object without a \"type\"");
  }
  if (*type == "FeatureCollection") {
    const Json* fs = member(doc, "features");
    if (!fs || !fs->is_array()) {
      src.fail("", fs ? "/features" : "", "FeatureCollection without a \"features\" array");
    }
    for (std::size_t n = 0; n < fs->size(); ++n) {
      features.emplace_back(&(*fs)[n], "/features/" + std::to_string(n));
    }
  } else {
    features.emplace_back(&doc, "");
  }
  for (std::size_t n = 0; n < features.size(); ++n) {
    const Json& f = *features[n].first;
    const std::string where = "feature " + std::to_string(n + 1);
    const Json* geom = member(f, "geometry");
    std::string geomPointer = features[n].second + "/geometry";
    if (!geom) {
      geom = &f; // a bare geometry
      geomPointer = features[n].second;
    }
    std::string base;
    const Json* props = member(f, "properties");
    if (const Json* name = props ? member(*props, "name") : nullptr; name && name->is_string()) {
      base = name->get<std::string>();
    }
    const Json* gtype = member(*geom, "type");
    const Json* coords = member(*geom, "coordinates");
    if (!gtype || !gtype->is_string() || !coords) {
      src.fail(where, geomPointer, "expected a geometry with \"type\" and \"coordinates\"");
    }
    const std::string gt = gtype->get<std::string>();
    const std::string coordsPointer = geomPointer + "/coordinates";
    if (gt == "Point") {
      Waypoint wp = positionToWaypoint(*coords, src, coordsPointer, where);
      wp.name = base.empty() ? "WP" + std::to_string(plan.waypoints.size() + 1) : base;
      plan.waypoints.push_back(std::move(wp));
    } else if (gt == "LineString" || gt == "MultiPoint") {
      if (!coords->is_array()) {
        src.fail(where, coordsPointer, gt + " coordinates must be an array of positions");
      }
      for (std::size_t k = 0; k < coords->size(); ++k) {
        Waypoint wp = positionToWaypoint((*coords)[k], src, coordsPointer + "/" + std::to_string(k),
                                         where + " vertex " + std::to_string(k + 1));
        wp.name =
            (base.empty() ? "WP" + std::to_string(plan.waypoints.size() + 1) : base + "-" + std::to_string(k + 1));
        plan.waypoints.push_back(std::move(wp));
      }
    } else {
      src.fail(where, geomPointer + "/type",
               "geometry type " + gt + " is not supported; expected Point, MultiPoint or LineString");
    }
  }
  return plan;
}

// Minimal KML reading: the text of <name> and <coordinates> inside each <Placemark>, and
// whether the coordinates belong to a <Point> or a <LineString>.
std::string_view tagContent(std::string_view s, std::string_view tag, std::size_t& pos) {
  const std::string open = "<" + std::string(tag);
  const std::string close = "</" + std::string(tag) + ">";
  while (true) {
    const auto a = s.find(open, pos);
    if (a == std::string_view::npos) {
      pos = std::string_view::npos;
      return {};
    }
    const char after = a + open.size() < s.size() ? s[a + open.size()] : '\0';
    if (after != '>' && after != ' ' && after != '\t' && after != '\n' && after != '\r') {
      pos = a + open.size(); // a longer tag name with the same prefix
      continue;
    }
    const auto gt = s.find('>', a);
    const auto b = s.find(close, gt);
    if (gt == std::string_view::npos || b == std::string_view::npos) {
      pos = std::string_view::npos;
      return {};
    }
    pos = b + close.size();
    return s.substr(gt + 1, b - gt - 1);
  }
}

std::string stripNamespaces(std::string_view s) {
  // "<kml:Placemark>" -> "<Placemark>": some exporters prefix every element.
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '<') {
      std::size_t j = i + 1;
      if (j < s.size() && s[j] == '/') {
        out += '/';
        ++j;
      }
      std::size_t k = j;
      while (k < s.size() && (std::isalnum(static_cast<unsigned char>(s[k])) || s[k] == '_' || s[k] == '-')) {
        ++k;
      }
      if (k < s.size() && s[k] == ':' && k > j) {
        i = k; // skip "prefix:"
      } else {
        i = j - 1;
      }
    }
  }
  return out;
}

Plan loadKml(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = stripNamespaces(readTextFile(path));
  Plan plan;
  plan.source = file;
  std::size_t pos = 0;
  std::size_t placemarks = 0;
  while (true) {
    const std::string_view pm = tagContent(text, "Placemark", pos);
    if (pos == std::string_view::npos) {
      break;
    }
    ++placemarks;
    std::size_t p = 0;
    std::string name(trim(tagContent(pm, "name", p)));
    const bool isLine = pm.find("<LineString") != std::string_view::npos;
    const bool isPoint = pm.find("<Point") != std::string_view::npos;
    if (!isLine && !isPoint) {
      continue; // polygons and other placemarks are not waypoints
    }
    p = 0;
    const std::string_view coords = tagContent(pm, "coordinates", p);
    if (p == std::string_view::npos) {
      throw InputError(file, 0, "Placemark " + std::to_string(placemarks) + " has no <coordinates>");
    }
    std::size_t k = 0;
    std::string tuple;
    const auto flush = [&]() {
      if (tuple.empty()) {
        return;
      }
      const auto parts = split(tuple, ',');
      const auto lon = parts.size() >= 2 ? parseDouble(parts[0]) : std::nullopt;
      const auto lat = parts.size() >= 2 ? parseDouble(parts[1]) : std::nullopt;
      if (!lon || !lat) {
        throw InputError(file, 0,
                         "Placemark " + std::to_string(placemarks) + ": coordinates tuple '" + printable(tuple) +
                             "', expected lon,lat[,alt]");
      }
      Waypoint wp;
      wp.lonDeg = *lon;
      wp.latDeg = *lat;
      if (parts.size() > 2) {
        if (const auto alt = parseDouble(parts[2])) {
          wp.altM = *alt;
        }
      }
      checkLatLon(wp.latDeg, wp.lonDeg, file, 0);
      ++k;
      if (isLine) {
        wp.name = (name.empty() ? "WP" + std::to_string(plan.waypoints.size() + 1) : name + "-" + std::to_string(k));
      } else {
        wp.name = name.empty() ? "WP" + std::to_string(plan.waypoints.size() + 1) : name;
      }
      plan.waypoints.push_back(std::move(wp));
      tuple.clear();
    };
    for (char c : coords) {
      if (c == ' ' || c == '\n' || c == '\t' || c == '\r') {
        flush();
      } else {
        tuple += c;
      }
    }
    flush();
  }
  if (placemarks == 0) {
    throw InputError(file, 0, "no <Placemark> found; expected KML with Point or LineString placemarks");
  }
  return plan;
}

} // namespace

Plan loadPlan(const std::filesystem::path& path) {
  const std::string ext = toLower(path.extension().string());
  Plan plan;
  if (ext == ".csv" || ext == ".txt") {
    plan = loadCsv(path);
  } else if (ext == ".geojson" || ext == ".json") {
    plan = loadGeoJson(path);
  } else if (ext == ".kml") {
    plan = loadKml(path);
  } else {
    throw InputError(path.string(), 0, "unknown plan format '" + ext + "'; expected .csv, .geojson, .json or .kml");
  }
  if (plan.waypoints.empty()) {
    throw InputError(path.string(), 0, "the plan holds no waypoints");
  }
  return plan;
}

Plan gridPlan(double minLatDeg, double minLonDeg, double maxLatDeg, double maxLonDeg, double spacingM,
              std::size_t maxPoints) {
  if (!(spacingM > 0.0)) {
    throw ConfigurationError("grid spacing must be a positive number of metres");
  }
  if (!(maxLatDeg > minLatDeg) || !(maxLonDeg > minLonDeg) || minLatDeg < -90 || maxLatDeg > 90) {
    throw ConfigurationError("grid box must have MINLAT < MAXLAT and MINLON < MAXLON (degrees)");
  }
  const Geodetic centre{(minLatDeg + maxLatDeg) / 2, (minLonDeg + maxLonDeg) / 2, 0.0};
  const EnuFrame frame(centre);
  const Eigen::Vector3d sw = frame.toEnu(geodeticToEcef({minLatDeg, minLonDeg, 0.0}));
  const Eigen::Vector3d ne = frame.toEnu(geodeticToEcef({maxLatDeg, maxLonDeg, 0.0}));
  const int cols = static_cast<int>(std::floor((ne.x() - sw.x()) / spacingM + 1e-9)) + 1;
  const int rows = static_cast<int>(std::floor((ne.y() - sw.y()) / spacingM + 1e-9)) + 1;
  if (static_cast<double>(cols) * rows > static_cast<double>(maxPoints)) {
    throw ConfigurationError("the grid would hold " + std::to_string(static_cast<long long>(cols) * rows) +
                             " points; the limit is " + std::to_string(maxPoints));
  }
  Plan plan;
  plan.ordered = false;
  plan.gridColumns = cols;
  plan.gridRows = rows;
  plan.source = "grid " + formatFixed(minLatDeg, 6) + "," + formatFixed(minLonDeg, 6) + " to " +
                formatFixed(maxLatDeg, 6) + "," + formatFixed(maxLonDeg, 6) + " every " + formatFixed(spacingM, 2) +
                " m";
  plan.waypoints.reserve(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector3d enu(sw.x() + c * spacingM, sw.y() + r * spacingM, 0.0);
      // Project onto the ellipsoid by taking the geodetic position of the tangent-plane point.
      const Geodetic g = ecefToGeodetic(frame.toEcef(enu));
      plan.waypoints.push_back({"R" + std::to_string(r) + "C" + std::to_string(c), g.latDeg, g.lonDeg, std::nullopt});
    }
  }
  return plan;
}

Plan parseGridPlan(std::string_view text) {
  const auto parts = split(text, ',');
  std::vector<double> v;
  for (auto p : parts) {
    const auto d = parseDouble(p);
    if (!d) {
      break;
    }
    v.push_back(*d);
  }
  if (v.size() != 5 || parts.size() != 5) {
    throw ConfigurationError("--grid: expected MINLAT,MINLON,MAXLAT,MAXLON,SPACING_M, got '" + std::string(text) + "'");
  }
  return gridPlan(v[0], v[1], v[2], v[3], v[4]);
}

Plan densify(const Plan& plan, double spacingM) {
  if (!plan.ordered || plan.waypoints.size() < 2) {
    return plan;
  }
  if (!(spacingM > 0.0)) {
    throw ConfigurationError("densification spacing must be a positive number of metres");
  }
  const auto& geod = GeographicLib::Geodesic::WGS84();
  Plan out = plan;
  out.waypoints.clear();
  for (std::size_t n = 0; n + 1 < plan.waypoints.size(); ++n) {
    const auto& a = plan.waypoints[n];
    const auto& b = plan.waypoints[n + 1];
    out.waypoints.push_back(a);
    double dist = 0, az1 = 0, az2 = 0;
    geod.Inverse(a.latDeg, a.lonDeg, b.latDeg, b.lonDeg, dist, az1, az2);
    const int steps = static_cast<int>(std::ceil(dist / spacingM - 1e-9));
    for (int s = 1; s < steps; ++s) {
      Waypoint wp;
      geod.Direct(a.latDeg, a.lonDeg, az1, s * spacingM, wp.latDeg, wp.lonDeg);
      wp.name = a.name + "+" + formatFixed(s * spacingM, 0) + "m";
      if (a.altM && b.altM) {
        wp.altM = *a.altM + (*b.altM - *a.altM) * (s * spacingM / dist);
      }
      out.waypoints.push_back(std::move(wp));
    }
  }
  out.waypoints.push_back(plan.waypoints.back());
  return out;
}

std::string_view altitudeModeName(AltitudeMode mode) {
  switch (mode) {
  case AltitudeMode::Agl: return "agl";
  case AltitudeMode::Ellipsoidal: return "ellipsoidal";
  case AltitudeMode::Msl: return "msl";
  }
  return "?";
}

std::vector<double> parseAltitudes(std::string_view text) {
  const auto bad = [&]() {
    throw ConfigurationError(
        "--altitudes: expected a list such as 0,10,20 or a range START:STOP:STEP such as 0:40:10, got '" +
        std::string(text) + "'");
  };
  std::vector<double> out;
  if (text.find(':') != std::string_view::npos) {
    const auto parts = split(text, ':');
    if (parts.size() != 3) bad();
    const auto a = parseDouble(parts[0]), b = parseDouble(parts[1]), s = parseDouble(parts[2]);
    if (!a || !b || !s || !std::isfinite(*a) || !std::isfinite(*b) || !std::isfinite(*s) || !(*s > 0) || *b < *a) bad();
    // Compared before the cast: a tiny step over a long range would overflow std::size_t.
    const double steps = std::floor((*b - *a) / *s + 1e-9);
    if (!(steps < 10000.0)) bad();
    const auto n = static_cast<std::size_t>(steps) + 1;
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back(*a + static_cast<double>(i) * *s);
    }
    return out;
  }
  for (auto p : split(text, ',')) {
    const auto v = parseDouble(p);
    if (!v) bad();
    out.push_back(*v); // non-finite values are the caller's to range-check (the command does)
  }
  if (out.empty()) bad();
  return out;
}

} // namespace gnssray
