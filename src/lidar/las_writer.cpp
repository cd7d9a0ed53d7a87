#include "gnssray/lidar/las_writer.hpp"

#include "core/le_bytes.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#ifdef GNSSRAY_WITH_LAZ
#include "lidar/laz_capi/gnssray_laz.h"
#endif

#include <proj.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace gnssray {

namespace {

constexpr std::size_t kDescriptorSize = 192;
// LAZ chunks compressed together on the worker threads before they are written in order.
constexpr std::size_t kChunksInFlight = 8;

std::uint16_t baseRecordLength(int format) { return format == 1 ? 28 : (format == 3 ? 34 : 30); }

// Little-endian stores into a record (any alignment, any host byte order).
template <class T>
void store(std::uint8_t* at, T v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof(T));
  for (std::size_t k = 0; k < sizeof(T); ++k) {
    at[k] = static_cast<std::uint8_t>(bits >> (8 * k));
  }
}

void vlrHeader(LeBytes& b, const std::string& userId, std::uint16_t record, std::size_t length,
               const std::string& what) {
  b.u16(0);
  b.text(userId, 16);
  b.u16(record);
  b.u16(static_cast<std::uint16_t>(length));
  b.text(what, 32);
}

#ifdef GNSSRAY_WITH_LAZ
struct LazBufferDeleter {
  void operator()(gnssray_laz_buffer* b) const { gnssray_laz_buffer_free(b); }
};
using LazBuffer = std::unique_ptr<gnssray_laz_buffer, LazBufferDeleter>;

LazBuffer checked(gnssray_laz_buffer* b, const std::string& what) {
  if (b == nullptr) {
    throw ProcessingError("LAZ writer: " + what + ": " + gnssray_laz_last_error());
  }
  return LazBuffer(b);
}
#endif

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

struct LasFileWriter::Impl {
  LasFileOptions o;
  AtomicFile file;
  LeBytes vlrs;
  std::uint32_t vlrCount = 0;
  std::uint16_t recordLength = 0;
  std::uint64_t count = 0;
  std::array<std::uint64_t, 15> byReturn{};
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> records; ///< encoded records not yet written (LAZ: not yet compressed)
  std::vector<std::uint8_t> lazVlr;
  std::vector<std::uint64_t> chunkPoints, chunkBytes;

  Impl(const std::filesystem::path& path, const LasFileOptions& options) : o(options), file(path, true) {}

  bool las14() const { return o.versionMinor == 4; }

