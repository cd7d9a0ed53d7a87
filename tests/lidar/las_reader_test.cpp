// LAS reader against files written by the test's own writer (las_writer.hpp, built from the
// ASPRS LAS 1.4 R15 field layout): every field of every point format 0-10 in versions 1.0-1.4,
// with and without extra bytes, and every malformed-header case giving a clear InputError.
#include "las_writer.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/lidar/point_cloud.hpp>

#include "support/errors.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gnssray;
using namespace gnssray::test;

namespace {

std::vector<TestPoint> makePoints(int format, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  const bool extended = format >= 6;
  std::vector<TestPoint> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    TestPoint& p = pts[i];
    p.X = static_cast<std::int32_t>(rng()); // full int32 range, negative included
    p.Y = static_cast<std::int32_t>(rng() % 2000000) - 1000000;
    p.Z = static_cast<std::int32_t>(rng() % 100000) - 5000;
    p.intensity = static_cast<std::uint16_t>(rng());
    p.numberOfReturns = static_cast<std::uint8_t>(1 + rng() % (extended ? 15 : 7));
    p.returnNumber = static_cast<std::uint8_t>(1 + rng() % p.numberOfReturns);
    p.classification = static_cast<std::uint8_t>(extended ? rng() % 256 : rng() % 32);
    p.synthetic = rng() % 2;
    p.keyPoint = rng() % 2;
    p.withheld = rng() % 2;
  }
  return pts;
}

// Expected LidarPoint of a raw TestPoint: scale and offset in double precision.
void expectPoint(const LidarPoint& got, const TestPoint& want, const LasSpec& spec, std::size_t i) {
  // Exact: the reader must compute raw * scale + offset in double, as we do here.
  EXPECT_EQ(got.x, want.X * spec.scale[0] + spec.offset[0]) << "point " << i;
  EXPECT_EQ(got.y, want.Y * spec.scale[1] + spec.offset[1]) << "point " << i;
  EXPECT_EQ(got.z, want.Z * spec.scale[2] + spec.offset[2]) << "point " << i;
  EXPECT_EQ(got.intensity, want.intensity) << "point " << i;
  EXPECT_EQ(got.returnNumber, want.returnNumber) << "point " << i;
  EXPECT_EQ(got.numberOfReturns, want.numberOfReturns) << "point " << i;
  EXPECT_EQ(got.classification, want.classification) << "point " << i;
}

using test::inputErrorOf;

std::string openError(const std::filesystem::path& path) {
  return inputErrorOf([&] {
    auto r = openPointCloud(path);
    readAllPoints(*r);
  });
}

} // namespace

TEST(LasReader, EveryFormatEveryVersionEveryField) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  for (int minor = 0; minor <= 4; ++minor) {
    for (int format = 0; format <= 10; ++format) {
      for (int extra : {0, 5}) {
        LasSpec spec;
        spec.versionMinor = minor;
        spec.pointFormat = format;
        spec.extraBytes = extra;
        spec.scale = {0.001, 0.0025, 0.01};
        spec.offset = {2445000.0, -603000.5, 100.25};
        const auto pts = makePoints(format, 57, static_cast<unsigned>(minor * 100 + format * 10 + extra));
        const auto path = dir / ("v1" + std::to_string(minor) + "_f" + std::to_string(format) + "_e" +
                                 std::to_string(extra) + ".las");
        writeBytes(path, buildLas(spec, pts));
        SCOPED_TRACE(path.filename().string());
        auto reader = openPointCloud(path);
        const CloudInfo& info = reader->info();
        EXPECT_EQ(info.pointCount, pts.size());
        ASSERT_TRUE(info.las.has_value());
        EXPECT_EQ(info.las->versionMinor, minor);
        EXPECT_EQ(info.las->pointFormat, format);
        EXPECT_EQ(info.las->pointRecordLength, kMinRecord[format] + extra);
        EXPECT_EQ(info.format, "LAS 1." + std::to_string(minor) + " point format " + std::to_string(format));
        EXPECT_TRUE(info.hasBounds);
        EXPECT_TRUE(info.crsWkt.empty());
        const auto got = readAllPoints(*reader);
        ASSERT_EQ(got.size(), pts.size());
        for (std::size_t i = 0; i < pts.size(); ++i) {
          expectPoint(got[i], pts[i], spec, i);
        }
        std::vector<LidarPoint> more(4);
        EXPECT_EQ(reader->read(more), 0u) << "reading past the end returns 0";
      }
    }
  }
}

