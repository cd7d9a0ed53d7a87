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
// results are identical to it, bit for bit; the tests check this. docs/raycast.md describes the
// loop (branch-free voxel steps) and the batching.
//
// Rays start inside or near the map and leave it upward: besides the layers' bounding box,
// every ray is clipped to the slab between the lowest and highest occupied voxel along the
// local vertical, so a ray above the canopy stops at once. The slab contains every occupied
// voxel entirely (with a margin), so this never changes a result.

#include "gnssray/raycast/traversal.hpp"
#include "gnssray/voxel/voxel_layer.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace gnssray {

/// A set of layer roles as bits: bit n is Layer(n). A mask selects every layer of its roles.
using LayerMask = unsigned;
inline constexpr LayerMask layerBit(Layer layer) { return 1U << static_cast<unsigned>(layer); }
inline constexpr LayerMask kAllLayers = (1U << kLayerRoleCount) - 1;

/// One layer as the raycaster sees it: its voxels and its role.
struct RaycastLayer {
  const VoxelLayer* voxels = nullptr; ///< nullptr for none
  Layer role = Layer::Building;
};

/// What one ray crossed in one layer.
struct LayerRayStats {
  std::uint32_t voxels = 0;       ///< occupied voxels crossed
  double lengthM = 0.0;           ///< path length through them (m)
  std::uint64_t points = 0;       ///< sum of their point counts
  double firstM = kInfiniteRange; ///< distance (m) from the origin to the first one; infinity when none
};

/// What one ray crossed, per role (indexed by Layer): a role's figures add up the figures of
/// every layer of that role (firstM is the nearest).
struct RayStats {
  std::array<LayerRayStats, kLayerRoleCount> layers{};
  const LayerRayStats& operator[](Layer l) const { return layers[static_cast<std::size_t>(l)]; }
  LayerRayStats& operator[](Layer l) { return layers[static_cast<std::size_t>(l)]; }
  bool operator==(const RayStats& o) const;
};

/// One occupied voxel crossed (list mode).
struct OccupiedCrossing {
  VoxelIndex voxel;
  Layer layer = Layer::Building; ///< the role of its layer
  std::uint8_t layerIndex = 0;   ///< the layer, as given to the raycaster
  double enterM = 0.0;           ///< ray parameter (m) where the ray enters the voxel
  double exitM = 0.0;            ///< ray parameter (m) where it leaves (or the segment ends)
  std::uint16_t points = 0;
  double lengthM() const { return exitM - enterM; }
  bool operator==(const OccupiedCrossing&) const = default;
};

/// Result of a first-hit query.
struct FirstHit {
  bool hit = false;
  VoxelIndex voxel;
  Layer layer = Layer::Building;     ///< the role of its layer
  std::uint8_t layerIndex = 0;       ///< the layer, as given to the raycaster
  double distanceM = kInfiniteRange; ///< ray parameter (m) where the voxel is entered
};

/// Work done by the hierarchical traversal for one ray (diagnostics and benchmarks).
struct MarchWork {
  std::uint64_t voxelSteps = 0;    ///< voxel steps inside occupied bricks
  std::uint64_t bricksVisited = 0; ///< occupied bricks entered
  std::uint64_t brickSkips = 0;    ///< empty bricks skipped in one step
  std::uint64_t superSkips = 0;    ///< empty 64^3 super cells skipped in one step
  std::uint64_t occupied = 0;      ///< occupied voxels reported (summed over layers)
  bool plainFallback = false;      ///< a face-lying ray, walked by the plain traversal
};

/// What cast() computes.
struct CastOptions {
  LayerMask layers = kAllLayers; ///< layers to report (others stay zero)
  bool points = true;            ///< sum point counts (one more memory access per occupied voxel)
};

/// Raycasting through the layers of one grid. Holds pointers to the layers, which must outlive it.
class VoxelRaycaster {
public:
  /// @param frame   the grid shared by the layers
  /// @param layers  at most kMaxLayers layers with their roles (empty or nullptr voxels allowed)
  VoxelRaycaster(const GridFrame& frame, std::span<const RaycastLayer> layers);
  /// Two layers: a building one and a foliage one.
  VoxelRaycaster(const GridFrame& frame, const VoxelLayer& building, const VoxelLayer& foliage);
  /// Every layer of a map, in its order (the map must outlive the raycaster).
  explicit VoxelRaycaster(const VoxelMap& map);

  /// Statistics of one ray.
  RayStats cast(const Ray& ray, const CastOptions& options = {}) const;
  /// Statistics of many rays; out.size() must equal rays.size(). Consecutive rays stay on one
  /// thread (put a receiver's rays together so they share the cache); batches are traced in
  /// order of their origins' position in the map, for the same reason. threads = 0 uses every
  /// core. Results do not depend on the thread count or the order.
  void cast(std::span<const Ray> rays, std::span<RayStats> out, unsigned threads = 1,
            const CastOptions& options = {}) const;

