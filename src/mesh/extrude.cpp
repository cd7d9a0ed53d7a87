// extrudeFootprints: footprints read, taken into one CRS and a local metric frame, checked, given
// a top and a base from the sources in order, and written as LoD1 CityJSON.
#include "gnssray/mesh/footprints.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/elevation/elevation.hpp"

#include "mesh/cityjson_writer.hpp"
#include "mesh/footprint_geometry.hpp"
#include "mesh/footprint_lidar.hpp"
#include "mesh/footprint_source.hpp"
#include "mesh/model_readers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace gnssray {

const char* heightSourceName(HeightSource source) {
  switch (source) {
  case HeightSource::Attribute: return "attribute";
  case HeightSource::Levels: return "levels";
  case HeightSource::Geometry: return "geometry";
  case HeightSource::Lidar: return "lidar";
  case HeightSource::Default: return "default";
  }
  return "?";
}

const char* baseSourceName(BaseSource source) {
  switch (source) {
  case BaseSource::Attribute: return "attribute";
  case BaseSource::Dem: return "dem";
  case BaseSource::Lidar: return "lidar";
  case BaseSource::Fixed: return "fixed";
  }
  return "?";
}

namespace {

template <typename Source, std::size_t N>
std::vector<Source> parseSources(const std::string& text, const char* what, const char* (*name)(Source)) {
  std::vector<Source> out;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < N; ++k)
    names.emplace_back(name(static_cast<Source>(k)));
  for (auto word : split(text, ',')) {
    word = trim(word);
    const auto it = std::find(names.begin(), names.end(), std::string(word));
    if (it == names.end()) {
      throw ConfigurationError(std::string(what) + ": unknown source '" + printable(word) + "' (expected " +
                               join(names, ", ") + ")");
    }
    const auto s = static_cast<Source>(it - names.begin());
    if (std::find(out.begin(), out.end(), s) != out.end()) {
      throw ConfigurationError(std::string(what) + ": source '" + *it + "' given twice");
    }
    out.push_back(s);
  }
  if (out.empty()) throw ConfigurationError(std::string(what) + ": expected at least one source");
  return out;
}

} // namespace

std::vector<HeightSource> parseHeightSources(const std::string& text) {
  return parseSources<HeightSource, kHeightSourceCount>(text, "height sources", heightSourceName);
}

std::vector<BaseSource> parseBaseSources(const std::string& text) {
  return parseSources<BaseSource, kBaseSourceCount>(text, "base sources", baseSourceName);
}

std::string FootprintReport::summary(std::size_t maxSkippedListed) const {
  std::string out = "footprints: " + std::to_string(footprints) + " read, " + std::to_string(written) + " extruded, " +
                    std::to_string(skipped.size()) + " skipped\n";
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < kHeightSourceCount; ++k) {
    if (heights[k] > 0)
      parts.push_back(std::string(heightSourceName(static_cast<HeightSource>(k))) + " " + std::to_string(heights[k]));
  }
  out += "heights from: " + (parts.empty() ? std::string("-") : join(parts, ", ")) + "\n";
  parts.clear();
  for (std::size_t k = 0; k < kBaseSourceCount; ++k) {
    if (bases[k] > 0)
      parts.push_back(std::string(baseSourceName(static_cast<BaseSource>(k))) + " " + std::to_string(bases[k]));
  }
  out += "bases from: " + (parts.empty() ? std::string("-") : join(parts, ", ")) + "\n";
  if (lidarPoints > 0 || lidarWithoutRoof > 0 || lidarWithoutGround > 0) {
    out += "lidar: " + std::to_string(lidarPoints) + " points read; " + std::to_string(lidarWithoutRoof) +
           " footprints without roof points, " + std::to_string(lidarWithoutGround) + " without ground points\n";
  }
  if (demWithout > 0) out += "dem: " + std::to_string(demWithout) + " footprints outside it or on no data\n";
  out += "crs: " + outputCrs + " (" + crsDescription + ")\n";
  for (const auto& w : warnings)
    out += "warning: " + w + "\n";
  for (std::size_t k = 0; k < skipped.size() && k < maxSkippedListed; ++k) {
    out += "skipped " + skipped[k].id + " (" + skipped[k].where + "): " + skipped[k].reason + "\n";
  }
  if (skipped.size() > maxSkippedListed) {
    out += "... and " + std::to_string(skipped.size() - maxSkippedListed) + " more skipped\n";
  }
  return out;
}

