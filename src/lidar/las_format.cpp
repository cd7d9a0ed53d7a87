#include "lidar/las_format.hpp"

#include "core/le_bytes.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <system_error>

namespace gnssray::lidar {

void ByteSource::readExact(std::uint64_t offset, std::span<std::byte> out, const std::string& what) {
  const std::size_t got = readAt(offset, out);
  if (got != out.size()) {
    throw InputError(name(), 0,
                     "file ends at byte " + std::to_string(offset + got) + " inside " + what + " (expected " +
                         std::to_string(out.size()) + " bytes from byte " + std::to_string(offset) +
                         "; truncated file?)");
  }
}

FileByteSource::FileByteSource(const std::filesystem::path& path) : m_path(path), m_name(path.string()) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(m_name, 0, "is a directory, expected a point-cloud file");
  }
  m_in.open(path, std::ios::binary);
  if (!m_in) {
    throw InputError(m_name, 0, std::string("cannot open: ") + std::strerror(errno));
  }
  m_in.seekg(0, std::ios::end);
  const auto end = m_in.tellg();
  if (end < 0) {
    throw InputError(m_name, 0, "cannot determine the file size");
  }
  m_size = static_cast<std::uint64_t>(end);
}

std::size_t FileByteSource::readAt(std::uint64_t offset, std::span<std::byte> out) {
  if (offset >= m_size || out.empty()) {
    return 0;
  }
  const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), m_size - offset));
  m_in.clear();
  m_in.seekg(static_cast<std::streamoff>(offset));
  m_in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(want));
  const auto got = static_cast<std::size_t>(m_in.gcount());
  if (got != want && m_in.bad()) {
    throw InputError(m_name, 0, "read error at byte " + std::to_string(offset + got));
  }
  return got;
}

std::size_t MemoryByteSource::readAt(std::uint64_t offset, std::span<std::byte> out) {
  if (offset >= m_data.size()) {
    return 0;
  }
  const std::size_t n = std::min<std::size_t>(out.size(), m_data.size() - static_cast<std::size_t>(offset));
  if (n > 0) { // an empty span may have a null data(), which memcpy must not get
    std::memcpy(out.data(), m_data.data() + offset, n);
  }
  return n;
}

namespace {

template <typename T>
T load(const std::byte* p) {
  return loadLittle<T>(p);
}

std::string fixedString(const std::byte* p, std::size_t n) {
  std::string s(reinterpret_cast<const char*>(p), n);
  const auto nul = s.find('\0');
  if (nul != std::string::npos) {
    s.resize(nul);
  }
  return s;
}

// Payloads kept: projection records and the LASzip record. Everything else is skipped.
bool keepPayload(const std::string& userId, std::uint16_t recordId) {
  if (userId == "LASF_Projection") {
    return recordId == 2112 || recordId == 34735 || recordId == 34736 || recordId == 34737;
  }
  if (userId == kGnssrayVlrUserId) {
    return recordId == kEnuFrameVlrRecordId;
  }
  return userId == "laszip encoded" && recordId == 22204;
}

// A projection record longer than this is corrupt (a WKT is a few kB).
constexpr std::uint64_t kMaxKeptPayload = 16u << 20;

const char* axisName(int i) { return i == 0 ? "x" : (i == 1 ? "y" : "z"); }

} // namespace

const LasVlr* LasHeader::find(const std::string& userId, std::uint16_t recordId) const {
  for (const auto& v : vlrs) {
    if (v.userId == userId && v.recordId == recordId) {
      return &v;
    }
  }
  return nullptr;
}

