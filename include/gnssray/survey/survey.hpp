#pragma once
// A survey's lidar files turned into a map ready for every signal model: classified from their
// geometry first when asked (classifyFiles, Dandurand et al. "Predicting GNSS satellite
// visibility from dense point clouds"), built into voxel layers and terrain (buildMap), and given
// the channels the models read: "delta" on every layer, the median geometry feature delta of the
// classified points in each voxel (the sky-map model's per-voxel delta; without it the model
// takes -1 for building and +1 for foliage voxels). `gnssray voxelize` is this function.

#include "gnssray/features/classify.hpp"
#include "gnssray/voxel/build_map.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

/// Which points get their class from the geometry before the map is built.
enum class Reclassify : std::uint8_t {
  None,       ///< the files' own classes
  Unlabelled, ///< points in class 0 (never classified) or 1 (unclassified); the others keep theirs
  All,        ///< every point, replacing the files' classes
};

struct SurveyInput {
  std::filesystem::path path;
  SourceRole role = SourceRole::Classified; ///< Classified: layers by class; Building/Foliage: all points to it
};

struct SurveyOptions {
  BuildOptions build;
  CrsOptions crs;
  Reclassify reclassify = Reclassify::None; ///< applies to inputs of role Classified
  ClassifyOptions classify;                 ///< the classifier's parameters when reclassify != None
};

struct SurveyMap {
  BuildResult build;
  /// Remarks for the user: files whose points mostly had classes already (kept without All).
  std::vector<std::string> notes;
};

/// Builds the map of `inputs`. Throws what openLidarSource, classifyFiles and buildMap throw.
SurveyMap buildSurveyMap(const std::vector<SurveyInput>& inputs, const SurveyOptions& options);

/// Adds the channel "delta" (f32, unitless) to every layer of `map`: per occupied voxel the median
/// delta of the points of `classified` with features (any class) that fall in it, NaN where none
/// does. `classified` gives the points in its own ENU frame (ClassifiedFiles::frame).
void addDeltaChannels(VoxelMap& map, const std::vector<const ClassifiedFiles*>& classified);

} // namespace gnssray
