#include "gnssray/voxel/map_info.hpp"

#include "gnssray/core/text.hpp"

#include "core/json.hpp"

#include <algorithm>
#include <sstream>

namespace gnssray {

namespace {

// Decimals: degrees to 1e-9 (0.1 mm), metres to 0.1 mm (ECEF) or 1 mm (heights).
constexpr int kDegDecimals = 9;
constexpr int kEcefDecimals = 4;
constexpr int kHeightDecimals = 3;

std::string mib(std::uint64_t bytes) { return formatFixed(static_cast<double>(bytes) / (1024.0 * 1024.0), 2) + " MiB"; }

std::string indexText(const VoxelIndex& v) {
  return "(" + std::to_string(v.i) + ", " + std::to_string(v.j) + ", " + std::to_string(v.k) + ")";
}

std::string ecefText(const Eigen::Vector3d& p) {
  return "(" + formatFixed(p.x(), 3) + ", " + formatFixed(p.y(), 3) + ", " + formatFixed(p.z(), 3) + ")";
}

struct TerrainHeights {
  double min = 0.0, max = 0.0;
};
TerrainHeights terrainHeights(const TerrainModel& t) {
  const auto range = t.heightRange();
  const double h0 = t.frame().originGeodetic().heightM;
  return {h0 + range[0], h0 + range[1]};
}

Json index3(const VoxelIndex& v) { return Json::array({v.i, v.j, v.k}); }

// Any number of values with the same decimals, as one array.
Json fixedArray(std::initializer_list<double> values, int decimals) {
  Json a = Json::array();
  for (const double v : values) {
    a.push_back(jsonRounded(v, decimals));
  }
  return a;
}

Json ecef3(const Eigen::Vector3d& p) { return fixedArray({p.x(), p.y(), p.z()}, kEcefDecimals); }

} // namespace

std::string mapInfoText(const VoxelMap& map, const std::string& fileName, std::uint64_t fileBytes) {
  std::ostringstream out;
  const Geodetic a = map.anchorGeodetic();
  out << "map:        " << fileName;
  if (fileBytes) {
    out << " (" << mib(fileBytes) << ", format version " << map.loadedFormatVersion << ")";
  }
  out << "\nvoxel size: " << formatFixed(map.frame.voxelSizeM, 3) << " m\n"
      << "anchor:     ECEF " << ecefText(map.frame.anchorEcef) << " m = lat " << formatFixed(a.latDeg, kDegDecimals)
      << " lon " << formatFixed(a.lonDeg, kDegDecimals) << " h " << formatFixed(a.heightM, kHeightDecimals)
      << " m (WGS84 ellipsoidal)\n";
  for (const MapLayer& l : map.layers) {
    const VoxelLayer& layer = l.voxels;
    out << "layer " << l.name;
    if (l.name != layerName(l.role)) {
      out << " (" << layerName(l.role) << ")";
    }
    out << ": " << layer.voxelCount() << " voxels in " << layer.bricks().size() << " bricks ("
        << mib(layer.memoryBytes()) << ")";
    if (!layer.empty()) {
      out << ", index box " << indexText(layer.bounds().min) << " .. " << indexText(layer.bounds().max);
    }
    out << "\n";
    for (const VoxelChannel& c : l.channels) {
      out << "  channel " << c.name << ": " << static_cast<unsigned>(c.components) << " x " << channelTypeName(c.type)
          << " per voxel (" << mib(c.data.size()) << ")";
      if (!c.description.empty()) {
        out << ", " << c.description;
      }
      out << "\n";
    }
  }
  if (const auto box = map.ecefBounds()) {
    out << "ECEF box:   " << ecefText((*box)[0]) << " .. " << ecefText((*box)[1]) << " m\n";
  }
  if (const auto g = map.geodeticBounds()) {
    out << "extent:     lat " << formatFixed(g->minLatDeg, 7) << " .. " << formatFixed(g->maxLatDeg, 7) << ", lon "
        << formatFixed(g->minLonDeg, 7) << " .. " << formatFixed(g->maxLonDeg, 7) << ", h "
        << formatFixed(g->minHeightM, 2) << " .. " << formatFixed(g->maxHeightM, 2) << " m\n";
  } else {
    out << "extent:     empty map\n";
  }
  const auto& t = map.terrain;
  if (t.empty()) {
    out << "terrain:    none (no ground points)\n";
  } else {
    const auto b = t.boundsLatLon();
    const auto h = terrainHeights(t);
    const std::uint64_t cells = t.cellCount();
    out << "terrain:    " << t.columns() << " x " << t.rows() << " cells of " << formatFixed(t.cellSizeM(), 2) << " m, "
        << t.measuredCount() << " measured, " << cells - t.measuredCount() << " filled; lat " << formatFixed(b[0], 7)
        << " .. " << formatFixed(b[2], 7) << ", lon " << formatFixed(b[1], 7) << " .. " << formatFixed(b[3], 7)
        << ", ground h " << formatFixed(h.min, 2) << " .. " << formatFixed(h.max, 2) << " m\n";
  }
  const auto& p = map.provenance;
  out << "created:    " << (p.createdUtc.empty() ? "unknown" : p.createdUtc) << " by gnssray "
      << (p.gnssrayVersion.empty() ? "unknown" : p.gnssrayVersion) << "\n"
      << "class map:  " << (p.classMap.empty() ? "unknown" : p.classMap) << "\n";
  for (const auto& s : p.sources) {
    out << "source:     " << s.path << " (" << s.role << ", " << s.pointsRead << " points"
        << (s.format.empty() ? "" : ", " + s.format) << ")" << (s.crsDescription.empty() ? "" : "; " + s.crsDescription)
        << "\n";
  }
  if (!p.sourceCrs.empty()) {
    std::string first = p.sourceCrs.substr(0, p.sourceCrs.find('\n'));
    if (first.size() > 100) {
      first = first.substr(0, 97) + "...";
    }
    out << "source CRS: " << first << "\n";
  }
  return out.str();
}

std::string mapInfoJson(const VoxelMap& map, const std::string& fileName, std::uint64_t fileBytes) {
  const Geodetic a = map.anchorGeodetic();
  Json j = {{"file", fileName},
            {"file_bytes", fileBytes},
            {"format_version", static_cast<unsigned long long>(map.loadedFormatVersion)},
            {"voxel_size_m", jsonRounded(map.frame.voxelSizeM, 6)},
            {"anchor_ecef_m", ecef3(map.frame.anchorEcef)},
            {"anchor_lla", Json::array({jsonRounded(a.latDeg, kDegDecimals), jsonRounded(a.lonDeg, kDegDecimals),
                                        jsonRounded(a.heightM, kHeightDecimals)})}};
  Json& layers = j["layers"] = Json::object();
  for (const MapLayer& l : map.layers) {
    const VoxelLayer& layer = l.voxels;
    Json channels = Json::array();
    for (const VoxelChannel& c : l.channels) {
      channels.push_back({{"name", c.name},
                          {"type", std::string(channelTypeName(c.type))},
                          {"components", static_cast<unsigned long long>(c.components)},
                          {"description", c.description}});
    }
    Json& o = layers[l.name] = {{"role", std::string(layerName(l.role))},
                                {"channels", std::move(channels)},
                                {"voxels", static_cast<unsigned long long>(layer.voxelCount())},
                                {"bricks", static_cast<unsigned long long>(layer.bricks().size())},
                                {"memory_bytes", static_cast<unsigned long long>(layer.memoryBytes())}};
    if (layer.empty()) {
      for (const char* key : {"index_min", "index_max", "bbox_ecef_m"}) {
        o[key] = nullptr;
      }
    } else {
      const auto& b = layer.bounds();
      o["index_min"] = index3(b.min);
      o["index_max"] = index3(b.max);
      const Eigen::Vector3d lo = map.frame.toEcef(Eigen::Vector3d(b.min.i, b.min.j, b.min.k));
      const Eigen::Vector3d hi = map.frame.toEcef(Eigen::Vector3d(b.max.i + 1.0, b.max.j + 1.0, b.max.k + 1.0));
      o["bbox_ecef_m"] = fixedArray({lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()}, kEcefDecimals);
    }
  }
  if (const auto box = map.ecefBounds()) {
    j["bbox_ecef_m"] = fixedArray(
        {(*box)[0].x(), (*box)[0].y(), (*box)[0].z(), (*box)[1].x(), (*box)[1].y(), (*box)[1].z()}, kEcefDecimals);
  } else {
    j["bbox_ecef_m"] = nullptr;
  }
  if (const auto g = map.geodeticBounds()) {
    j["bbox_lla"] = fixedArray({g->minLatDeg, g->minLonDeg, g->maxLatDeg, g->maxLonDeg}, kDegDecimals);
    j["height_range_m"] = fixedArray({g->minHeightM, g->maxHeightM}, kHeightDecimals);
  } else {
    j["bbox_lla"] = nullptr;
    j["height_range_m"] = nullptr;
  }
  const auto& t = map.terrain;
  if (t.empty()) {
    j["terrain"] = nullptr;
  } else {
    const auto b = t.boundsLatLon();
    const auto h = terrainHeights(t);
    j["terrain"] = {{"resolution_m", jsonRounded(t.cellSizeM(), 6)},
                    {"columns", static_cast<unsigned long long>(t.columns())},
                    {"rows", static_cast<unsigned long long>(t.rows())},
                    {"first_cell_en", Json::array({t.firstCellEast(), t.firstCellNorth()})},
                    {"measured_cells", static_cast<unsigned long long>(t.measuredCount())},
                    {"filled_cells", static_cast<unsigned long long>(t.cellCount() - t.measuredCount())},
                    {"bbox_lla", fixedArray({b[0], b[1], b[2], b[3]}, kDegDecimals)},
                    {"height_range_m", fixedArray({h.min, h.max}, kHeightDecimals)}};
  }
  const auto& p = map.provenance;
  Json sources = Json::array();
  for (const auto& s : p.sources) {
    sources.push_back({{"path", s.path},
                       {"format", s.format},
                       {"role", s.role},
                       {"points", static_cast<unsigned long long>(s.pointsRead)},
                       {"crs", s.crsDescription}});
  }
  j["provenance"] = {{"gnssray_version", p.gnssrayVersion},
                     {"created_utc", p.createdUtc},
                     {"class_map", p.classMap},
                     {"source_crs", p.sourceCrs},
                     {"sources", std::move(sources)}};
  return jsonText(j, 2);
}

} // namespace gnssray