  LeBytes header() const {
    LeBytes h;
    h.text("LASF", 4);
    h.u16(0); // file source id
    h.u16(static_cast<std::uint16_t>(o.globalEncoding | (las14() && !o.crsWkt.empty() ? (1U << 4) : 0U)));
    h.zeros(16); // project GUID
    h.u8(1);
    h.u8(static_cast<std::uint8_t>(o.versionMinor));
    h.text(o.systemIdentifier, 32);
    h.text(o.generatingSoftware, 32);
    h.lasCreationDate();
    const std::uint16_t headerSize = las14() ? 375 : 227;
    h.u16(headerSize);
    h.u32(static_cast<std::uint32_t>(headerSize + vlrs.data().size()));
    h.u32(vlrCount);
    h.u8(static_cast<std::uint8_t>(o.pointFormat | (o.compressed ? 0x80 : 0)));
    h.u16(recordLength);
    // Legacy counts: formats 0-5 while they fit 32 bits, else 0 (LAS 1.4).
    const bool legacy = o.pointFormat < 6 && count <= std::numeric_limits<std::uint32_t>::max();
    h.u32(legacy ? static_cast<std::uint32_t>(count) : 0U);
    for (std::size_t n = 0; n < 5; ++n) {
      h.u32(legacy ? static_cast<std::uint32_t>(byReturn[n]) : 0U);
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
    if (las14()) {
      h.u64(0); // start of waveform data
      h.u64(0); // start of the first EVLR
      h.u32(0); // EVLR count
      h.u64(count);
      for (const auto r : byReturn) {
        h.u64(r);
      }
    }
    return h;
  }

  void writeBytes(const std::uint8_t* data, std::size_t size) {
    file.stream().write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }

  // One record at `at`; the stored (quantised) coordinates go to `stored`. False when a
  // coordinate does not fit.
  bool encode(const LidarPoint& p, const float* extras, const std::array<std::uint16_t, 3>* rgb, std::uint8_t* at,
              Eigen::Vector3d& stored) const {
    const double xyz[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) {
      const double q = std::round((xyz[a] - o.offset[a]) / o.scale[a]);
      if (!(std::abs(q) <= 2147483647.0)) {
        return false;
      }
      store(at + 4 * a, static_cast<std::int32_t>(q));
      stored[a] = q * o.scale[a] + o.offset[a];
    }
    store(at + 12, p.intensity);
    if (o.pointFormat == 6) {
      const std::uint8_t ret = std::clamp<std::uint8_t>(p.returnNumber, 1, 15);
      const std::uint8_t rets = std::clamp<std::uint8_t>(std::max(p.numberOfReturns, ret), 1, 15);
      at[14] = static_cast<std::uint8_t>(ret | (rets << 4));
      at[15] = 0; // classification flags, scanner channel, scan direction, edge of flight line
      at[16] = p.classification;
      at[17] = 0;                       // user data
      store<std::int16_t>(at + 18, 0);  // scan angle
      store<std::uint16_t>(at + 20, 0); // point source id
      store(at + 22, 0.0);              // GPS time
    } else {
      const std::uint8_t ret = std::clamp<std::uint8_t>(p.returnNumber, 1, 7);
      const std::uint8_t rets = std::clamp<std::uint8_t>(std::max(p.numberOfReturns, ret), 1, 7);
      at[14] = static_cast<std::uint8_t>(ret | (rets << 3));
      at[15] = p.classification & 0x1F; // ASPRS class, flag bits clear
      at[16] = 0;                       // scan angle rank
      at[17] = 0;                       // user data
      store<std::uint16_t>(at + 18, 0); // point source id
      store(at + 20, 0.0);              // GPS time
      if (o.pointFormat == 3) {
        for (int c = 0; c < 3; ++c) {
          store(at + 28 + 2 * c, rgb != nullptr ? (*rgb)[static_cast<std::size_t>(c)] : std::uint16_t{0});
        }
      }
    }
    std::uint8_t* e = at + baseRecordLength(o.pointFormat);
    for (std::size_t f = 0; f < o.extraFloats.size(); ++f) {
      store(e + 4 * f, extras[f]);
    }
    return true;
  }

  // LAZ: compresses the whole chunks of `records` (all of them at the end) on the worker threads
  // and writes them in order.
  void flushChunks([[maybe_unused]] bool last) {
#ifdef GNSSRAY_WITH_LAZ
    const std::size_t chunkBytesRaw = std::size_t{o.lazChunkPoints} * recordLength;
    const std::size_t whole = records.size() / chunkBytesRaw;
    const std::size_t chunks = whole + (last && records.size() % chunkBytesRaw != 0 ? 1 : 0);
    std::vector<LazBuffer> done(chunks);
    std::vector<std::string> failed(chunks); // the encoder's messages are per thread
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      const std::size_t begin = c * chunkBytesRaw, size = std::min(chunkBytesRaw, records.size() - begin);
      done[c].reset(
          gnssray_laz_compress_chunk(lazVlr.data(), lazVlr.size(), records.data() + begin, size, size / recordLength));
      if (!done[c]) {
        failed[c] = gnssray_laz_last_error();
      }
    });
    for (std::size_t c = 0; c < chunks; ++c) {
      if (!done[c]) {
        throw ProcessingError("LAZ writer: chunk " + std::to_string(chunkBytes.size() + 1) + ": " + failed[c]);
      }
      const std::size_t size = gnssray_laz_buffer_size(done[c].get());
      writeBytes(gnssray_laz_buffer_data(done[c].get()), size);
      chunkBytes.push_back(size);
      chunkPoints.push_back(std::min(chunkBytesRaw, records.size() - c * chunkBytesRaw) / recordLength);
    }
    records.erase(records.begin(),
                  records.begin() + static_cast<std::ptrdiff_t>(std::min(records.size(), chunks * chunkBytesRaw)));
#endif
  }

  void finishLaz() {
#ifdef GNSSRAY_WITH_LAZ
    flushChunks(true);
    const std::uint64_t tableAt = static_cast<std::uint64_t>(file.stream().tellp());
    const LazBuffer table = checked(
        gnssray_laz_chunk_table(lazVlr.data(), lazVlr.size(), chunkPoints.data(), chunkBytes.data(), chunkBytes.size()),
        "chunk table");
    writeBytes(gnssray_laz_buffer_data(table.get()), gnssray_laz_buffer_size(table.get()));
    std::uint8_t offset[8];
    store(offset, static_cast<std::int64_t>(tableAt));
    file.stream().seekp(static_cast<std::streamoff>(header().data().size() + vlrs.data().size()));
    writeBytes(offset, 8);
#endif
  }
};