  /// The first occupied voxel of the layers in `mask` along the ray; stops there.
  FirstHit firstHit(const Ray& ray, LayerMask mask = kAllLayers) const;
  /// cast(ray, {kAllLayers, false}) and firstHit(ray, stop) in one traversal: statistics without
  /// point counts until the first occupied voxel of a layer in `stop`, where it stops. When the
  /// ray crosses none, `stopped` is false and `stats` equals cast's, bit for bit (the same
  /// voxels summed in the same order); when it does, `stopped` is true (firstHit's `hit`) and
  /// `stats` holds what the ray crossed before.
  struct Until {
    RayStats stats;
    bool stopped = false;
  };
  Until castUntil(const Ray& ray, LayerMask stop) const;
  void firstHit(std::span<const Ray> rays, std::span<FirstHit> out, LayerMask mask = kAllLayers,
                unsigned threads = 1) const;

  /// Appends every occupied voxel of the layers in `mask` crossed by the ray, in order of entry
  /// (a voxel occupied in several layers: in the order of the layers).
  void list(const Ray& ray, std::vector<OccupiedCrossing>& out, LayerMask mask = kAllLayers) const;

  /// What the traversal of one ray costs, counted.
  MarchWork work(const Ray& ray) const;

  /// The same statistics by the plain traversal (VoxelWalker over every voxel of the bounds, a
  /// lookup per voxel): slow, for checks.
  RayStats castPlain(const Ray& ray) const;

  const GridFrame& frame() const { return m_frame; }
  /// Union of the layers' bounds (inclusive voxel indices); empty when every layer is.
  const IndexBox& bounds() const { return m_bounds; }
  std::size_t layerCount() const { return m_layerCount; }
  /// The voxels of layer n (an empty layer when none was given).
  const VoxelLayer& layerVoxels(std::size_t n) const { return *m_layers[n]; }
  Layer layerRole(std::size_t n) const { return m_roles[n]; }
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
    std::array<std::uint32_t, kMaxLayers> brick;
  };
  /// A layer brick's mask as the traversal reads it: one cache line.
  struct alignas(64) Brick {
    std::array<std::uint64_t, 8> mask;
  };
  /// What counting needs besides the mask: the occupied voxels before each mask word (rank in
  /// O(1)) and the brick's first count.
  struct BrickMeta {
    std::array<std::uint16_t, 8> prefix;
    std::uint32_t firstCount;
  };
  /// Which of a block's 512 brick slots hold a brick of any layer: empty bricks are skipped
  /// without touching their slot.
  struct alignas(64) BlockMask {
    std::array<std::uint64_t, 8> bits;
  };
  struct Cursor;
  struct PointStats;
  struct ListVisit;
  struct UntilVisit;
  template <typename Visit>
  bool begin(Cursor& c, const Ray& ray, LayerMask mask, Visit& visit, MarchWork* work) const;
  template <bool kCount, typename Visit>
  bool advance(Cursor& c, Visit& visit, MarchWork* work) const;
  bool skip(Cursor& c, int shift) const;
  template <unsigned kPresent, bool kCount, typename Visit>
  bool runBrick(Cursor& c, Visit& visit, MarchWork* work) const;
  template <unsigned kPresent, bool kCount, typename Visit>
  bool dispatchBrick(unsigned present, Cursor& c, Visit& visit, MarchWork* work) const;
  template <bool kCount, typename Visit>
  void march(const Ray& ray, LayerMask mask, Visit& visit, MarchWork* work) const;
  template <typename Visit, typename Make, typename Done>
  void interleave(std::span<const Ray> rays, std::span<const std::uint32_t> order, LayerMask mask, const Make& make,
                  const Done& done) const;
  template <typename Visit>
  void marchPlain(const GridRay& ray, LayerMask mask, Visit& visit) const;
  RayInterval clipToData(const GridRay& ray) const;
  const Slot* slotOf(std::int32_t i, std::int32_t j, std::int32_t k) const;
  std::uint16_t countOf(std::size_t layer, const Brick& brick, unsigned local) const;
  /// Order in which to trace a batch: by the super cell of the origin, and in big batches by its
  /// brick (stable), so rays that start close together run one after the other.
  std::vector<std::uint32_t> traceOrder(std::span<const Ray> rays) const;

  GridFrame m_frame;
  std::size_t m_layerCount = 0;
  std::array<const VoxelLayer*, kMaxLayers> m_layers{};
  std::array<Layer, kMaxLayers> m_roles{};
  IndexBox m_bounds;
  std::array<std::int32_t, 3> m_superMin{}; ///< super-cell coordinates of m_super[0]
  std::array<std::int32_t, 3> m_superDim{};
  std::vector<std::uint32_t> m_super;                  ///< per super cell: block number or kNone
  std::vector<Slot> m_slots;                           ///< 512 per block
  std::vector<BlockMask> m_blockMasks;                 ///< one per block
  std::array<std::vector<Brick>, kMaxLayers> m_bricks; ///< parallel to each layer's bricks()
  std::array<std::vector<BrickMeta>, kMaxLayers> m_meta;
  Eigen::Vector3d m_up = Eigen::Vector3d::UnitZ();
  double m_slabLo = 0.0; ///< grid units along m_up
  double m_slabHi = 0.0;
};

} // namespace gnssray
