#pragma once
// Accelerated raycasting through a map's voxel layers: per ray and layer, the occupied voxels
// crossed, the path length through them, their point counts and the distance to the first one;
// a list mode; and an early-exit first-hit query.
//
// The acceleration structure skips empty space at two levels above the layers' own 8^3 bricks:
// a dense grid of 64^3-voxel super cells over the layers' bounds, each occupied super cell
// pointing at a block of 512 brick slots (one per 8^3 brick, holding that brick's index in
// each layer). A ray marches super cells, descends into occupied ones, marches bricks, and
// steps voxels (testing the layers' 512-bit masks) only inside occupied bricks. Every ray
// parameter comes from the same plane formula as the plain traversal (traversal.hpp), so the
// results are identical to it, bit for bit; the tests check this.
//
// Rays start inside or near the map and leave it upward: besides the layers' bounding box,
// every ray is clipped to the slab between the lowest and highest occupied voxel along the
// local vertical, so a ray above the canopy stops at once. The slab contains every occupied
// voxel entirely (with a margin), so this never changes a result.

#include "gnssray/raycast/traversal.hpp"
#include "gnssray/voxel/voxel_layer.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace gnssray {

/// A set of layers as bits: bit n is Layer(n).
using LayerMask = unsigned;
inline constexpr LayerMask layerBit(Layer layer) { return 1U << static_cast<unsigned>(layer); }
inline constexpr LayerMask kAllLayers = (1U << kLayerCount) - 1;

/// What one ray crossed in one layer.
struct LayerRayStats {
  std::uint32_t voxels = 0;       ///< occupied voxels crossed
  double lengthM = 0.0;           ///< path length through them (m)
  std::uint64_t points = 0;       ///< sum of their point counts
  double firstM = kInfiniteRange; ///< distance (m) from the origin to the first one; infinity when none
};

/// What one ray crossed, per layer (indexed by Layer).
struct RayStats {
  std::array<LayerRayStats, kLayerCount> layers{};
  const LayerRayStats& operator[](Layer l) const { return layers[static_cast<std::size_t>(l)]; }
  LayerRayStats& operator[](Layer l) { return layers[static_cast<std::size_t>(l)]; }
  bool operator==(const RayStats& o) const;
};

/// One occupied voxel crossed (list mode).
struct OccupiedCrossing {
  VoxelIndex voxel;
  Layer layer = Layer::Building;
  double enterM = 0.0; ///< ray parameter (m) where the ray enters the voxel
  double exitM = 0.0;  ///< ray parameter (m) where it leaves (or the segment ends)
  std::uint16_t points = 0;
  double lengthM() const { return exitM - enterM; }
  bool operator==(const OccupiedCrossing&) const = default;
};

/// Result of a first-hit query.
struct FirstHit {
  bool hit = false;
  VoxelIndex voxel;
  Layer layer = Layer::Building;
  double distanceM = kInfiniteRange; ///< ray parameter (m) where the voxel is entered
};

/// Raycasting through the layers of one grid. Holds pointers to the layers, which must outlive it.
class VoxelRaycaster {
public:
  /// @param frame   the grid shared by the layers
  /// @param layers  layers[n] is the layer of Layer(n); nullptr or an empty layer for none
  VoxelRaycaster(const GridFrame& frame, std::array<const VoxelLayer*, kLayerCount> layers);
  VoxelRaycaster(const GridFrame& frame, const VoxelLayer& building, const VoxelLayer& foliage)
      : VoxelRaycaster(frame, {&building, &foliage}) {}

  /// Statistics of one ray over every layer.
  RayStats cast(const Ray& ray) const;
  /// Statistics of many rays; out.size() must equal rays.size(). Consecutive rays stay on one
  /// thread (put a receiver's rays together so they share the cache). threads = 0 uses every
  /// core. Results do not depend on the thread count.
  void cast(std::span<const Ray> rays, std::span<RayStats> out, unsigned threads = 1) const;

  /// The first occupied voxel of the layers in `mask` along the ray; stops there.
  FirstHit firstHit(const Ray& ray, LayerMask mask = kAllLayers) const;
  void firstHit(std::span<const Ray> rays, std::span<FirstHit> out, LayerMask mask = kAllLayers,
                unsigned threads = 1) const;

  /// Appends every occupied voxel of the layers in `mask` crossed by the ray, in order of entry
  /// (a voxel occupied in two layers: building first).
  void list(const Ray& ray, std::vector<OccupiedCrossing>& out, LayerMask mask = kAllLayers) const;

  /// The same statistics by the plain traversal (VoxelWalker over every voxel of the bounds, a
  /// lookup per voxel): slow, for checks.
  RayStats castPlain(const Ray& ray) const;

  const GridFrame& frame() const { return m_frame; }
  /// Union of the layers' bounds (inclusive voxel indices); empty when every layer is.
  const IndexBox& bounds() const { return m_bounds; }
  const VoxelLayer& layer(Layer l) const { return *m_layers[static_cast<std::size_t>(l)]; }
  /// Occupied voxels summed over the layers (a voxel in both layers counts twice).
  std::size_t occupiedVoxels() const;
  /// Bytes of the acceleration structure (not counting the layers).
  std::size_t memoryBytes() const;
  /// Bytes of the layers' own storage (bricks and counts).
  std::size_t layerBytes() const;
  /// Unit vector (ECEF) of the vertical used for the height slab, and the slab in grid units.
  const Eigen::Vector3d& slabNormal() const { return m_up; }

private:
  struct Slot {
    std::array<std::uint32_t, kLayerCount> brick;
  };
  struct Cursor;
  template <typename Visit>
  void march(const GridRay& ray, LayerMask mask, Visit& visit) const;
  template <typename Visit>
  void marchPlain(const GridRay& ray, LayerMask mask, Visit& visit) const;
  RayInterval clipToData(const GridRay& ray) const;
  const Slot* slotOf(std::int32_t i, std::int32_t j, std::int32_t k) const;
  std::uint16_t countOf(std::size_t layer, std::uint32_t brick, unsigned local) const;

  GridFrame m_frame;
  std::array<const VoxelLayer*, kLayerCount> m_layers{};
  IndexBox m_bounds;
  std::array<std::int32_t, 3> m_superMin{}; ///< super-cell coordinates of m_super[0]
  std::array<std::int32_t, 3> m_superDim{};
  std::vector<std::uint32_t> m_super; ///< per super cell: block number or kNone
  std::vector<Slot> m_slots;          ///< 512 per block
  /// Per layer and brick: occupied voxels in the mask words before each word (rank in O(1)).
  std::array<std::vector<std::array<std::uint16_t, 8>>, kLayerCount> m_prefix;
  Eigen::Vector3d m_up = Eigen::Vector3d::UnitZ();
  double m_slabLo = 0.0; ///< grid units along m_up
  double m_slabHi = 0.0;
};

} // namespace gnssray