namespace {

/// One footprint on its way through the extrusion.
struct Work {
  const Footprint* source = nullptr;
  const FootprintFile* file = nullptr;
  std::string id;
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> polygons; ///< output CRS, cleaned and oriented
  std::vector<std::vector<Ring2>> local;                           ///< the same in the local frame (m)
  std::vector<std::vector<Eigen::Vector2d>> outlineLatLon;         ///< outer rings' vertices (degrees)
  Eigen::Vector2d centroidLatLon = Eigen::Vector2d::Zero();
  std::string problem;
  // Candidate values (output datum, m); NaN when the source has none.
  double demBase = std::nan(""), lidarRoof = std::nan(""), lidarGround = std::nan("");
  std::size_t roofPoints = 0, groundPoints = 0;
};

/// The CRS of the output and the transformation its heights go through.
struct OutputCrs {
  std::string definition;
  bool geographic = false;
  std::unique_ptr<CrsTransformer> crs;
};

/// The vertical CRS of a file's CRS (or its override), "" when it has none or cannot be read.
std::string verticalOf(const std::string& fileCrs, const CrsOptions& options) {
  const std::string def = options.crsOverride.empty() ? fileCrs : options.crsOverride;
  if (def.empty() || toLower(def.substr(0, 4)) == "enu:") return "";
  return describeCrs(def).vertical;
}

OutputCrs outputCrs(const std::string& footprintCrs, const CrsOptions& crs, const FootprintOptions& options,
                    const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const std::filesystem::path& file) {
  const CrsSummary f = describeCrs(footprintCrs);
  OutputCrs out;
  out.geographic = f.geographic;
  out.definition = footprintCrs;
  if (f.vertical.empty() && crs.heights != HeightMode::Ellipsoidal) {
    // 2-D footprints: the lidar's vertical datum, else the DEM's, else EGM96.
    std::string vertical;
    if (!options.lidar.empty())
      vertical = verticalOf(openPointCloud(options.lidar.front())->info().crsWkt, options.lidarCrs);
    if (vertical.empty() && !options.dem.empty())
      vertical = verticalOf(readRasterInfo(options.dem).crs, options.demCrs);
    if (vertical.empty()) vertical = "EPSG:5773";
    out.definition = compoundCrs(f.horizontal, vertical);
  }
  CloudInfo info;
  info.path = file;
  info.crsWkt = out.definition;
  info.crsSource = "footprints";
  info.minXyz = Eigen::Vector3d(lo.x(), lo.y(), 0.0);
  info.maxXyz = Eigen::Vector3d(hi.x(), hi.y(), 0.0);
  info.hasBounds = true;
  CrsOptions heights;
  heights.heights = crs.heights;
  out.crs = std::make_unique<CrsTransformer>(info, heights);
  return out;
}

/// Drops repeated vertices (1 mm apart in the local frame) and orients a ring in both frames.
void cleanRing(std::vector<Eigen::Vector3d>& ring, Ring2& local, bool outer) {
  std::vector<Eigen::Vector3d> r;
  Ring2 l;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    if (!l.empty() && (local[i] - l.back()).norm() < 1e-3) continue;
    r.push_back(ring[i]);
    l.push_back(local[i]);
  }
  while (l.size() > 1 && (l.front() - l.back()).norm() < 1e-3) {
    l.pop_back();
    r.pop_back();
  }
  if ((signedArea(l) > 0.0) != outer) {
    std::reverse(r.begin(), r.end());
    std::reverse(l.begin(), l.end());
  }
  ring = std::move(r);
  local = std::move(l);
}

} // namespace

