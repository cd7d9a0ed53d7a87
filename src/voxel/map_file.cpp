// The .gvx map file: a fixed 128-byte header, a table of sections, and 64-byte aligned
// sections each with its own CRC32. Layout byte by byte in docs/map-format.md. Layers are
// stored as the in-memory brick and count arrays, so loading is one read per section.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/voxel/voxel_map.hpp"
#include "voxel/map_file_fuzzing.hpp"

#include "core/le_bytes.hpp"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <type_traits>
#include <utility>

namespace gnssray {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the .gvx format stores little-endian arrays written straight from memory");
static_assert(sizeof(VoxelBrick) == 80 && std::is_trivially_copyable_v<VoxelBrick> &&
                  std::is_standard_layout_v<VoxelBrick>,
              "the .gvx brick record is the in-memory VoxelBrick");

constexpr std::array<unsigned char, 8> kMagic{0x89, 'G', 'V', 'X', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::size_t kHeaderSize = 128;
constexpr std::size_t kEntrySize = 32;
constexpr std::size_t kAlign = 64;
constexpr std::size_t kTerrainHeaderSize = 64;

constexpr std::uint32_t tag(const char (&s)[5]) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(s[0])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[1])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[3])) << 24;
}
constexpr std::uint32_t kMeta = tag("META");
constexpr std::uint32_t kLayerTable = tag("LAYR");
constexpr std::uint32_t kTerrainDense = tag("TERR"); // format 1: every cell of the extent
constexpr std::uint32_t kTerrain = tag("TERS");      // sparse: the measured cells only
constexpr std::size_t kSparseCellBytes = 16;         // column u32, row u32, height f64
// Version 1: two fixed layers, building then foliage.
constexpr std::array<std::uint32_t, 2> kV1Bricks{tag("BLDB"), tag("FOLB")};
constexpr std::array<std::uint32_t, 2> kV1Counts{tag("BLDC"), tag("FOLC")};

// Version 2 data sections are numbered: "LB07" = bricks of layer 7, "LC07" its counts, "CH12" =
// channel 12 of the map (channels numbered across layers in table order).
constexpr std::uint32_t numberedTag(char a, char b, std::size_t n) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8 |
         static_cast<std::uint32_t>('0' + (n / 10) % 10) << 16 | static_cast<std::uint32_t>('0' + n % 10) << 24;
}
constexpr std::size_t kMaxChannels = 100;

std::string tagName(std::uint32_t t) {
  std::string s(4, ' ');
  for (int n = 0; n < 4; ++n) {
    const char c = static_cast<char>((t >> (8 * n)) & 0xff);
    s[static_cast<std::size_t>(n)] = (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return s;
}

std::uint32_t crc(const void* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), static_cast<const Bytef*>(data), size));
}

std::atomic<bool> g_checksumsVerified{true};

// Whether a stored CRC matches; any value does while the fuzz target has switched checks off
// (map_file_fuzzing.hpp).
bool crcMatches(std::uint32_t computed, std::uint32_t stored) {
  return computed == stored || !g_checksumsVerified.load(std::memory_order_relaxed);
}

template <typename T>
void put(std::string& out, T value) {
  appendLittle(out, value);
}

template <typename T>
T get(const unsigned char* p) {
  return loadLittle<T>(p);
}

void putString(std::string& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}

std::size_t padded(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

// A section to write: either owned bytes or a view of a map array.
struct OutSection {
  std::uint32_t tag;
  std::string owned;
  const void* data = nullptr;
  std::size_t size = 0;
};

std::string encodeMeta(const MapProvenance& p) {
  std::vector<std::pair<std::string, std::string>> kv{{"gnssray_version", p.gnssrayVersion},
                                                      {"created_utc", p.createdUtc},
                                                      {"class_map", p.classMap},
                                                      {"source_crs", p.sourceCrs}};
  for (const auto& s : p.sources) {
    kv.emplace_back("source.path", s.path);
    kv.emplace_back("source.format", s.format);
    kv.emplace_back("source.role", s.role);
    kv.emplace_back("source.points", std::to_string(s.pointsRead));
    kv.emplace_back("source.crs", s.crsDescription);
  }
  std::string out;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(kv.size()));
  for (const auto& [k, v] : kv) {
    putString(out, k);
    putString(out, v);
  }
  return out;
}

