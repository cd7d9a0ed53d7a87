// Streaming LAS/LAZ point reader: raw records are read (LAS) or decompressed (LAZ, through the
// Rust crate `laz`) into fixed buffers, block by block, and decoded by decodeLasRecords. A large
// LAZ read is split between the worker threads, each with its own decoder that seeks to its share
// through the chunk table (the same records, in the same order).
#include "gnssray/core/error.hpp"
#include "lidar/las_format.hpp"

#ifdef GNSSRAY_WITH_LAZ
#include "lidar/laz_capi/gnssray_laz.h"
#endif

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <thread>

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
using LazDecoder = std::unique_ptr<gnssray_laz_decoder, LazDecoderDeleter>;

// One decoder with its own view of the file and its position (the next point it decodes).
struct LazStream {
  std::unique_ptr<ByteSource> source; ///< null for the reader's own source
  LazDecoder decoder;
  std::uint64_t next = 0;
  std::vector<std::byte> buffer;
};

// A LAZ read of at least this many points per thread is split between threads.
constexpr std::size_t kParallelLazPoints = 50000;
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
#ifdef GNSSRAY_WITH_LAZ
    if (m_header.compressed) {
      done = readLazInParallel(out);
    }
#endif
    while (done < out.size() && m_remaining > 0) {
      const std::size_t n = static_cast<std::size_t>(
          std::min<std::uint64_t>({out.size() - done, m_remaining, static_cast<std::uint64_t>(m_blockPoints)}));
      const std::size_t bytes = n * m_layout.recordLength;
      if (m_header.compressed) {
#ifdef GNSSRAY_WITH_LAZ
        decompress(m_streams.front(), m_next, n);
        decodeLasRecords(m_streams.front().buffer.data(), n, m_layout, out.data() + done);
#endif
      } else {
        const std::uint64_t pos = m_header.offsetToPointData + m_next * m_layout.recordLength;
        m_source->readExact(pos, std::span(m_buffer).first(bytes),
                            "point records " + std::to_string(m_next + 1) + "-" + std::to_string(m_next + n));
        decodeLasRecords(m_buffer.data(), n, m_layout, out.data() + done);
      }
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
    m_lazVlr = vlr;
    m_streams.emplace_back();
    openStream(m_streams.front(), *m_source);
#else
    throw InputError(m_source->name(), 0,
                     "is a LAZ (compressed LAS) file, but this gnssray was built without LAZ support "
                     "(CMake option GNSSRAY_WITH_LAZ=OFF); rebuild with it ON or decompress the file to LAS");
#endif
  }

#ifdef GNSSRAY_WITH_LAZ
  void openStream(LazStream& s, ByteSource& source) {
    s.decoder.reset(gnssray_laz_open(reinterpret_cast<const std::uint8_t*>(m_lazVlr->data.data()),
                                     m_lazVlr->data.size(), m_header.offsetToPointData, m_header.pointCount,
                                     source.size(), &lazRead, &source,
                                     GNSSRAY_LAZ_Z | GNSSRAY_LAZ_CLASSIFICATION | GNSSRAY_LAZ_INTENSITY));
    if (!s.decoder) {
      throw InputError(source.name(), 0, std::string("cannot decode LAZ: ") + gnssray_laz_last_error());
    }
    const std::uint32_t size = gnssray_laz_record_size(s.decoder.get());
    if (size != m_header.recordLength) {
      throw InputError(source.name(), 0,
                       "the LASzip VLR describes " + std::to_string(size) + "-byte point records but the header says " +
                           std::to_string(m_header.recordLength));
    }
  }

  // Decompresses points [first, first + n) with stream s into its buffer (seeking there first
  // when it is elsewhere).
  void decompress(LazStream& s, std::uint64_t first, std::size_t n) {
    const std::string& name = m_source->name();
    if (s.next != first && gnssray_laz_seek(s.decoder.get(), first, m_header.pointCount) != 0) {
      throw InputError(name, 0, "LAZ point record " + std::to_string(first + 1) + ": " + gnssray_laz_last_error());
    }
    s.buffer.resize(n * m_layout.recordLength);
    if (gnssray_laz_decompress(s.decoder.get(), reinterpret_cast<std::uint8_t*>(s.buffer.data()), s.buffer.size(), n) !=
        0) {
      throw InputError(name, 0,
                       "LAZ point records " + std::to_string(first + 1) + "-" + std::to_string(first + n) + " of " +
                           std::to_string(m_header.pointCount) + ": " + gnssray_laz_last_error());
    }
    s.next = first + n;
  }

  // A read large enough for several threads: rounds of consecutive shares (at most eight blocks
  // each), one per thread, each decoded by its own stream. Returns the points read (0 when the
  // read is too small to split).
  std::size_t readLazInParallel(std::span<LidarPoint> out) {
    const std::size_t threads = std::max(1U, std::thread::hardware_concurrency());
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), m_remaining));
    std::size_t done = 0;
    while (threads > 1 && want - done >= 2 * kParallelLazPoints) {
      const std::size_t left = want - done;
      const std::size_t parts = std::min(threads, left / kParallelLazPoints);
      while (m_streams.size() < parts) {
        LazStream& s = m_streams.emplace_back();
        s.source = m_source->reopen();
        openStream(s, *s.source);
      }
      const std::size_t share = std::min((left + parts - 1) / parts, m_blockPoints * 8);
      const std::size_t round = std::min(left, parts * share);
      tbb::parallel_for(std::size_t{0}, parts, [&](std::size_t k) {
        const std::size_t begin = k * share;
        const std::size_t n = begin < round ? std::min(share, round - begin) : 0;
        if (n > 0) {
          decompress(m_streams[k], m_next + begin, n);
          decodeLasRecords(m_streams[k].buffer.data(), n, m_layout, out.data() + done + begin);
        }
      });
      done += round;
      m_next += round;
      m_remaining -= round;
    }
    return done;
  }
#endif

  std::unique_ptr<ByteSource> m_source;
  LasHeader m_header;
  CloudInfo m_info;
  LasRecordLayout m_layout;
  std::uint64_t m_remaining = 0;
  std::uint64_t m_next = 0;
  std::size_t m_blockPoints = 1;
  std::vector<std::byte> m_buffer;
#ifdef GNSSRAY_WITH_LAZ
  const LasVlr* m_lazVlr = nullptr;
  std::vector<LazStream> m_streams; ///< [0] reads from m_source; the others from their own
#endif
};

} // namespace

std::unique_ptr<PointReader> makeLasReader(std::unique_ptr<ByteSource> source, const std::filesystem::path& path) {
  return std::make_unique<LasPointReader>(std::move(source), path);
}

} // namespace gnssray::lidar
