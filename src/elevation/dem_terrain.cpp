// terrainFromDem: a DEM resampled into the map's terrain model; emptyMapFor: a map for rasters
// when there is no voxel map.
#include "gnssray/elevation/elevation.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/voxel/build_map.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace gnssray {

namespace {

/// The latitude/longitude whose foot point (at the frame origin's height) has these ENU east and
/// north (m): the tangent plane's point, corrected for the plane's departure from the surface.
Eigen::Vector2d footLatLon(const EnuFrame& frame, double east, double north) {
  const double h0 = frame.originGeodetic().heightM;
  const Eigen::Vector2d target(east, north);
  Eigen::Vector2d guess = target;
  Geodetic g;
  constexpr int kIterations = 4; // the correction shrinks by (distance / Earth radius)^2 per step
  for (int it = 0; it < kIterations; ++it) {
    g = ecefToGeodetic(frame.toEcef(Eigen::Vector3d(guess.x(), guess.y(), 0.0)));
    guess += target - frame.toEnu(geodeticToEcef({g.latDeg, g.lonDeg, h0})).head<2>();
  }
  return {g.latDeg, g.lonDeg};
}

} // namespace

TerrainModel terrainFromDem(const ElevationRaster& dem, const Geodetic& origin, double cellSizeM,
                            const LatLonBox& region, unsigned threads) {
  if (!(cellSizeM >= 0.1 && cellSizeM <= 1000.0)) {
    throw ConfigurationError("DEM terrain cell size: expected 0.1 to 1000 m, got " + formatFixed(cellSizeM, 3));
  }
  const EnuFrame frame(origin);
  // The region's foot-point extent in the frame (its outline sampled, since the box's edges bend).
  double eMin = std::numeric_limits<double>::infinity(), eMax = -eMin, nMin = eMin, nMax = -eMin;
  constexpr int kOutline = 8;
  for (int i = 0; i <= kOutline; ++i) {
    for (int j = 0; j <= kOutline; ++j) {
      if (i != 0 && i != kOutline && j != 0 && j != kOutline) continue;
      const double lat = region.southDeg + (region.northDeg - region.southDeg) * i / kOutline;
      const double lon = region.westDeg + (region.eastDeg - region.westDeg) * j / kOutline;
      const Eigen::Vector3d p = frame.toEnu(geodeticToEcef({lat, lon, origin.heightM}));
      eMin = std::min(eMin, p.x());
      eMax = std::max(eMax, p.x());
      nMin = std::min(nMin, p.y());
      nMax = std::max(nMax, p.y());
    }
  }
  const auto ce0 = static_cast<std::int64_t>(std::floor(eMin / cellSizeM));
  const auto cn0 = static_cast<std::int64_t>(std::floor(nMin / cellSizeM));
  const auto cols = static_cast<std::int64_t>(std::floor(eMax / cellSizeM)) - ce0 + 1;
  const auto rows = static_cast<std::int64_t>(std::floor(nMax / cellSizeM)) - cn0 + 1;
  if (static_cast<double>(cols) * static_cast<double>(rows) > static_cast<double>(kMaxDemTerrainCells)) {
    throw ProcessingError(dem.path().string() + ": its terrain over the area needed would take " +
                          std::to_string(cols) + " x " + std::to_string(rows) + " cells of " +
                          formatFixed(cellSizeM, 2) + " m, more than the limit of " +
                          std::to_string(kMaxDemTerrainCells) + "; use a coarser cell or a smaller area");
  }
  std::vector<std::vector<TerrainCell>> perRow(static_cast<std::size_t>(rows));
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(std::int64_t{0}, rows, [&](std::int64_t r) {
      std::vector<Eigen::Vector2d> at(static_cast<std::size_t>(cols));
      for (std::int64_t c = 0; c < cols; ++c)
        at[static_cast<std::size_t>(c)] = footLatLon(frame, (ce0 + c + 0.5) * cellSizeM, (cn0 + r + 0.5) * cellSizeM);
      std::vector<double> h(at.size());
      dem.sample(at, h);
      auto& out = perRow[static_cast<std::size_t>(r)];
      for (std::int64_t c = 0; c < cols; ++c) {
        const double v = h[static_cast<std::size_t>(c)];
        if (std::isfinite(v))
          out.push_back({static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r), v - origin.heightM});
      }
    });
  });
  // The model's extent: the box of the cells with a value (cells outside the DEM stay outside).
  std::uint32_t c0 = std::numeric_limits<std::uint32_t>::max(), c1 = 0, r0 = c0, r1 = 0;
  std::size_t count = 0;
  for (const auto& row : perRow) {
    for (const auto& cell : row) {
      c0 = std::min(c0, cell.column);
      c1 = std::max(c1, cell.column);
      r0 = std::min(r0, cell.row);
      r1 = std::max(r1, cell.row);
      ++count;
    }
  }
  if (count == 0) {
    throw ProcessingError(dem.path().string() + ": no value over the area needed (latitude " +
                          formatFixed(region.southDeg, 6) + " to " + formatFixed(region.northDeg, 6) + ", longitude " +
                          formatFixed(region.westDeg, 6) + " to " + formatFixed(region.eastDeg, 6) + ")");
  }
  std::vector<TerrainCell> cells;
  cells.reserve(count);
  for (const auto& row : perRow) {
    for (const auto& cell : row)
      cells.push_back({cell.column - c0, cell.row - r0, cell.heightM});
  }
  return TerrainModel(origin, cellSizeM, static_cast<std::int32_t>(ce0 + c0), static_cast<std::int32_t>(cn0 + r0),
                      c1 - c0 + 1, r1 - r0 + 1, std::move(cells));
}

VoxelMap emptyMapFor(const LatLonBox& region, double heightM, double voxelSizeM) {
  if (!(voxelSizeM >= 0.05 && voxelSizeM <= 10.0)) {
    throw ConfigurationError("voxel size: expected 0.05 to 10 m, got " + formatFixed(voxelSizeM, 3));
  }
  const Eigen::Vector3d corners[] = {geodeticToEcef({region.southDeg, region.westDeg, heightM}),
                                     geodeticToEcef({region.northDeg, region.eastDeg, heightM})};
  VoxelMap map;
  map.frame.voxelSizeM = voxelSizeM;
  map.frame.anchorEcef = lowerCentreAnchor(corners, voxelSizeM);
  return map;
}

} // namespace gnssray