std::string encodeTerrainHeader(const TerrainModel& t) {
  std::string out;
  const Geodetic& o = t.frame().originGeodetic();
  put<double>(out, o.latDeg);
  put<double>(out, o.lonDeg);
  put<double>(out, o.heightM);
  put<double>(out, t.cellSizeM());
  put<std::int32_t>(out, t.firstCellEast());
  put<std::int32_t>(out, t.firstCellNorth());
  put<std::uint32_t>(out, t.columns());
  put<std::uint32_t>(out, t.rows());
  put<std::uint64_t>(out, t.measuredCount());
  out.resize(kTerrainHeaderSize, '\0');
  const auto cells = t.measuredCells();
  for (const auto& c : cells) {
    put<std::uint32_t>(out, c.column);
  }
  for (const auto& c : cells) {
    put<std::uint32_t>(out, c.row);
  }
  for (const auto& c : cells) {
    put<double>(out, c.heightM);
  }
  return out;
}

// Reads sections of one file with bounds checks; every failure names the file.
class Reader {
public:
  explicit Reader(const std::filesystem::path& path) : m_path(path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      fail("is a directory, expected a .gvx map file");
    }
    m_file.reset(std::fopen(path.string().c_str(), "rb"));
    if (!m_file) {
      fail(std::string("cannot open: ") + std::strerror(errno));
    }
    m_size = std::filesystem::file_size(path, ec);
    if (ec) {
      fail("cannot read its size: " + ec.message());
    }
  }

  [[noreturn]] void fail(const std::string& what) const { throw InputError(m_path.string(), 0, what); }
  std::uint64_t size() const { return m_size; }

  void read(std::uint64_t offset, void* out, std::size_t bytes, const std::string& what) {
    if (offset > m_size || bytes > m_size - offset) {
      fail("truncated: " + what + " needs bytes " + std::to_string(offset) + "-" + std::to_string(offset + bytes) +
           " but the file has " + std::to_string(m_size));
    }
    if (bytes == 0) {
      return;
    }
    if (std::fseek(m_file.get(), static_cast<long>(offset), SEEK_SET) != 0 ||
        std::fread(out, 1, bytes, m_file.get()) != bytes) {
      fail("read error in " + what + (std::ferror(m_file.get()) ? std::string(": ") + std::strerror(errno) : ""));
    }
  }

private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::filesystem::path m_path;
  std::unique_ptr<std::FILE, Closer> m_file;
  std::uint64_t m_size = 0;
};

struct Entry {
  std::uint32_t tag = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};

// Cursor over a section of records (META, LAYR).
class MetaParser {
public:
  MetaParser(const std::vector<unsigned char>& data, Reader& r, std::string section = "META")
      : m_data(data), m_reader(r), m_section(std::move(section)) {}
  template <typename T>
  T value() {
    need(sizeof(T));
    const auto v = get<T>(m_data.data() + m_pos);
    m_pos += sizeof(T);
    return v;
  }
  std::uint32_t u32() { return value<std::uint32_t>(); }
  std::string str() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(m_data.data() + m_pos), n);
    m_pos += n;
    return s;
  }
  bool atEnd() const { return m_pos == m_data.size(); }

private:
  void need(std::size_t n) {
    if (n > m_data.size() - m_pos) {
      m_reader.fail("section " + m_section + ": record at byte " + std::to_string(m_pos) +
                    " runs past the section end");
    }
  }
  const std::vector<unsigned char>& m_data;
  Reader& m_reader;
  std::string m_section;
  std::size_t m_pos = 0;
};

MapProvenance decodeMeta(const std::vector<unsigned char>& data, Reader& r) {
  MetaParser p(data, r);
  MapProvenance out;
  const std::uint32_t n = p.u32();
  for (std::uint32_t e = 0; e < n; ++e) {
    const std::string key = p.str();
    std::string value = p.str();
    if (key == "gnssray_version") {
      out.gnssrayVersion = std::move(value);
    } else if (key == "created_utc") {
      out.createdUtc = std::move(value);
    } else if (key == "class_map") {
      out.classMap = std::move(value);
    } else if (key == "source_crs") {
      out.sourceCrs = std::move(value);
    } else if (key == "source.path") {
      out.sources.push_back({});
      out.sources.back().path = std::move(value);
    } else if (key.rfind("source.", 0) == 0) {
      if (out.sources.empty()) {
        r.fail("section META: '" + key + "' before any 'source.path'");
      }
      auto& s = out.sources.back();
      if (key == "source.format") {
        s.format = std::move(value);
      } else if (key == "source.role") {
        s.role = std::move(value);
      } else if (key == "source.crs") {
        s.crsDescription = std::move(value);
      } else if (key == "source.points") {
        char* end = nullptr;
        s.pointsRead = std::strtoull(value.c_str(), &end, 10);
      }
    }
    // Other keys are from a later minor revision: skipped, so older readers still load the map.
  }
  if (!p.atEnd()) {
    r.fail("section META: " + std::to_string(n) + " records do not fill the section");
  }
  return out;
}

