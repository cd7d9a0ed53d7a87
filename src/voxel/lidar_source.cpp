// A map source over one lidar file: the reader feeds the serial read stage, and one
// CrsTransformer is shared by the worker threads (its toEcef() is thread-safe: each concurrent
// call takes its own PROJ context from a pool).
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/build_map.hpp"

#include <memory>

namespace gnssray {

MapSource openLidarSource(const std::filesystem::path& path, SourceRole role, const CrsOptions& crs) {
  auto reader = std::make_shared<std::shared_ptr<PointReader>>(openPointCloud(path));
  const CloudInfo info = (*reader)->info();
  // Built now so a missing or bad CRS fails before any work, naming the file.
  auto transformer = std::make_shared<const CrsTransformer>(info, crs);

  MapSource src;
  src.name = path.string();
  src.format = info.format;
  src.crsDescription = transformer->description();
  src.crsText = crs.crsOverride.empty() ? info.crsWkt : crs.crsOverride;
  src.role = role;
  src.pointCount = info.pointCount;
  for (const auto& note : info.notes) {
    src.warnings.push_back(path.string() + ": " + note);
  }
  for (const auto& w : transformer->warnings()) {
    src.warnings.push_back(path.string() + ": " + w);
  }
  if (info.hasBounds) {
    std::vector<LidarPoint> corners(8);
    for (int c = 0; c < 8; ++c) {
      auto& p = corners[static_cast<std::size_t>(c)];
      p.x = (c & 1) ? info.maxXyz.x() : info.minXyz.x();
      p.y = (c & 2) ? info.maxXyz.y() : info.minXyz.y();
      p.z = (c & 4) ? info.maxXyz.z() : info.minXyz.z();
    }
    std::vector<Eigen::Vector3d> ecef(8);
    try {
      transformer->toEcef(corners, ecef);
      src.cornersEcef = std::move(ecef);
    } catch (const InputError&) {
      // Header bounds PROJ cannot transform (a bogus header): the anchor then comes from the
      // first points, and the points themselves report any real problem.
    }
  }
  src.read = [reader](std::span<LidarPoint> out) { return (*reader)->read(out); };
  src.rewind = [reader, path]() { *reader = openPointCloud(path); };
  src.makeTransform = [transformer]() -> PointTransform {
    return [transformer](std::span<const LidarPoint> in, std::span<Eigen::Vector3d> out, std::uint64_t first) {
      transformer->toEcef(in, out, first);
    };
  };
  return src;
}

} // namespace gnssray
