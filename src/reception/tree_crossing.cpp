#include "gnssray/reception/tree_crossing.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/voxel/trees.hpp"

#include <algorithm>

namespace gnssray {

TreeCrossings::TreeCrossings(const VoxelMap& map, const VoxelRaycaster& raycaster) : m_caster(raycaster) {
  for (std::size_t n = 0; n < raycaster.layerCount(); ++n) {
    const MapLayer* layer = n < map.layers.size() ? &map.layers[n] : nullptr;
    if (layer != nullptr && layer->channel("tree_id") != nullptr && layer->channel("tree_canopy_ratio") == nullptr) {
      throw ConfigurationError("layer " + layer->name + " has tree_id but no tree_canopy_ratio channel");
    }
    m_layers.push_back(layer != nullptr && layer->channel("tree_id") != nullptr ? layer : nullptr);
  }
}

bool TreeCrossings::hasTrees() const {
  return std::any_of(m_layers.begin(), m_layers.end(), [](const MapLayer* l) { return l != nullptr; });
}

void TreeCrossings::trees(const Ray& ray, std::vector<std::uint16_t>& ids, std::vector<double>& ratios) const {
  ids.clear();
  ratios.clear();
  std::vector<OccupiedCrossing> crossings;
  m_caster.list(ray, crossings, layerBit(Layer::Foliage));
  std::vector<std::pair<std::uint16_t, double>> found;
  for (const auto& c : crossings) {
    const MapLayer* layer = c.layerIndex < m_layers.size() ? m_layers[c.layerIndex] : nullptr;
    if (layer == nullptr) {
      continue;
    }
    const auto rank = layer->voxels.rankOf(c.voxel);
    if (rank < 0) {
      continue;
    }
    const auto id = layer->channel("tree_id")->values<std::uint16_t>()[static_cast<std::size_t>(rank)];
    if (id != 0) {
      found.emplace_back(id, layer->channel("tree_canopy_ratio")->values<float>()[static_cast<std::size_t>(rank)]);
    }
  }
  std::sort(found.begin(), found.end());
  for (const auto& [id, ratio] : found) {
    if (ids.empty() || ids.back() != id) {
      ids.push_back(id);
      ratios.push_back(ratio);
    }
  }
}

SignalResult TreeCrossings::evaluate(const SignalModel& model, const Ray& ray, const RayStats& stats,
                                     double elevationDeg) const {
  std::vector<std::uint16_t> ids;
  std::vector<double> ratios;
  if (stats[Layer::Foliage].voxels > 0 && stats[Layer::Building].voxels == 0) {
    trees(ray, ids, ratios);
  }
  return model.evaluateCrossedTrees(stats, elevationDeg, ratios);
}

} // namespace gnssray
