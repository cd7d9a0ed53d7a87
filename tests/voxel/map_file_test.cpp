// The .gvx file: bit-identical round trips, and clear errors on damaged files.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"
#include "test_config.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

using namespace gnssray;
namespace fs = std::filesystem;

namespace {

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
  m.layers = VoxelMap::standardLayers(randomLayer(1, 30000, 200), randomLayer(2, 50000, 120));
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
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const VoxelMap m = sampleMap();
  saveMap(m, dir / "a.gvx");
  const VoxelMap r = loadMap(dir / "a.gvx");
  EXPECT_EQ(r.frame.anchorEcef, m.frame.anchorEcef);
  EXPECT_EQ(r.frame.voxelSizeM, m.frame.voxelSizeM);
  ASSERT_EQ(r.layers.size(), m.layers.size());
  for (std::size_t l = 0; l < m.layers.size(); ++l) {
    EXPECT_EQ(r.layers[l].name, m.layers[l].name);
    EXPECT_EQ(r.layers[l].role, m.layers[l].role);
    expectSameLayer(r.layers[l].voxels, m.layers[l].voxels);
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
  EXPECT_EQ(count, 7U); // META, LAYR, LB00, LC00, LB01, LC01, TERS
  EXPECT_EQ(readAt<std::uint32_t>(bytes, 8), kMapFormatVersion);
  for (std::uint32_t n = 0; n < count; ++n) {
    EXPECT_EQ(readAt<std::uint64_t>(bytes, 128 + 32 * n + 8) % 64, 0U);
  }
  EXPECT_EQ(readAt<std::uint64_t>(bytes, 16), bytes.size());
}

TEST(MapFile, EmptyMapRoundTrips) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  VoxelMap m;
  m.frame.anchorEcef = {1.0, 2.0, 6378137.0};
  saveMap(m, dir / "e.gvx");
  const VoxelMap r = loadMap(dir / "e.gvx");
  EXPECT_TRUE(r.layers.empty());
  EXPECT_TRUE(r.terrain.empty());
  EXPECT_FALSE(r.geodeticBounds());
  EXPECT_EQ(r.frame.voxelSizeM, 0.5);
}

TEST(MapFile, DamagedFilesGiveClearErrors) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  saveMap(sampleMap(), dir / "good.gvx");
  const std::string good = slurp(dir / "good.gvx");
  const fs::path bad = dir / "bad.gvx";

  spit(bad, "PK\x03\x04 this is a zip, not a map");
  EXPECT_NE(loadError(bad).find("not a gnssray map"), std::string::npos);
  spit(bad, "");
  EXPECT_NE(loadError(bad).find("not a gnssray map"), std::string::npos);

  std::string future = good;
  const std::uint32_t next = kMapFormatVersion + 1;
  std::memcpy(future.data() + 8, &next, 4);
  spit(bad, future);
  EXPECT_NE(loadError(bad).find("version " + std::to_string(next)), std::string::npos);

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
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  saveMap(sampleMap(), dir / "good.gvx");
  std::string s = slurp(dir / "good.gvx");
  const std::size_t bld = 128 + 32 * 2; // entry of LB00, the building layer's bricks
  ASSERT_EQ(s.substr(bld, 4), "LB00");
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
  EXPECT_NE(msg.find("LB00/LC00"), std::string::npos) << msg;
  EXPECT_NE(msg.find("count offset"), std::string::npos) << msg;
}

TEST(MapFile, SaveIsAtomic) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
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
  const test::TempDir scratch;
  const auto& dir = scratch.path();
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

// ---- layers and channels as data (format version 2) ----------------------------------------

