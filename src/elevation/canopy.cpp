// canopyLayer: columns of foliage voxels from a canopy height raster, on the map's grid.
#include "gnssray/elevation/elevation.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <regex>

namespace gnssray {

namespace {

void checkOptions(const CanopyOptions& o) {
  if (!(o.crownBase >= 0.0 && o.crownBase < 1.0)) {
    throw ConfigurationError("--crown-base: expected a fraction of the canopy height from 0 to below 1, got " +
                             formatFixed(o.crownBase, 3));
  }
  if (!(o.minHeightM >= 0.0 && o.minHeightM <= 200.0)) {
    throw ConfigurationError("canopy minimum height: expected 0 to 200 m, got " + formatFixed(o.minHeightM, 3));
  }
  if (!std::regex_match(o.layerName, std::regex("[a-z0-9_]+"))) {
    throw ConfigurationError("canopy layer name '" + o.layerName + "': expected [a-z0-9_]+");
  }
}

/// The ECEF (m) of one raster row's pixel centres and of the points half a pixel along +col and
/// +row from them (z 0 in the raster's vertical: only the horizontal position is used).
struct RowGeometry {
  std::vector<Eigen::Vector3d> centre, alongCol, alongRow;
};

RowGeometry rowGeometry(const ElevationRaster& raster, int row) {
  const RasterWindow& w = raster.window();
  std::vector<LidarPoint> pts(static_cast<std::size_t>(w.cols) * 3);
  for (int c = 0; c < w.cols; ++c) {
    const double col = w.col0 + c + 0.5, r = row + 0.5;
    const Eigen::Vector2d p[3] = {raster.crsXy(col, r), raster.crsXy(col + 0.5, r), raster.crsXy(col, r + 0.5)};
    for (int k = 0; k < 3; ++k) {
      pts[static_cast<std::size_t>(c) * 3 + static_cast<std::size_t>(k)].x = p[k].x();
      pts[static_cast<std::size_t>(c) * 3 + static_cast<std::size_t>(k)].y = p[k].y();
    }
  }
  std::vector<Eigen::Vector3d> ecef(pts.size());
  raster.crs().toEcef(pts, ecef);
  RowGeometry g;
  for (int c = 0; c < w.cols; ++c) {
    g.centre.push_back(ecef[static_cast<std::size_t>(c) * 3]);
    g.alongCol.push_back(ecef[static_cast<std::size_t>(c) * 3 + 1]);
    g.alongRow.push_back(ecef[static_cast<std::size_t>(c) * 3 + 2]);
  }
  return g;
}

/// Adds the voxels of one column: a lattice of samples across the pixel (half-pixel vectors du,
/// dv, ECEF m) and up the local vertical from `baseM` to `topM` (ellipsoidal, m).
void fillColumn(const GridFrame& grid, const Geodetic& foot, const Eigen::Vector3d& du, const Eigen::Vector3d& dv,
                double baseM, double topM, VoxelLayerBuilder& builder) {
  const double step = 0.5 * grid.voxelSizeM;
  const int nu = std::max(1, static_cast<int>(std::ceil(2.0 * du.norm() / step)));
  const int nv = std::max(1, static_cast<int>(std::ceil(2.0 * dv.norm() / step)));
  const int nz = std::max(1, static_cast<int>(std::ceil((topM - baseM) / step)));
  const double lat = foot.latDeg * M_PI / 180.0, lon = foot.lonDeg * M_PI / 180.0;
  const Eigen::Vector3d up(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const Eigen::Vector3d base = geodeticToEcef({foot.latDeg, foot.lonDeg, baseM});
  const double dz = (topM - baseM) / nz;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const Eigen::Vector3d offset = (2.0 * (i + 0.5) / nu - 1.0) * du + (2.0 * (j + 0.5) / nv - 1.0) * dv;
      VoxelIndex last{kMaxVoxelIndex + 1, 0, 0};
      for (int k = 0; k < nz; ++k) {
        const VoxelIndex v = grid.indexOf(base + offset + ((k + 0.5) * dz) * up);
        if (v == last) continue; // a column crosses each voxel in a run of samples
        builder.add(v);
        last = v;
      }
    }
  }
}

} // namespace

MapLayer canopyLayer(const ElevationRaster& canopy, const TerrainModel& ground, const GridFrame& grid,
                     const CanopyOptions& options, CanopySummary* summary) {
  checkOptions(options);
  if (ground.empty()) {
    throw ConfigurationError("a canopy layer needs the ground under it: a DEM (--dem) or a map with a terrain model");
  }
  const RasterWindow& w = canopy.window();
  std::atomic<std::uint64_t> columns{0}, low{0}, noGround{0};
  tbb::combinable<VoxelLayerBuilder> builders([] { return VoxelLayerBuilder(1 << 18); });
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(options.threads));
  arena.execute([&] {
    tbb::parallel_for(0, w.rows, [&](int r) {
      const RowGeometry g = rowGeometry(canopy, w.row0 + r);
      VoxelLayerBuilder& builder = builders.local();
      for (int c = 0; c < w.cols; ++c) {
        const double h = w.at(c, r);
        if (!(h >= options.minHeightM) || h <= 0.0) {
          ++low;
          continue;
        }
        const auto cu = static_cast<std::size_t>(c);
        const Geodetic foot = ecefToGeodetic(g.centre[cu]);
        const auto base = ground.heightAt(foot.latDeg, foot.lonDeg);
        if (!base) {
          ++noGround;
          continue;
        }
        fillColumn(grid, foot, g.alongCol[cu] - g.centre[cu], g.alongRow[cu] - g.centre[cu],
                   base->heightM + options.crownBase * h, base->heightM + h, builder);
        ++columns;
      }
    });
  });
  VoxelLayerBuilder all(1 << 18);
  builders.combine_each([&](VoxelLayerBuilder& b) { all.merge(std::move(b)); });
  MapLayer layer;
  layer.name = options.layerName;
  layer.role = Layer::Foliage;
  layer.voxels = all.build();
  if (summary) {
    summary->pixels = static_cast<std::uint64_t>(w.cols) * static_cast<std::uint64_t>(w.rows);
    summary->columns = columns;
    summary->belowMinimum = low;
    summary->withoutGround = noGround;
    summary->voxels = layer.voxels.voxelCount();
  }
  return layer;
}

} // namespace gnssray
