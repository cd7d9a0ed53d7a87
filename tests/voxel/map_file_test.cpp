// The .gvx file: bit-identical round trips, and clear errors on damaged files.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

using namespace gnssray;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() / ("gnssray_map_" + std::string(info->name()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

VoxelLayer randomLayer(unsigned seed, int n, int spread) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(-spread, spread);
  VoxelLayerBuilder b(777);
  for (int k = 0; k < n; ++k) {
    b.add({d(rng), d(rng), d(rng) / 3}, 1 + static_cast<std::uint32_t>(k % 5));
  }
  return b.build();
}

VoxelMap sampleMap() {
  VoxelMap m;
  m.frame.anchorEcef = {4283000.5, 647000.25, 4670000.75};
  m.frame.voxelSizeM = 0.25;
  m.layers[0] = randomLayer(1, 30000, 200);
  m.layers[1] = randomLayer(2, 50000, 120);
  std::vector<float> h(12 * 7);
  std::vector<std::uint8_t> f(12 * 7);
  for (std::size_t n = 0; n < h.size(); ++n) {
    h[n] = 0.125F * static_cast<float>(n);
    f[n] = n % 3 ? 1 : 0;
  }
  m.terrain = TerrainModel(ecefToGeodetic(m.frame.anchorEcef), 1.5, -5, -3, 12, 7, h, f);
  m.provenance.gnssrayVersion = "0.1.0";
  m.provenance.createdUtc = "2024-05-01T12:00:00Z";
  m.provenance.classMap = "building=6 foliage=3-5 ground=2";
  m.provenance.sourceCrs = "PROJCS[\"CH1903 / LV03\",...]\nEPSG:2180";
  m.provenance.sources = {{"/data/zürich.laz", "LAZ 1.2 point format 1", "classified", 656837, "EPSG:21781 + LN02"},
                          {"b.las", "LAS 1.4", "building", 0, ""}};
  return m;
}

void expectSameLayer(const VoxelLayer& a, const VoxelLayer& b) {
  ASSERT_EQ(a.bricks().size(), b.bricks().size());
  ASSERT_EQ(a.counts().size(), b.counts().size());
  EXPECT_EQ(0, std::memcmp(a.bricks().data(), b.bricks().data(), a.bricks().size_bytes()));
  EXPECT_EQ(0, std::memcmp(a.counts().data(), b.counts().data(), a.counts().size_bytes()));
  EXPECT_EQ(a.bounds().min, b.bounds().min);
  EXPECT_EQ(a.bounds().max, b.bounds().max);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

std::string loadError(const fs::path& p) {
  try {
    loadMap(p);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "loaded a damaged file";
  return "";
}

template <typename T>
T readAt(const std::string& s, std::size_t off) {
  T v;
  std::memcpy(&v, s.data() + off, sizeof v);
  return v;
}

} // namespace

TEST(MapFile, RoundTripIsBitIdentical) {
  const auto dir = tempDir();
  const VoxelMap m = sampleMap();
  saveMap(m, dir / "a.gvx");
  const VoxelMap r = loadMap(dir / "a.gvx");
  EXPECT_EQ(r.frame.anchorEcef, m.frame.anchorEcef);
  EXPECT_EQ(r.frame.voxelSizeM, m.frame.voxelSizeM);
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    expectSameLayer(r.layers[l], m.layers[l]);
  }
  const auto& t = r.terrain;
  EXPECT_EQ(t.columns(), 12U);
  EXPECT_EQ(t.rows(), 7U);
  EXPECT_EQ(t.firstCellEast(), -5);
  EXPECT_EQ(t.firstCellNorth(), -3);
  EXPECT_EQ(t.cellSizeM(), 1.5);
  for (std::uint32_t row = 0; row < t.rows(); ++row) {
    for (std::uint32_t c = 0; c < t.columns(); ++c) {
      EXPECT_EQ(t.cellHeight(c, row), m.terrain.cellHeight(c, row));
      EXPECT_EQ(t.cellMeasured(c, row), m.terrain.cellMeasured(c, row));
    }
  }
  EXPECT_EQ(t.frame().originGeodetic().latDeg, m.terrain.frame().originGeodetic().latDeg);
  const auto& p = r.provenance;
  EXPECT_EQ(p.gnssrayVersion, "0.1.0");
  EXPECT_EQ(p.createdUtc, "2024-05-01T12:00:00Z");
  EXPECT_EQ(p.classMap, m.provenance.classMap);
  EXPECT_EQ(p.sourceCrs, m.provenance.sourceCrs);
  ASSERT_EQ(p.sources.size(), 2U);
  EXPECT_EQ(p.sources[0].path, "/data/zürich.laz");
  EXPECT_EQ(p.sources[0].pointsRead, 656837U);
  EXPECT_EQ(p.sources[0].crsDescription, "EPSG:21781 + LN02");
  EXPECT_EQ(p.sources[1].role, "building");
  // Saving the loaded map gives the same bytes (save is deterministic).
  saveMap(r, dir / "b.gvx");
  EXPECT_EQ(slurp(dir / "a.gvx"), slurp(dir / "b.gvx"));
  // Sections are 64-byte aligned, as documented in docs/map-format.md.
  const std::string bytes = slurp(dir / "a.gvx");
  const auto count = readAt<std::uint32_t>(bytes, 24);
  EXPECT_EQ(count, 6U);
  for (std::uint32_t n = 0; n < count; ++n) {
    EXPECT_EQ(readAt<std::uint64_t>(bytes, 128 + 32 * n + 8) % 64, 0U);
  }
  EXPECT_EQ(readAt<std::uint64_t>(bytes, 16), bytes.size());
}

TEST(MapFile, EmptyMapRoundTrips) {
  const auto dir = tempDir();
  VoxelMap m;
  m.frame.anchorEcef = {1.0, 2.0, 6378137.0};
  saveMap(m, dir / "e.gvx");
  const VoxelMap r = loadMap(dir / "e.gvx");
  EXPECT_TRUE(r.layers[0].empty());
  EXPECT_TRUE(r.layers[1].empty());
  EXPECT_TRUE(r.terrain.empty());
  EXPECT_FALSE(r.geodeticBounds());
  EXPECT_EQ(r.frame.voxelSizeM, 0.5);
}

TEST(MapFile, DamagedFilesGiveClearErrors) {
  const auto dir = tempDir();
  saveMap(sampleMap(), dir / "good.gvx");
  const std::string good = slurp(dir / "good.gvx");
  const fs::path bad = dir / "bad.gvx";

  spit(bad, "PK\x03\x04 this is a zip, not a map");
  EXPECT_NE(loadError(bad).find("not a gnssray map"), std::string::npos);
  spit(bad, "");
  EXPECT_NE(loadError(bad).find("not a gnssray map"), std::string::npos);

  std::string future = good;
  const std::uint32_t v2 = 2;
  std::memcpy(future.data() + 8, &v2, 4);
  spit(bad, future);
  EXPECT_NE(loadError(bad).find("version 2"), std::string::npos);

  // Truncation at every interesting place: inside the magic, header, table and each section.
  for (const std::size_t len :
       {std::size_t{5}, std::size_t{100}, std::size_t{200}, good.size() / 3, good.size() / 2, good.size() - 1}) {
    spit(bad, good.substr(0, len));
    const std::string msg = loadError(bad);
    EXPECT_TRUE(msg.find("truncated") != std::string::npos || msg.find("not a gnssray map") != std::string::npos)
        << len << ": " << msg;
  }
  spit(bad, good + "x");
  EXPECT_NE(loadError(bad).find("trailing"), std::string::npos);

  // One flipped bit in the header, the table, and in each section, named by its tag.
  const auto flip = [&](std::size_t off) {
    std::string s = good;
    s[off] = static_cast<char>(s[off] ^ 0x10);
    spit(bad, s);
    return loadError(bad);
  };
  EXPECT_NE(flip(40).find("header checksum"), std::string::npos);
  EXPECT_NE(flip(128 + 32 + 12).find("section table checksum"), std::string::npos);
  const auto count = readAt<std::uint32_t>(good, 24);
  for (std::uint32_t n = 0; n < count; ++n) {
    const std::size_t e = 128 + 32 * n;
    std::string tag = good.substr(e, 4);
    const auto off = readAt<std::uint64_t>(good, e + 8);
    const auto size = readAt<std::uint64_t>(good, e + 16);
    if (size == 0) {
      continue;
    }
    const std::string msg = flip(static_cast<std::size_t>(off + size / 2));
    EXPECT_NE(msg.find("section " + tag + " checksum"), std::string::npos) << msg;
  }
  EXPECT_NE(loadError(dir).find("directory"), std::string::npos);
  EXPECT_NE(loadError(dir / "missing.gvx").find("cannot open"), std::string::npos);
}

TEST(MapFile, ConsistentChecksumsButBadContentIsStillCaught) {
  // A section rewritten with a valid checksum but inconsistent content (a brick count offset
  // off by one) is caught by the layer validation, not trusted.
  const auto dir = tempDir();
  saveMap(sampleMap(), dir / "good.gvx");
  std::string s = slurp(dir / "good.gvx");
  const std::size_t bld = 128 + 32 * 1; // entry of BLDB
  ASSERT_EQ(s.substr(bld, 4), "BLDB");
  const auto off = readAt<std::uint64_t>(s, bld + 8);
  const auto size = readAt<std::uint64_t>(s, bld + 16);
  // Second brick's firstCount (offset 12 within the 80-byte brick).
  std::uint32_t fc = readAt<std::uint32_t>(s, off + 80 + 12) + 1;
  std::memcpy(s.data() + off + 80 + 12, &fc, 4);
  // Recompute the section CRC, then the table CRC, as a buggy writer would have.
  const auto crc32 = [](const char* p, std::size_t n) {
    std::uint32_t c = 0xFFFFFFFFU;
    for (std::size_t k = 0; k < n; ++k) {
      c ^= static_cast<unsigned char>(p[k]);
      for (int b = 0; b < 8; ++b) {
        c = (c >> 1) ^ (0xEDB88320U & (0U - (c & 1U)));
      }
    }
    return ~c;
  };
  const std::uint32_t sc = crc32(s.data() + off, size);
  std::memcpy(s.data() + bld + 24, &sc, 4);
  const auto count = readAt<std::uint32_t>(s, 24);
  const std::uint32_t tc = crc32(s.data() + 128, 32 * count);
  std::memcpy(s.data() + 28, &tc, 4);
  const std::uint32_t hc = crc32(s.data(), 124);
  std::memcpy(s.data() + 124, &hc, 4);
  const fs::path bad = dir / "bad.gvx";
  spit(bad, s);
  const std::string msg = loadError(bad);
  EXPECT_NE(msg.find("BLDB/BLDC"), std::string::npos) << msg;
  EXPECT_NE(msg.find("count offset"), std::string::npos) << msg;
}

TEST(MapFile, SaveIsAtomic) {
  const auto dir = tempDir();
  // Into a folder that does not exist: an error, and nothing written anywhere.
  EXPECT_THROW(saveMap(sampleMap(), dir / "no" / "such" / "m.gvx"), Error);
  EXPECT_FALSE(fs::exists(dir / "no"));
  // Over an existing file: replaced whole; no temporary files left beside it.
  spit(dir / "m.gvx", "old");
  saveMap(sampleMap(), dir / "m.gvx");
  EXPECT_NO_THROW(loadMap(dir / "m.gvx"));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1U);
}

