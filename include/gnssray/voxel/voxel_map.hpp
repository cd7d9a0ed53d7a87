#pragma once
// A voxel map: named layers on one grid (each with a role: building voxels block, foliage
// voxels attenuate), optional typed per-voxel channels on each layer, the terrain model, and
// where it all came from. Saved to and loaded from our own versioned, checksummed .gvx format
// (docs/map-format.md).

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/terrain.hpp"
#include "gnssray/voxel/voxel_layer.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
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

/// Current .gvx format version written by saveMap(). Version 1 (two fixed layers, no channels)
/// is still read.
inline constexpr std::uint32_t kMapFormatVersion = 2;

/// Element type of a channel.
enum class ChannelType : std::uint8_t { U8 = 1, U16 = 2, F32 = 3 };
std::string_view channelTypeName(ChannelType type); ///< "u8", "u16", "f32"
std::size_t channelTypeBytes(ChannelType type);     ///< 1, 2, 4

/// A per-voxel attribute of one layer: `components` values of `type` per occupied voxel, in the
/// order of the layer's counts() (VoxelLayer::rankOf gives a voxel's position). Examples: the
/// median spherical level delta (f32, 1), a tree-component id (u16, 1), a surface normal (f32, 3,
/// ECEF unit vector). The unit and frame of the values are part of the channel's description.
struct VoxelChannel {
  std::string name; ///< [a-z0-9_]+, unique within the layer, e.g. "delta"
  ChannelType type = ChannelType::F32;
  std::uint8_t components = 1; ///< values per voxel, 1 to 16
  std::string description;     ///< what the values mean, with unit and frame, e.g. "median delta, unitless"
  std::vector<std::byte> data; ///< voxelCount() * components * channelTypeBytes(type) bytes, little-endian

  /// Makes a channel from typed values. T must match `type` (uint8_t, uint16_t or float).
  template <typename T>
  static VoxelChannel of(std::string name, std::uint8_t components, std::span<const T> values, std::string description);
  /// The values as T; throws Error when T does not match the type.
  template <typename T>
  std::span<const T> values() const;
  /// Values per voxel times voxels: the number of elements.
  std::size_t elements() const { return data.size() / channelTypeBytes(type); }
};

/// One layer of a map: its name, role, occupied voxels and channels.
struct MapLayer {
  std::string name;             ///< [a-z0-9_]+, unique in the map, e.g. "building", "foliage"
  Layer role = Layer::Building; ///< what its voxels do to a signal
  VoxelLayer voxels;
  std::vector<VoxelChannel> channels;

  /// The channel of that name; nullptr when there is none.
  const VoxelChannel* channel(std::string_view name) const;
};

/// The map. Plain data: buildMap() and loadMap() fill it.
struct VoxelMap {
  GridFrame frame;              ///< the grid shared by every layer
  std::vector<MapLayer> layers; ///< at most kMaxLayers, names unique
  TerrainModel terrain;         ///< empty when there were no ground points
  MapProvenance provenance;
  /// Format version of the .gvx file the map was loaded from; the current version otherwise.
  std::uint32_t loadedFormatVersion = kMapFormatVersion;

  /// The two standard layers, "building" (role Building) then "foliage" (role Foliage).
  static std::vector<MapLayer> standardLayers(VoxelLayer building = {}, VoxelLayer foliage = {});
  /// The layer of that name; nullptr when there is none.
  const MapLayer* find(std::string_view name) const;
  MapLayer* find(std::string_view name);
  /// The voxels of the one layer of a role (an empty layer when there is none); throws Error
  /// when several layers have that role (iterate `layers` then).
  const VoxelLayer& layer(Layer role) const;
  /// Occupied voxels summed over the layers of a role.
  std::size_t voxelCount(Layer role) const;
  /// Throws Error when the layers break the rules above (count, names, channel sizes).
  void validate() const;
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

/// Writes a map atomically (a failed write leaves no file and any old file untouched).
/// Throws Error on write failure.
void saveMap(const VoxelMap& map, const std::filesystem::path& path);

/// Reads a map. Throws InputError naming the file and what is wrong: not a .gvx file (magic),
/// a newer format version, truncation, a checksum mismatch (naming the section), or
/// inconsistent content.
VoxelMap loadMap(const std::filesystem::path& path);

template <typename T>
VoxelChannel VoxelChannel::of(std::string name, std::uint8_t components, std::span<const T> values,
                              std::string description) {
  static_assert(std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::uint16_t> || std::is_same_v<T, float>,
                "channel values are uint8_t, uint16_t or float");
  VoxelChannel c;
  c.name = std::move(name);
  c.type = std::is_same_v<T, float>           ? ChannelType::F32
           : std::is_same_v<T, std::uint16_t> ? ChannelType::U16
                                              : ChannelType::U8;
  c.components = components;
  c.description = std::move(description);
  const auto bytes = std::as_bytes(values);
  c.data.assign(bytes.begin(), bytes.end());
  return c;
}

[[noreturn]] void throwChannelTypeMismatch(const VoxelChannel& channel, ChannelType asked);

template <typename T>
std::span<const T> VoxelChannel::values() const {
  constexpr ChannelType want = std::is_same_v<T, float>           ? ChannelType::F32
                               : std::is_same_v<T, std::uint16_t> ? ChannelType::U16
                                                                  : ChannelType::U8;
  static_assert(std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::uint16_t> || std::is_same_v<T, float>);
  if (type != want) {
    throwChannelTypeMismatch(*this, want);
  }
  return {reinterpret_cast<const T*>(data.data()), data.size() / sizeof(T)};
}

} // namespace gnssray