TEST(LasReader, ChunkedReadsAcrossInternalBlocks) {
  // 70,000 records of 34 bytes span three of the reader's 1 MiB blocks; reading in odd-sized
  // chunks must return each point once, in order.
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  LasSpec spec;
  spec.pointFormat = 3;
  const auto pts = makePoints(3, 70000, 7);
  writeBytes(dir / "big.las", buildLas(spec, pts));
  auto reader = openPointCloud(dir / "big.las");
  std::vector<LidarPoint> chunk(7777);
  std::size_t total = 0;
  while (const std::size_t n = reader->read(chunk)) {
    for (std::size_t i = 0; i < n; ++i) {
      expectPoint(chunk[i], pts[total + i], spec, total + i);
    }
    total += n;
  }
  EXPECT_EQ(total, pts.size());
}

TEST(LasReader, Las14SixtyFourBitCount) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  LasSpec spec;
  spec.versionMinor = 4;
  spec.pointFormat = 1; // legacy format in 1.4: both counts are written
  const auto pts = makePoints(1, 10, 3);
  spec.legacyCountOverride = 0; // a 1.4 writer may leave the legacy count at 0
  writeBytes(dir / "a.las", buildLas(spec, pts));
  EXPECT_EQ(openPointCloud(dir / "a.las")->info().pointCount, 10u);
  // Disagreeing counts: the 64-bit one wins, with a note.
  spec.legacyCountOverride = 3;
  writeBytes(dir / "b.las", buildLas(spec, pts));
  auto reader = openPointCloud(dir / "b.las");
  EXPECT_EQ(reader->info().pointCount, 10u);
  ASSERT_EQ(reader->info().notes.size(), 1u);
  EXPECT_NE(reader->info().notes[0].find("64-bit"), std::string::npos);
  EXPECT_EQ(readAllPoints(*reader).size(), 10u);
}

TEST(LasReader, WktVlrGeoTiffKeysAndPrecedence) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const auto pts = makePoints(3, 5, 1);
  const std::string wkt = "PROJCRS[\"RGF93 v1 / Lambert-93\",ID[\"EPSG\",2154]]";
  LasSpec spec;
  spec.vlrs = {{"LASF_Projection", 34735, geoKeys({{1024, 1}, {3072, 32633}, {3076, 9001}})},
               {"LASF_Projection", 2112, wkt + std::string(1, '\0')}};
  writeBytes(dir / "both.las", buildLas(spec, pts));
  auto both = openPointCloud(dir / "both.las");
  EXPECT_EQ(both->info().crsWkt, wkt) << "the WKT VLR takes precedence over GeoTIFF keys";
  EXPECT_EQ(both->info().crsSource, "WKT VLR");

  spec.vlrs = {
      {"LASF_Projection", 34735, geoKeys({{1024, 1}, {3072, 2154}, {4096, 5720}, {3076, 9001}, {4099, 9001}})}};
  writeBytes(dir / "geotiff.las", buildLas(spec, pts));
  auto gt = openPointCloud(dir / "geotiff.las");
  EXPECT_EQ(gt->info().crsWkt, "EPSG:2154+5720");
  EXPECT_EQ(gt->info().crsSource, "GeoTIFF keys");
  EXPECT_EQ(gt->info().horizontalUnitCode, 9001);
  EXPECT_EQ(gt->info().verticalUnitCode, 9001);

  spec.vlrs = {{"LASF_Projection", 34735, geoKeys({{1024, 2}, {2048, 4326}})}};
  writeBytes(dir / "geog.las", buildLas(spec, pts));
  EXPECT_EQ(openPointCloud(dir / "geog.las")->info().crsWkt, "EPSG:4326");

  spec.vlrs = {{"LASF_Projection", 34735, geoKeys({{1024, 1}, {3072, 32767}})}};
  writeBytes(dir / "user.las", buildLas(spec, pts));
  auto user = openPointCloud(dir / "user.las");
  EXPECT_TRUE(user->info().crsWkt.empty()) << "a user-defined GeoTIFF CRS is not guessed";
  ASSERT_FALSE(user->info().notes.empty());
  EXPECT_NE(user->info().notes[0].find("user-defined"), std::string::npos);

  // An empty WKT (warsaw_small.las holds "''") counts as no CRS, and GeoTIFF keys are used.
  spec.vlrs = {{"LASF_Projection", 2112, std::string("''\0", 3)}, {"LASF_Projection", 34735, geoKeys({{3072, 2180}})}};
  writeBytes(dir / "emptywkt.las", buildLas(spec, pts));
  auto empty = openPointCloud(dir / "emptywkt.las");
  EXPECT_EQ(empty->info().crsWkt, "EPSG:2180");
  ASSERT_FALSE(empty->info().notes.empty());
  EXPECT_NE(empty->info().notes[0].find("empty"), std::string::npos);

  // LAS 1.4 WKT in an EVLR after the points.
  spec.versionMinor = 4;
  spec.pointFormat = 6;
  const auto pts6 = makePoints(6, 5, 2);
  spec.vlrs = {{"LASF_Projection", 2112, wkt, true}};
  writeBytes(dir / "evlr.las", buildLas(spec, pts6));
  auto evlr = openPointCloud(dir / "evlr.las");
  EXPECT_EQ(evlr->info().crsWkt, wkt);
  EXPECT_EQ(evlr->info().crsSource, "WKT EVLR");
  EXPECT_EQ(readAllPoints(*evlr).size(), 5u) << "EVLRs after the points do not count as point data";
}

