// Trajectories and routes (CSV, GPX, KML) and the receiver position of each epoch from them.
#include "gnssray/validation/receiver_track.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geoid.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace gnssray {

namespace {

std::uint64_t lineAt(std::string_view text, std::size_t pos) {
  return static_cast<std::uint64_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n')) +
         1;
}

/// The value of attribute `name` in the tag text `tag` ("<trkpt lat="1" lon="2">"), or nullopt.
std::optional<std::string_view> attribute(std::string_view tag, std::string_view name) {
  for (std::size_t pos = tag.find(name); pos != std::string_view::npos; pos = tag.find(name, pos + 1)) {
    const bool startsWord = pos > 0 && std::isspace(static_cast<unsigned char>(tag[pos - 1])) != 0;
    std::size_t k = pos + name.size();
    while (k < tag.size() && tag[k] == ' ')
      ++k;
    if (!startsWord || k >= tag.size() || tag[k] != '=') continue;
    ++k;
    while (k < tag.size() && tag[k] == ' ')
      ++k;
    if (k >= tag.size() || (tag[k] != '"' && tag[k] != '\'')) continue;
    const auto end = tag.find(tag[k], k + 1);
    if (end == std::string_view::npos) return std::nullopt;
    return tag.substr(k + 1, end - k - 1);
  }
  return std::nullopt;
}

/// The text between <name ...> and </name> starting the search at `from`; npos when absent.
struct Element {
  std::size_t start = std::string_view::npos; ///< of '<'
  std::size_t end = std::string_view::npos;   ///< past the closing tag
  std::string_view tag;                       ///< the opening tag's text
  std::string_view body;
};

Element element(std::string_view text, std::string_view name, std::size_t from, std::size_t until) {
  Element e;
  const std::string open = "<" + std::string(name);
  for (std::size_t pos = text.find(open, from); pos != std::string_view::npos && pos < until;
       pos = text.find(open, pos + 1)) {
    const char next = pos + open.size() < text.size() ? text[pos + open.size()] : '\0';
    if (next != '>' && next != ' ' && next != '/' && std::isspace(static_cast<unsigned char>(next)) == 0) continue;
    const auto tagEnd = text.find('>', pos);
    if (tagEnd == std::string_view::npos) return e;
    e.start = pos;
    e.tag = text.substr(pos, tagEnd - pos + 1);
    if (text[tagEnd - 1] == '/') {
      e.end = tagEnd + 1;
      return e;
    }
    const std::string close = "</" + std::string(name) + ">";
    const auto closeAt = text.find(close, tagEnd);
    if (closeAt == std::string_view::npos) return e;
    e.body = text.substr(tagEnd + 1, closeAt - tagEnd - 1);
    e.end = closeAt + close.size();
    return e;
  }
  return e;
}

double number(std::string_view text, std::string_view what, const std::string& source, std::uint64_t line) {
  const auto v = parseDouble(trim(text));
  if (!v || !std::isfinite(*v)) {
    throw InputError(source, line, "expected " + std::string(what) + ", got '" + printable(trim(text), 40) + "'");
  }
  return *v;
}

void checkLatLon(double lat, double lon, const std::string& source, std::uint64_t line) {
  if (std::abs(lat) > 90.0 || lon < -180.0 || lon > 360.0) {
    throw InputError(source, line,
                     "expected a latitude in [-90, 90] and a longitude in [-180, 360] degrees, got " +
                         formatFixed(lat, 6) + ", " + formatFixed(lon, 6));
  }
}

GpsTime isoTime(std::string_view text, const std::string& source, std::uint64_t line) {
  try {
    return parseIso8601(trim(text), TimeScale::UTC);
  } catch (const Error& e) {
    throw InputError(source, line, std::string("expected an ISO 8601 time: ") + e.what());
  }
}

void parseGpx(std::string_view text, Track& t) {
  for (const char* name : {"trkpt", "rtept", "wpt"}) {
    for (Element e = element(text, name, 0, text.size()); e.start != std::string_view::npos;
         e = element(text, name, e.end, text.size())) {
      const auto line = lineAt(text, e.start);
      const auto lat = attribute(e.tag, "lat");
      const auto lon = attribute(e.tag, "lon");
      if (!lat || !lon) {
        throw InputError(t.source, line, std::string("GPX ") + name + " without lat and lon attributes");
      }
      TrackPoint p;
      p.latDeg = number(*lat, "a latitude (degrees)", t.source, line);
      p.lonDeg = number(*lon, "a longitude (degrees)", t.source, line);
      checkLatLon(p.latDeg, p.lonDeg, t.source, line);
      if (const Element ele = element(e.body, "ele", 0, e.body.size()); ele.start != std::string_view::npos) {
        p.heightM = number(ele.body, "a height (m)", t.source, line);
      }
      if (const Element time = element(e.body, "time", 0, e.body.size()); time.start != std::string_view::npos) {
        p.time = isoTime(time.body, t.source, line);
      }
      t.points.push_back(p);
      if (e.end == std::string_view::npos) break;
    }
    if (!t.points.empty()) return;
  }
}

/// One "lon,lat[,alt]" KML tuple.
TrackPoint kmlTuple(std::string_view tuple, char separator, bool absolute, const std::string& source,
                    std::uint64_t line) {
  const auto parts = split(trim(tuple), separator);
  std::vector<std::string_view> fields;
  for (const auto p : parts) {
    if (!trim(p).empty()) fields.push_back(p);
  }
  if (fields.size() < 2 || fields.size() > 3) {
    throw InputError(source, line, "expected KML coordinates lon,lat[,alt], got '" + printable(trim(tuple), 40) + "'");
  }
  TrackPoint p;
  p.lonDeg = number(fields[0], "a longitude (degrees)", source, line);
  p.latDeg = number(fields[1], "a latitude (degrees)", source, line);
  checkLatLon(p.latDeg, p.lonDeg, source, line);
  if (absolute && fields.size() == 3) {
    // KML altitudes are above the EGM96 geoid.
    p.heightM = number(fields[2], "an altitude (m)", source, line) + GeoidGrid::egm96().undulationM(p.latDeg, p.lonDeg);
  }
  return p;
}

bool absoluteAltitudes(std::string_view placemark) {
  const Element mode = element(placemark, "altitudeMode", 0, placemark.size());
  return mode.start != std::string_view::npos && trim(mode.body) == "absolute";
}

void parseKml(std::string_view text, Track& t) {
  // gx:Track: <when> times and <gx:coord> "lon lat alt" in the same order.
  for (Element track = element(text, "gx:Track", 0, text.size()); track.start != std::string_view::npos;
       track = element(text, "gx:Track", track.end, text.size())) {
    const bool absolute = absoluteAltitudes(track.body);
    std::vector<GpsTime> whens;
    for (Element w = element(track.body, "when", 0, track.body.size()); w.start != std::string_view::npos;
         w = element(track.body, "when", w.end, track.body.size())) {
      whens.push_back(isoTime(w.body, t.source, lineAt(text, track.start)));
    }
    std::size_t k = 0;
    for (Element c = element(track.body, "gx:coord", 0, track.body.size()); c.start != std::string_view::npos;
         c = element(track.body, "gx:coord", c.end, track.body.size()), ++k) {
      TrackPoint p = kmlTuple(c.body, ' ', absolute, t.source, lineAt(text, track.start));
      if (k < whens.size()) p.time = whens[k];
      t.points.push_back(p);
    }
    if (k != whens.size()) {
      throw InputError(t.source, lineAt(text, track.start),
                       "gx:Track with " + std::to_string(whens.size()) + " <when> and " + std::to_string(k) +
                           " <gx:coord>: expected one of each per point");
    }
    if (track.end == std::string_view::npos) break;
  }
  if (!t.points.empty()) return;
  // Points and lines: every <coordinates> in document order (a route of Point placemarks or a
  // LineString), each placemark's altitudeMode deciding its heights.
  for (Element pm = element(text, "Placemark", 0, text.size()); pm.start != std::string_view::npos;
       pm = element(text, "Placemark", pm.end, text.size())) {
    const bool absolute = absoluteAltitudes(pm.body);
    for (Element c = element(pm.body, "coordinates", 0, pm.body.size()); c.start != std::string_view::npos;
         c = element(pm.body, "coordinates", c.end, pm.body.size())) {
      for (const auto tuple : split(c.body, ' ')) {
        for (const auto piece : split(tuple, '\n')) {
          if (!trim(piece).empty())
            t.points.push_back(kmlTuple(piece, ',', absolute, t.source, lineAt(text, pm.start)));
        }
      }
      if (c.end == std::string_view::npos) break;
    }
    if (pm.end == std::string_view::npos) break;
  }
}

void parseCsv(std::string_view text, Track& t) {
  const auto lines = split(text, '\n');
  std::vector<std::string> names;
  int time = -1, lat = -1, lon = -1, h = -1;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    auto line = trim(lines[n]);
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line, ',');
    if (names.empty()) {
      for (std::size_t k = 0; k < f.size(); ++k) {
        std::string name(trim(f[k]));
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
        names.push_back(name);
        const int i = static_cast<int>(k);
        if (name == "time" || name == "time_utc" || name == "timestamp") time = i;
        if (name == "lat" || name == "latitude" || name == "lat_deg") lat = i;
        if (name == "lon" || name == "longitude" || name == "lon_deg" || name == "lng") lon = i;
        if (name == "h" || name == "height" || name == "h_m" || name == "height_m" || name == "ele") h = i;
      }
      if (lat < 0 || lon < 0) {
        throw InputError(t.source, n + 1,
                         "expected a CSV header naming lat and lon (and time, h), got '" + printable(line, 60) + "'");
      }
      continue;
    }
    const auto get = [&](int i) {
      return i >= 0 && static_cast<std::size_t>(i) < f.size() ? f[i] : std::string_view{};
    };
    TrackPoint p;
    p.latDeg = number(get(lat), "a latitude (degrees)", t.source, n + 1);
    p.lonDeg = number(get(lon), "a longitude (degrees)", t.source, n + 1);
    checkLatLon(p.latDeg, p.lonDeg, t.source, n + 1);
    if (h >= 0 && !trim(get(h)).empty()) p.heightM = number(get(h), "a height (m)", t.source, n + 1);
    if (time >= 0) p.time = isoTime(get(time), t.source, n + 1);
    t.points.push_back(p);
  }
}

} // namespace