namespace {

// The fixed fields of the public header (the first 227, 235 or 375 bytes, by version), checked
// against the version and the file size. `got` bytes of `raw` were read.
LasHeader readPublicHeader(const std::array<std::byte, 375>& raw, std::size_t got, std::uint64_t fileSize,
                           const std::string& file) {
  LasHeader h;
  if (got < 4 || std::memcmp(raw.data(), "LASF", 4) != 0) {
    throw InputError(
        file, 0,
        "not a LAS file: the signature is '" +
            escapeBytes(std::string_view(reinterpret_cast<const char*>(raw.data()), std::min<std::size_t>(got, 4))) +
            "', expected 'LASF'");
  }
  if (got < 227) {
    throw InputError(file, 0,
                     "LAS header truncated: the file has " + std::to_string(fileSize) +
                         " bytes, a LAS header needs at least 227");
  }
  h.versionMajor = static_cast<int>(raw[24]);
  h.versionMinor = static_cast<int>(raw[25]);
  if (h.versionMajor != 1 || h.versionMinor > 4) {
    throw InputError(file, 0,
                     "unsupported LAS version " + std::to_string(h.versionMajor) + "." +
                         std::to_string(h.versionMinor) + " (expected 1.0 to 1.4)");
  }
  h.headerSize = load<std::uint16_t>(&raw[94]);
  h.offsetToPointData = load<std::uint32_t>(&raw[96]);
  h.vlrCount = load<std::uint32_t>(&raw[100]);
  const auto formatByte = static_cast<unsigned>(raw[104]);
  h.pointFormat = static_cast<int>(formatByte & 0x3Fu);
  // LASzip marks compressed data with bit 7 (bit 6 in some early writers) of the format byte.
  h.compressed = (formatByte & 0xC0u) != 0;
  h.recordLength = load<std::uint16_t>(&raw[105]);
  const std::uint32_t legacyCount = load<std::uint32_t>(&raw[107]);
  for (int i = 0; i < 3; ++i) {
    h.scale[i] = load<double>(&raw[131 + 8 * i]);
    h.offset[i] = load<double>(&raw[155 + 8 * i]);
    h.maxXyz[i] = load<double>(&raw[179 + 16 * i]);
    h.minXyz[i] = load<double>(&raw[187 + 16 * i]);
  }
  const std::uint16_t minHeader = h.versionMinor >= 4 ? 375 : (h.versionMinor == 3 ? 235 : 227);
  if (h.headerSize < minHeader) {
    throw InputError(file, 0,
                     "LAS " + std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) + " header size " +
                         std::to_string(h.headerSize) + " is smaller than the " + std::to_string(minHeader) +
                         " bytes the version defines");
  }
  if (got < minHeader) {
    throw InputError(file, 0,
                     "LAS header truncated: the file has " + std::to_string(fileSize) + " bytes, the header needs " +
                         std::to_string(minHeader));
  }
  h.pointCount = legacyCount;
  if (h.versionMinor >= 4) {
    h.evlrStart = load<std::uint64_t>(&raw[235]);
    h.evlrCount = load<std::uint32_t>(&raw[243]);
    const std::uint64_t count64 = load<std::uint64_t>(&raw[247]);
    if (count64 != 0) {
      if (legacyCount != 0 && legacyCount != count64) {
        h.notes.push_back("the legacy point count (" + std::to_string(legacyCount) +
                          ") disagrees with the LAS 1.4 64-bit count (" + std::to_string(count64) +
                          "); the 64-bit count is used");
      }
      h.pointCount = count64;
    }
  }
  return h;
}

// The point format, record length, scales, offsets and the offset to the point data.
void checkHeaderFields(const LasHeader& h, std::uint64_t fileSize, const std::string& file) {
  if (h.pointFormat > 10) {
    throw InputError(file, 0,
                     "unsupported LAS point data format " + std::to_string(h.pointFormat) + " (expected 0 to 10)");
  }
  const int minRecord = kLasMinRecordLength[static_cast<std::size_t>(h.pointFormat)];
  if (h.recordLength < minRecord) {
    throw InputError(file, 0,
                     "point record length " + std::to_string(h.recordLength) + " is smaller than the " +
                         std::to_string(minRecord) + " bytes point data format " + std::to_string(h.pointFormat) +
                         " needs");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(h.scale[i]) || h.scale[i] == 0.0) {
      throw InputError(file, 0,
                       std::string("header scale factor for ") + axisName(i) + " is " + std::to_string(h.scale[i]) +
                           ", expected a finite non-zero number such as 0.01");
    }
    if (!std::isfinite(h.offset[i])) {
      throw InputError(file, 0, std::string("header offset for ") + axisName(i) + " is not a finite number");
    }
  }
  if (h.offsetToPointData < h.headerSize) {
    throw InputError(file, 0,
                     "offset to point data " + std::to_string(h.offsetToPointData) + " lies inside the " +
                         std::to_string(h.headerSize) + "-byte header");
  }
  if (h.offsetToPointData > fileSize) {
    throw InputError(file, 0,
                     "offset to point data " + std::to_string(h.offsetToPointData) + " is beyond the end of the " +
                         std::to_string(fileSize) + "-byte file (truncated file?)");
  }
}

