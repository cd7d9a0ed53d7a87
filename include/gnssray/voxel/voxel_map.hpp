#pragma once
// A voxel map: the building and foliage layers on one grid, the terrain model, and where it
// all came from. Saved to and loaded from our own versioned, checksummed .gvx format
// (docs/map-format.md).

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/terrain.hpp"
#include "gnssray/voxel/voxel_layer.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// One input of a map.
struct MapSourceRecord {
  std::string path;   ///< as given to the voxelizer
  std::string format; ///< e.g. "LAS 1.4 point format 6"
  std::string role;   ///< "classified", "building" or "foliage"
  std::uint64_t pointsRead = 0;
  std::string crsDescription; ///< human-readable source CRS and height handling
};

/// Where a map came from.
struct MapProvenance {
  std::vector<MapSourceRecord> sources;
  std::string sourceCrs;      ///< CRS text of the inputs (WKT, EPSG code or override), "" when unknown
  std::string classMap;       ///< ClassMap::toString() of the mapping used
  std::string gnssrayVersion; ///< version of the gnssray that built the map
  std::string createdUtc;     ///< ISO 8601 UTC creation time, e.g. "2024-05-01T12:00:00Z"
};

/// Latitude, longitude and ellipsoidal height ranges (degrees, degrees, metres).
struct GeodeticBox {
  double minLatDeg = 0.0, minLonDeg = 0.0, minHeightM = 0.0;
  double maxLatDeg = 0.0, maxLonDeg = 0.0, maxHeightM = 0.0;
};

/// The map. Plain data: buildMap() and loadMap() fill it.
struct VoxelMap {
  GridFrame frame;                              ///< the grid shared by every layer
  std::array<VoxelLayer, kLayerCount> layers{}; ///< indexed by Layer
  TerrainModel terrain;                         ///< empty when there were no ground points
  MapProvenance provenance;

  const VoxelLayer& layer(Layer l) const { return layers[static_cast<std::size_t>(l)]; }
  /// Geodetic position of the anchor (the corner of voxel (0, 0, 0)).
  Geodetic anchorGeodetic() const { return ecefToGeodetic(frame.anchorEcef); }
  /// Union of the layers' index boxes (empty when both layers are).
  IndexBox indexBounds() const;
  /// ECEF (m) box {min, max} of the occupied voxels' outer faces; nullopt when both layers are empty.
  std::optional<std::array<Eigen::Vector3d, 2>> ecefBounds() const;
  /// Geodetic box of the occupied voxels (their corners), and of the terrain extent when there
  /// is one; nullopt when the map is empty. Visits every voxel (about 10 ns each).
  std::optional<GeodeticBox> geodeticBounds() const;
  std::size_t memoryBytes() const;
};

/// Current .gvx format version written by saveMap().
inline constexpr std::uint32_t kMapFormatVersion = 1;

/// Writes a map atomically (a failed write leaves no file and any old file untouched).
/// Throws Error on write failure.
void saveMap(const VoxelMap& map, const std::filesystem::path& path);

/// Reads a map. Throws InputError naming the file and what is wrong: not a .gvx file (magic),
/// a newer format version, truncation, a checksum mismatch (naming the section), or
/// inconsistent content.
VoxelMap loadMap(const std::filesystem::path& path);

} // namespace gnssray