namespace {

/// Takes the vertices of files in another CRS into the footprints' CRS (through ECEF).
void reproject(FootprintFile& file, const std::string& footprintCrs, const CrsOptions& crs) {
  CloudInfo from;
  from.path = file.path;
  from.crsWkt = file.crs;
  from.crsSource = file.crsSource;
  CloudInfo to = from;
  to.crsWkt = footprintCrs;
  CrsOptions heights;
  heights.heights = crs.heights;
  const CrsTransformer a(from, heights), b(to, heights);
  for (auto& fp : file.footprints) {
    for (auto& poly : fp.polygons) {
      for (auto& ring : poly.rings) {
        std::vector<LidarPoint> pts(ring.size());
        for (std::size_t k = 0; k < ring.size(); ++k)
          pts[k] = {ring[k].x(), ring[k].y(), std::isfinite(ring[k].z()) ? ring[k].z() : 0.0};
        std::vector<Eigen::Vector3d> ecef(pts.size()), xyz(pts.size());
        a.toEcef(pts, ecef);
        b.fromEcef(ecef, xyz);
        for (std::size_t k = 0; k < ring.size(); ++k)
          ring[k] = Eigen::Vector3d(xyz[k].x(), xyz[k].y(), std::isfinite(ring[k].z()) ? xyz[k].z() : std::nan(""));
      }
    }
  }
  file.crs = footprintCrs;
}

/// The footprints as work items: rings in the local frame, checked and oriented.
std::vector<Work> prepare(const std::vector<FootprintFile>& files, const OutputCrs& out, EnuFrame& frame) {
  std::vector<Work> work;
  std::vector<LidarPoint> pts;
  for (const auto& file : files) {
    for (const auto& fp : file.footprints) {
      Work w;
      w.source = &fp;
      w.file = &file;
      w.id = fp.id;
      for (const auto& poly : fp.polygons) {
        w.polygons.push_back(poly.rings);
        for (const auto& ring : poly.rings) {
          for (const auto& p : ring)
            pts.push_back({p.x(), p.y(), 0.0});
        }
      }
      work.push_back(std::move(w));
    }
  }
  std::vector<Eigen::Vector3d> ecef(pts.size());
  out.crs->toEcef(pts, ecef);
  std::vector<Geodetic> geo(ecef.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < ecef.size(); ++k) {
    geo[k] = ecefToGeodetic(ecef[k]);
    mean += ecef[k] / static_cast<double>(ecef.size());
  }
  const Geodetic c = ecef.empty() ? Geodetic{} : ecefToGeodetic(mean);
  frame = EnuFrame(Geodetic{c.latDeg, c.lonDeg, 0.0});
  std::size_t k = 0;
  for (auto& w : work) {
    for (auto& poly : w.polygons) {
      std::vector<Ring2> local;
      for (std::size_t r = 0; r < poly.size(); ++r) {
        Ring2 l;
        if (r == 0) w.outlineLatLon.emplace_back();
        for (std::size_t i = 0; i < poly[r].size(); ++i, ++k) {
          l.push_back(footEastNorth(frame, geo[k].latDeg, geo[k].lonDeg));
          if (r == 0) w.outlineLatLon.back().emplace_back(geo[k].latDeg, geo[k].lonDeg);
        }
        cleanRing(poly[r], l, r == 0);
        local.push_back(std::move(l));
      }
      if (w.problem.empty()) w.problem = polygonProblem(local);
      w.local.push_back(std::move(local));
    }
    if (w.polygons.empty()) {
      w.problem = w.source->otherGeometries.empty()
                      ? "empty geometry"
                      : "no polygon (its geometry: " + join(w.source->otherGeometries, ", ") + ")";
    }
    if (w.problem.empty()) {
      const Eigen::Vector2d cen = PlanarFootprint(w.local).centroid();
      const Geodetic g = ecefToGeodetic(frame.toEcef(Eigen::Vector3d(cen.x(), cen.y(), 0.0)));
      w.centroidLatLon = Eigen::Vector2d(g.latDeg, g.lonDeg);
    }
  }
  return work;
}

/// Ellipsoidal heights (m) at latitudes/longitudes into the output datum's heights.
std::vector<double> toOutputHeights(const OutputCrs& out, const std::vector<Eigen::Vector2d>& at,
                                    const std::vector<double>& h) {
  std::vector<double> z(h.size(), std::nan(""));
  std::vector<Eigen::Vector3d> ecef;
  std::vector<std::size_t> which;
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (!std::isfinite(h[k])) continue;
    ecef.push_back(geodeticToEcef({at[k].x(), at[k].y(), h[k]}));
    which.push_back(k);
  }
  std::vector<Eigen::Vector3d> xyz(ecef.size());
  out.crs->fromEcef(ecef, xyz);
  for (std::size_t n = 0; n < which.size(); ++n)
    z[which[n]] = xyz[n].z();
  return z;
}

