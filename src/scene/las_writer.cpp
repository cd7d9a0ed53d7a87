#include "gnssray/scene/las_writer.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/lidar/las_writer.hpp"

#include <array>
#include <vector>

namespace gnssray {

namespace {

std::array<std::uint16_t, 3> colourOf(std::uint8_t cls) {
  switch (cls) {
  case kClassGround: return {0x9000, 0x7000, 0x4000};
  case kClassHighVegetation: return {0x2000, 0xA000, 0x2000};
  case kClassBuilding: return {0xB000, 0xB000, 0xB000};
  default: return {0x8000, 0x8000, 0x8000};
  }
}

// The synthetic scene as LAS 1.2 through the one LAS writer (gnssray/lidar/las_writer.hpp).
LasFileOptions fileOptions(const LasWriterOptions& options) {
  if (options.pointFormat != 1 && options.pointFormat != 3) {
    throw ConfigurationError("LAS writer: point format must be 1 or 3, got " + std::to_string(options.pointFormat));
  }
  if (!(options.scaleM > 0.0) || !std::isfinite(options.scaleM)) {
    throw ConfigurationError("LAS writer: scale must be > 0");
  }
  LasFileOptions o;
  o.versionMinor = 2;
  o.pointFormat = options.pointFormat;
  o.scale = Eigen::Vector3d::Constant(options.scaleM);
  o.offset = options.offsetM;
  o.generatingSoftware = options.generatingSoftware;
  o.systemIdentifier = "gnssray synthetic scene";
  if (options.enuOrigin) {
    const std::string frame = enuFrameString(*options.enuOrigin);
    o.systemIdentifier = frame.size() <= 32 ? frame : "gnssray enu frame: see VLR";
    o.vlrs.push_back({kGnssrayVlrUserId, kEnuFrameVlrRecordId, "local ENU frame enu:LAT,LON,H", frame});
  }
  return o;
}

} // namespace

struct LasWriter::Impl {
  LasFileWriter file;
  bool colours;
  std::vector<LidarPoint> points;
  std::vector<std::array<std::uint16_t, 3>> rgb;
  Impl(const std::filesystem::path& path, const LasWriterOptions& o)
      : file(path, fileOptions(o)), colours(o.pointFormat == 3) {}
};

LasWriter::LasWriter(const std::filesystem::path& path, const LasWriterOptions& options)
    : m_impl(std::make_unique<Impl>(path, options)) {}

LasWriter::~LasWriter() = default;

std::uint64_t LasWriter::pointCount() const { return m_impl->file.pointCount(); }

void LasWriter::add(std::span<const ScenePoint> points) {
  Impl& m = *m_impl;
  m.points.resize(points.size());
  m.rgb.resize(m.colours ? points.size() : 0);
  for (std::size_t n = 0; n < points.size(); ++n) {
    LidarPoint& p = m.points[n];
    p.x = points[n].x;
    p.y = points[n].y;
    p.z = points[n].z;
    p.classification = points[n].classification;
    p.returnNumber = 1; // every point is return 1 of 1
    p.numberOfReturns = 1;
    if (m.colours) {
      m.rgb[n] = colourOf(points[n].classification);
    }
  }
  m.file.add(m.points, {}, m.rgb);
}

void LasWriter::finish() { m_impl->file.finish(); }

} // namespace gnssray
