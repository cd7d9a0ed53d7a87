#include "gnssray/voxel/map_info.hpp"

#include "gnssray/core/json.hpp"
#include "gnssray/core/text.hpp"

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

void index3(JsonWriter& j, const VoxelIndex& v) { j.beginArray().value(v.i).value(v.j).value(v.k).endArray(); }

void ecef3(JsonWriter& j, const Eigen::Vector3d& p) {
  j.beginArray().value(p.x(), kEcefDecimals).value(p.y(), kEcefDecimals).value(p.z(), kEcefDecimals).endArray();
}

} // namespace

std::string mapInfoText(const VoxelMap& map, const std::string& fileName, std::uint64_t fileBytes) {
  std::ostringstream out;
  const Geodetic a = map.anchorGeodetic();
  out << "map:        " << fileName;
  if (fileBytes) {
    out << " (" << mib(fileBytes) << ", format version " << kMapFormatVersion << ")";
  }
  out << "\nvoxel size: " << formatFixed(map.frame.voxelSizeM, 3) << " m\n"
      << "anchor:     ECEF " << ecefText(map.frame.anchorEcef) << " m = lat " << formatFixed(a.latDeg, kDegDecimals)
      << " lon " << formatFixed(a.lonDeg, kDegDecimals) << " h " << formatFixed(a.heightM, kHeightDecimals)
      << " m (WGS84 ellipsoidal)\n";
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto& layer = map.layers[l];
    out << "layer " << layerName(static_cast<Layer>(l)) << ": " << layer.voxelCount() << " voxels in "
        << layer.bricks().size() << " bricks (" << mib(layer.memoryBytes()) << ")";
    if (!layer.empty()) {
      out << ", index box " << indexText(layer.bounds().min) << " .. " << indexText(layer.bounds().max);
    }
    out << "\n";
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
  JsonWriter j;
  const Geodetic a = map.anchorGeodetic();
  j.beginObject();
  j.key("file").value(fileName);
  j.key("file_bytes").value(static_cast<unsigned long long>(fileBytes));
  j.key("format_version").value(static_cast<unsigned long long>(kMapFormatVersion));
  j.key("voxel_size_m").value(map.frame.voxelSizeM, 6);
  j.key("anchor_ecef_m");
  ecef3(j, map.frame.anchorEcef);
  j.key("anchor_lla")
      .beginArray()
      .value(a.latDeg, kDegDecimals)
      .value(a.lonDeg, kDegDecimals)
      .value(a.heightM, kHeightDecimals)
      .endArray();
  j.key("layers").beginObject();
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto& layer = map.layers[l];
    j.key(layerName(static_cast<Layer>(l))).beginObject();
    j.key("voxels").value(static_cast<unsigned long long>(layer.voxelCount()));
    j.key("bricks").value(static_cast<unsigned long long>(layer.bricks().size()));
    j.key("memory_bytes").value(static_cast<unsigned long long>(layer.memoryBytes()));
    if (layer.empty()) {
      j.key("index_min").null();
      j.key("index_max").null();
      j.key("bbox_ecef_m").null();
    } else {
      const auto& b = layer.bounds();
      j.key("index_min");
      index3(j, b.min);
      j.key("index_max");
      index3(j, b.max);
      j.key("bbox_ecef_m").beginArray();
      const Eigen::Vector3d lo = map.frame.toEcef(Eigen::Vector3d(b.min.i, b.min.j, b.min.k));
      const Eigen::Vector3d hi = map.frame.toEcef(Eigen::Vector3d(b.max.i + 1.0, b.max.j + 1.0, b.max.k + 1.0));
      for (const double v : {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()}) {
        j.value(v, kEcefDecimals);
      }
      j.endArray();
    }
    j.endObject();
  }
  j.endObject();
  j.key("bbox_ecef_m");
  if (const auto box = map.ecefBounds()) {
    j.beginArray();
    for (const double v : {(*box)[0].x(), (*box)[0].y(), (*box)[0].z(), (*box)[1].x(), (*box)[1].y(), (*box)[1].z()}) {
      j.value(v, kEcefDecimals);
    }
    j.endArray();
  } else {
    j.null();
  }
  const auto g = map.geodeticBounds();
  j.key("bbox_lla");
  if (g) {
    j.beginArray()
        .value(g->minLatDeg, kDegDecimals)
        .value(g->minLonDeg, kDegDecimals)
        .value(g->maxLatDeg, kDegDecimals)
        .value(g->maxLonDeg, kDegDecimals)
        .endArray();
    j.key("height_range_m")
        .beginArray()
        .value(g->minHeightM, kHeightDecimals)
        .value(g->maxHeightM, kHeightDecimals)
        .endArray();
  } else {
    j.null();
    j.key("height_range_m").null();
  }
  j.key("terrain");
  const auto& t = map.terrain;
  if (t.empty()) {
    j.null();
  } else {
    const auto b = t.boundsLatLon();
    const auto h = terrainHeights(t);
    j.beginObject();
    j.key("resolution_m").value(t.cellSizeM(), 6);
    j.key("columns").value(static_cast<unsigned long long>(t.columns()));
    j.key("rows").value(static_cast<unsigned long long>(t.rows()));
    j.key("first_cell_en").beginArray().value(t.firstCellEast()).value(t.firstCellNorth()).endArray();
    j.key("measured_cells").value(static_cast<unsigned long long>(t.measuredCount()));
    j.key("filled_cells").value(static_cast<unsigned long long>(t.cellCount() - t.measuredCount()));
    j.key("bbox_lla").beginArray();
    for (const double v : b) {
      j.value(v, kDegDecimals);
    }
    j.endArray();
    j.key("height_range_m").beginArray().value(h.min, kHeightDecimals).value(h.max, kHeightDecimals).endArray();
    j.endObject();
  }
  const auto& p = map.provenance;
  j.key("provenance").beginObject();
  j.key("gnssray_version").value(p.gnssrayVersion);
  j.key("created_utc").value(p.createdUtc);
  j.key("class_map").value(p.classMap);
  j.key("source_crs").value(p.sourceCrs);
  j.key("sources").beginArray();
  for (const auto& s : p.sources) {
    j.beginObject();
    j.key("path").value(s.path);
    j.key("format").value(s.format);
    j.key("role").value(s.role);
    j.key("points").value(static_cast<unsigned long long>(s.pointsRead));
    j.key("crs").value(s.crsDescription);
    j.endObject();
  }
  j.endArray();
  j.endObject();
  j.endObject();
  return j.str();
}

} // namespace gnssray
