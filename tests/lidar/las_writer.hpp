#pragma once
// A small LAS writer for the tests only (the library reads LAS, it does not write it): builds
// LAS 1.0-1.4 files of any point format 0-10, with extra bytes, VLRs and EVLRs, from the field
// layout of the ASPRS LAS 1.4 R15 specification, independently of the reader's code.

#include <gnssray/lidar/point_cloud.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace gnssray::test {

struct TestPoint {
  std::int32_t X = 0, Y = 0, Z = 0; ///< raw integers (scale and offset applied by readers)
  std::uint16_t intensity = 0;
  std::uint8_t returnNumber = 1;
  std::uint8_t numberOfReturns = 1;
  std::uint8_t classification = 1;
  bool synthetic = false, keyPoint = false, withheld = false; ///< legacy class flags
};

struct TestVlr {
  std::string userId;
  std::uint16_t recordId = 0;
  std::string payload;
  bool extended = false; ///< an EVLR after the point data (LAS 1.4)
};

struct LasSpec {
  int versionMinor = 2;
  int pointFormat = 3;
  int extraBytes = 0;
  std::array<double, 3> scale = {0.01, 0.01, 0.01};
  std::array<double, 3> offset = {0.0, 0.0, 0.0};
  std::vector<TestVlr> vlrs;
  /// Overrides written as-is when set (to make bad files).
  int recordLengthOverride = -1;
  std::int64_t legacyCountOverride = -1;
  std::int64_t count64Override = -1;
  bool compressedBit = false;
  std::string signature = "LASF";
};

inline constexpr int kMinRecord[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

class ByteWriter {
public:
  std::vector<char> bytes;
  template <typename T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T)); // test host is little-endian (x86-64), as LAS is
    bytes.insert(bytes.end(), b, b + sizeof(T));
  }
  void putString(const std::string& s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      bytes.push_back(i < s.size() ? s[i] : '\0');
    }
  }
  void zeros(std::size_t n) { bytes.insert(bytes.end(), n, '\0'); }
  template <typename T>
  void patch(std::size_t at, T v) {
    std::memcpy(bytes.data() + at, &v, sizeof(T));
  }
};

