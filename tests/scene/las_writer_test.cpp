// The LAS 1.2 writer, read back field by field from the specification's byte layout (ASPRS LAS
// 1.2, public header block of 227 bytes, VLR header of 54 bytes, point formats 1 and 3).
#include "gnssray/core/error.hpp"
#include "gnssray/scene/las_writer.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

using namespace gnssray;

namespace {

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

template <typename T>
T at(const std::string& b, std::size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof(T)); // the test host is little-endian, as LAS is
  return v;
}

} // namespace

TEST(LasWriter, HeaderVlrAndPointsFollowTheSpecification) {
  const test::TempDir tmp;
  const auto path = tmp.path() / "scene.las";
  const std::vector<ScenePoint> pts = {
      {1.2344, -5.0, 3.5, kClassBuilding}, {-7.25, 8.0, 0.0, kClassGround}, {0.0, 0.0, 19.9996, kClassHighVegetation}};
  LasWriterOptions o;
  o.enuOrigin = Geodetic{37.0861, -76.3799, 0.0};
  {
    LasWriter w(path, o);
    w.add(std::span(pts).subspan(0, 2));
    w.add(std::span(pts).subspan(2));
    EXPECT_EQ(w.pointCount(), 3U);
    w.finish();
  }
  const std::string b = readAll(path);
  ASSERT_EQ(b.substr(0, 4), "LASF");
  EXPECT_EQ(at<std::uint8_t>(b, 24), 1); // version 1.2
  EXPECT_EQ(at<std::uint8_t>(b, 25), 2);
  EXPECT_EQ(std::string(b.c_str() + 26), "enu:37.0861,-76.3799,0"); // system identifier
  EXPECT_EQ(at<std::uint16_t>(b, 94), 227);                         // header size
  const auto pointOffset = at<std::uint32_t>(b, 96);
  EXPECT_EQ(at<std::uint32_t>(b, 100), 1U);    // one VLR
  EXPECT_EQ(at<std::uint8_t>(b, 104), 1);      // point format 1
  EXPECT_EQ(at<std::uint16_t>(b, 105), 28);    // its record length
  EXPECT_EQ(at<std::uint32_t>(b, 107), 3U);    // point count
  EXPECT_EQ(at<std::uint32_t>(b, 111), 3U);    // all first returns
  EXPECT_EQ(at<double>(b, 131), 0.001);        // x scale
  EXPECT_DOUBLE_EQ(at<double>(b, 179), 1.234); // max x (quantised)
  EXPECT_DOUBLE_EQ(at<double>(b, 187), -7.25); // min x
  EXPECT_DOUBLE_EQ(at<double>(b, 211), 20.0);  // max z: 19.9996 stored as 20.000
  // The VLR right after the header: user id "gnssray", record 1, payload the frame string.
  EXPECT_EQ(std::string(b.c_str() + 227 + 2), "gnssray");
  EXPECT_EQ(at<std::uint16_t>(b, 227 + 18), 1);
  const auto len = at<std::uint16_t>(b, 227 + 20);
  EXPECT_EQ(b.substr(227 + 54, len), "enu:37.0861,-76.3799,0");
  EXPECT_EQ(pointOffset, 227U + 54U + len);
  ASSERT_EQ(b.size(), pointOffset + 3U * 28U);
  // First point: scaled integers, return 1 of 1, class 6.
  EXPECT_EQ(at<std::int32_t>(b, pointOffset), 1234);
  EXPECT_EQ(at<std::int32_t>(b, pointOffset + 4), -5000);
  EXPECT_EQ(at<std::int32_t>(b, pointOffset + 8), 3500);
  EXPECT_EQ(at<std::uint8_t>(b, pointOffset + 14), 0x09);
  EXPECT_EQ(at<std::uint8_t>(b, pointOffset + 15), kClassBuilding);
  EXPECT_EQ(at<std::uint8_t>(b, pointOffset + 28 + 15), kClassGround);
  // gnssray's own reader takes the ENU frame from that VLR as the file's CRS, so a synthetic scene
  // voxelizes without --crs, and its points come back as written.
  const auto reader = openPointCloud(path);
  EXPECT_EQ(reader->info().crsWkt, "enu:37.0861,-76.3799,0");
  EXPECT_EQ(reader->info().crsSource, "gnssray ENU VLR");
  std::vector<LidarPoint> back(3);
  ASSERT_EQ(reader->read(back), 3U);
  EXPECT_DOUBLE_EQ(back[0].x, 1.234);
  EXPECT_EQ(back[2].classification, kClassHighVegetation);
  std::filesystem::remove(path);
}

TEST(LasWriter, PointFormat3AndErrors) {
  const test::TempDir tmp;
  const auto path = tmp.path() / "rgb.las";
  LasWriterOptions o;
  o.pointFormat = 3;
  {
    LasWriter w(path, o);
    const std::vector<ScenePoint> pts = {{0, 0, 0, kClassHighVegetation}};
    w.add(pts);
    w.finish();
  }
  const std::string b = readAll(path);
  EXPECT_EQ(at<std::uint8_t>(b, 104), 3);
  EXPECT_EQ(at<std::uint16_t>(b, 105), 34);
  EXPECT_EQ(at<std::uint32_t>(b, 96), 227U); // no VLR without an ENU origin
  EXPECT_EQ(b.size(), 227U + 34U);
  std::filesystem::remove(path);

  o.pointFormat = 2;
  EXPECT_THROW(LasWriter(path, o), ConfigurationError);
  o.pointFormat = 1;
  const auto big = tmp.path() / "big.las";
  {
    LasWriter w(big, o);
    const std::vector<ScenePoint> far = {{3e6, 0, 0, 1}};
    EXPECT_THROW(w.add(far), ProcessingError); // 3e9 mm does not fit an int32
  }                                            // destroyed without finish(): no file
  EXPECT_FALSE(std::filesystem::exists(big));
}
