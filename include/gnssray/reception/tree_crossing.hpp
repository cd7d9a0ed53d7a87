#pragma once
// Which trees a ray crosses, from the foliage layer's "tree_id" channel (segmentTrees,
// addTreeChannels) through the raycaster's list mode, and the probability the satellite survives
// them (the paper's prod P_L) with a model that needs trees (SignalModel::needsTrees).

#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gnssray {

/// Per raycaster layer: its tree_id and tree_canopy_ratio channels (nullptr when it has none).
class TreeCrossings {
public:
  /// The raycaster must have been built over `map` (VoxelRaycaster(map)): layer n of one is
  /// layer n of the other. Throws ConfigurationError when a tree_id channel lacks its ratios.
  TreeCrossings(const VoxelMap& map, const VoxelRaycaster& raycaster);
  /// Whether any layer carries tree identities.
  bool hasTrees() const;
  /// The distinct trees (ids, ascending) the ray crosses, and the canopy ratio of each.
  void trees(const Ray& ray, std::vector<std::uint16_t>& ids, std::vector<double>& ratios) const;
  /// The model's verdict with the canopy ratio of each tree crossed
  /// (SignalModel::evaluateCrossedTrees); a ray that crosses a building voxel, or no foliage,
  /// passes no trees.
  SignalResult evaluate(const SignalModel& model, const Ray& ray, const RayStats& stats, double elevationDeg) const;

private:
  const VoxelRaycaster& m_caster;
  std::vector<const MapLayer*> m_layers;
};

} // namespace gnssray