inline std::vector<char> buildLas(const LasSpec& spec, const std::vector<TestPoint>& points) {
  const int minor = spec.versionMinor;
  const std::uint16_t headerSize = minor >= 4 ? 375 : (minor == 3 ? 235 : 227);
  const int recordLength =
      spec.recordLengthOverride >= 0 ? spec.recordLengthOverride : kMinRecord[spec.pointFormat] + spec.extraBytes;
  std::uint32_t vlrBytes = 0, vlrCount = 0, evlrCount = 0;
  for (const auto& v : spec.vlrs) {
    if (v.extended) {
      ++evlrCount;
    } else {
      ++vlrCount;
      vlrBytes += 54 + static_cast<std::uint32_t>(v.payload.size());
    }
  }
  ByteWriter w;
  w.putString(spec.signature, 4);
  w.put<std::uint16_t>(0);                   // file source id
  w.put<std::uint16_t>(minor >= 4 ? 16 : 0); // global encoding: WKT bit for 1.4
  w.zeros(16);                               // GUID
  w.put<std::uint8_t>(1);
  w.put<std::uint8_t>(static_cast<std::uint8_t>(minor));
  w.putString("gnssray test", 32);
  w.putString("las_writer.hpp", 32);
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(2024);
  w.put<std::uint16_t>(headerSize);
  w.put<std::uint32_t>(headerSize + vlrBytes);
  w.put<std::uint32_t>(vlrCount);
  w.put<std::uint8_t>(static_cast<std::uint8_t>(spec.pointFormat | (spec.compressedBit ? 0x80 : 0)));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(recordLength));
  const std::uint64_t n = points.size();
  const std::uint32_t legacy = spec.legacyCountOverride >= 0
                                   ? static_cast<std::uint32_t>(spec.legacyCountOverride)
                                   : (spec.pointFormat >= 6 && minor >= 4 ? 0u : static_cast<std::uint32_t>(n));
  w.put<std::uint32_t>(legacy);
  w.zeros(20); // legacy points by return
  for (double s : spec.scale)
    w.put<double>(s);
  for (double o : spec.offset)
    w.put<double>(o);
  // Bounds: max x, min x, max y, min y, max z, min z.
  std::array<double, 3> lo = {0, 0, 0}, hi = {0, 0, 0};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t raw[3] = {points[i].X, points[i].Y, points[i].Z};
    for (int a = 0; a < 3; ++a) {
      const double v = raw[a] * spec.scale[a] + spec.offset[a];
      lo[a] = i == 0 ? v : std::min(lo[a], v);
      hi[a] = i == 0 ? v : std::max(hi[a], v);
    }
  }
  for (int a = 0; a < 3; ++a) {
    w.put<double>(hi[a]);
    w.put<double>(lo[a]);
  }
  if (minor >= 3) {
    w.put<std::uint64_t>(0); // start of waveform data
  }
  std::size_t evlrStartAt = 0;
  if (minor >= 4) {
    evlrStartAt = w.bytes.size();
    w.put<std::uint64_t>(0); // patched below
    w.put<std::uint32_t>(evlrCount);
    w.put<std::uint64_t>(spec.count64Override >= 0 ? static_cast<std::uint64_t>(spec.count64Override) : n);
    w.zeros(15 * 8);
  }
  for (const auto& v : spec.vlrs) {
    if (v.extended) continue;
    w.put<std::uint16_t>(0);
    w.putString(v.userId, 16);
    w.put<std::uint16_t>(v.recordId);
    w.put<std::uint16_t>(static_cast<std::uint16_t>(v.payload.size()));
    w.putString("test vlr", 32);
    w.bytes.insert(w.bytes.end(), v.payload.begin(), v.payload.end());
  }
  for (const auto& p : points) {
    const std::size_t start = w.bytes.size();
    w.put<std::int32_t>(p.X);
    w.put<std::int32_t>(p.Y);
    w.put<std::int32_t>(p.Z);
    w.put<std::uint16_t>(p.intensity);
    if (spec.pointFormat >= 6) {
      w.put<std::uint8_t>(static_cast<std::uint8_t>((p.returnNumber & 0x0F) | (p.numberOfReturns << 4)));
      w.put<std::uint8_t>(
          0x5A); // classification flags, scanner channel, scan direction, edge: noise the reader must ignore
      w.put<std::uint8_t>(p.classification);
      w.put<std::uint8_t>(7);    // user data
      w.put<std::int16_t>(-123); // scan angle
      w.put<std::uint16_t>(42);  // point source id
      w.put<double>(123456.75);  // GPS time
    } else {
      w.put<std::uint8_t>(static_cast<std::uint8_t>((p.returnNumber & 7) | ((p.numberOfReturns & 7) << 3) | 0x40));
      w.put<std::uint8_t>(static_cast<std::uint8_t>((p.classification & 0x1F) | (p.synthetic ? 0x20 : 0) |
                                                    (p.keyPoint ? 0x40 : 0) | (p.withheld ? 0x80 : 0)));
      w.put<std::int8_t>(-12);  // scan angle rank
      w.put<std::uint8_t>(3);   // user data
      w.put<std::uint16_t>(17); // point source id
    }
    // Rest of the record (GPS time, RGB, NIR, wave packets, extra bytes): a recognisable pattern.
    while (w.bytes.size() - start < static_cast<std::size_t>(recordLength)) {
      w.bytes.push_back(static_cast<char>(0xA5));
    }
    w.bytes.resize(start + static_cast<std::size_t>(recordLength));
  }
  if (minor >= 4 && evlrCount > 0) {
    w.patch<std::uint64_t>(evlrStartAt, w.bytes.size());
    for (const auto& v : spec.vlrs) {
      if (!v.extended) continue;
      w.put<std::uint16_t>(0);
      w.putString(v.userId, 16);
      w.put<std::uint16_t>(v.recordId);
      w.put<std::uint64_t>(v.payload.size());
      w.putString("test evlr", 32);
      w.bytes.insert(w.bytes.end(), v.payload.begin(), v.payload.end());
    }
  }
  return w.bytes;
}

inline void writeBytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// GeoTIFF GeoKeyDirectory payload from (key, value) pairs stored in the directory itself.
inline std::string geoKeys(const std::vector<std::pair<int, int>>& keys) {
  ByteWriter w;
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(1);
  w.put<std::uint16_t>(0);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(keys.size()));
  for (const auto& [id, value] : keys) {
    w.put<std::uint16_t>(static_cast<std::uint16_t>(id));
    w.put<std::uint16_t>(0);
    w.put<std::uint16_t>(1);
    w.put<std::uint16_t>(static_cast<std::uint16_t>(value));
  }
  return std::string(w.bytes.begin(), w.bytes.end());
}

} // namespace gnssray::test