TEST(LasReader, BadInputGivesClearErrors) {
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  LasSpec spec;
  const auto pts = makePoints(3, 20, 5);
  const auto good = buildLas(spec, pts);

  // Truncated in the middle of the point records.
  writeBytes(dir / "truncated.las", std::vector<char>(good.begin(), good.end() - 50));
  auto msg = openError(dir / "truncated.las");
  EXPECT_NE(msg.find("truncated.las"), std::string::npos) << msg;
  EXPECT_NE(msg.find("number of point records (20)"), std::string::npos) << msg; // names the header field
  EXPECT_NE(msg.find("the file holds: 18 complete point records"), std::string::npos) << msg;

  // Truncated inside the header.
  writeBytes(dir / "short.las", std::vector<char>(good.begin(), good.begin() + 100));
  msg = openError(dir / "short.las");
  EXPECT_NE(msg.find("header truncated"), std::string::npos) << msg;

  // Wrong signature.
  LasSpec wrongSig = spec;
  wrongSig.signature = "LASX";
  writeBytes(dir / "sig.las", buildLas(wrongSig, pts));
  msg = openError(dir / "sig.las");
  EXPECT_NE(msg.find("signature is 'LASX', expected 'LASF'"), std::string::npos) << msg;

  // Header count larger than the file holds.
  LasSpec tooMany = spec;
  tooMany.legacyCountOverride = 1000;
  writeBytes(dir / "count.las", buildLas(tooMany, pts));
  msg = openError(dir / "count.las");
  EXPECT_NE(msg.find("number of point records (1000)"), std::string::npos) << msg;

  // Point record length smaller than the format needs.
  LasSpec shortRecord = spec;
  shortRecord.recordLengthOverride = 28; // format 3 needs 34
  writeBytes(dir / "reclen.las", buildLas(shortRecord, pts));
  msg = openError(dir / "reclen.las");
  EXPECT_NE(msg.find("point record length 28 is smaller than the 34 bytes point data format 3 needs"),
            std::string::npos)
      << msg;

  // NaN and infinite scale factors or offsets would make every coordinate non-finite.
  LasSpec nanScale = spec;
  nanScale.scale[1] = std::nan("");
  writeBytes(dir / "nan.las", buildLas(nanScale, pts));
  msg = openError(dir / "nan.las");
  EXPECT_NE(msg.find("scale factor for y"), std::string::npos) << msg;
  LasSpec infOffset = spec;
  infOffset.offset[2] = INFINITY;
  writeBytes(dir / "inf.las", buildLas(infOffset, pts));
  msg = openError(dir / "inf.las");
  EXPECT_NE(msg.find("offset for z is not a finite number"), std::string::npos) << msg;

  // Empty cloud.
  writeBytes(dir / "empty.las", buildLas(spec, {}));
  msg = openError(dir / "empty.las");
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;

  // Unsupported point format and version.
  auto bytes = good;
  bytes[104] = 11;
  writeBytes(dir / "format11.las", bytes);
  msg = openError(dir / "format11.las");
  EXPECT_NE(msg.find("point data format 11 (expected 0 to 10)"), std::string::npos) << msg;
  bytes = good;
  bytes[25] = 5;
  writeBytes(dir / "v15.las", bytes);
  msg = openError(dir / "v15.las");
  EXPECT_NE(msg.find("unsupported LAS version 1.5"), std::string::npos) << msg;

  // A VLR whose length runs into the point data.
  LasSpec vlr = spec;
  vlr.vlrs = {{"LASF_Projection", 34735, geoKeys({{3072, 2154}})}};
  bytes = buildLas(vlr, pts);
  bytes[227 + 20] = 100; // record length after header: 16 -> 100 bytes
  writeBytes(dir / "vlr.las", bytes);
  msg = openError(dir / "vlr.las");
  EXPECT_NE(msg.find("VLR 1 of 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("runs past the start of point data"), std::string::npos) << msg;

  // Compressed bit without a LASzip VLR.
  LasSpec fakeLaz = spec;
  fakeLaz.compressedBit = true;
  writeBytes(dir / "fake.laz", buildLas(fakeLaz, pts));
  msg = openError(dir / "fake.laz");
  if (lazSupported()) {
    EXPECT_NE(msg.find("no LASzip VLR"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("without LAZ support"), std::string::npos) << msg;
  }

  // A .las name on something else.
  writeText(dir / "text.las", "1 2 3\n");
  msg = openError(dir / "text.las");
  EXPECT_NE(msg.find("not a LAS file"), std::string::npos) << msg;
  EXPECT_NE(openError(dir / "missing.las").find("cannot open"), std::string::npos);
}
