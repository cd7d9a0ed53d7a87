#pragma once
// What `gnssray info` reports about a map, as text or JSON (keys in docs/map-format.md).

#include "gnssray/voxel/voxel_map.hpp"

#include <cstdint>
#include <string>

namespace gnssray {

/// Human-readable description of a map. `fileName` and `fileBytes` describe where it was read
/// from (fileBytes 0 when unknown).
std::string mapInfoText(const VoxelMap& map, const std::string& fileName, std::uint64_t fileBytes);

/// The same as a JSON object. Keys: file, file_bytes, format_version, voxel_size_m,
/// anchor_ecef_m [x, y, z], anchor_lla [lat_deg, lon_deg, h_m], layers {building, foliage}
/// each {voxels, bricks, memory_bytes, index_min, index_max, bbox_ecef_m}, bbox_ecef_m
/// [min_x, min_y, min_z, max_x, max_y, max_z], bbox_lla [min_lat, min_lon, max_lat, max_lon],
/// height_range_m [min, max], terrain {resolution_m, columns, rows, first_cell_en,
/// measured_cells, filled_cells, bbox_lla, height_range_m} or null, provenance {...}.
/// Boxes are null for an empty map.
std::string mapInfoJson(const VoxelMap& map, const std::string& fileName, std::uint64_t fileBytes);

} // namespace gnssray