bool Track::timed() const {
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].time || (k > 0 && !(*points[k - 1].time < *points[k].time))) return false;
  }
  return !points.empty();
}

Track parseTrack(std::string_view text, const std::string& source) {
  Track t;
  t.source = source;
  const auto head = text.substr(0, std::min<std::size_t>(text.size(), 4096));
  if (head.find("<gpx") != std::string_view::npos) {
    t.format = "GPX";
    parseGpx(text, t);
  } else if (head.find("<kml") != std::string_view::npos) {
    t.format = "KML";
    parseKml(text, t);
  } else {
    t.format = "CSV";
    parseCsv(text, t);
  }
  if (t.points.empty()) {
    throw InputError(source, 0,
                     "no points in this " + t.format +
                         " file: expected GPX trkpt/rtept/wpt, KML gx:Track or coordinates, or CSV rows lat,lon");
  }
  return t;
}

Track readTrack(const std::filesystem::path& path) { return parseTrack(readTextFile(path), path.string()); }

namespace {

Placement onTrajectory(const ReceiverPlacement& pl, GpsTime t) {
  const auto& pts = pl.track.points;
  const auto it =
      std::lower_bound(pts.begin(), pts.end(), t, [](const TrackPoint& p, GpsTime x) { return *p.time < x; });
  const auto ecef = [](const TrackPoint& p) { return geodeticToEcef({p.latDeg, p.lonDeg, p.heightM.value_or(0.0)}); };
  Placement out;
  if (it != pts.end() && *it->time == t) {
    out.ecef = ecef(*it);
  } else if (it != pts.begin() && it != pts.end() && *it->time - *(it - 1)->time <= 2.0 * pl.maxGapS) {
    const double f = (t - *(it - 1)->time) / (*it->time - *(it - 1)->time);
    out.ecef = (1.0 - f) * ecef(*(it - 1)) + f * ecef(*it);
  } else {
    out.skipReason = "epoch outside the trajectory's times (or in a gap of it)";
  }
  return out;
}

Placement onRoute(const ReceiverPlacement& pl, const std::optional<Eigen::Vector3d>& own) {
  Placement out;
  if (!own) {
    out.skipReason = "epoch without a fix to snap to the route";
    return out;
  }
  const auto& pts = pl.track.points;
  const EnuFrame frame(Geodetic{pts.front().latDeg, pts.front().lonDeg, 0.0});
  const auto plane = [&](const Eigen::Vector3d& ecef) { return Eigen::Vector2d(frame.toEnu(ecef).head<2>()); };
  const Eigen::Vector2d p = plane(*own);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d nearest = p;
  Eigen::Vector2d a = plane(geodeticToEcef({pts.front().latDeg, pts.front().lonDeg, 0.0}));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Eigen::Vector2d b = plane(geodeticToEcef({pts[k].latDeg, pts[k].lonDeg, 0.0}));
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double f = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + f * ab;
    if ((p - q).norm() < best) {
      best = (p - q).norm();
      nearest = q;
    }
    a = b;
  }
  out.snapDistanceM = best;
  if (best > pl.snapMaxM) {
    out.skipReason = "fix farther than --snap-max from the route";
    return out;
  }
  // The snapped point keeps the fix's height (lifted to --agl after, when asked).
  const Geodetic fix = ecefToGeodetic(*own);
  Geodetic snapped = ecefToGeodetic(frame.toEcef(Eigen::Vector3d(nearest.x(), nearest.y(), 0.0)));
  snapped.heightM = fix.heightM;
  out.ecef = geodeticToEcef(snapped);
  return out;
}

} // namespace

Placement placeReceiver(const ReceiverPlacement& pl, GpsTime t, const std::optional<Eigen::Vector3d>& own) {
  Placement out;
  switch (pl.mode) {
  case ReceiverPlacement::Mode::Fixes:
    out.ecef = own;
    if (!own) out.skipReason = "epoch without a receiver position";
    break;
  case ReceiverPlacement::Mode::Trajectory: out = onTrajectory(pl, t); break;
  case ReceiverPlacement::Mode::Route: out = onRoute(pl, own); break;
  }
  if (out.ecef && pl.aglM) {
    Geodetic g = ecefToGeodetic(*out.ecef);
    const auto ground = pl.ground ? pl.ground(g) : std::nullopt;
    if (!ground) {
      out.ecef.reset();
      out.skipReason = "no ground height at the receiver for --agl";
      return out;
    }
    g.heightM = *ground + *pl.aglM;
    out.ecef = geodeticToEcef(g);
  }
  return out;
}

} // namespace gnssray