LasFileWriter::LasFileWriter(const std::filesystem::path& path, const LasFileOptions& options) {
  if (options.versionMinor != 2 && options.versionMinor != 4) {
    throw ConfigurationError("LAS writer: version 1.2 or 1.4, got 1." + std::to_string(options.versionMinor));
  }
  if (options.pointFormat != 1 && options.pointFormat != 3 &&
      !(options.pointFormat == 6 && options.versionMinor == 4)) {
    throw ConfigurationError("LAS writer: point format 1 or 3 (LAS 1.2, 1.4) or 6 (LAS 1.4), got " +
                             std::to_string(options.pointFormat));
  }
  if (options.versionMinor == 2 && (!options.extraFloats.empty() || !options.crsWkt.empty())) {
    throw ConfigurationError("LAS writer: extra bytes and a WKT CRS need LAS 1.4");
  }
  for (int a = 0; a < 3; ++a) {
    if (!(options.scale[a] > 0.0) || !std::isfinite(options.scale[a]) || !std::isfinite(options.offset[a])) {
      throw ConfigurationError("LAS writer: scales must be > 0 and offsets finite");
    }
  }
  for (const auto& f : options.extraFloats) {
    if (f.name.empty() || f.name.size() > 32 || f.description.size() > 32) {
      throw ConfigurationError("LAS writer: extra field '" + f.name + "': names 1-32 characters, descriptions <= 32");
    }
  }
  for (const auto& v : options.vlrs) {
    if (v.userId.size() > 16 || v.description.size() > 32 || v.payload.size() > 65535) {
      throw ConfigurationError("LAS writer: VLR '" + v.userId +
                               "': user id <= 16 characters, description <= 32, "
                               "payload <= 65535 bytes");
    }
  }
  if (options.compressed && (!lazSupported() || options.lazChunkPoints == 0)) {
    throw ConfigurationError(lazSupported() ? "LAZ writer: chunks of at least 1 point"
                                            : "LAZ output needs a gnssray built with LAZ (GNSSRAY_WITH_LAZ=ON)");
  }
  m_impl = std::make_unique<Impl>(path, options);
  Impl& m = *m_impl;
  m.recordLength = static_cast<std::uint16_t>(baseRecordLength(options.pointFormat) + 4 * options.extraFloats.size());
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
  for (const auto& v : options.vlrs) {
    vlrHeader(m.vlrs, v.userId, v.recordId, v.payload.size(), v.description);
    m.vlrs.raw(v.payload);
    ++m.vlrCount;
  }
#ifdef GNSSRAY_WITH_LAZ
  if (options.compressed) {
    const LazBuffer vlr = checked(gnssray_laz_encoder_vlr(static_cast<std::uint8_t>(options.pointFormat),
                                                          static_cast<std::uint16_t>(4 * options.extraFloats.size()),
                                                          options.lazChunkPoints),
                                  "LASzip VLR");
    const std::uint8_t* bytes = gnssray_laz_buffer_data(vlr.get());
    m.lazVlr.assign(bytes, bytes + gnssray_laz_buffer_size(vlr.get()));
    vlrHeader(m.vlrs, "laszip encoded", 22204, m.lazVlr.size(), "by laz (Rust) for gnssray");
    m.vlrs.raw(m.lazVlr);
    ++m.vlrCount;
  }
#endif
  // A placeholder header (and, for LAZ, chunk table offset), rewritten by finish().
  const LeBytes h = m.header();
  m.writeBytes(h.data().data(), h.data().size());
  m.writeBytes(m.vlrs.data().data(), m.vlrs.data().size());
  if (options.compressed) {
    const std::uint8_t none[8] = {};
    m.writeBytes(none, 8);
  }
}