// LAYR: u32 layer count, then per layer: name, u8 role, u8 x 3 reserved, u32 channel count, and
// per channel: name, u8 type, u8 components, u16 reserved, description. Data sections are
// numbered (numberedTag), so the table holds no offsets.
std::string encodeLayerTable(const std::vector<MapLayer>& layers) {
  std::string out;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(layers.size()));
  for (const auto& l : layers) {
    putString(out, l.name);
    put<std::uint8_t>(out, static_cast<std::uint8_t>(l.role));
    out.append(3, '\0');
    put<std::uint32_t>(out, static_cast<std::uint32_t>(l.channels.size()));
    for (const auto& c : l.channels) {
      putString(out, c.name);
      put<std::uint8_t>(out, static_cast<std::uint8_t>(c.type));
      put<std::uint8_t>(out, c.components);
      put<std::uint16_t>(out, 0);
      putString(out, c.description);
    }
  }
  return out;
}

// The section table of a file, read and checked.
class SectionTable {
public:
  SectionTable(Reader& r, const std::vector<unsigned char>& table) : m_reader(r) {
    for (std::size_t n = 0; n < table.size() / kEntrySize; ++n) {
      const unsigned char* p = table.data() + n * kEntrySize;
      Entry e{get<std::uint32_t>(p), get<std::uint64_t>(p + 8), get<std::uint64_t>(p + 16), get<std::uint32_t>(p + 24)};
      if (e.offset % kAlign != 0 || e.offset > r.size() || e.size > r.size() - e.offset) {
        r.fail("section " + tagName(e.tag) + ": bytes " + std::to_string(e.offset) + "+" + std::to_string(e.size) +
               " lie outside the file or are misaligned");
      }
      if (!m_entries.emplace(e.tag, e).second) {
        r.fail("section " + tagName(e.tag) + " appears twice");
      }
    }
  }

  bool has(std::uint32_t t) const { return m_entries.count(t) != 0; }

  const Entry& section(std::uint32_t t) const {
    const auto it = m_entries.find(t);
    if (it == m_entries.end()) {
      m_reader.fail("required section " + tagName(t) + " is missing");
    }
    return it->second;
  }

  // Reads a section straight into an array of T, checking its size and checksum.
  template <typename T>
  void readArray(std::uint32_t t, std::vector<T>& out) const {
    const Entry& e = section(t);
    if (e.size % sizeof(T) != 0) {
      m_reader.fail("section " + tagName(e.tag) + ": " + std::to_string(e.size) + " bytes is not a whole number of " +
                    std::to_string(sizeof(T)) + "-byte records");
    }
    out.resize(e.size / sizeof(T));
    m_reader.read(e.offset, out.data(), e.size, "section " + tagName(e.tag));
    if (!crcMatches(crc(out.data(), e.size), e.crc)) {
      m_reader.fail("section " + tagName(e.tag) + " checksum mismatch (corrupted file)");
    }
  }

  Reader& reader() const { return m_reader; }

private:
  Reader& m_reader;
  std::map<std::uint32_t, Entry> m_entries;
};

struct Header {
  std::uint32_t version = 0;
  std::vector<unsigned char> table; ///< the raw section table
};