// VLRs: 54-byte headers between the public header and the point data.
void readVlrs(ByteSource& source, LasHeader& h) {
  const std::string& file = source.name();
  const std::uint64_t vlrSpace = h.offsetToPointData - h.headerSize;
  if (static_cast<std::uint64_t>(h.vlrCount) * 54 > vlrSpace) {
    throw InputError(file, 0,
                     "the header declares " + std::to_string(h.vlrCount) + " VLRs, more than fit in the " +
                         std::to_string(vlrSpace) + " bytes before the point data");
  }
  std::uint64_t pos = h.headerSize;
  for (std::uint32_t i = 0; i < h.vlrCount; ++i) {
    std::array<std::byte, 54> vh{};
    const std::string where = "VLR " + std::to_string(i + 1) + " of " + std::to_string(h.vlrCount);
    if (pos + 54 > h.offsetToPointData) {
      throw InputError(file, 0, where + " starts at byte " + std::to_string(pos) + ", past the start of point data");
    }
    source.readExact(pos, vh, where + " header");
    LasVlr v;
    v.userId = fixedString(&vh[2], 16);
    v.recordId = load<std::uint16_t>(&vh[18]);
    const std::uint16_t length = load<std::uint16_t>(&vh[20]);
    pos += 54;
    if (pos + length > h.offsetToPointData) {
      throw InputError(file, 0,
                       where + " ('" + v.userId + "' record " + std::to_string(v.recordId) + ", " +
                           std::to_string(length) + " bytes) runs past the start of point data at byte " +
                           std::to_string(h.offsetToPointData));
    }
    if (keepPayload(v.userId, v.recordId)) {
      v.data.resize(length);
      source.readExact(pos, v.data, where + " payload");
    }
    pos += length;
    h.vlrs.push_back(std::move(v));
  }
}

// EVLRs (LAS 1.4): 60-byte headers with 64-bit lengths, after the point data. A header whose
// EVLRs cannot be in the file gets a note, and its EVLRs are ignored.
void readEvlrs(ByteSource& source, LasHeader& h, std::uint64_t fileSize) {
  const std::string& file = source.name();
  if (h.versionMinor < 4 || h.evlrCount == 0) {
    return;
  }
  if (h.evlrStart < h.offsetToPointData || h.evlrStart > fileSize) {
    h.notes.push_back("the header's start of the first EVLR (" + std::to_string(h.evlrStart) +
                      ") is outside the file; EVLRs ignored");
    return;
  }
  if (static_cast<std::uint64_t>(h.evlrCount) * 60 > fileSize - h.evlrStart) {
    h.notes.push_back("the header declares " + std::to_string(h.evlrCount) +
                      " EVLRs, more than fit in the file; EVLRs ignored");
    return;
  }
  std::uint64_t pos = h.evlrStart;
  for (std::uint32_t i = 0; i < h.evlrCount; ++i) {
    const std::string where = "EVLR " + std::to_string(i + 1) + " of " + std::to_string(h.evlrCount);
    std::array<std::byte, 60> vh{};
    source.readExact(pos, vh, where + " header");
    LasVlr v;
    v.extended = true;
    v.userId = fixedString(&vh[2], 16);
    v.recordId = load<std::uint16_t>(&vh[18]);
    const std::uint64_t length = load<std::uint64_t>(&vh[20]);
    pos += 60;
    if (length > fileSize - pos) {
      throw InputError(file, 0,
                       where + " ('" + v.userId + "' record " + std::to_string(v.recordId) + ", " +
                           std::to_string(length) + " bytes) runs past the end of the file");
    }
    if (keepPayload(v.userId, v.recordId)) {
      if (length > kMaxKeptPayload) {
        throw InputError(file, 0,
                         where + " is a projection record of " + std::to_string(length) + " bytes; expected at most " +
                             std::to_string(kMaxKeptPayload));
      }
      v.data.resize(static_cast<std::size_t>(length));
      source.readExact(pos, v.data, where + " payload");
    }
    pos += length;
    h.vlrs.push_back(std::move(v));
  }
}