LasFileWriter::~LasFileWriter() = default;

std::uint64_t LasFileWriter::pointCount() const { return m_impl->count; }

void LasFileWriter::add(std::span<const LidarPoint> points, std::span<const float> extras,
                        std::span<const std::array<std::uint16_t, 3>> rgb) {
  Impl& m = *m_impl;
  const std::size_t fields = m.o.extraFloats.size();
  if (extras.size() != points.size() * fields || (!rgb.empty() && rgb.size() != points.size())) {
    throw ConfigurationError("LAS writer: " + std::to_string(fields) + " extra values and 0 or 1 colour per point");
  }
  if (m.o.versionMinor == 2 && m.count + points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw ProcessingError("LAS 1.2 holds at most 4294967295 points");
  }
  const std::size_t first = m.records.size();
  m.records.resize(first + points.size() * m.recordLength);
  // Encoded on the worker threads in blocks, each with its own bounds; the first point that does
  // not fit is reported.
  constexpr std::size_t kBlock = 16384;
  const std::size_t blocks = (points.size() + kBlock - 1) / kBlock;
  std::vector<Eigen::Vector3d> lo(blocks, m.min), hi(blocks, m.max);
  std::vector<std::size_t> bad(blocks, points.size());
  std::vector<std::array<std::uint64_t, 15>> returns(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    Eigen::Vector3d stored;
    for (std::size_t n = b * kBlock; n < std::min(points.size(), (b + 1) * kBlock); ++n) {
      if (!m.encode(points[n], extras.data() + n * fields, rgb.empty() ? nullptr : &rgb[n],
                    m.records.data() + first + n * m.recordLength, stored)) {
        bad[b] = std::min(bad[b], n);
        continue;
      }
      lo[b] = lo[b].cwiseMin(stored);
      hi[b] = hi[b].cwiseMax(stored);
      const int maxReturn = m.o.pointFormat == 6 ? 15 : 7;
      returns[b][static_cast<std::size_t>(std::clamp<int>(points[n].returnNumber, 1, maxReturn) - 1)] += 1;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b) {
    if (bad[b] < points.size()) {
      m.records.resize(first);
      const LidarPoint& p = points[bad[b]];
      throw ProcessingError("LAS writer: point " + std::to_string(m.count + bad[b]) + " (" + std::to_string(p.x) +
                            ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
                            ") does not fit the scaled 32-bit integers; use a larger scale or an offset");
    }
    m.min = m.min.cwiseMin(lo[b]);
    m.max = m.max.cwiseMax(hi[b]);
    for (std::size_t r = 0; r < 15; ++r) {
      m.byReturn[r] += returns[b][r];
    }
  }
  m.count += points.size();
  if (!m.o.compressed) {
    m.writeBytes(m.records.data(), m.records.size());
    m.records.clear();
  } else if (m.records.size() >= kChunksInFlight * m.o.lazChunkPoints * m.recordLength) {
    m.flushChunks(false);
  }
}

void LasFileWriter::finish() {
  Impl& m = *m_impl;
  if (m.o.compressed) {
    m.finishLaz();
  }
  const LeBytes h = m.header();
  m.file.stream().seekp(0);
  m.writeBytes(h.data().data(), h.data().size());
  m.file.commit();
}

} // namespace gnssray