/// The DEM base of every footprint: the floor percentile of the DEM along its outer rings (each
/// vertex and points every DEM pixel along the edges).
void demBases(std::vector<Work>& work, const FootprintOptions& options, const OutputCrs& out,
              std::vector<std::string>& warnings) {
  LatLonBox box{90.0, 180.0, -90.0, -180.0};
  for (const auto& w : work) {
    for (const auto& ring : w.outlineLatLon) {
      for (const auto& p : ring)
        box = box.united({p.x(), p.y(), p.x(), p.y()});
    }
  }
  if (box.southDeg > box.northDeg) return;
  ElevationOptions eo;
  eo.crs = options.demCrs;
  eo.region = box.grown(50.0);
  const ElevationRaster dem(options.dem, RasterValues::Elevation, eo);
  for (const auto& wtext : dem.warnings())
    warnings.push_back(wtext);
  constexpr double kMetresPerDegree = 111320.0;
  const double stepDeg = std::max(dem.pixelSizeM(), 0.5) / kMetresPerDegree;
  std::vector<Eigen::Vector2d> centres;
  std::vector<double> bases;
  for (auto& w : work) {
    if (!w.problem.empty()) continue;
    std::vector<Eigen::Vector2d> at;
    for (const auto& o : w.outlineLatLon) {
      for (std::size_t i = 0; i < o.size(); ++i) {
        const Eigen::Vector2d a = o[i], b = o[(i + 1) % o.size()];
        const Eigen::Vector2d d((b - a).x(), (b - a).y() * std::cos(a.x() * M_PI / 180.0));
        const int n = std::clamp(static_cast<int>(std::ceil(d.norm() / stepDeg)), 1, 256);
        for (int k = 0; k < n; ++k)
          at.push_back(a + (b - a) * (static_cast<double>(k) / n));
      }
    }
    std::vector<double> h(at.size());
    dem.sample(at, h);
    HeightAccumulator acc;
    for (const double v : h) {
      if (std::isfinite(v)) acc.add(v);
    }
    centres.push_back(w.centroidLatLon);
    bases.push_back(acc.count() > 0 ? acc.percentile(options.floorPercentile) : std::nan(""));
  }
  const auto z = toOutputHeights(out, centres, bases);
  std::size_t n = 0;
  for (auto& w : work) {
    if (w.problem.empty()) w.demBase = z[n++];
  }
}

