// A map source over one lidar file: the reader is shared by the serial read stage, and each
// worker thread builds its own CrsTransformer (PROJ objects are not meant to be shared).
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/build_map.hpp"

#include <memory>
#include <mutex>
#include <utility>

namespace gnssray {

MapSource openLidarSource(const std::filesystem::path& path, SourceRole role, const CrsOptions& crs) {
  std::shared_ptr<PointReader> reader = openPointCloud(path);
  const CloudInfo info = reader->info();
  // Built now so a missing or bad CRS fails before any work, naming the file.
  auto first = std::make_shared<CrsTransformer>(info, crs);

  MapSource src;
  src.name = path.string();
  src.format = info.format;
  src.crsDescription = first->description();
  src.crsText = crs.crsOverride.empty() ? info.crsWkt : crs.crsOverride;
  src.role = role;
  src.pointCount = info.pointCount;
  src.warnings = first->warnings();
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
      first->toEcef(corners, ecef);
      bool finite = true;
      for (const auto& e : ecef) {
        finite = finite && e.allFinite();
      }
      if (finite) {
        src.cornersEcef = std::move(ecef);
      }
    } catch (const InputError&) {
      // Header bounds PROJ cannot transform (a bogus header): the anchor then comes from the
      // first points, and the points themselves will report any real problem.
    }
  }
  src.read = [reader](std::span<LidarPoint> out) { return reader->read(out); };
  // The first worker takes the transformer built above; later ones build their own.
  auto spare = std::make_shared<std::shared_ptr<CrsTransformer>>(first);
  auto mutex = std::make_shared<std::mutex>();
  src.makeTransform = [info, crs, spare, mutex]() -> PointTransform {
    std::shared_ptr<CrsTransformer> t;
    {
      std::lock_guard lock(*mutex);
      t = std::exchange(*spare, nullptr);
    }
    if (!t) {
      t = std::make_shared<CrsTransformer>(info, crs);
    }
    return [t](std::span<const LidarPoint> in, std::span<Eigen::Vector3d> out) { t->toEcef(in, out); };
  };
  return src;
}

} // namespace gnssray
