#include "gnssray/features/las14_writer.hpp"

#include "core/le_bytes.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#include <proj.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace gnssray {

namespace {

constexpr std::uint16_t kHeaderSize = 375; // LAS 1.4 public header block
constexpr std::uint16_t kPointSize = 30;   // point data record format 6
constexpr std::size_t kDescriptorSize = 192;

using Bytes = LeBytes;

void vlrHeader(Bytes& b, const std::string& userId, std::uint16_t record, std::size_t length, const std::string& what) {
  b.u16(0);
  b.text(userId, 16);
  b.u16(record);
  b.u16(static_cast<std::uint16_t>(length));
  b.text(what, 32);
}

} // namespace

std::string crsDefinitionToWkt(const std::string& definition) {
  if (definition.empty() || definition.rfind("enu:", 0) == 0) {
    return "";
  }
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* crs = proj_create(ctx, definition.c_str());
  std::string wkt;
  if (crs) {
    const char* text = proj_as_wkt(ctx, crs, PJ_WKT1_GDAL, nullptr);
    wkt = text ? text : "";
    proj_destroy(crs);
  }
  proj_context_destroy(ctx);
  if (wkt.empty()) {
    throw InputError("CRS '" + definition.substr(0, 80) + "': PROJ cannot express it as WKT");
  }
  return wkt;
}

struct Las14Writer::Impl {
  Las14WriterOptions o;
  AtomicFile file;
  Bytes vlrs;
  std::uint32_t vlrCount = 0;
  std::uint64_t count = 0;
  std::array<std::uint64_t, 15> byReturn{};
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Bytes buffer;

  Impl(const std::filesystem::path& path, const Las14WriterOptions& options) : o(options), file(path, true) {}

  std::uint16_t recordLength() const { return static_cast<std::uint16_t>(kPointSize + 4 * o.extraFloats.size()); }

  Bytes header() const {
    Bytes h;
    h.text("LASF", 4);
    h.u16(0);                                // file source id
    h.u16(o.crsWkt.empty() ? 0 : (1U << 4)); // global encoding: WKT CRS
    h.zeros(16);                             // project GUID
    h.u8(1);
    h.u8(4);
    h.text(o.systemIdentifier, 32);
    h.text(o.generatingSoftware, 32);
    h.lasCreationDate();
    h.u16(kHeaderSize);
    h.u32(static_cast<std::uint32_t>(kHeaderSize + vlrs.data().size()));
    h.u32(vlrCount);
    h.u8(6);
    h.u16(recordLength());
    h.u32(0); // legacy counts: 0 for point format 6
    for (int n = 0; n < 5; ++n) {
      h.u32(0);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(o.scale[a]);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(o.offset[a]);
    }
    for (int a = 0; a < 3; ++a) {
      h.f64(count ? max[a] : 0.0);
      h.f64(count ? min[a] : 0.0);
    }
    h.u64(0); // start of waveform data
    h.u64(0); // start of the first EVLR
    h.u32(0); // EVLR count
    h.u64(count);
    for (const auto r : byReturn) {
      h.u64(r);
    }
    return h;
  }
};

Las14Writer::Las14Writer(const std::filesystem::path& path, const Las14WriterOptions& options) {
  for (int a = 0; a < 3; ++a) {
    if (!(options.scale[a] > 0.0) || !std::isfinite(options.scale[a]) || !std::isfinite(options.offset[a])) {
      throw ConfigurationError("LAS 1.4 writer: scales must be > 0 and offsets finite");
    }
  }
  for (const auto& f : options.extraFloats) {
    if (f.name.empty() || f.name.size() > 32 || f.description.size() > 32) {
      throw ConfigurationError("LAS 1.4 writer: extra field '" + f.name +
                               "': names 1-32 characters, descriptions <= 32");
    }
  }
  m_impl = std::make_unique<Impl>(path, options);
  Impl& m = *m_impl;
  if (!options.crsWkt.empty()) {
    std::vector<std::uint8_t> wkt(options.crsWkt.begin(), options.crsWkt.end());
    wkt.push_back(0);
    vlrHeader(m.vlrs, "LASF_Projection", 2112, wkt.size(), "OGC coordinate system WKT");
    m.vlrs.raw(wkt);
    ++m.vlrCount;
  }
  if (!options.extraFloats.empty()) {
    vlrHeader(m.vlrs, "LASF_Spec", 4, kDescriptorSize * options.extraFloats.size(), "extra bytes");
    for (const auto& f : options.extraFloats) {
      m.vlrs.u16(0);
      m.vlrs.u8(9); // float
      m.vlrs.u8(0); // options: no no-data, min, max, scale or offset
      m.vlrs.text(f.name, 32);
      m.vlrs.zeros(4);
      m.vlrs.zeros(24 * 5); // no_data, min, max, scale, offset
      m.vlrs.text(f.description, 32);
    }
    ++m.vlrCount;
  }
  // A placeholder header, rewritten by finish().
  const Bytes h = m.header();
  auto& s = m.file.stream();
  s.write(reinterpret_cast<const char*>(h.data().data()), static_cast<std::streamsize>(h.data().size()));
  s.write(reinterpret_cast<const char*>(m.vlrs.data().data()), static_cast<std::streamsize>(m.vlrs.data().size()));
}

Las14Writer::~Las14Writer() = default;

std::uint64_t Las14Writer::pointCount() const { return m_impl->count; }

void Las14Writer::add(const LidarPoint& p, std::span<const float> extras) {
  Impl& m = *m_impl;
  if (extras.size() != m.o.extraFloats.size()) {
    throw ConfigurationError("LAS 1.4 writer: " + std::to_string(m.o.extraFloats.size()) +
                             " extra values per point, got " + std::to_string(extras.size()));
  }
  Bytes& b = m.buffer;
  b.clear();
  const double xyz[3] = {p.x, p.y, p.z};
  for (int a = 0; a < 3; ++a) {
    const double q = std::round((xyz[a] - m.o.offset[a]) / m.o.scale[a]);
    if (!(std::abs(q) <= 2147483647.0)) {
      throw ProcessingError("LAS 1.4 writer: coordinate " + std::to_string(xyz[a]) +
                            " does not fit the scaled 32-bit integers of point " + std::to_string(m.count));
    }
    b.i32(static_cast<std::int32_t>(q));
    const double stored = q * m.o.scale[a] + m.o.offset[a];
    m.min[a] = std::min(m.min[a], stored);
    m.max[a] = std::max(m.max[a], stored);
  }
  const std::uint8_t ret = std::clamp<std::uint8_t>(p.returnNumber, 1, 15);
  const std::uint8_t rets = std::clamp<std::uint8_t>(std::max(p.numberOfReturns, ret), 1, 15);
  b.u16(p.intensity);
  b.u8(static_cast<std::uint8_t>(ret | (rets << 4)));
  b.u8(0); // classification flags, scanner channel, scan direction, edge of flight line
  b.u8(p.classification);
  b.u8(0);  // user data
  b.u16(0); // scan angle
  b.u16(0); // point source id
  b.f64(0.0);
  for (const float v : extras) {
    b.f32(v);
  }
  m.byReturn[ret - 1U] += 1;
  ++m.count;
  m.file.stream().write(reinterpret_cast<const char*>(b.data().data()), static_cast<std::streamsize>(b.data().size()));
}

void Las14Writer::finish() {
  Impl& m = *m_impl;
  const Bytes h = m.header();
  m.file.stream().seekp(0);
  m.file.stream().write(reinterpret_cast<const char*>(h.data().data()), static_cast<std::streamsize>(h.data().size()));
  m.file.commit();
}

} // namespace gnssray
