// Tree segmentation on the shared forest plots, against an independent count: MixedConifer.laz
// carries a per-point treeID extra byte (the plot's reference segmentation), read here straight
// from the LAS header, its extra-bytes VLR and the LAZ decoder, without gnssray's reader.
#include "gnssray/voxel/build_map.hpp"
#include "gnssray/voxel/trees.hpp"
#include "lidar/laz_capi/gnssray_laz.h"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <vector>

using namespace gnssray;

namespace {

template <typename T>
T le(const std::vector<std::uint8_t>& b, std::size_t at) {
  T v{};
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

int64_t readAt(void* user, uint64_t offset, uint8_t* buf, size_t len) {
  const auto& bytes = *static_cast<const std::vector<std::uint8_t>*>(user);
  if (offset >= bytes.size()) {
    return 0;
  }
  const std::size_t n = std::min<std::size_t>(len, bytes.size() - offset);
  std::memcpy(buf, bytes.data() + offset, n);
  return static_cast<int64_t>(n);
}

// Distinct non-zero values of an extra dimension `name` stored as u8, u16 or f64 (type 1, 3, 10).
std::set<unsigned> distinctExtra(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto headerSize = le<std::uint16_t>(f, 94);
  const auto pointOffset = le<std::uint32_t>(f, 96);
  const auto vlrCount = le<std::uint32_t>(f, 100);
  const auto format = static_cast<unsigned>(f[104] & 0x3F);
  const auto count = le<std::uint32_t>(f, 107);
  const std::size_t standard[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  std::size_t at = headerSize, extraOffset = 0;
  unsigned extraType = 0;
  const std::uint8_t* laszip = nullptr;
  std::size_t laszipLen = 0;
  for (std::uint32_t v = 0; v < vlrCount; ++v) {
    const std::string user(reinterpret_cast<const char*>(f.data() + at + 2),
                           strnlen(reinterpret_cast<const char*>(f.data() + at + 2), 16));
    const auto id = le<std::uint16_t>(f, at + 18);
    const auto len = le<std::uint16_t>(f, at + 20);
    const std::size_t payload = at + 54;
    if (user == "laszip encoded" && id == 22204) {
      laszip = f.data() + payload;
      laszipLen = len;
    }
    if (user == "LASF_Spec" && id == 4) { // extra bytes: 192-byte descriptors
      std::size_t offset = standard[format];
      for (std::size_t d = payload; d + 192 <= payload + len; d += 192) {
        const unsigned type = f[d + 2];
        const std::size_t size = type == 0 ? f[d + 3]
                                           : (type <= 2                ? 1
                                              : type <= 4              ? 2
                                              : type <= 6 || type == 9 ? 4
                                                                       : 8);
        if (std::string(reinterpret_cast<const char*>(f.data() + d + 4),
                        strnlen(reinterpret_cast<const char*>(f.data() + d + 4), 32)) == name) {
          extraOffset = offset;

          extraType = type;
        }
        offset += size;
      }
    }
    at = payload + len;
  }
  EXPECT_NE(laszip, nullptr);
  const bool known = extraType == 1 || extraType == 3 || extraType == 10;
  EXPECT_TRUE(known) << name << " type " << extraType;
  std::set<unsigned> ids;
  if (laszip == nullptr || !known) {
    return ids;
  }
  auto* dec = gnssray_laz_open(laszip, laszipLen, pointOffset, count, f.size(), readAt,
                               const_cast<std::vector<std::uint8_t>*>(&f), GNSSRAY_LAZ_ALL);
  EXPECT_NE(dec, nullptr);
  const std::size_t rec = gnssray_laz_record_size(dec);
  std::vector<std::uint8_t> buf(rec * 4096);
  for (std::uint32_t done = 0; done < count;) {
    const std::uint32_t n = std::min<std::uint32_t>(4096, count - done);
    EXPECT_EQ(gnssray_laz_decompress(dec, buf.data(), buf.size(), n), 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint8_t* p = buf.data() + i * rec + extraOffset;
      double d = 0.0;
      std::memcpy(&d, p, sizeof d);
      const unsigned v = extraType == 1   ? p[0]
                         : extraType == 3 ? static_cast<unsigned>(p[0] | (p[1] << 8))
                                          : static_cast<unsigned>(std::lround(d));
      if (v != 0) {
        ids.insert(v);
      }
    }
    done += n;
  }
  gnssray_laz_close(dec);
  return ids;
}

VoxelMap mapOf(const std::filesystem::path& path, const std::string& classMap) {
  BuildOptions o;
  o.classMap = ClassMap::parse(classMap);
  std::vector<MapSource> sources;
  sources.push_back(openLidarSource(path, SourceRole::Classified, {}));
  return buildMap(std::move(sources), o).map;
}

} // namespace

// The plot's canopy is in class 1 (only the ground is classified): class 1 is taken as foliage.
TEST(TreesData, MixedConiferCountWithinTwentyPercentOfTreeIds) {
  GNSSRAY_REQUIRE_SHARED("lidar/MixedConifer.laz");
  const auto path = test::sharedData() / "lidar/MixedConifer.laz";
  const auto reference = distinctExtra(path, "treeID").size();
  ASSERT_GT(reference, 100U);
  const auto s = segmentTrees(mapOf(path, "foliage=1 ground=2"));
  std::cout << "MixedConifer: " << s.trees.size() << " trees, reference " << reference << "\n";
  EXPECT_NEAR(static_cast<double>(s.trees.size()), static_cast<double>(reference), 0.2 * reference);
}

namespace {

// The independent count of tests/voxel/treetop_count.py (points, not voxels: treetops as local
// maxima of a canopy height model with a window by height), with the Python of the project's
// environment (scripts/setup.sh: /opt/gnssray-venv, or $GNSSRAY_VENV; laspy + lazrs); -1 when it
// cannot run (the test then skips and says why).
long treetopCount(const std::filesystem::path& file, int vegClass, std::string& why) {
  const char* venv = std::getenv("GNSSRAY_VENV");
  const std::filesystem::path python = std::filesystem::path(venv ? venv : "/opt/gnssray-venv") / "bin/python";
  const std::filesystem::path script = test::testData().parent_path() / "voxel/treetop_count.py";
  if (!std::filesystem::exists(python)) {
    why = python.string() + " is absent (run scripts/setup.sh)";
    return -1;
  }
  // The parameters that reproduce MixedConifer's treeID count (TreetopMethodOnMixedConifer).
  const std::string cmd = python.string() + " " + script.string() + " " + file.string() + " --veg " +
                          std::to_string(vegClass) + " --cell 0.5 --sigma 0.5 --window popescu 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    why = "cannot run " + cmd;
    return -1;
  }
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    out += buf;
  }
  const int rc = pclose(pipe);
  char* end = nullptr;
  const long n = std::strtol(out.c_str(), &end, 10);
  if (rc != 0 || end == out.c_str()) {
    why = cmd + " failed: " + out;
    return -1;
  }
  return n;
}

} // namespace

