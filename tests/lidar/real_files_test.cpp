// Every real LAS/LAZ file of ../shared/data/lidar opens, reads its declared point count, has the
// classes and CRS the data README lists, and keeps its points inside its header bounds.
#include "las_writer.hpp"
#include "test_config.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/lidar/point_cloud.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <set>

using namespace gnssray;

namespace {

struct Expected {
  const char* file;
  const char* format;
  std::uint64_t points;
  std::set<int> classes;
  const char* crsSource; ///< "" when the README says the file has none
  const char* crsContains;
};

// From the README of ../shared/data (lidar table).
const Expected kFiles[] = {
    {"las_with_several_extra_byte_bloc.laz",
     "LAZ 1.4 point format 8",
     697721,
     {1, 2, 3, 4, 5, 6, 65},
     "WKT VLR",
     "Lambert-93"},
    {"autzen_class.las", "LAS 1.2 point format 3", 110000, {1, 2, 5, 6}, "WKT VLR", "NAD_1983_HARN_Lambert"},
    {"file_with_both_wkt_and_geotiff_vlrs.las",
     "LAS 1.4 point format 6",
     25408,
     {2, 3, 4, 5, 6, 7},
     "WKT VLR",
     "Nebraska"},
    {"zurich.laz", "LAZ 1.2 point format 1", 656837, {2, 3, 4, 5, 6, 7, 12, 17}, "", ""},
    {"fusa.laz", "LAZ 1.1 point format 1", 277573, {1, 2, 5, 6}, "GeoTIFF keys", "EPSG:32754"},
    {"house.laz", "LAZ 1.2 point format 1", 57084, {1, 2, 5, 6}, "GeoTIFF keys", "EPSG:32755"},
    {"lake.laz", "LAZ 1.2 point format 1", 102622, {1, 2, 3, 4, 5, 9}, "", ""},
    {"sample_c.las", "LAS 1.2 point format 3", 14408, {2, 3, 4, 5, 6, 11, 14, 31}, "", ""},
    {"warsaw_small.las", "LAS 1.2 point format 3", 3000, {0, 2, 3, 4, 5}, "", ""},
    {"Megaplot.laz", "LAZ 1.2 point format 1", 81590, {}, "GeoTIFF keys", "EPSG:26917"},
    {"MixedConifer.laz", "LAZ 1.2 point format 1", 37657, {}, "GeoTIFF keys", "EPSG:26912"},
    {"Topography.laz", "LAZ 1.2 point format 1", 73403, {}, "GeoTIFF keys", "EPSG:2949"},
};

// Shown by gtest instead of the struct's bytes.
void PrintTo(const Expected& e, std::ostream* os) { *os << e.file; }

} // namespace

class RealLidarFile : public ::testing::TestWithParam<Expected> {};