namespace {

// A map of three layers, two of one role, with channels of every type on two of them.
VoxelMap channelMap() {
  VoxelMap m = sampleMap();
  MapLayer shrubs;
  shrubs.name = "shrubs";
  shrubs.role = Layer::Foliage;
  shrubs.voxels = randomLayer(3, 2000, 40);
  m.layers.push_back(std::move(shrubs));
  const std::size_t nb = m.layers[0].voxels.voxelCount();
  const std::size_t nf = m.layers[1].voxels.voxelCount();
  std::vector<float> normal(3 * nb);
  for (std::size_t n = 0; n < normal.size(); ++n) {
    normal[n] = static_cast<float>(n % 7) * 0.25F - 0.75F;
  }
  std::vector<float> delta(nf);
  std::vector<std::uint16_t> tree(nf);
  std::vector<std::uint8_t> flag(nf);
  for (std::size_t n = 0; n < nf; ++n) {
    delta[n] = static_cast<float>(n % 200) / 100.0F - 1.0F;
    tree[n] = static_cast<std::uint16_t>(n * 7919 % 65536);
    flag[n] = static_cast<std::uint8_t>(n % 3);
  }
  m.layers[0].channels.push_back(
      VoxelChannel::of<float>("normal", 3, normal, "surface normal, ECEF unit vector (x, y, z)"));
  m.layers[1].channels.push_back(VoxelChannel::of<float>("delta", 1, delta, "median spherical level delta, unitless"));
  m.layers[1].channels.push_back(VoxelChannel::of<std::uint16_t>("tree_id", 1, tree, "tree component, 0 = none"));
  m.layers[1].channels.push_back(VoxelChannel::of<std::uint8_t>("flag", 1, flag, ""));
  return m;
}

} // namespace

TEST(MapFile, LayersAndChannelsRoundTrip) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const VoxelMap m = channelMap();
  saveMap(m, dir / "c.gvx");
  const VoxelMap r = loadMap(dir / "c.gvx");
  ASSERT_EQ(r.layers.size(), 3U);
  for (std::size_t l = 0; l < 3; ++l) {
    EXPECT_EQ(r.layers[l].name, m.layers[l].name);
    EXPECT_EQ(r.layers[l].role, m.layers[l].role);
    expectSameLayer(r.layers[l].voxels, m.layers[l].voxels);
    ASSERT_EQ(r.layers[l].channels.size(), m.layers[l].channels.size());
    for (std::size_t c = 0; c < m.layers[l].channels.size(); ++c) {
      const VoxelChannel& a = r.layers[l].channels[c];
      const VoxelChannel& b = m.layers[l].channels[c];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.type, b.type);
      EXPECT_EQ(a.components, b.components);
      EXPECT_EQ(a.description, b.description);
      EXPECT_EQ(a.data, b.data);
    }
  }
  // Typed access: the values written, at the voxel's rank.
  const MapLayer* fol = r.find("foliage");
  ASSERT_NE(fol, nullptr);
  const auto delta = fol->channel("delta")->values<float>();
  ASSERT_EQ(delta.size(), fol->voxels.voxelCount());
  std::size_t n = 0;
  fol->voxels.forEach([&](const VoxelIndex& v, std::uint16_t) {
    ASSERT_EQ(fol->voxels.rankOf(v), static_cast<std::ptrdiff_t>(n));
    EXPECT_EQ(delta[n], static_cast<float>(n % 200) / 100.0F - 1.0F);
    ++n;
  });
  EXPECT_EQ(fol->voxels.rankOf({100000, 0, 0}), -1);
  EXPECT_THROW(fol->channel("delta")->values<std::uint16_t>(), Error);
  EXPECT_EQ(fol->channel("missing"), nullptr);
  // Two foliage layers: the per-role counts add; the single-layer accessor refuses to choose.
  EXPECT_EQ(r.voxelCount(Layer::Foliage), m.layers[1].voxels.voxelCount() + m.layers[2].voxels.voxelCount());
  EXPECT_THROW(r.layer(Layer::Foliage), Error);
  EXPECT_EQ(&r.layer(Layer::Building), &r.layers[0].voxels);
  // Deterministic: saving the loaded map gives the same bytes.
  saveMap(r, dir / "d.gvx");
  EXPECT_EQ(slurp(dir / "c.gvx"), slurp(dir / "d.gvx"));
}