/// The lidar roof and ground of every footprint.
std::uint64_t lidarHeights(std::vector<Work>& work, const FootprintOptions& options, const OutputCrs& out,
                           const EnuFrame& frame, std::vector<std::string>& warnings) {
  std::vector<LidarFootprint> shapes;
  std::vector<std::size_t> which;
  for (std::size_t k = 0; k < work.size(); ++k) {
    if (!work[k].problem.empty()) continue;
    shapes.push_back({PlanarFootprint(work[k].local), {}, {}});
    which.push_back(k);
  }
  const std::uint64_t points = accumulateLidar(options, frame, shapes, warnings);
  std::vector<Eigen::Vector2d> at;
  std::vector<double> roof, ground;
  for (std::size_t n = 0; n < shapes.size(); ++n) {
    Work& w = work[which[n]];
    w.roofPoints = shapes[n].roof.count();
    w.groundPoints = shapes[n].ground.count();
    at.push_back(w.centroidLatLon);
    roof.push_back(w.roofPoints >= std::max<std::size_t>(options.minRoofPoints, 1)
                       ? shapes[n].roof.percentile(options.roofPercentile)
                       : std::nan(""));
    ground.push_back(w.groundPoints > 0 ? shapes[n].ground.percentile(options.floorPercentile) : std::nan(""));
  }
  const auto zr = toOutputHeights(out, at, roof);
  const auto zg = toOutputHeights(out, at, ground);
  for (std::size_t n = 0; n < which.size(); ++n) {
    work[which[n]].lidarRoof = zr[n];
    work[which[n]].lidarGround = zg[n];
  }
  return points;
}

} // namespace

