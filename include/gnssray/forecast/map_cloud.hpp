#pragma once
// The voxels of a map decimated for the 3-D view of forecast.html: few enough cubes for a
// browser to draw at once on maps of 10 million voxels and more.
//
// Rule. Level L merges the map's voxels into cubes of 2^L x 2^L x 2^L voxels on the map's own
// grid (ECEF-aligned): cube (a, b, c) holds the voxels with i - i0 in [a 2^L, (a + 1) 2^L),
// likewise j and k, where (i0, j0, k0) is the corner of the lowest 8-voxel brick of the map
// (i0 = 8 floor(min i / 8) over every occupied voxel, likewise j0 and k0).
// A cube is building when any of its voxels is (any layer of role building), else foliage when
// any is. A cube whose six face neighbours are all occupied (either role) cannot be seen and is
// not kept. L is the smallest level whose kept cubes number at most maxCubes and whose extent fits
// kMaxCloudSide cubes per axis (16-bit corner coordinates). At level 0 the cubes are the voxels
// themselves. Each kept cube says which of its faces are open (no occupied neighbour across
// them): only those need drawing.
//
// Frame: the map's local ENU frame, as the map picture's (map_image.hpp: the terrain model's frame,
// the anchor's when the map has no terrain). Positions are true ENU (no curvature correction).

#include "gnssray/geodesy/geodesy.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gnssray {

struct VoxelMap;

/// Most cubes along an axis of the cloud (the page draws faces at doubled coordinates 2c and
/// 2c + 2, which fit 16 bits).
inline constexpr std::int64_t kMaxCloudSide = 32767;

/// A kept cube: its coordinates and its open faces (bit 0 +i, 1 -i, 2 +j, 3 -j, 4 +k, 5 -k, along
/// the map's grid axes i, j, k).
struct CloudCube {
  std::array<std::uint16_t, 3> at{};
  std::uint8_t faces = 0;
};

struct MapCloudOptions {
  std::size_t maxCubes = 150'000;     ///< most cubes kept (>= 1)
  std::uint32_t maxTerrainSide = 256; ///< most terrain samples per side of the height field (>= 2)
};

/// A decimated map. Cube coordinates (x, y, z) are 16-bit cube indices relative to the
/// smallest kept cube; `matrix` maps them to ENU metres.
struct MapCloud {
  Geodetic origin;               ///< geodetic origin of the ENU frame
  double voxelSizeM = 0;         ///< edge of the map's voxels (m)
  int level = 0;                 ///< cubes of 2^level voxels a side
  double cubeEdgeM = 0;          ///< voxelSizeM * 2^level (m)
  std::size_t mapVoxels = 0;     ///< occupied voxels of the map, every building and foliage layer
  std::size_t occupiedCubes = 0; ///< occupied cubes at `level`, kept or hidden
  std::size_t maxCubes = 0;      ///< the limit it was decimated to
  /// Column-major 4 x 4 affine matrix: ENU (m) of the centre of cube (x, y, z) is
  /// matrix * (x, y, z, 1); its columns 0-2 are the ENU edges of one cube (ECEF-aligned).
  std::array<double, 16> matrix{};
  std::vector<CloudCube> building; ///< kept building cubes
  std::vector<CloudCube> foliage;  ///< kept foliage cubes (no building voxel)

  /// Terrain height field (empty without terrain): sample (column c, row r) lies at east
  /// terrainWestM + c * terrainStepM, north terrainSouthM + r * terrainStepM (m, row 0 southmost);
  /// its value is the ground's ENU up (m), NaN outside the terrain model.
  std::uint32_t terrainColumns = 0, terrainRows = 0;
  double terrainWestM = 0, terrainSouthM = 0, terrainStepM = 0;
  std::vector<float> terrainUpM;

  std::size_t keptCubes() const { return building.size() + foliage.size(); }
};

/// Decimates a map by the rule above. Throws ConfigurationError for a bad option. An empty map
/// gives no cubes.
MapCloud decimateMap(const VoxelMap& map, const MapCloudOptions& options = {});

/// The kept cubes as bytes: building cubes then foliage cubes, each x, y, z as little-endian
/// unsigned 16-bit integers and the open-face bits (7 bytes a cube).
std::string packCubes(const MapCloud& cloud);

/// The height field as little-endian 32-bit floats, row by row (NaN outside the terrain).
std::string packTerrain(const MapCloud& cloud);

} // namespace gnssray