TEST(MapFile, InvalidLayersAndChannelsAreRefusedOnSave) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const auto saveError = [&](const VoxelMap& m) {
    try {
      saveMap(m, dir / "x.gvx");
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(dir / "x.gvx"));
      return std::string(e.what());
    }
    ADD_FAILURE() << "saved an invalid map";
    return std::string();
  };
  VoxelMap m = channelMap();
  m.layers[1].channels[0].data.pop_back();
  EXPECT_NE(saveError(m).find("channel 'delta'"), std::string::npos);
  m = channelMap();
  m.layers[2].name = "foliage";
  EXPECT_NE(saveError(m).find("appears twice"), std::string::npos);
  m = channelMap();
  m.layers[2].name = "Bad Name";
  EXPECT_NE(saveError(m).find("name"), std::string::npos);
  m = channelMap();
  m.layers[0].channels[0].components = 0;
  EXPECT_NE(saveError(m).find("components"), std::string::npos);
  m = channelMap();
  while (m.layers.size() <= kMaxLayers) {
    MapLayer extra;
    extra.name = "extra" + std::to_string(m.layers.size());
    m.layers.push_back(std::move(extra));
  }
  EXPECT_NE(saveError(m).find("at most"), std::string::npos);
}

TEST(MapFile, DamagedChannelSectionsGiveClearErrors) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  saveMap(channelMap(), dir / "c.gvx");
  const std::string good = slurp(dir / "c.gvx");
  const fs::path bad = dir / "bad.gvx";
  // Every section, the channel sections CH00.. included, named on a flipped bit.
  const auto count = readAt<std::uint32_t>(good, 24);
  std::set<std::string> tags;
  for (std::uint32_t n = 0; n < count; ++n) {
    const std::size_t e = 128 + 32 * n;
    const std::string tag = good.substr(e, 4);
    tags.insert(tag);
    std::string s = good;
    const auto off = readAt<std::uint64_t>(good, e + 8);
    const auto size = readAt<std::uint64_t>(good, e + 16);
    if (size == 0) {
      continue;
    }
    s[off + size / 2] = static_cast<char>(s[off + size / 2] ^ 0x04);
    spit(bad, s);
    EXPECT_NE(loadError(bad).find("section " + tag + " checksum"), std::string::npos) << tag;
  }
  EXPECT_EQ(tags, (std::set<std::string>{"META", "LAYR", "LB00", "LC00", "LB01", "LC01", "LB02", "LC02", "CH00", "CH01",
                                         "CH02", "CH03", "TERS"}));
}

TEST(MapFile, ReadsFormatVersion1) {
  // A map written by gnssray before format version 2 (tests/data/map_v1/README.md): two fixed
  // layers. It loads as the two standard layers, and saving it writes version 2 with the same
  // layers; tests/cli checks that rays on it print what that gnssray printed.
  const fs::path v1 = gnssray::test::testData() / "map_v1" / "v1_mixed.gvx";
  const VoxelMap m = loadMap(v1);
  EXPECT_EQ(m.loadedFormatVersion, 1U);
  ASSERT_EQ(m.layers.size(), 2U);
  EXPECT_EQ(m.layers[0].name, "building");
  EXPECT_EQ(m.layers[0].role, Layer::Building);
  EXPECT_EQ(m.layers[1].name, "foliage");
  EXPECT_EQ(m.layers[1].role, Layer::Foliage);
  // The voxel counts gnssray info printed for this file then (v1_mixed_info.json).
  EXPECT_EQ(m.layers[0].voxels.voxelCount(), 276U);
  EXPECT_EQ(m.layers[1].voxels.voxelCount(), 1706U);
  EXPECT_FALSE(m.terrain.empty());
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  saveMap(m, dir / "v2.gvx");
  const VoxelMap r = loadMap(dir / "v2.gvx");
  EXPECT_EQ(r.loadedFormatVersion, kMapFormatVersion);
  for (std::size_t l = 0; l < 2; ++l) {
    expectSameLayer(r.layers[l].voxels, m.layers[l].voxels);
  }
}