namespace {

/// The sources in order: the given ones (each checked to be configured) or the configured ones.
struct Orders {
  std::vector<HeightSource> heights;
  std::vector<BaseSource> bases;
  bool kmlFirst = false; ///< the KML altitudes first, for the files that have them
};

Orders sourceOrders(const FootprintOptions& o, bool anyAltitudes) {
  Orders out;
  const auto configured = [&](HeightSource s) {
    switch (s) {
    case HeightSource::Attribute: return !o.heightField.empty();
    case HeightSource::Levels: return !o.levelsField.empty();
    case HeightSource::Geometry: return true;
    case HeightSource::Lidar: return !o.lidar.empty();
    case HeightSource::Default: return o.defaultHeightM.has_value();
    }
    return false;
  };
  const auto baseConfigured = [&](BaseSource s) {
    switch (s) {
    case BaseSource::Attribute: return !o.baseField.empty();
    case BaseSource::Dem: return !o.dem.empty();
    case BaseSource::Lidar: return !o.lidar.empty();
    case BaseSource::Fixed: return o.groundHeightM.has_value();
    }
    return false;
  };
  static const char* const kHeightOption[] = {"a height field", "a levels field", "", "lidar files",
                                              "a default height"};
  static const char* const kBaseOption[] = {"a base field", "a DEM", "lidar files", "a ground height"};
  for (const auto s : o.heightOrder) {
    if (!configured(s)) {
      throw ConfigurationError(std::string("height source '") + heightSourceName(s) + "' is listed but no " +
                               kHeightOption[static_cast<std::size_t>(s)] + " is given");
    }
  }
  for (const auto s : o.baseOrder) {
    if (!baseConfigured(s)) {
      throw ConfigurationError(std::string("base source '") + baseSourceName(s) + "' is listed but no " +
                               kBaseOption[static_cast<std::size_t>(s)] + " is given");
    }
  }
  out.heights = o.heightOrder;
  if (out.heights.empty()) {
    for (const auto s : {HeightSource::Attribute, HeightSource::Levels, HeightSource::Lidar, HeightSource::Default}) {
      if (configured(s)) out.heights.push_back(s);
    }
  }
  out.kmlFirst = o.kmlAltitudesFirst &&
                 std::find(out.heights.begin(), out.heights.end(), HeightSource::Geometry) == out.heights.end();
  out.bases = o.baseOrder;
  if (out.bases.empty()) {
    for (const auto s : {BaseSource::Attribute, BaseSource::Dem, BaseSource::Lidar, BaseSource::Fixed}) {
      if (baseConfigured(s)) out.bases.push_back(s);
    }
  }
  if (out.heights.empty() && !(anyAltitudes && out.kmlFirst)) {
    throw ConfigurationError("no source for the buildings' heights: give a height field, a levels field, lidar files "
                             "or a default height (the footprints have no KML altitudes)");
  }
  if (out.bases.empty()) {
    throw ConfigurationError("no source for the buildings' bases: give a ground height, a DEM, lidar files or a "
                             "base field");
  }
  return out;
}

/// An attribute as a number: numeric fields as they are, text such as "12.5" or "12 m" read.
std::optional<double> attributeNumber(const Footprint& fp, const std::string& name, std::string& why) {
  for (const auto& f : fp.attributes) {
    if (f.name != name) continue;
    if (f.number && std::isfinite(*f.number)) return f.number;
    std::string_view t = trim(f.text);
    if (t.size() > 1 && t.back() == 'm') t = trim(t.substr(0, t.size() - 1));
    if (const auto v = parseDouble(t); v && std::isfinite(*v)) return v;
    why = "attribute '" + name + "' is not a number ('" + printable(f.text) + "')";
    return std::nullopt;
  }
  why = "no attribute '" + name + "'";
  return std::nullopt;
}

struct Resolved {
  bool ok = false;
  double base = 0.0, top = 0.0;
  HeightSource height = HeightSource::Default;
  BaseSource baseSource = BaseSource::Fixed;
  std::string reason;
};

std::optional<double> baseFrom(BaseSource s, const Work& w, const FootprintOptions& o, std::string& why) {
  switch (s) {
  case BaseSource::Attribute: return attributeNumber(*w.source, o.baseField, why);
  case BaseSource::Dem:
    if (std::isfinite(w.demBase)) return w.demBase;
    why = "the DEM has no value along its outline";
    return std::nullopt;
  case BaseSource::Lidar:
    if (std::isfinite(w.lidarGround)) return w.lidarGround;
    why = "no lidar ground point within " + formatFixed(o.groundBufferM, 1) + " m of its outline";
    return std::nullopt;
  case BaseSource::Fixed: return o.groundHeightM;
  }
  return std::nullopt;
}

/// The top from one source: {value, absolute?}.
std::optional<std::pair<double, bool>> topFrom(HeightSource s, const Work& w, const FootprintOptions& o,
                                               std::string& why) {
  const auto positive = [&](std::optional<double> v, const char* what) -> std::optional<std::pair<double, bool>> {
    if (!v) return std::nullopt;
    if (!(*v > 0.0)) {
      why = std::string(what) + " is not above 0 (" + formatFixed(*v, 3) + ")";
      return std::nullopt;
    }
    return std::pair{*v, false};
  };
  switch (s) {
  case HeightSource::Attribute: return positive(attributeNumber(*w.source, o.heightField, why), "the height");
  case HeightSource::Levels: {
    const auto levels = attributeNumber(*w.source, o.levelsField, why);
    return positive(levels ? std::optional<double>(*levels * o.levelHeightM) : std::nullopt, "the levels' height");
  }
  case HeightSource::Geometry: {
    const auto& polys = w.source->polygons;
    const std::string mode = polys.empty() ? "" : polys.front().altitudeMode;
    double z = -std::numeric_limits<double>::infinity();
    for (const auto& poly : w.polygons) {
      for (const auto& ring : poly) {
        for (const auto& p : ring)
          z = std::max(z, std::isfinite(p.z()) ? p.z() : -std::numeric_limits<double>::infinity());
      }
    }
    if (!std::isfinite(z)) {
      why = "its geometry has no altitudes";
      return std::nullopt;
    }
    if (mode == "relativeToGround") return positive(z, "its relativeToGround altitude");
    if (mode == "absolute" || (mode.empty() && !w.file->altitudeModes)) return std::pair{z, true};
    why = "altitudeMode " + (mode.empty() ? std::string("clampToGround") : mode) + " gives no height";
    return std::nullopt;
  }
  case HeightSource::Lidar:
    if (std::isfinite(w.lidarRoof)) return std::pair{w.lidarRoof, true};
    why = std::to_string(w.roofPoints) + " lidar roof points inside it";
    return std::nullopt;
  case HeightSource::Default: return positive(o.defaultHeightM, "the default height");
  }
  return std::nullopt;
}

Resolved resolve(const Work& w, const Orders& orders, const FootprintOptions& o) {
  Resolved r;
  std::vector<std::string> whys;
  bool haveBase = false;
  for (const auto s : orders.bases) {
    std::string why;
    if (const auto v = baseFrom(s, w, o, why)) {
      r.base = *v;
      r.baseSource = s;
      haveBase = true;
      break;
    }
    whys.push_back(std::string(baseSourceName(s)) + ": " + why);
  }
  if (!haveBase) {
    r.reason = "no base height (" + join(whys, "; ") + ")";
    return r;
  }
  whys.clear();
  std::vector<HeightSource> heights = orders.heights;
  if (orders.kmlFirst && w.file->altitudeModes) heights.insert(heights.begin(), HeightSource::Geometry);
  for (const auto s : heights) {
    std::string why;
    if (const auto v = topFrom(s, w, o, why)) {
      r.top = v->second ? v->first : r.base + v->first;
      r.height = s;
      if (!(r.top > r.base + 0.01)) {
        r.reason = "its top (" + formatFixed(r.top, 3) + " m, from " + heightSourceName(s) +
                   ") is not above its base (" + formatFixed(r.base, 3) + " m, from " + baseSourceName(r.baseSource) +
                   ")";
        return r;
      }
      r.ok = true;
      return r;
    }
    whys.push_back(std::string(heightSourceName(s)) + ": " + why);
  }
  r.reason = "no height (" + join(whys, "; ") + ")";
  return r;
}

} // namespace

