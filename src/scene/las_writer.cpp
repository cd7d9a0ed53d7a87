#include "gnssray/scene/las_writer.hpp"

#include "core/le_bytes.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace gnssray {

namespace {

constexpr std::uint16_t kHeaderSize = 227; // LAS 1.2 public header block
constexpr std::size_t kVlrHeaderSize = 54;

using Bytes = LeBytes;

std::array<std::uint16_t, 3> colourOf(std::uint8_t cls) {
  switch (cls) {
  case kClassGround: return {0x9000, 0x7000, 0x4000};
  case kClassHighVegetation: return {0x2000, 0xA000, 0x2000};
  case kClassBuilding: return {0xB000, 0xB000, 0xB000};
  default: return {0x8000, 0x8000, 0x8000};
  }
}

} // namespace

struct LasWriter::Impl {
  LasWriterOptions options;
  AtomicFile file;
  std::string vlrs;
  std::uint32_t vlrCount = 0;
  std::uint64_t count = 0;
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Bytes buffer;

  Impl(const std::filesystem::path& path, const LasWriterOptions& o) : options(o), file(path, true) {}

  std::string systemId() const {
    if (!options.enuOrigin) {
      return "gnssray synthetic scene";
    }
    const std::string s = enuFrameString(*options.enuOrigin);
    return s.size() <= 32 ? s : "gnssray enu frame: see VLR";
  }

  std::string header() const {
    Bytes h;
    h.text("LASF", 4);
    h.u16(0);       // file source id
    h.u16(0);       // global encoding: GPS week time
    h.text("", 16); // project GUID
    h.u8(1);
    h.u8(2);
    h.text(systemId(), 32);
    h.text(options.generatingSoftware, 32);
    h.lasCreationDate();
    h.u16(kHeaderSize);
    h.u32(static_cast<std::uint32_t>(kHeaderSize + vlrs.size()));
    h.u32(vlrCount);
    h.u8(options.pointFormat);
    h.u16(options.pointFormat == 1 ? 28 : 34);
    h.u32(static_cast<std::uint32_t>(count));
    h.u32(static_cast<std::uint32_t>(count)); // every point is return 1 of 1
    for (int n = 0; n < 4; ++n) {
      h.u32(0);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(options.scaleM);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(options.offsetM[a]);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(count ? max[a] : 0.0);
      h.f64(count ? min[a] : 0.0);
    }
    return {h.data().begin(), h.data().end()};
  }
};

LasWriter::LasWriter(const std::filesystem::path& path, const LasWriterOptions& options) {
  if (options.pointFormat != 1 && options.pointFormat != 3) {
    throw ConfigurationError("LAS writer: point format must be 1 or 3, got " + std::to_string(options.pointFormat));
  }
  if (!(options.scaleM > 0.0) || !std::isfinite(options.scaleM)) {
    throw ConfigurationError("LAS writer: scale must be > 0");
  }
  m_impl = std::make_unique<Impl>(path, options);
  if (options.enuOrigin) {
    const std::string payload = enuFrameString(*options.enuOrigin);
    Bytes v;
    v.u16(0); // reserved
    v.text(kGnssrayVlrUserId, 16);
    v.u16(kEnuFrameVlrRecordId);
    v.u16(static_cast<std::uint16_t>(payload.size()));
    v.text("local ENU frame enu:LAT,LON,H", 32);
    v.raw(payload);
    m_impl->vlrs.assign(v.data().begin(), v.data().end());
    m_impl->vlrCount = 1;
    static_assert(kVlrHeaderSize == 2 + 16 + 2 + 2 + 32);
  }
  // A placeholder header, rewritten by finish() once counts and bounds are known.
  const std::string h = m_impl->header();
  m_impl->file.stream().write(h.data(), static_cast<std::streamsize>(h.size()));
  m_impl->file.stream().write(m_impl->vlrs.data(), static_cast<std::streamsize>(m_impl->vlrs.size()));
}

LasWriter::~LasWriter() = default;

std::uint64_t LasWriter::pointCount() const { return m_impl->count; }

void LasWriter::add(std::span<const ScenePoint> points) {
  Impl& m = *m_impl;
  if (m.count + points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw ProcessingError("LAS 1.2 holds at most 4294967295 points");
  }
  Bytes& b = m.buffer;
  b.clear();
  for (const auto& p : points) {
    const double xyz[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) {
      const double q = std::round((xyz[a] - m.options.offsetM[a]) / m.options.scaleM);
      if (!(std::abs(q) <= 2147483647.0)) {
        throw ProcessingError("LAS writer: coordinate " + std::to_string(xyz[a]) +
                              " m does not fit the scaled 32-bit integers; use a larger scale or an offset");
      }
      b.i32(static_cast<std::int32_t>(q));
      // Bounds of the stored (quantised) coordinates, as readers will see them.
      const double stored = q * m.options.scaleM + m.options.offsetM[a];
      m.min[a] = std::min(m.min[a], stored);
      m.max[a] = std::max(m.max[a], stored);
    }
    b.u16(0);                      // intensity
    b.u8(0x09);                    // return 1 of 1
    b.u8(p.classification & 0x1F); // ASPRS class, flag bits clear
    b.u8(0);                       // scan angle rank
    b.u8(0);                       // user data
    b.u16(0);                      // point source id
    b.f64(0.0);                    // GPS time
    if (m.options.pointFormat == 3) {
      for (const auto c : colourOf(p.classification)) {
        b.u16(c);
      }
    }
  }
  m.count += points.size();
  m.file.stream().write(reinterpret_cast<const char*>(b.data().data()), static_cast<std::streamsize>(b.data().size()));
}

void LasWriter::finish() {
  Impl& m = *m_impl;
  const std::string h = m.header();
  m.file.stream().seekp(0);
  m.file.stream().write(h.data(), static_cast<std::streamsize>(h.size()));
  m.file.commit();
}

} // namespace gnssray