// Reads and checks the fixed header and the section table; fills the map's grid frame.
Header readHeader(Reader& r, GridFrame& frame) {
  std::array<unsigned char, kHeaderSize> h{};
  if (r.size() < kMagic.size()) {
    r.fail("not a gnssray map (.gvx): only " + std::to_string(r.size()) + " bytes");
  }
  r.read(0, h.data(), kMagic.size(), "magic");
  if (std::memcmp(h.data(), kMagic.data(), kMagic.size()) != 0) {
    r.fail("not a gnssray map (.gvx): wrong magic bytes at the start of the file");
  }
  r.read(0, h.data(), kHeaderSize, "header");
  const auto version = get<std::uint32_t>(h.data() + 8);
  if (version == 0 || version > kMapFormatVersion) {
    r.fail("map format version " + std::to_string(version) + ", this gnssray reads versions 1 to " +
           std::to_string(kMapFormatVersion) + (version > kMapFormatVersion ? " (written by a newer gnssray?)" : ""));
  }
  if (!crcMatches(crc(h.data(), kHeaderSize - 4), get<std::uint32_t>(h.data() + kHeaderSize - 4))) {
    r.fail("header checksum mismatch (corrupted file)");
  }
  if (get<std::uint32_t>(h.data() + 12) != kHeaderSize) {
    r.fail("header size " + std::to_string(get<std::uint32_t>(h.data() + 12)) + ", expected 128");
  }
  const auto fileSize = get<std::uint64_t>(h.data() + 16);
  if (fileSize != r.size()) {
    r.fail((r.size() < fileSize ? "truncated: " : "trailing bytes: ") + std::string("the header says ") +
           std::to_string(fileSize) + " bytes, the file has " + std::to_string(r.size()));
  }
  const auto count = get<std::uint32_t>(h.data() + 24);
  if (count > 1024) {
    r.fail("section count " + std::to_string(count) + " is implausible (corrupted header)");
  }
  std::vector<unsigned char> table(count * kEntrySize);
  r.read(kHeaderSize, table.data(), table.size(), "section table");
  if (!crcMatches(crc(table.data(), table.size()), get<std::uint32_t>(h.data() + 28))) {
    r.fail("section table checksum mismatch (corrupted file)");
  }
  frame.anchorEcef = {get<double>(h.data() + 32), get<double>(h.data() + 40), get<double>(h.data() + 48)};
  frame.voxelSizeM = get<double>(h.data() + 56);
  if (!frame.anchorEcef.allFinite() || !(frame.voxelSizeM > 0.0) || !std::isfinite(frame.voxelSizeM)) {
    r.fail("header: anchor or voxel size is not a finite positive value");
  }
  return {version, std::move(table)};
}

// One layer's bricks and counts, validated.
VoxelLayer readLayer(const SectionTable& s, std::uint32_t bricksTag, std::uint32_t countsTag, const std::string& name) {
  Reader& r = s.reader();
  std::vector<VoxelBrick> bricks;
  std::vector<std::uint16_t> counts;
  s.readArray(bricksTag, bricks);
  s.readArray(countsTag, counts);
  // Brick coordinates beyond the index range would overflow when turned into voxel indices.
  constexpr std::int32_t kMaxBrick = (kMaxVoxelIndex >> kBrickShift) + 1;
  for (std::size_t n = 0; n < bricks.size(); ++n) {
    const auto& b = bricks[n];
    if (std::max({std::abs(std::int64_t{b.bx}), std::abs(std::int64_t{b.by}), std::abs(std::int64_t{b.bz})}) >
        kMaxBrick) {
      r.fail("section " + tagName(bricksTag) + ": brick " + std::to_string(n) + " at (" + std::to_string(b.bx) + ", " +
             std::to_string(b.by) + ", " + std::to_string(b.bz) + ") is beyond the index range");
    }
  }
  VoxelLayer layer;
  try {
    layer = VoxelLayer(std::move(bricks), std::move(counts));
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    r.fail("sections " + tagName(bricksTag) + "/" + tagName(countsTag) + ": " + e.what());
  }
  const IndexBox& b = layer.bounds();
  if (!b.empty() && (std::max({-b.min.i, -b.min.j, -b.min.k, b.max.i, b.max.j, b.max.k}) > kMaxVoxelIndex)) {
    r.fail("layer " + name + ": voxel index beyond +/-" + std::to_string(kMaxVoxelIndex));
  }
  return layer;
}

std::vector<MapLayer> readLayersV1(const SectionTable& s) {
  std::vector<MapLayer> layers = VoxelMap::standardLayers();
  for (std::size_t l = 0; l < layers.size(); ++l) {
    layers[l].voxels = readLayer(s, kV1Bricks[l], kV1Counts[l], layers[l].name);
  }
  return layers;
}