namespace {

void checkOptions(const FootprintOptions& o) {
  const auto range = [](double v, double lo, double hi, const char* what, const char* unit) {
    if (!(v >= lo && v <= hi)) {
      throw ConfigurationError(std::string(what) + ": expected " + formatFixed(lo, 0) + " to " + formatFixed(hi, 0) +
                               unit + ", got " + formatFixed(v, 3));
    }
  };
  range(o.roofPercentile, 0.0, 100.0, "roof percentile", "");
  range(o.floorPercentile, 0.0, 100.0, "floor percentile", "");
  range(o.groundBufferM, 0.0, 1000.0, "ground buffer", " m");
  range(o.levelHeightM, 0.0, 100.0, "level height", " m");
  if (o.defaultHeightM) range(*o.defaultHeightM, 0.0, 10000.0, "default height", " m");
  if (o.groundHeightM) range(*o.groundHeightM, -12000.0, 10000.0, "ground height", " m");
}

/// Makes ids unique (a second "b" becomes "b_2") in the order of the footprints.
void uniqueIds(std::vector<Work>& work) {
  std::set<std::string> seen;
  for (auto& w : work) {
    if (w.id.empty()) w.id = "footprint";
    std::string id = w.id;
    for (int n = 2; !seen.insert(id).second; ++n)
      id = w.id + "_" + std::to_string(n);
    w.id = id;
  }
}

ExtrudedBuilding buildingOf(const Work& w, const Resolved& r) {
  ExtrudedBuilding b;
  b.id = w.id;
  b.attributes = w.source->attributes;
  b.gnssrayAttributes = {{"gnssray_height_source", heightSourceName(r.height)},
                         {"gnssray_base_source", baseSourceName(r.baseSource)}};
  for (const auto& poly : w.polygons) {
    std::vector<std::vector<Eigen::Vector2d>> rings;
    for (const auto& ring : poly) {
      std::vector<Eigen::Vector2d> xy;
      for (const auto& p : ring)
        xy.emplace_back(p.x(), p.y());
      rings.push_back(std::move(xy));
    }
    b.polygons.push_back(std::move(rings));
  }
  b.baseZ = r.base;
  b.topZ = r.top;
  return b;
}

} // namespace

