#pragma once
// The voxel grid every layer shares, and one layer's sparse storage.
//
// Grid: axes aligned with ECEF, origin at a double-precision ECEF anchor near the data. Voxel
// (i, j, k) spans ECEF  anchor + [i, i+1) * size  on x, likewise j on y and k on z. Indices are
// relative to the anchor, so no coordinate is ever stored as a raw ECEF float.
//
// Layer storage: occupied voxels grouped in 8 x 8 x 8 bricks. A brick holds a 512-bit occupancy
// mask and the offset of its first count in one array of saturating 16-bit point counts, in
// local-index order (rank = popcount of the mask below the bit). Cost: 2 bytes per occupied
// voxel plus 80 bytes per brick; bricks are sorted by (bz, by, bx) for binary search and for
// memory-mapped loading.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace gnssray {

/// What a layer's voxels do to a signal: building voxels block, foliage voxels attenuate. A map
/// holds any number of layers (up to kMaxLayers), each with a name and one of these roles; the
/// signal models read the ray statistics per role.
enum class Layer : std::uint8_t { Building = 0, Foliage = 1 };
/// Number of roles (the size of per-role arrays such as RayStats::layers).
inline constexpr std::size_t kLayerRoleCount = 2;
/// Most layers a map (and a raycaster) holds.
inline constexpr std::size_t kMaxLayers = 4;
std::string_view layerName(Layer layer); ///< "building", "foliage"
/// The role named "building" or "foliage"; nullopt for any other text.
std::optional<Layer> layerFromName(std::string_view name);

/// Integer voxel index relative to the grid anchor.
struct VoxelIndex {
  std::int32_t i = 0;
  std::int32_t j = 0;
  std::int32_t k = 0;
  auto operator<=>(const VoxelIndex&) const = default;
};

/// Largest |i|, |j|, |k| a layer can store: 2^20 voxels (105 km at 0.1 m, 1049 km at 1 m).
inline constexpr std::int32_t kMaxVoxelIndex = (1 << 20) - 1;

/// Placement of the grid in ECEF.
struct GridFrame {
  Eigen::Vector3d anchorEcef = Eigen::Vector3d::Zero(); ///< ECEF (m) of the corner of voxel (0,0,0)
  double voxelSizeM = 0.5;                              ///< edge length (m)

  /// Continuous grid coordinates ((ecef - anchor) / size): voxel (i,j,k) is [i, i+1) x ...
  Eigen::Vector3d toGrid(const Eigen::Vector3d& ecef) const { return (ecef - anchorEcef) / voxelSizeM; }
  /// ECEF (m) of continuous grid coordinates.
  Eigen::Vector3d toEcef(const Eigen::Vector3d& grid) const { return anchorEcef + grid * voxelSizeM; }
  /// The voxel containing an ECEF point (floor of the grid coordinates).
  VoxelIndex indexOf(const Eigen::Vector3d& ecef) const;
  /// ECEF (m) of the centre of a voxel.
  Eigen::Vector3d centerEcef(const VoxelIndex& v) const {
    return anchorEcef + Eigen::Vector3d(v.i + 0.5, v.j + 0.5, v.k + 0.5) * voxelSizeM;
  }
};

/// One brick of 8 x 8 x 8 voxels. Local index of voxel (i,j,k): (i&7) | (j&7)<<3 | (k&7)<<6.
struct VoxelBrick {
  std::int32_t bx = 0; ///< brick coordinates: floor(i / 8), floor(j / 8), floor(k / 8)
  std::int32_t by = 0;
  std::int32_t bz = 0;
  std::uint32_t firstCount = 0;        ///< offset of this brick's first count in counts()
  std::array<std::uint64_t, 8> mask{}; ///< bit l of the 512 set when local voxel l is occupied

  bool occupied(unsigned local) const { return (mask[local >> 6] >> (local & 63)) & 1U; }
  /// Occupied voxels below local index `local` (the voxel's offset from firstCount).
  unsigned rank(unsigned local) const;
  unsigned population() const;
};

inline constexpr int kBrickShift = 3;
inline constexpr int kBrickSize = 1 << kBrickShift;

/// Inclusive index bounds of a set of voxels; empty() when there are none.
struct IndexBox {
  VoxelIndex min{kMaxVoxelIndex, kMaxVoxelIndex, kMaxVoxelIndex};
  VoxelIndex max{-kMaxVoxelIndex, -kMaxVoxelIndex, -kMaxVoxelIndex};
  bool empty() const { return min.i > max.i; }
  void extend(const VoxelIndex& v);
};

/// An immutable sparse set of occupied voxels with their point counts.
class VoxelLayer {
public:
  VoxelLayer() = default;
  /// Takes bricks sorted by (bz, by, bx) and their counts; validates offsets and populations
  /// (used by the map-file loader). Throws Error on inconsistent data.
  VoxelLayer(std::vector<VoxelBrick> bricks, std::vector<std::uint16_t> counts);

  std::size_t voxelCount() const { return m_counts.size(); }
  bool empty() const { return m_counts.empty(); }
  /// Point count of a voxel; 0 when it is not occupied.
  std::uint16_t count(const VoxelIndex& v) const;
  /// Position of an occupied voxel in counts() (and in every channel of the layer); -1 when the
  /// voxel is not occupied.
  std::ptrdiff_t rankOf(const VoxelIndex& v) const;
  bool occupied(const VoxelIndex& v) const { return count(v) != 0; }
  /// Calls fn for each occupied voxel, in brick order.
  void forEach(const std::function<void(const VoxelIndex&, std::uint16_t)>& fn) const;
  const IndexBox& bounds() const { return m_bounds; }

  std::span<const VoxelBrick> bricks() const { return m_bricks; }
  std::span<const std::uint16_t> counts() const { return m_counts; }
  /// Index of the brick with these brick coordinates in bricks(), or -1.
  std::ptrdiff_t findBrick(std::int32_t bx, std::int32_t by, std::int32_t bz) const;
  /// Bytes held by this layer's storage.
  std::size_t memoryBytes() const;

private:
  std::vector<VoxelBrick> m_bricks;
  std::vector<std::uint16_t> m_counts;
  IndexBox m_bounds;
};

/// Accumulates points into a layer, streaming: memory is about 10 bytes per distinct occupied
/// voxel plus a fixed staging buffer, independent of the number of points.
class VoxelLayerBuilder {
public:
  /// @param stagingKeys  points buffered before they are merged (8 bytes each)
  explicit VoxelLayerBuilder(std::size_t stagingKeys = 1 << 22);

  /// Adds `n` points in voxel v. Throws ProcessingError when |index| exceeds kMaxVoxelIndex.
  void add(const VoxelIndex& v, std::uint32_t n = 1);
  /// Merges another builder's voxels into this one (counts add, saturating at 65535).
  void merge(VoxelLayerBuilder&& other);
  /// Distinct occupied voxels so far (merges the staging buffer first).
  std::size_t distinctVoxels();
  /// Finishes: the builder is left empty.
  VoxelLayer build();

  /// Estimated bytes per distinct voxel while building (for memory estimates before work).
  static constexpr std::size_t kBytesPerVoxel = 10;

private:
  void flush();
  std::vector<std::uint64_t> m_staging;
  std::size_t m_stagingLimit;
  std::vector<std::uint64_t> m_keys; // sorted, unique, brick-major packed keys
  std::vector<std::uint16_t> m_keyCounts;
};

} // namespace gnssray
