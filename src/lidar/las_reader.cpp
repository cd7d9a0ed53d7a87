// Streaming LAS/LAZ point reader: raw records are read (LAS) or decompressed (LAZ, through the
// Rust crate `laz`) into one fixed buffer, chunk by chunk, and decoded by decodeLasRecords.
#include "gnssray/core/error.hpp"
#include "lidar/las_format.hpp"

#ifdef GNSSRAY_WITH_LAZ
#include "lidar/laz_capi/gnssray_laz.h"
#endif

#include <algorithm>
#include <cmath>

namespace gnssray::lidar {

namespace {

// About 1 MiB of raw records per block: large enough that per-call overheads vanish, small
// enough to stay in cache-friendly territory and never scale with the file.
constexpr std::size_t kBlockBytes = 1u << 20;

#ifdef GNSSRAY_WITH_LAZ
// Positional read callback for the Rust decoder; exceptions must not cross the C ABI.
std::int64_t lazRead(void* user, std::uint64_t offset, std::uint8_t* buf, std::size_t len) noexcept {
  try {
    auto* src = static_cast<ByteSource*>(user);
    return static_cast<std::int64_t>(src->readAt(offset, {reinterpret_cast<std::byte*>(buf), len}));
  } catch (...) {
    return -1;
  }
}

struct LazDecoderDeleter {
  void operator()(gnssray_laz_decoder* d) const { gnssray_laz_close(d); }
};
#endif

class LasPointReader final : public PointReader {
public:
  LasPointReader(std::unique_ptr<ByteSource> source, const std::filesystem::path& path)
      : m_source(std::move(source)), m_header(parseLasHeader(*m_source)) {
    const LasHeader& h = m_header;
    m_info.path = path;
    m_info.las = CloudInfo::Las{h.versionMajor, h.versionMinor, h.pointFormat, h.recordLength, h.compressed};
    m_info.format = std::string(h.compressed ? "LAZ " : "LAS ") + std::to_string(h.versionMajor) + "." +
                    std::to_string(h.versionMinor) + " point format " + std::to_string(h.pointFormat);
    m_info.pointCount = h.pointCount;
    m_info.notes = h.notes;
    bool finiteBounds = true;
    for (int i = 0; i < 3; ++i) {
      m_info.minXyz[i] = h.minXyz[i];
      m_info.maxXyz[i] = h.maxXyz[i];
      finiteBounds =
          finiteBounds && std::isfinite(h.minXyz[i]) && std::isfinite(h.maxXyz[i]) && h.minXyz[i] <= h.maxXyz[i];
    }
    m_info.hasBounds = finiteBounds;
    if (!finiteBounds) {
      m_info.notes.push_back("the header bounds are not finite or not ordered; ignored");
    }
    crsFromHeader(h, m_info);
    if (h.pointCount == 0) {
      throw InputError(m_source->name(), 0, "the LAS header declares no points: the cloud is empty");
    }
    m_layout.pointFormat = h.pointFormat;
    m_layout.recordLength = h.recordLength;
    m_layout.scale = h.scale;
    m_layout.offset = h.offset;
    m_remaining = h.pointCount;
    m_blockPoints = std::max<std::size_t>(1, kBlockBytes / h.recordLength);
    m_buffer.resize(m_blockPoints * h.recordLength);
    if (h.compressed) {
      openLaz();
    }
  }

  const CloudInfo& info() const override { return m_info; }

  std::size_t read(std::span<LidarPoint> out) override {
    std::size_t done = 0;
    while (done < out.size() && m_remaining > 0) {
      const std::size_t n = static_cast<std::size_t>(
          std::min<std::uint64_t>({out.size() - done, m_remaining, static_cast<std::uint64_t>(m_blockPoints)}));
      const std::size_t bytes = n * m_layout.recordLength;
      if (m_header.compressed) {
        decompress(n, bytes);
      } else {
        const std::uint64_t pos = m_header.offsetToPointData + m_next * m_layout.recordLength;
        m_source->readExact(pos, std::span(m_buffer).first(bytes),
                            "point records " + std::to_string(m_next + 1) + "-" + std::to_string(m_next + n));
      }
      decodeLasRecords(m_buffer.data(), n, m_layout, out.data() + done);
      done += n;
      m_next += n;
      m_remaining -= n;
    }
    return done;
  }

private:
  void openLaz() {
#ifdef GNSSRAY_WITH_LAZ
    const LasVlr* vlr = m_header.find("laszip encoded", 22204);
    if (vlr == nullptr) {
      throw InputError(m_source->name(), 0,
                       "the point format byte marks the points as compressed (LAZ) but the file has no LASzip VLR "
                       "('laszip encoded', record 22204)");
    }
    m_laz.reset(gnssray_laz_open(reinterpret_cast<const std::uint8_t*>(vlr->data.data()), vlr->data.size(),
                                 m_header.offsetToPointData, m_header.pointCount, m_source->size(), &lazRead,
                                 m_source.get()));
    if (!m_laz) {
      throw InputError(m_source->name(), 0, std::string("cannot decode LAZ: ") + gnssray_laz_last_error());
    }
    const std::uint32_t size = gnssray_laz_record_size(m_laz.get());
    if (size != m_header.recordLength) {
      throw InputError(m_source->name(), 0,
                       "the LASzip VLR describes " + std::to_string(size) + "-byte point records but the header says " +
                           std::to_string(m_header.recordLength));
    }
#else
    throw InputError(m_source->name(), 0,
                     "is a LAZ (compressed LAS) file, but this gnssray was built without LAZ support "
                     "(CMake option GNSSRAY_WITH_LAZ=OFF); rebuild with it ON or decompress the file to LAS");
#endif
  }

  void decompress([[maybe_unused]] std::size_t n, [[maybe_unused]] std::size_t bytes) {
#ifdef GNSSRAY_WITH_LAZ
    if (gnssray_laz_decompress(m_laz.get(), reinterpret_cast<std::uint8_t*>(m_buffer.data()), bytes, n) != 0) {
      throw InputError(m_source->name(), 0,
                       "LAZ point records " + std::to_string(m_next + 1) + "-" + std::to_string(m_next + n) + " of " +
                           std::to_string(m_header.pointCount) + ": " + gnssray_laz_last_error());
    }
#endif
  }

  std::unique_ptr<ByteSource> m_source;
  LasHeader m_header;
  CloudInfo m_info;
  LasRecordLayout m_layout;
  std::uint64_t m_remaining = 0;
  std::uint64_t m_next = 0;
  std::size_t m_blockPoints = 1;
  std::vector<std::byte> m_buffer;
#ifdef GNSSRAY_WITH_LAZ
  std::unique_ptr<gnssray_laz_decoder, LazDecoderDeleter> m_laz;
#endif
};

} // namespace

std::unique_ptr<PointReader> makeLasReader(std::unique_ptr<ByteSource> source, const std::filesystem::path& path) {
  return std::make_unique<LasPointReader>(std::move(source), path);
}

} // namespace gnssray::lidar
