#pragma once
// Test-only map sources over points held in memory, with a closed-form transformation to ECEF.
#include "gnssray/voxel/build_map.hpp"

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gnssray::test {

/// Points whose x, y, z are already ECEF (m).
inline Eigen::Vector3d identityEcef(const LidarPoint& p) { return {p.x, p.y, p.z}; }

/// A source reading `points` in order; `toEcef` maps one point to ECEF. With `withCorners`,
/// the ECEF of the 8 corners of the points' x/y/z bounding box are given as header corners.
inline MapSource vectorSource(std::string name, std::vector<LidarPoint> points,
                              std::function<Eigen::Vector3d(const LidarPoint&)> toEcef = identityEcef,
                              SourceRole role = SourceRole::Classified, bool withCorners = false) {
  auto data = std::make_shared<std::vector<LidarPoint>>(std::move(points));
  auto next = std::make_shared<std::size_t>(0);
  MapSource s;
  s.name = std::move(name);
  s.format = "test points";
  s.crsDescription = "test frame";
  s.crsText = "TEST";
  s.role = role;
  s.pointCount = data->size();
  if (withCorners && !data->empty()) {
    LidarPoint lo = data->front(), hi = data->front();
    for (const auto& p : *data) {
      lo.x = std::min(lo.x, p.x), lo.y = std::min(lo.y, p.y), lo.z = std::min(lo.z, p.z);
      hi.x = std::max(hi.x, p.x), hi.y = std::max(hi.y, p.y), hi.z = std::max(hi.z, p.z);
    }
    for (int c = 0; c < 8; ++c) {
      LidarPoint p;
      p.x = (c & 1) ? hi.x : lo.x;
      p.y = (c & 2) ? hi.y : lo.y;
      p.z = (c & 4) ? hi.z : lo.z;
      s.cornersEcef.push_back(toEcef(p));
    }
  }
  s.read = [data, next](std::span<LidarPoint> out) {
    const std::size_t n = std::min(out.size(), data->size() - *next);
    std::copy_n(data->begin() + static_cast<std::ptrdiff_t>(*next), n, out.begin());
    *next += n;
    return n;
  };
  s.rewind = [next]() { *next = 0; };
  s.makeTransform = [toEcef]() -> PointTransform {
    return [toEcef](std::span<const LidarPoint> in, std::span<Eigen::Vector3d> out, std::uint64_t) {
      for (std::size_t n = 0; n < in.size(); ++n) {
        out[n] = toEcef(in[n]);
      }
    };
  };
  return s;
}

inline LidarPoint point(double x, double y, double z, std::uint8_t cls) {
  LidarPoint p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.classification = cls;
  return p;
}

} // namespace gnssray::test