// Uncompressed: every declared record must be in the file; the records end where the EVLRs
// start, if any.
void checkPointRoom(const LasHeader& h, std::uint64_t fileSize, const std::string& file) {
  if (h.compressed) {
    return;
  }
  std::uint64_t end = fileSize;
  if (h.versionMinor >= 4 && h.evlrCount > 0 && h.evlrStart >= h.offsetToPointData && h.evlrStart <= fileSize) {
    end = h.evlrStart;
  }
  const std::uint64_t room = (end - h.offsetToPointData) / h.recordLength;
  if (h.pointCount > room) {
    throw InputError(file, 0,
                     "the header's number of point records (" + std::to_string(h.pointCount) + ") of " +
                         std::to_string(h.recordLength) +
                         " bytes each is more than the file holds: " + std::to_string(room) +
                         " complete point records after byte " + std::to_string(h.offsetToPointData) +
                         " (truncated file, or a wrong point count or record length)");
  }
}

} // namespace

LasHeader parseLasHeader(ByteSource& source) {
  const std::string& file = source.name();
  const std::uint64_t fileSize = source.size();
  std::array<std::byte, 375> raw{};
  const std::size_t got = source.readAt(0, raw);
  LasHeader h = readPublicHeader(raw, got, fileSize, file);
  checkHeaderFields(h, fileSize, file);
  readVlrs(source, h);
  readEvlrs(source, h, fileSize);
  checkPointRoom(h, fileSize, file);
  return h;
}

