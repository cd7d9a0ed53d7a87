// XYZ/CSV text, PCD and PLY readers against small files written here, with the values known.
#include "las_writer.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/lidar/point_cloud.hpp>

#include <gtest/gtest.h>

#include <clocale>

using namespace gnssray;
using namespace gnssray::test;

namespace {

std::string errorOf(const std::filesystem::path& p) {
  try {
    auto r = openPointCloud(p);
    readAllPoints(*r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "NO EXCEPTION";
}

} // namespace

TEST(XyzReader, SpaceSeparatedWithCommentsAndClass) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "a.xyz", "# a comment\n\n 1.5 2.25 -3e2  6\n10\t20\t30\t2 # trailing comment\n");
  auto r = openPointCloud(dir / "a.xyz");
  EXPECT_EQ(r->info().format, "XYZ");
  const auto pts = readAllPoints(*r);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].x, 1.5);
  EXPECT_EQ(pts[0].y, 2.25);
  EXPECT_EQ(pts[0].z, -300.0);
  EXPECT_EQ(pts[0].classification, 6);
  EXPECT_EQ(pts[1].x, 10.0);
  EXPECT_EQ(pts[1].classification, 2);
}

TEST(XyzReader, CsvWithHeaderInAnyOrder) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "a.csv", "Classification,intensity,X,Y,Z\n5,300,1.25,2.5,3.75\n2,7,-1,-2,-3\n");
  const auto pts = readAllPoints(*openPointCloud(dir / "a.csv"));
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].x, 1.25);
  EXPECT_EQ(pts[0].y, 2.5);
  EXPECT_EQ(pts[0].z, 3.75);
  EXPECT_EQ(pts[0].classification, 5);
  EXPECT_EQ(pts[0].intensity, 300);
  EXPECT_EQ(pts[1].z, -3.0);
  writeText(dir / "b.csv", "x,y,z\n1,2,3\n");
  const auto three = readAllPoints(*openPointCloud(dir / "b.csv"));
  ASSERT_EQ(three.size(), 1u);
  EXPECT_EQ(three[0].classification, 0);
}

TEST(XyzReader, IndependentOfTheLocale) {
  // A decimal-comma locale must not change how "1.5" is read (parseDouble is from_chars based).
  const char* set = std::setlocale(LC_NUMERIC, "de_DE.UTF-8");
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "a.txt", "1.5 2.5 3.5\n");
  const auto pts = readAllPoints(*openPointCloud(dir / "a.txt"));
  std::setlocale(LC_NUMERIC, "C");
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].x, 1.5);
  if (set == nullptr) {
    GTEST_SKIP() << "de_DE.UTF-8 is not installed; read in the C locale only";
  }
}

TEST(XyzReader, BadInputNamesFileAndLine) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "nan.xyz", "1 2 3\n4 nan 6\n");
  auto msg = errorOf(dir / "nan.xyz");
  EXPECT_NE(msg.find("nan.xyz:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  writeText(dir / "inf.xyz", "1 2 inf\n");
  EXPECT_NE(errorOf(dir / "inf.xyz").find("not finite"), std::string::npos);
  writeText(dir / "word.xyz", "1 2 3\n1 two 3\n");
  msg = errorOf(dir / "word.xyz");
  EXPECT_NE(msg.find("word.xyz:2: y 'two' is not a number"), std::string::npos) << msg;
  writeText(dir / "class.csv", "1,2,3,300\n");
  EXPECT_NE(errorOf(dir / "class.csv").find("class '300' is not an integer from 0 to 255"), std::string::npos);
  writeText(dir / "cols.xyz", "1 2 3 4 5 6\n");
  EXPECT_NE(errorOf(dir / "cols.xyz").find("has 6 columns"), std::string::npos);
  writeText(dir / "short.xyz", "1 2 3\n1 2\n");
  EXPECT_NE(errorOf(dir / "short.xyz").find("short.xyz:2: has 2 columns, expected 3"), std::string::npos);
  writeText(dir / "header.csv", "a,b,c\n1,2,3\n");
  EXPECT_NE(errorOf(dir / "header.csv").find("does not name the columns x, y and z"), std::string::npos);
  writeText(dir / "empty.xyz", "# nothing here\n\n");
  EXPECT_NE(errorOf(dir / "empty.xyz").find("no points"), std::string::npos);
  writeText(dir / "cloud.bin", "1 2 3\n");
  EXPECT_NE(errorOf(dir / "cloud.bin").find("unknown point-cloud format"), std::string::npos);
}

TEST(PclReader, AsciiPcdWithLabels) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "a.pcd", "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity label\n"
                           "SIZE 8 8 4 4 4\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                           "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
                           "2600000.125 1200000.5 400.25 12 2\n1 2 3 65535 6\n-1 -2 -3 0 255\n");
  auto r = openPointCloud(dir / "a.pcd");
  EXPECT_EQ(r->info().format, "PCD");
  EXPECT_EQ(r->info().pointCount, 3u);
  const auto pts = readAllPoints(*r);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[0].x, 2600000.125); // double fields keep full precision
  EXPECT_EQ(pts[0].y, 1200000.5);
  EXPECT_FLOAT_EQ(static_cast<float>(pts[0].z), 400.25f);
  EXPECT_EQ(pts[0].intensity, 12);
  EXPECT_EQ(pts[0].classification, 2);
  EXPECT_EQ(pts[1].intensity, 65535);
  EXPECT_EQ(pts[2].classification, 255);
}