TEST(MapFile, RandomDamageIsAlwaysAnInputError) {
  // Any single changed byte or any truncation: an InputError, never a crash or a silent load
  // (every byte is under a checksum; the padding between sections is covered by the file size
  // only, so changes there load the same map).
  const auto dir = tempDir();
  saveMap(sampleMap(), dir / "good.gvx");
  const std::string good = slurp(dir / "good.gvx");
  // Bytes covered by a checksum: header, table, and each section's [offset, offset + size).
  std::vector<std::pair<std::size_t, std::size_t>> covered{{0, 128 + 32 * readAt<std::uint32_t>(good, 24)}};
  for (std::uint32_t n = 0; n < readAt<std::uint32_t>(good, 24); ++n) {
    const auto off = readAt<std::uint64_t>(good, 128 + 32 * n + 8);
    covered.emplace_back(off, off + readAt<std::uint64_t>(good, 128 + 32 * n + 16));
  }
  const auto isCovered = [&](std::size_t pos) {
    return std::any_of(covered.begin(), covered.end(), [&](const auto& c) { return pos >= c.first && pos < c.second; });
  };
  std::mt19937 rng(99);
  std::uniform_int_distribution<std::size_t> pos(0, good.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  const fs::path bad = dir / "bad.gvx";
  int checked = 0;
  for (int k = 0; k < 300; ++k) {
    std::string s = good;
    const std::size_t p = pos(rng);
    s[p] = static_cast<char>(s[p] ^ (1 << bit(rng)));
    spit(bad, s);
    if (isCovered(p)) {
      EXPECT_THROW(loadMap(bad), InputError) << "byte " << p;
      ++checked;
    } else {
      EXPECT_NO_THROW(loadMap(bad)) << "padding byte " << p;
    }
  }
  EXPECT_GT(checked, 250);
  for (int k = 0; k < 50; ++k) {
    spit(bad, good.substr(0, pos(rng)));
    EXPECT_THROW(loadMap(bad), InputError);
  }
}