std::vector<MapLayer> readLayersV2(const SectionTable& s) {
  Reader& r = s.reader();
  std::vector<unsigned char> table;
  s.readArray(kLayerTable, table);
  MetaParser p(table, r, "LAYR");
  const std::uint32_t n = p.u32();
  if (n > kMaxLayers) {
    r.fail("section LAYR: " + std::to_string(n) + " layers, this gnssray reads at most " + std::to_string(kMaxLayers));
  }
  std::vector<MapLayer> layers(n);
  std::size_t channel = 0;
  for (std::size_t l = 0; l < n; ++l) {
    MapLayer& layer = layers[l];
    layer.name = p.str();
    const auto role = p.value<std::uint8_t>();
    if (role >= kLayerRoleCount) {
      r.fail("section LAYR: layer '" + layer.name + "' has role " + std::to_string(role) +
             ", expected 0 (building) or 1 (foliage)");
    }
    layer.role = static_cast<Layer>(role);
    p.value<std::uint8_t>();
    p.value<std::uint16_t>();
    const std::uint32_t channels = p.u32();
    if (channel + channels > kMaxChannels) {
      r.fail("section LAYR: more than " + std::to_string(kMaxChannels) + " channels");
    }
    layer.voxels = readLayer(s, numberedTag('L', 'B', l), numberedTag('L', 'C', l), "'" + layer.name + "'");
    for (std::uint32_t c = 0; c < channels; ++c) {
      VoxelChannel ch;
      ch.name = p.str();
      ch.type = static_cast<ChannelType>(p.value<std::uint8_t>());
      ch.components = p.value<std::uint8_t>();
      p.value<std::uint16_t>();
      ch.description = p.str();
      s.readArray(numberedTag('C', 'H', channel++), ch.data);
      layer.channels.push_back(std::move(ch));
    }
  }
  if (!p.atEnd()) {
    r.fail("section LAYR: " + std::to_string(n) + " layers do not fill the section");
  }
  return layers;
}

// The terrain section, sparse (TERS) or the dense TERR of format 1.
TerrainModel readTerrain(const SectionTable& s) {
  Reader& r = s.reader();
  const bool sparse = s.has(kTerrain);
  const Entry& e = s.section(sparse || !s.has(kTerrainDense) ? kTerrain : kTerrainDense);
  const std::string name = "section " + tagName(e.tag);
  std::vector<unsigned char> terr;
  s.readArray(e.tag, terr);
  if (terr.size() < kTerrainHeaderSize) {
    r.fail(name + ": " + std::to_string(terr.size()) + " bytes, shorter than its 64-byte header");
  }
  const unsigned char* t = terr.data();
  const Geodetic origin{get<double>(t), get<double>(t + 8), get<double>(t + 16)};
  const double cell = get<double>(t + 24);
  const auto firstE = get<std::int32_t>(t + 32);
  const auto firstN = get<std::int32_t>(t + 36);
  const auto cols = get<std::uint32_t>(t + 40);
  const auto rows = get<std::uint32_t>(t + 44);
  const std::uint64_t cells = sparse ? get<std::uint64_t>(t + 48) : std::uint64_t{cols} * rows;
  const std::uint64_t bytesPerCell = sparse ? kSparseCellBytes : 5;
  if (cells > (terr.size() - kTerrainHeaderSize) / bytesPerCell ||
      terr.size() != kTerrainHeaderSize + cells * bytesPerCell) {
    r.fail(name + ": " + std::to_string(terr.size()) + " bytes, expected " + std::to_string(kTerrainHeaderSize) +
           " + " + std::to_string(bytesPerCell) + " per cell for " + std::to_string(cells) + " cells");
  }
  if (cells == 0) {
    return {};
  }
  const unsigned char* body = t + kTerrainHeaderSize;
  try {
    if (!sparse) {
      std::vector<float> heights(cells);
      std::vector<std::uint8_t> flags(cells);
      std::memcpy(heights.data(), body, cells * sizeof(float));
      std::memcpy(flags.data(), body + cells * sizeof(float), cells);
      return TerrainModel(origin, cell, firstE, firstN, cols, rows, heights, flags);
    }
    std::vector<TerrainCell> measured(cells);
    for (std::size_t n = 0; n < cells; ++n) {
      measured[n] = {get<std::uint32_t>(body + 4 * n), get<std::uint32_t>(body + 4 * (cells + n)),
                     get<double>(body + 8 * (cells + n))};
    }
    return TerrainModel(origin, cell, firstE, firstN, cols, rows, std::move(measured));
  } catch (const Error& ex) {
    r.fail(name + ": " + ex.what());
  }
}

} // namespace