TEST(PclReader, AsciiPlyWithClassification) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "a.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                           "property double z\nproperty uchar classification\nend_header\n"
                           "10.5 20.25 30.125 6\n-1 -2 -3 2\n");
  auto r = openPointCloud(dir / "a.ply");
  EXPECT_EQ(r->info().format, "PLY");
  const auto pts = readAllPoints(*r);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].x, 10.5);
  EXPECT_EQ(pts[0].y, 20.25);
  EXPECT_EQ(pts[0].z, 30.125);
  EXPECT_EQ(pts[0].classification, 6);
  EXPECT_EQ(pts[1].classification, 2);
}

TEST(PclReader, BadInput) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  writeText(dir / "nan.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                             "POINTS 2\nDATA ascii\n1 2 3\nnan nan nan\n");
  auto msg = errorOf(dir / "nan.pcd");
  EXPECT_NE(msg.find("point 2 has a NaN or infinite coordinate"), std::string::npos) << msg;
  writeText(dir / "junk.pcd", "this is not a pcd file\n");
  EXPECT_NE(errorOf(dir / "junk.pcd").find("junk.pcd:1: unexpected PCD header line"), std::string::npos);
  writeText(dir / "nofields.pcd", "VERSION 0.7\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_NE(errorOf(dir / "nofields.pcd").find("FIELDS, SIZE, TYPE"), std::string::npos);
  writeText(dir / "short.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nPOINTS 3\nDATA ascii\n1 2 3\n4 5\n");
  // 3 points of 3 ASCII values need at least 17 bytes ("0 " per value); the 10 there are refused
  // by the header check before PCL reads anything.
  EXPECT_NE(errorOf(dir / "short.pcd").find("the header's POINTS (3) is more than the 10 bytes"), std::string::npos)
      << errorOf(dir / "short.pcd");
  writeText(dir / "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                             "end_header\n1 2\n");
  EXPECT_NE(errorOf(dir / "noz.ply").find("no x, y and z"), std::string::npos);
}

// Point counts a header claims are checked against the bytes after it before PCL allocates for
// them (PCL sizes its blob from the header): 10^12 points in a file of a few hundred bytes are
// refused at once, naming the header field. Before the check PCL tried to allocate 12 TB.
TEST(PclReader, HugeHeaderCountsAreRefusedBeforeAllocation) {
  gnssray::test::TempDir scratch;
  const auto& dir = scratch.path();
  const std::string pcd = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\nHEIGHT 1\nPOINTS 1000000000000\n";
  writeText(dir / "huge_binary.pcd", pcd + "DATA binary\n" + std::string(24, '\0'));
  auto msg = errorOf(dir / "huge_binary.pcd");
  EXPECT_NE(msg.find("the header's POINTS (1000000000000) is more than the 24 bytes of binary data"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("at most 2 points of 12 bytes"), std::string::npos) << msg;
  writeText(dir / "huge_lzf.pcd", pcd + "DATA binary_compressed\n" + std::string(24, '\0'));
  msg = errorOf(dir / "huge_lzf.pcd");
  EXPECT_NE(msg.find("POINTS (1000000000000) is more than the 24 bytes of binary_compressed"), std::string::npos)
      << msg;
  writeText(dir / "overflow.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967296\n"
                                  "POINTS 0\nDATA ascii\n");
  EXPECT_NE(errorOf(dir / "overflow.pcd").find("WIDTH x HEIGHT = POINTS"), std::string::npos); // 2^64 wraps to 0
  writeText(dir / "huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                              "property float y\nproperty float z\nend_header\n" +
                                  std::string(36, '\0'));
  msg = errorOf(dir / "huge.ply");
  EXPECT_NE(msg.find("the header's element 'vertex' count (1000000000000) is more than the 36 bytes"),
            std::string::npos)
      << msg;
  writeText(dir / "huge_faces.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 99999999\nproperty list uchar int vertex_indices\n"
                                    "end_header\n1 2 3\n");
  // PCD inputs that crashed PCL 1.13 (found by fuzz_cloud_pcd) are refused by the header check.
  writeText(dir / "blank.pcd",
            "\t\t\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\nDATA binary\n" + std::string(24, '\0'));
  EXPECT_NE(errorOf(dir / "blank.pcd").find("blank.pcd:1: blank line in the PCD header"), std::string::npos);
  writeText(dir / "eof.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\nDATA binary");
  EXPECT_NE(errorOf(dir / "eof.pcd").find("POINTS (2) is more than the 0 bytes"), std::string::npos)
      << errorOf(dir / "eof.pcd");
  writeText(dir / "keyword.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\nFIELDS\n"
                                 "4 4 4\nHEIGHT 1\n");
  EXPECT_NE(errorOf(dir / "keyword.pcd").find("keyword.pcd:7: header keyword FIELDS after the DATA line"),
            std::string::npos)
      << errorOf(dir / "keyword.pcd");
  msg = errorOf(dir / "huge_faces.ply");
  EXPECT_NE(msg.find("element 'face' count (99999999)"), std::string::npos) << msg;
}
