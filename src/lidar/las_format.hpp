#pragma once
// The LAS 1.0-1.4 format: public header, VLRs and EVLRs, the CRS they carry (OGC WKT or GeoTIFF
// keys), and the decoding of raw point records (shared by LAS and LAZ). Private to the lidar module.

#include "gnssray/lidar/point_cloud.hpp"
#include "lidar/byte_source.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gnssray::lidar {

/// Minimum point record length (bytes) of each LAS point data format 0-10.
inline constexpr std::array<int, 11> kLasMinRecordLength = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

/// A variable length record (or extended VLR) of interest. Only the records gnssray uses keep
/// their payload (projection records and the LASzip record); others are skipped.
struct LasVlr {
  std::string userId;
  std::uint16_t recordId = 0;
  bool extended = false;
  std::vector<std::byte> data;
};

struct LasHeader {
  int versionMajor = 1;
  int versionMinor = 0;
  std::uint16_t headerSize = 0;
  std::uint32_t offsetToPointData = 0;
  std::uint32_t vlrCount = 0;
  int pointFormat = 0;
  bool compressed = false;
  std::uint16_t recordLength = 0;
  std::uint64_t pointCount = 0;
  std::array<double, 3> scale{};
  std::array<double, 3> offset{};
  std::array<double, 3> minXyz{};
  std::array<double, 3> maxXyz{};
  std::uint64_t evlrStart = 0;
  std::uint32_t evlrCount = 0;
  std::vector<LasVlr> vlrs;
  std::vector<std::string> notes;

  const LasVlr* find(const std::string& userId, std::uint16_t recordId) const;
};

/// Parses and validates the header, VLRs and EVLRs. Throws InputError (file, what was expected)
/// for a wrong signature, an unsupported version or point format, a record length below the
/// format's minimum, bad scale factors, VLRs overrunning the point data, or (uncompressed files)
/// more points declared than the file holds.
LasHeader parseLasHeader(ByteSource& source);

/// The CRS of a parsed header, as CloudInfo fields (crsWkt, crsSource, unit codes, notes).
void crsFromHeader(const LasHeader& header, CloudInfo& info);

/// Builds a PROJ definition from GeoTIFF GeoKeyDirectory (34735) keys with their double (34736)
/// and ASCII (34737) parameters. Returns "" (and a note) when the keys do not name a usable CRS.
std::string crsFromGeoTiffKeys(std::span<const std::byte> directory, int& horizontalUnitCode, int& verticalUnitCode,
                               std::vector<std::string>& notes);

/// How to turn raw point records into LidarPoints.
struct LasRecordLayout {
  int pointFormat = 0;
  std::size_t recordLength = 0;
  std::array<double, 3> scale{};
  std::array<double, 3> offset{};
};

/// Decodes `count` consecutive raw records (recordLength bytes each) into out[0..count).
void decodeLasRecords(const std::byte* records, std::size_t count, const LasRecordLayout& layout, LidarPoint* out);

/// A reader over a LAS or LAZ source (the header tells which).
std::unique_ptr<PointReader> makeLasReader(std::unique_ptr<ByteSource> source, const std::filesystem::path& path);

} // namespace gnssray::lidar
