// The lidar pass: roof and ground heights per footprint, the clouds streamed once.
#include "mesh/footprint_lidar.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/lidar/point_cloud.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <array>
#include <bitset>
#include <cmath>
#include <unordered_map>

namespace gnssray {

Eigen::Vector2d footEastNorth(const EnuFrame& frame, double latDeg, double lonDeg) {
  return frame.toEnu(geodeticToEcef({latDeg, lonDeg, frame.originGeodetic().heightM})).head<2>();
}

namespace {

/// Footprints by grid cell: each footprint is listed in every cell its box (grown by the ground
/// buffer) touches.
class FootprintGrid {
public:
  FootprintGrid(const std::vector<LidarFootprint>& footprints, double marginM) {
    for (std::uint32_t f = 0; f < footprints.size(); ++f) {
      const auto& s = footprints[f].shape;
      const auto lo = cellOf(s.boxMin() - Eigen::Vector2d::Constant(marginM));
      const auto hi = cellOf(s.boxMax() + Eigen::Vector2d::Constant(marginM));
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
          m_cells[key(x, y)].push_back(f);
      }
    }
  }
  const std::vector<std::uint32_t>* at(const Eigen::Vector2d& p) const {
    const auto c = cellOf(p);
    const auto it = m_cells.find(key(c[0], c[1]));
    return it == m_cells.end() ? nullptr : &it->second;
  }

private:
  static constexpr double kCellM = 32.0; // a few footprints per cell in a dense city
  static std::array<std::int64_t, 2> cellOf(const Eigen::Vector2d& p) {
    return {static_cast<std::int64_t>(std::floor(p.x() / kCellM)),
            static_cast<std::int64_t>(std::floor(p.y() / kCellM))};
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32) | static_cast<std::uint32_t>(x);
  }
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> m_cells;
};

/// A height for a footprint's roof (kind 0) or ground (kind 1).
struct Contribution {
  std::uint32_t footprint;
  std::uint8_t kind;
  double heightM;
};

struct ClassSets {
  std::bitset<256> roof, ground;
  explicit ClassSets(const FootprintOptions& o) {
    for (auto c : o.roofClasses)
      roof.set(c);
    for (auto c : o.groundClasses)
      ground.set(c);
  }
};

/// The contributions of points [begin, end) of a chunk (their ECEF given).
void classify(const std::vector<LidarPoint>& pts, const std::vector<Eigen::Vector3d>& ecef, std::size_t begin,
              std::size_t end, const ClassSets& classes, const FootprintGrid& grid, const EnuFrame& frame,
              const std::vector<LidarFootprint>& footprints, double bufferM, std::vector<Contribution>& out) {
  for (std::size_t i = begin; i < end; ++i) {
    const Geodetic g = ecefToGeodetic(ecef[i]);
    const Eigen::Vector2d p = footEastNorth(frame, g.latDeg, g.lonDeg);
    const auto* candidates = grid.at(p);
    if (!candidates) continue;
    const bool roof = classes.roof.test(pts[i].classification);
    const bool ground = classes.ground.test(pts[i].classification);
    for (const std::uint32_t f : *candidates) {
      const PlanarFootprint& s = footprints[f].shape;
      if ((p.array() < s.boxMin().array() - bufferM).any() || (p.array() > s.boxMax().array() + bufferM).any()) {
        continue;
      }
      const bool inside = s.contains(p);
      if (roof && inside) out.push_back({f, 0, g.heightM});
      if (ground && !inside && s.distanceToOutline(p) <= bufferM) out.push_back({f, 1, g.heightM});
    }
  }
}

} // namespace

std::uint64_t accumulateLidar(const FootprintOptions& options, const EnuFrame& frame,
                              std::vector<LidarFootprint>& footprints, std::vector<std::string>& warnings) {
  const ClassSets classes(options);
  const FootprintGrid grid(footprints, options.groundBufferM);
  std::vector<std::unique_ptr<PointReader>> readers;
  std::uint64_t total = 0;
  for (const auto& path : options.lidar) {
    readers.push_back(openPointCloud(path));
    total += readers.back()->info().pointCount;
  }
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(options.threads));
  const int slices = std::max(1, arena.max_concurrency());
  constexpr std::size_t kChunk = 1 << 16;
  std::uint64_t read = 0;
  for (std::size_t r = 0; r < readers.size(); ++r) {
    PointReader& reader = *readers[r];
    const CrsTransformer crs(reader.info(), options.lidarCrs);
    for (const auto& w : crs.warnings())
      warnings.push_back(options.lidar[r].string() + ": " + w);
    std::vector<LidarPoint> chunk(kChunk), kept;
    std::vector<Eigen::Vector3d> ecef;
    std::uint64_t record = 0, roofPoints = 0, groundPoints = 0;
    while (const std::size_t n = reader.read(chunk)) {
      // Only the classes used are transformed.
      kept.clear();
      for (std::size_t i = 0; i < n; ++i) {
        const auto c = chunk[i].classification;
        roofPoints += classes.roof.test(c) ? 1 : 0;
        groundPoints += classes.ground.test(c) ? 1 : 0;
        if (classes.roof.test(c) || classes.ground.test(c)) kept.push_back(chunk[i]);
      }
      ecef.resize(kept.size());
      std::vector<std::vector<Contribution>> parts(static_cast<std::size_t>(slices));
      arena.execute([&] {
        tbb::parallel_for(0, slices, [&](int s) {
          const std::size_t b = kept.size() * static_cast<std::size_t>(s) / static_cast<std::size_t>(slices);
          const std::size_t e = kept.size() * static_cast<std::size_t>(s + 1) / static_cast<std::size_t>(slices);
          if (b == e) return;
          crs.toEcef(std::span(kept).subspan(b, e - b), std::span(ecef).subspan(b, e - b), record);
          classify(kept, ecef, b, e, classes, grid, frame, footprints, options.groundBufferM,
                   parts[static_cast<std::size_t>(s)]);
        });
      });
      for (const auto& part : parts) {
        for (const auto& c : part)
          (c.kind == 0 ? footprints[c.footprint].roof : footprints[c.footprint].ground).add(c.heightM);
      }
      record += n;
      read += n;
      if (options.progress) options.progress(read, total);
    }
    if (roofPoints == 0) {
      warnings.push_back(options.lidar[r].string() + " holds no point of the roof classes (" +
                         join(options.roofClasses, ",", [](std::uint8_t c) { return std::to_string(c); }) + ")");
    }
    if (groundPoints == 0) {
      warnings.push_back(options.lidar[r].string() + " holds no point of the ground classes (" +
                         join(options.groundClasses, ",", [](std::uint8_t c) { return std::to_string(c); }) + ")");
    }
  }
  return read;
}

} // namespace gnssray