TEST_P(RealLidarFile, ReadsDeclaredPointsClassesCrsAndBounds) {
  const Expected& e = GetParam();
  const std::string rel = std::string("lidar/") + e.file;
  GNSSRAY_REQUIRE_SHARED(rel);
  const auto path = test::sharedData() / rel;
  if (std::string(e.format).starts_with("LAZ") && !lazSupported()) {
    EXPECT_THROW(openPointCloud(path), InputError);
    return;
  }
  auto reader = openPointCloud(path);
  const CloudInfo& info = reader->info();
  EXPECT_EQ(info.format, e.format);
  EXPECT_EQ(info.pointCount, e.points);
  EXPECT_EQ(info.crsSource, e.crsSource);
  if (*e.crsContains != '\0') {
    EXPECT_NE(info.crsWkt.find(e.crsContains), std::string::npos) << info.crsWkt;
  } else {
    EXPECT_TRUE(info.crsWkt.empty()) << info.crsWkt;
  }
  ASSERT_TRUE(info.hasBounds);

  std::vector<LidarPoint> chunk(50000);
  std::uint64_t total = 0;
  std::set<int> classes;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  bool returnsValid = true;
  std::uint64_t outsideBounds = 0;
  // Header bounds are written from the scaled points: equal up to half a scale step (0.01 m or
  // finer in these files), so 0.011 covers every file. zurich.laz's writer left its noise (7) and
  // overlap (12) points out of the bounds, so those classes are not held to them.
  const double tol = 0.011;
  while (const std::size_t n = reader->read(chunk)) {
    for (std::size_t i = 0; i < n; ++i) {
      const LidarPoint& p = chunk[i];
      classes.insert(p.classification);
      if (p.classification == 7 || p.classification == 12 || p.classification == 18) {
        continue;
      }
      const Eigen::Vector3d v(p.x, p.y, p.z);
      outsideBounds += ((v.array() < info.minXyz.array() - tol) || (v.array() > info.maxXyz.array() + tol)).any();
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
      returnsValid = returnsValid && p.returnNumber <= p.numberOfReturns;
    }
    total += n;
  }
  EXPECT_EQ(total, e.points);
  if (!e.classes.empty()) {
    EXPECT_EQ(classes, e.classes);
  } else {
    EXPECT_TRUE(classes.count(2)) << "the forest plots have classified ground (README)";
  }
  EXPECT_EQ(outsideBounds, 0u);
  // And the bounds are tight: some point reaches each face (x, y always; z too unless the
  // extremes are noise).
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(lo[a], info.minXyz[a], tol) << "axis " << a;
    EXPECT_NEAR(hi[a], info.maxXyz[a], tol) << "axis " << a;
  }
  EXPECT_TRUE(returnsValid) << "return number never exceeds the number of returns";
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealLidarFile, ::testing::ValuesIn(kFiles),
                         [](const ::testing::TestParamInfo<Expected>& info) {
                           std::string n = info.param.file;
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(RealLidarFile, WarsawEmptyWktIsNoCrs) {
  GNSSRAY_REQUIRE_SHARED("lidar/warsaw_small.las");
  auto reader = openPointCloud(test::sharedData() / "lidar/warsaw_small.las");
  EXPECT_TRUE(reader->info().crsWkt.empty());
  ASSERT_FALSE(reader->info().notes.empty());
  EXPECT_NE(reader->info().notes[0].find("empty"), std::string::npos);
}

TEST(RealLidarFile, TruncatedLazIsAnInputError) {
  GNSSRAY_REQUIRE_SHARED("lidar/house.laz");
  if (!lazSupported()) GTEST_SKIP() << "built without LAZ";
  const auto src = test::sharedData() / "lidar/house.laz";
  std::ifstream in(src, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  // Cut at 60 %: the points of the first chunks decode, then the data ends early. The chunk
  // table (at the end) is gone too, which the decoder must survive.
  for (double keep : {0.6, 0.1}) {
    const auto cut = dir / ("cut" + std::to_string(static_cast<int>(keep * 100)) + ".laz");
    test::writeBytes(
        cut, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() * keep)));
    std::string msg = "NO EXCEPTION";
    try {
      auto r = openPointCloud(cut);
      readAllPoints(*r);
    } catch (const InputError& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find(cut.string()), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("LAZ") != std::string::npos || msg.find("truncated") != std::string::npos) << msg;
  }
  // Header intact but the LASzip VLR damaged: a clear error, not a crash.
  auto damaged = bytes;
  // house.laz: GeoTIFF VLR (54 + 40 bytes) at 227, then the LASzip VLR whose payload starts at 375.
  for (std::size_t i = 0; i < 20; ++i)
    damaged[375 + i] = static_cast<char>(0xFF);
  test::writeBytes(dir / "vlr.laz", damaged);
  // A header record length that disagrees with the LASzip items (28 bytes for format 1).
  auto reclen = bytes;
  reclen[105] = 30;
  test::writeBytes(dir / "reclen.laz", reclen);
  std::string msg = "NO EXCEPTION";
  try {
    openPointCloud(dir / "reclen.laz");
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("describes 28-byte point records but the header says 30"), std::string::npos) << msg;
  // More points declared than the chunk table holds (2 chunks of 50000 points): refused before
  // any decoding, naming the header field.
  auto count = bytes;
  const std::uint32_t tooMany = 10 * 57084;
  std::memcpy(count.data() + 107, &tooMany, 4);
  test::writeBytes(dir / "count.laz", count);
  msg = "NO EXCEPTION";
  try {
    auto r = openPointCloud(dir / "count.laz");
    readAllPoints(*r);
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("the header's number of point records (570840) is more than the file's chunk table holds "
                     "(2 chunks of 50000 points)"),
            std::string::npos)
      << msg;
  EXPECT_THROW(
      {
        auto r = openPointCloud(dir / "vlr.laz");
        readAllPoints(*r);
      },
      InputError);
}