ExtrudedCity extrudeFootprints(const std::vector<std::filesystem::path>& paths, const FootprintOptions& options,
                               const CrsOptions& crs) {
  checkOptions(options);
  if (paths.empty()) throw ConfigurationError("no footprint file given");
  std::vector<FootprintFile> files;
  bool anyAltitudes = false;
  for (const auto& path : paths) {
    files.push_back(readFootprintFile(path, options));
    anyAltitudes = anyAltitudes || files.back().altitudeModes;
  }
  const Orders orders = sourceOrders(options, anyAltitudes);
  const std::string footprintCrs = crs.crsOverride.empty() ? files.front().crs : crs.crsOverride;
  if (footprintCrs.empty()) {
    throw InputError(paths.front().string(), 0,
                     "declares no CRS; give the footprints' CRS (extrude --crs, or --mesh-crs where the footprints "
                     "are a --mesh; e.g. EPSG:28992)");
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (auto& file : files) {
    if (crs.crsOverride.empty() && file.crs != footprintCrs) {
      if (file.crs.empty())
        throw InputError(file.path.string(), 0,
                         "declares no CRS; give the footprints' CRS (extrude --crs, or --mesh-crs where "
                         "the footprints are a --mesh)");
      reproject(file, footprintCrs, crs);
    }
    for (const auto& fp : file.footprints) {
      for (const auto& poly : fp.polygons) {
        for (const auto& ring : poly.rings) {
          for (const auto& p : ring) {
            lo = lo.cwiseMin(p.head<2>());
            hi = hi.cwiseMax(p.head<2>());
          }
        }
      }
    }
  }
  const OutputCrs out = outputCrs(footprintCrs, crs, options, lo, hi, paths.front());
  ExtrudedCity city;
  FootprintReport& report = city.report;
  report.outputCrs = out.definition;
  report.crsDescription = out.crs->description();
  report.warnings = out.crs->warnings();
  EnuFrame frame;
  std::vector<Work> work = prepare(files, out, frame);
  report.footprints = work.size();
  uniqueIds(work);
  const auto uses = [&](auto list, auto source) { return std::find(list.begin(), list.end(), source) != list.end(); };
  if (uses(orders.bases, BaseSource::Dem)) demBases(work, options, out, report.warnings);
  if (uses(orders.bases, BaseSource::Lidar) || uses(orders.heights, HeightSource::Lidar)) {
    report.lidarPoints = lidarHeights(work, options, out, frame, report.warnings);
  }
  std::vector<ExtrudedBuilding> buildings;
  for (const auto& w : work) {
    if (!w.problem.empty()) {
      report.skipped.push_back({w.id, w.source->where, w.problem});
      continue;
    }
    if (uses(orders.bases, BaseSource::Dem) && !std::isfinite(w.demBase)) ++report.demWithout;
    if (!options.lidar.empty() && !std::isfinite(w.lidarRoof)) ++report.lidarWithoutRoof;
    if (!options.lidar.empty() && !std::isfinite(w.lidarGround)) ++report.lidarWithoutGround;
    const Resolved r = resolve(w, orders, options);
    if (!r.ok) {
      report.skipped.push_back({w.id, w.source->where, r.reason});
      continue;
    }
    ++report.heights[static_cast<std::size_t>(r.height)];
    ++report.bases[static_cast<std::size_t>(r.baseSource)];
    buildings.push_back(buildingOf(w, r));
  }
  report.written = buildings.size();
  if (buildings.empty()) {
    const std::string first = report.skipped.empty() ? "" : ": " + report.skipped.front().reason;
    throw InputError(paths.front().string(), 0,
                     "no footprint could be extruded (" + std::to_string(report.footprints) + " read" + first + ")");
  }
  std::vector<std::string> names;
  for (const auto& p : paths)
    names.push_back(p.filename().string());
  city.cityJson = writeCityJson(buildings, out.definition, out.geographic,
                                "LoD1 blocks extruded by gnssray from " + join(names, ", "));
  return city;
}

} // namespace gnssray