// The independent method itself against a labelled truth: on MixedConifer (205 non-zero treeIDs)
// it must count within 20 % too, which is how its parameters were chosen (0.5 m CHM, Gaussian
// 0.5 m, Popescu window: 215 when written; 1 m cells or more smoothing undercount, 101-145).
TEST(TreesData, TreetopMethodOnMixedConifer) {
  GNSSRAY_REQUIRE_SHARED("lidar/MixedConifer.laz");
  const auto path = test::sharedData() / "lidar/MixedConifer.laz";
  std::string why;
  const long n = treetopCount(path, 1, why);
  if (n < 0) {
    GTEST_SKIP() << why;
  }
  const auto reference = distinctExtra(path, "treeID").size();
  std::cout << "MixedConifer: " << n << " CHM treetops, reference " << reference << "\n";
  EXPECT_NEAR(static_cast<double>(n), static_cast<double>(reference), 0.2 * reference);
}

// fusa.laz (classified: vegetation in class 5, no labels): the segmentation against the
// independent CHM count, within 20 %. Uncertainty of that count: over CHM cells of 0.5 and 1 m,
// smoothing of 0 to 1 m and two crown-width laws it ranges 253-1135 on fusa (the plot's
// vegetation is low, median 4 m, and sparse, 18 % cover, with many isolated clumps that count as
// small trees or merge depending on the grid); the segmentation follows the same trend (908 at
// its 0.5 m default, 318 with 1 m cells). 908 against 880 when written.
TEST(TreesData, FusaCountWithinTwentyPercentOfTreetops) {
  GNSSRAY_REQUIRE_SHARED("lidar/fusa.laz");
  const auto path = test::sharedData() / "lidar/fusa.laz";
  const auto s = segmentTrees(mapOf(path, "building=6 foliage=3-5 ground=2"));
  std::cout << "fusa: " << s.trees.size() << " trees, " << s.unassignedVoxels << " low foliage voxels outside trees\n";
  ASSERT_GT(s.trees.size(), 0U);
  std::string why;
  const long n = treetopCount(path, 5, why);
  if (n < 0) {
    GTEST_SKIP() << why;
  }
  std::cout << "fusa: " << n << " CHM treetops\n";
  EXPECT_NEAR(static_cast<double>(s.trees.size()), static_cast<double>(n), 0.2 * static_cast<double>(n));
}
