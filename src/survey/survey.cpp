#include "gnssray/survey/survey.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <memory>

namespace gnssray {

namespace {

// Replaces the source's reader by the file's points with classes from their geometry: every
// point with `all`, else only those in class 0 or 1.
std::shared_ptr<ClassifiedFiles> reclassifySource(MapSource& source, const std::filesystem::path& file,
                                                  const SurveyOptions& options, std::vector<std::string>& notes) {
  const bool all = options.reclassify == Reclassify::All;
  auto files = std::make_shared<ClassifiedFiles>(classifyFiles({file}, options.crs, options.classify));
  const std::size_t count = files->points.size();
  if (!all && files->alreadyClassified * 2 > count) {
    notes.push_back(file.string() + ": " + std::to_string(files->alreadyClassified) + " of " + std::to_string(count) +
                    " points already have classes other than 0/1; they are kept (--classify-all replaces them)");
  }
  for (std::size_t n = 0; n < count; ++n) {
    auto& p = files->points[n];
    p.classification = (all || p.classification <= 1) ? files->result.classes[n] : p.classification;
  }
  auto next = std::make_shared<std::size_t>(0);
  source.read = [files, next](std::span<LidarPoint> out) {
    const std::size_t take = std::min(out.size(), files->points.size() - *next);
    std::copy_n(files->points.begin() + static_cast<std::ptrdiff_t>(*next), take, out.begin());
    *next += take;
    return take;
  };
  source.rewind = [next] { *next = 0; };
  return files;
}

} // namespace

void addDeltaChannels(VoxelMap& map, const std::vector<const ClassifiedFiles*>& classified) {
  std::map<VoxelIndex, std::vector<float>> deltas;
  for (const ClassifiedFiles* files : classified) {
    const FeatureCloud& fc = files->result.features;
    for (std::size_t n = 0; n < files->enu.size(); ++n) {
      const PointFeatures& f = fc.features[fc.representative[n]];
      if (f.shaped) {
        deltas[map.frame.indexOf(files->frame.toEcef(files->enu[n]))].push_back(f.delta);
      }
    }
  }
  for (MapLayer& layer : map.layers) {
    std::vector<float> values;
    layer.voxels.forEach([&](const VoxelIndex& v, std::uint16_t) {
      const auto it = deltas.find(v);
      if (it == deltas.end()) {
        values.push_back(std::numeric_limits<float>::quiet_NaN());
        return;
      }
      auto& d = it->second;
      std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
      values.push_back(d[d.size() / 2]);
    });
    layer.channels.push_back(VoxelChannel::of<float>(
        "delta", 1, values,
        "median delta (Dandurand et al.) of the classified points in the voxel, unitless; NaN: none"));
  }
}

SurveyMap buildSurveyMap(const std::vector<SurveyInput>& inputs, const SurveyOptions& options) {
  SurveyMap out;
  std::vector<MapSource> sources;
  std::vector<std::shared_ptr<ClassifiedFiles>> classified;
  for (const auto& in : inputs) {
    sources.push_back(openLidarSource(in.path, in.role, options.crs));
    if (in.role == SourceRole::Classified && options.reclassify != Reclassify::None) {
      classified.push_back(reclassifySource(sources.back(), in.path, options, out.notes));
    }
  }
  out.build = buildMap(std::move(sources), options.build);
  if (!classified.empty()) {
    std::vector<const ClassifiedFiles*> views;
    for (const auto& c : classified) {
      views.push_back(c.get());
    }
    addDeltaChannels(out.build.map, views);
  }
  return out;
}

} // namespace gnssray