void saveMap(const VoxelMap& map, const std::filesystem::path& path) {
  if (!(map.frame.voxelSizeM > 0.0) || !map.frame.anchorEcef.allFinite()) {
    throw Error(path.string() + ": cannot save a map without a positive voxel size and a finite anchor");
  }
  try {
    map.validate();
  } catch (const Error& e) {
    throw Error(path.string() + ": cannot save the map: " + e.what());
  }
  std::vector<OutSection> sections;
  sections.push_back({kMeta, encodeMeta(map.provenance)});
  sections.push_back({kLayerTable, encodeLayerTable(map.layers)});
  std::size_t channel = 0;
  for (std::size_t l = 0; l < map.layers.size(); ++l) {
    const VoxelLayer& layer = map.layers[l].voxels;
    sections.push_back({numberedTag('L', 'B', l), {}, layer.bricks().data(), layer.bricks().size_bytes()});
    sections.push_back({numberedTag('L', 'C', l), {}, layer.counts().data(), layer.counts().size_bytes()});
    for (const auto& c : map.layers[l].channels) {
      sections.push_back({numberedTag('C', 'H', channel++), {}, c.data.data(), c.data.size()});
    }
  }
  sections.push_back({kTerrain, encodeTerrainHeader(map.terrain)});
  for (auto& s : sections) {
    if (!s.data) {
      s.data = s.owned.data();
      s.size = s.owned.size();
    }
  }

  std::string table;
  std::uint64_t offset = padded(kHeaderSize + sections.size() * kEntrySize);
  for (const auto& s : sections) {
    put<std::uint32_t>(table, s.tag);
    put<std::uint32_t>(table, 0);
    put<std::uint64_t>(table, offset);
    put<std::uint64_t>(table, s.size);
    put<std::uint32_t>(table, crc(s.data, s.size));
    put<std::uint32_t>(table, 0);
    offset += padded(s.size);
  }
  const std::uint64_t fileSize = offset;

  std::string header(reinterpret_cast<const char*>(kMagic.data()), kMagic.size());
  put<std::uint32_t>(header, kMapFormatVersion);
  put<std::uint32_t>(header, kHeaderSize);
  put<std::uint64_t>(header, fileSize);
  put<std::uint32_t>(header, static_cast<std::uint32_t>(sections.size()));
  put<std::uint32_t>(header, crc(table.data(), table.size()));
  put<double>(header, map.frame.anchorEcef.x());
  put<double>(header, map.frame.anchorEcef.y());
  put<double>(header, map.frame.anchorEcef.z());
  put<double>(header, map.frame.voxelSizeM);
  header.resize(kHeaderSize - 4, '\0');
  put<std::uint32_t>(header, crc(header.data(), header.size()));

  AtomicFile out(path, true);
  auto& os = out.stream();
  const auto write = [&](const void* p, std::size_t n) {
    os.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
  };
  const std::string zeros(kAlign, '\0');
  write(header.data(), header.size());
  write(table.data(), table.size());
  std::uint64_t at = kHeaderSize + table.size();
  write(zeros.data(), padded(at) - at);
  for (const auto& s : sections) {
    write(s.data, s.size);
    write(zeros.data(), padded(s.size) - s.size);
  }
  out.commit();
}

VoxelMap loadMap(const std::filesystem::path& path) {
  Reader r(path);
  VoxelMap map;
  const Header header = readHeader(r, map.frame);
  const SectionTable sections(r, header.table);

  std::vector<unsigned char> meta;
  sections.readArray(kMeta, meta);
  map.provenance = decodeMeta(meta, r);
  map.loadedFormatVersion = header.version;
  map.layers = header.version == 1 ? readLayersV1(sections) : readLayersV2(sections);
  try {
    map.validate();
  } catch (const Error& e) {
    r.fail(std::string("section LAYR: ") + e.what());
  }
  map.terrain = readTerrain(sections);
  return map;
}

namespace detail {

void setMapChecksumsVerified(bool verified) { g_checksumsVerified.store(verified, std::memory_order_relaxed); }

} // namespace detail

} // namespace gnssray
