#include "gnssray/voxel/voxel_map.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gnssray {

std::string_view channelTypeName(ChannelType type) {
  switch (type) {
  case ChannelType::U8: return "u8";
  case ChannelType::U16: return "u16";
  case ChannelType::F32: return "f32";
  }
  return "?";
}

std::size_t channelTypeBytes(ChannelType type) {
  switch (type) {
  case ChannelType::U8: return 1;
  case ChannelType::U16: return 2;
  case ChannelType::F32: return 4;
  }
  return 1;
}

void throwChannelTypeMismatch(const VoxelChannel& channel, ChannelType asked) {
  throw Error("channel '" + channel.name + "' holds " + std::string(channelTypeName(channel.type)) +
              " values, read as " + std::string(channelTypeName(asked)));
}

const VoxelChannel* MapLayer::channel(std::string_view channelName) const {
  for (const auto& c : channels) {
    if (c.name == channelName) {
      return &c;
    }
  }
  return nullptr;
}

std::vector<MapLayer> VoxelMap::standardLayers(VoxelLayer building, VoxelLayer foliage) {
  std::vector<MapLayer> out(2);
  out[0].name = std::string(layerName(Layer::Building));
  out[0].role = Layer::Building;
  out[0].voxels = std::move(building);
  out[1].name = std::string(layerName(Layer::Foliage));
  out[1].role = Layer::Foliage;
  out[1].voxels = std::move(foliage);
  return out;
}

const MapLayer* VoxelMap::find(std::string_view layerNameText) const {
  for (const auto& l : layers) {
    if (l.name == layerNameText) {
      return &l;
    }
  }
  return nullptr;
}

MapLayer* VoxelMap::find(std::string_view layerNameText) {
  return const_cast<MapLayer*>(std::as_const(*this).find(layerNameText));
}

const VoxelLayer& VoxelMap::layer(Layer role) const {
  static const VoxelLayer kEmpty;
  const VoxelLayer* found = &kEmpty;
  bool seen = false;
  for (const auto& l : layers) {
    if (l.role == role) {
      if (seen) {
        throw Error("the map has several " + std::string(layerName(role)) + " layers");
      }
      found = &l.voxels;
      seen = true;
    }
  }
  return *found;
}

std::size_t VoxelMap::voxelCount(Layer role) const {
  std::size_t n = 0;
  for (const auto& l : layers) {
    n += l.role == role ? l.voxels.voxelCount() : 0;
  }
  return n;
}

namespace {

bool validName(std::string_view name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

} // namespace

void VoxelMap::validate() const {
  if (layers.size() > kMaxLayers) {
    throw Error("a map holds at most " + std::to_string(kMaxLayers) + " layers, this one " +
                std::to_string(layers.size()));
  }
  for (std::size_t n = 0; n < layers.size(); ++n) {
    const MapLayer& l = layers[n];
    if (!validName(l.name)) {
      throw Error("layer " + std::to_string(n) + ": name '" + l.name + "' is not 1-64 characters of a-z, 0-9, _");
    }
    if (static_cast<std::size_t>(l.role) >= kLayerRoleCount) {
      throw Error("layer '" + l.name + "': unknown role " + std::to_string(static_cast<int>(l.role)));
    }
    for (std::size_t m = 0; m < n; ++m) {
      if (layers[m].name == l.name) {
        throw Error("layer name '" + l.name + "' appears twice");
      }
    }
    for (std::size_t c = 0; c < l.channels.size(); ++c) {
      const VoxelChannel& ch = l.channels[c];
      const std::string where = "layer '" + l.name + "' channel '" + ch.name + "'";
      if (!validName(ch.name)) {
        throw Error(where + ": name is not 1-64 characters of a-z, 0-9, _");
      }
      if (ch.type != ChannelType::U8 && ch.type != ChannelType::U16 && ch.type != ChannelType::F32) {
        throw Error(where + ": unknown value type " + std::to_string(static_cast<int>(ch.type)));
      }
      if (ch.components < 1 || ch.components > 16) {
        throw Error(where + ": " + std::to_string(ch.components) + " components, expected 1 to 16");
      }
      const std::size_t want = l.voxels.voxelCount() * ch.components * channelTypeBytes(ch.type);
      if (ch.data.size() != want) {
        throw Error(where + ": " + std::to_string(ch.data.size()) + " bytes, expected " + std::to_string(want) + " (" +
                    std::to_string(l.voxels.voxelCount()) + " voxels x " + std::to_string(ch.components) + " x " +
                    std::string(channelTypeName(ch.type)) + ")");
      }
      for (std::size_t d = 0; d < c; ++d) {
        if (l.channels[d].name == ch.name) {
          throw Error(where + " appears twice");
        }
      }
    }
  }
}

IndexBox VoxelMap::indexBounds() const {
  IndexBox box;
  for (const auto& layer : layers) {
    if (!layer.voxels.empty()) {
      box.extend(layer.voxels.bounds().min);
      box.extend(layer.voxels.bounds().max);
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
    layer.voxels.forEach([&](const VoxelIndex& v, std::uint16_t) {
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
    n += layer.voxels.memoryBytes();
    for (const auto& c : layer.channels) {
      n += c.data.size();
    }
  }
  return n;
}

} // namespace gnssray
