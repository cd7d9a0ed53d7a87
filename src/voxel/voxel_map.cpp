#include "gnssray/voxel/voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnssray {

IndexBox VoxelMap::indexBounds() const {
  IndexBox box;
  for (const auto& layer : layers) {
    if (!layer.empty()) {
      box.extend(layer.bounds().min);
      box.extend(layer.bounds().max);
    }
  }
  return box;
}

std::optional<std::array<Eigen::Vector3d, 2>> VoxelMap::ecefBounds() const {
  const IndexBox box = indexBounds();
  if (box.empty()) {
    return std::nullopt;
  }
  const Eigen::Vector3d lo(box.min.i, box.min.j, box.min.k);
  const Eigen::Vector3d hi(box.max.i + 1.0, box.max.j + 1.0, box.max.k + 1.0);
  return std::array<Eigen::Vector3d, 2>{frame.toEcef(lo), frame.toEcef(hi)};
}

std::optional<GeodeticBox> VoxelMap::geodeticBounds() const {
  // Box the voxels in the ENU frame at the anchor (cheap per voxel: one rotation), then take
  // the geodetic coordinates of that box's corners. Each voxel is a cube whose half-extent
  // along an ENU axis a is s/2 * sum_c |R(a, c)|.
  const EnuFrame enu(anchorGeodetic());
  const Eigen::Matrix3d& rot = enu.ecefToEnuRotation();
  const Eigen::Vector3d half = rot.cwiseAbs().rowwise().sum() * (frame.voxelSizeM / 2);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  bool any = false;
  for (const auto& layer : layers) {
    layer.forEach([&](const VoxelIndex& v, std::uint16_t) {
      const Eigen::Vector3d c = rot * (Eigen::Vector3d(v.i + 0.5, v.j + 0.5, v.k + 0.5) * frame.voxelSizeM);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
      any = true;
    });
  }
  GeodeticBox out{90.0,  180.0,  std::numeric_limits<double>::infinity(),
                  -90.0, -180.0, -std::numeric_limits<double>::infinity()};
  if (any) {
    lo -= half;
    hi += half;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                              (corner & 4) ? hi.z() : lo.z());
      const Geodetic g = ecefToGeodetic(enu.toEcef(p));
      out.minLatDeg = std::min(out.minLatDeg, g.latDeg);
      out.maxLatDeg = std::max(out.maxLatDeg, g.latDeg);
      out.minLonDeg = std::min(out.minLonDeg, g.lonDeg);
      out.maxLonDeg = std::max(out.maxLonDeg, g.lonDeg);
      out.minHeightM = std::min(out.minHeightM, g.heightM);
      out.maxHeightM = std::max(out.maxHeightM, g.heightM);
    }
  }
  if (!terrain.empty()) {
    const auto b = terrain.boundsLatLon();
    out.minLatDeg = std::min(out.minLatDeg, b[0]);
    out.minLonDeg = std::min(out.minLonDeg, b[1]);
    out.maxLatDeg = std::max(out.maxLatDeg, b[2]);
    out.maxLonDeg = std::max(out.maxLonDeg, b[3]);
    const double h0 = terrain.frame().originGeodetic().heightM;
    const auto range = terrain.heightRange();
    out.minHeightM = std::min(out.minHeightM, h0 + range[0]);
    out.maxHeightM = std::max(out.maxHeightM, h0 + range[1]);
    any = true;
  }
  if (!any) {
    return std::nullopt;
  }
  return out;
}

std::size_t VoxelMap::memoryBytes() const {
  std::size_t n = terrain.memoryBytes();
  for (const auto& layer : layers) {
    n += layer.memoryBytes();
  }
  return n;
}

} // namespace gnssray