namespace {

std::string wktPayload(const LasVlr& v) {
  std::string s(reinterpret_cast<const char*>(v.data.data()), v.data.size());
  const auto nul = s.find('\0');
  if (nul != std::string::npos) {
    s.resize(nul);
  }
  // Trim whitespace and the quotes some writers leave around an empty string ('' or "").
  const auto first = s.find_first_not_of(" \t\r\n'\"");
  if (first == std::string::npos) {
    return "";
  }
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

} // namespace

std::string crsFromGeoTiffKeys(std::span<const std::byte> directory, int& horizontalUnitCode, int& verticalUnitCode,
                               std::vector<std::string>& notes) {
  horizontalUnitCode = 0;
  verticalUnitCode = 0;
  const std::size_t shorts = directory.size() / 2;
  if (shorts < 4) {
    notes.push_back("the GeoTIFF key directory is too short; ignored");
    return "";
  }
  auto at = [&](std::size_t i) { return load<std::uint16_t>(directory.data() + 2 * i); };
  const std::size_t keyCount = at(3);
  if (4 + 4 * keyCount > shorts) {
    notes.push_back("the GeoTIFF key directory declares " + std::to_string(keyCount) + " keys but holds only " +
                    std::to_string((shorts - 4) / 4) + "; ignored");
    return "";
  }
  // Only keys stored directly in the directory (location 0) carry codes; that is where the
  // EPSG codes and unit codes live.
  std::map<int, int> keys;
  for (std::size_t k = 0; k < keyCount; ++k) {
    const std::size_t e = 4 + 4 * k;
    if (at(e + 1) == 0) {
      keys[at(e)] = at(e + 3);
    }
  }
  auto key = [&](int id) {
    const auto it = keys.find(id);
    return it == keys.end() ? 0 : it->second;
  };
  constexpr int kUserDefined = 32767;
  const int projected = key(3072);
  const int geographic = key(2048);
  const int vertical = key(4096);
  std::string horizontal;
  if (projected > 0 && projected < kUserDefined) {
    horizontal = "EPSG:" + std::to_string(projected);
    horizontalUnitCode = key(3076);
  } else if (projected == kUserDefined) {
    notes.push_back("GeoTIFF keys describe a user-defined projected CRS (ProjectedCSTypeGeoKey 32767) that gnssray "
                    "does not rebuild from its parameters; give the CRS explicitly");
    return "";
  } else if (geographic > 0 && geographic < kUserDefined) {
    horizontal = "EPSG:" + std::to_string(geographic);
  } else {
    if (geographic == kUserDefined) {
      notes.push_back("GeoTIFF keys describe a user-defined geographic CRS (GeographicTypeGeoKey 32767) that gnssray "
                      "does not rebuild; give the CRS explicitly");
    } else if (!keys.empty()) {
      notes.push_back("GeoTIFF keys name no projected (3072) or geographic (2048) EPSG code; no CRS taken from them");
    }
    return "";
  }
  verticalUnitCode = key(4099);
  if (vertical > 0 && vertical < kUserDefined) {
    return horizontal + "+" + std::to_string(vertical);
  }
  if (vertical == kUserDefined) {
    notes.push_back("GeoTIFF keys describe a user-defined vertical CRS (VerticalCSTypeGeoKey 32767); the vertical "
                    "datum is unknown");
  }
  return horizontal;
}

void crsFromHeader(const LasHeader& header, CloudInfo& info) {
  info.crsWkt.clear();
  info.crsSource.clear();
  info.horizontalUnitCode = 0;
  info.verticalUnitCode = 0;
  bool emptyWkt = false;
  for (const auto& v : header.vlrs) {
    if (v.userId == "LASF_Projection" && v.recordId == 2112) {
      std::string wkt = wktPayload(v);
      if (wkt.empty()) {
        emptyWkt = true;
        continue;
      }
      info.crsWkt = std::move(wkt);
      info.crsSource = v.extended ? "WKT EVLR" : "WKT VLR";
      return;
    }
  }
  if (emptyWkt) {
    info.notes.push_back("the OGC WKT VLR is an empty string: it declares no CRS");
  }
  if (const LasVlr* keys = header.find("LASF_Projection", 34735)) {
    int horizontalUnit = 0, verticalUnit = 0;
    std::string def = crsFromGeoTiffKeys(keys->data, horizontalUnit, verticalUnit, info.notes);
    if (!def.empty()) {
      // The keys' unit codes belong to the CRS they define: kept only when it is the file's CRS.
      info.crsWkt = std::move(def);
      info.crsSource = "GeoTIFF keys";
      info.horizontalUnitCode = horizontalUnit;
      info.verticalUnitCode = verticalUnit;
      return;
    }
  }
  if (const LasVlr* enu = header.find(kGnssrayVlrUserId, kEnuFrameVlrRecordId)) {
    std::string text = wktPayload(*enu);
    if (text.rfind("enu:", 0) == 0) {
      info.crsWkt = std::move(text);
      info.crsSource = "gnssray ENU VLR";
    } else {
      info.notes.push_back("the gnssray ENU-frame VLR does not hold enu:LAT,LON,H; ignored");
    }
  }
}

void decodeLasRecords(const std::byte* records, std::size_t count, const LasRecordLayout& layout, LidarPoint* out) {
  const std::size_t step = layout.recordLength;
  const double sx = layout.scale[0], sy = layout.scale[1], sz = layout.scale[2];
  const double ox = layout.offset[0], oy = layout.offset[1], oz = layout.offset[2];
  const bool extended = layout.pointFormat >= 6;
  for (std::size_t i = 0; i < count; ++i) {
    const std::byte* r = records + i * step;
    LidarPoint& p = out[i];
    p.x = static_cast<double>(load<std::int32_t>(r)) * sx + ox;
    p.y = static_cast<double>(load<std::int32_t>(r + 4)) * sy + oy;
    p.z = static_cast<double>(load<std::int32_t>(r + 8)) * sz + oz;
    p.intensity = load<std::uint16_t>(r + 12);
    const auto returns = static_cast<std::uint8_t>(r[14]);
    if (extended) {
      // Formats 6-10: 4-bit return number and number of returns, 8-bit class in byte 16.
      p.returnNumber = returns & 0x0Fu;
      p.numberOfReturns = static_cast<std::uint8_t>(returns >> 4);
      p.classification = static_cast<std::uint8_t>(r[16]);
    } else {
      // Formats 0-5: 3-bit fields, then the class in the low 5 bits of byte 15 (the high 3 are
      // the synthetic, key-point and withheld flags).
      p.returnNumber = returns & 0x07u;
      p.numberOfReturns = static_cast<std::uint8_t>((returns >> 3) & 0x07u);
      p.classification = static_cast<std::uint8_t>(r[15]) & 0x1Fu;
    }
  }
}

} // namespace gnssray::lidar
