#pragma once
// Individual trees in the foliage layer (Lohani and Kumar, "A Model for GPS-GDOP Prediction in
// Urban Environment Using LiDAR Data"): each tree is a component of the
// foliage with its own probability of letting a satellite through. The foliage voxels are
// projected onto a canopy height model (CHM: per horizontal cell, the highest foliage above the
// ground), tree tops are the CHM's local maxima, and a marker watershed floods the CHM downward
// from them, so crowns that touch are split along the valley between them; CHM cells no top
// reaches (a low component next to a taller tree) become trees of their own (connected
// components). Every foliage voxel takes the tree of its column.
//
// Per tree, the paper's canopy ratio: foliage points in the canopy (within canopyDepthM below the
// CHM surface of their column) / foliage points in and below the canopy (down to the ground, as
// given by the terrain model; without one, down to the lowest foliage voxel). A dense crown stops
// the pulses near its top (ratio near 1); a thin one lets them through to the lower branches.

#include "gnssray/voxel/voxel_map.hpp"

#include <cstdint>
#include <string_view>
#include <vector>

namespace gnssray {

/// Defaults: chosen on MixedConifer.laz (205 reference trees; 217 found with these). The count
/// depends on them: on that plot, cell 0.5 m with peak radius 1.5 / 2 / 2.5 m gives 297 / 245 /
/// 217 trees (one smoothing pass), and cell 1 m with radius 2 m gives 153.
struct TreeSegmentationParams {
  std::string_view layer = "foliage"; ///< the layer to segment (role foliage)
  double cellM = 0.5;                 ///< CHM cell edge (m, horizontal ENU at the map anchor), > 0
  double minHeightM = 2.0;            ///< CHM cells lower than this above the ground hold no tree (m)
  double peakRadiusM = 2.5;           ///< a tree top is the highest CHM cell within this radius (m)
  double canopyDepthM = 2.0;          ///< depth of the canopy below the CHM surface (m), > 0
  int smoothPasses = 1;               ///< 3 x 3 mean passes over the CHM before finding tops (0..5)
};

/// One tree.
struct TreeComponent {
  std::uint16_t id = 0; ///< 1-based (0 in the channel means "no tree")
  double eastM = 0.0;   ///< top position, ENU about the map anchor (m)
  double northM = 0.0;
  double topHeightM = 0.0;  ///< CHM height of the top above the ground (m)
  std::uint32_t voxels = 0; ///< foliage voxels
  std::uint64_t canopyPoints = 0;
  std::uint64_t belowPoints = 0;
  double canopyRatio = 0.0; ///< canopyPoints / (canopyPoints + belowPoints), dimensionless
};

struct TreeSegmentation {
  std::vector<TreeComponent> trees;     ///< trees[id - 1]
  std::vector<std::uint16_t> voxelTree; ///< per foliage voxel (layer rank order): tree id, 0 for none
  std::uint32_t unassignedVoxels = 0;   ///< foliage below minHeightM outside every tree
};

/// Segments a map's foliage layer. Throws ConfigurationError for bad parameters or a missing
/// layer, ProcessingError when there are more than 65,535 trees.
TreeSegmentation segmentTrees(const VoxelMap& map, const TreeSegmentationParams& params = {});

/// Adds (or replaces) the channels "tree_id" (u16, tree of each voxel, 0 for none) and
/// "tree_canopy_ratio" (f32, the canopy ratio of the voxel's tree, 0 for none) to the layer.
void addTreeChannels(VoxelMap& map, const TreeSegmentation& segmentation, std::string_view layer = "foliage");

} // namespace gnssray
