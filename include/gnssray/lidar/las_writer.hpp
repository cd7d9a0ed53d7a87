#pragma once
// The one LAS/LAZ writer (ASPRS LAS 1.2 and 1.4 R15; LAZ through LASzip's format as the Rust crate
// `laz` writes it, the crate the reader decodes with):
//   - point formats 1 (GPS time), 3 (GPS time and RGB) and 6 (the LAS 1.4 base record);
//   - per-point float "extra bytes" after the record (LAS 1.4 only: an Extra Bytes VLR, user id
//     "LASF_Spec", record 4, one 192-byte descriptor per field, data type 9 = float);
//   - the CRS as an OGC WKT VLR ("LASF_Projection", record 2112; LAS 1.4, with the WKT bit of the
//     global encoding) and any other VLRs the caller gives (the synthetic scenes' ENU frame);
//   - LAZ: fixed chunks of points compressed independently (on the worker threads), the chunk
//     table after the last one, the LASzip VLR ("laszip encoded", record 22204), and bit 7 of the
//     point format byte set, as LASzip and laspy read it.
// Points are streamed: memory holds at most a few chunks of encoded records, whatever the file's
// size. Coordinates are written in whatever CRS and units the caller's points are in.

#include "gnssray/lidar/point_cloud.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// A float extra-bytes field of LAS 1.4 (one 4-byte value per point).
struct ExtraBytesField {
  std::string name;        ///< 1-32 characters
  std::string description; ///< at most 32 characters
};

/// A variable length record to write as it is.
struct LasVlrRecord {
  std::string userId; ///< at most 16 characters
  std::uint16_t recordId = 0;
  std::string description; ///< at most 32 characters
  std::string payload;     ///< at most 65535 bytes
};

struct LasFileOptions {
  int versionMinor = 4;                                     ///< LAS 1.2 (2) or 1.4 (4)
  int pointFormat = 6;                                      ///< 1, 3 or 6 (6 needs LAS 1.4)
  bool compressed = false;                                  ///< LAZ instead of LAS
  std::uint32_t lazChunkPoints = 50000;                     ///< points per independently compressed LAZ chunk
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.001); ///< file units per integer step (> 0)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();         ///< file units
  std::uint16_t globalEncoding = 0;                         ///< LAS 1.4 with crsWkt also gets bit 4 (WKT CRS)
  std::string crsWkt;                         ///< OGC WKT written as a WKT VLR (LAS 1.4 only); empty: none
  std::vector<ExtraBytesField> extraFloats;   ///< LAS 1.4 only
  std::vector<LasVlrRecord> vlrs;             ///< further VLRs, written after the CRS and extra bytes
  std::string systemIdentifier = "gnssray";   ///< header field, at most 32 characters kept
  std::string generatingSoftware = "gnssray"; ///< header field, at most 32 characters kept
};

/// Writes points as they come; finish() completes the header (counts, bounds) and renames the
/// file into place (atomic). Destroyed without finish(), it leaves no file behind.
class LasFileWriter {
public:
  /// Throws ConfigurationError for an unsupported version, format or combination (extra bytes or
  /// a WKT in LAS 1.2), a bad scale, a name too long, and LAZ in a build without it.
  LasFileWriter(const std::filesystem::path& path, const LasFileOptions& options);
  ~LasFileWriter();
  LasFileWriter(const LasFileWriter&) = delete;
  LasFileWriter& operator=(const LasFileWriter&) = delete;

  /// Appends points. `extras` holds points.size() x extraFloats.size() values, point by point (NaN
  /// where undefined); `rgb` one 16-bit colour per point for format 3 (empty: black). Return
  /// numbers are clamped to 1..7 (formats 1, 3) or 1..15 (format 6), the number of returns to at
  /// least the return number; formats 1 and 3 keep the low 5 bits of the class. Throws
  /// ProcessingError when a coordinate does not fit the scaled 32-bit integers, or for more
  /// points than LAS 1.2 counts.
  void add(std::span<const LidarPoint> points, std::span<const float> extras = {},
           std::span<const std::array<std::uint16_t, 3>> rgb = {});
  /// Writes what remains (the last LAZ chunks, the chunk table), the header, and commits the file.
  void finish();
  std::uint64_t pointCount() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// The OGC WKT (WKT1, as LAS 1.4 readers expect) of a CRS definition PROJ accepts ("EPSG:2994",
/// WKT, PROJJSON, a PROJ string); "" for "" and for gnssray's "enu:LAT,LON,H" frames. Throws
/// InputError naming the definition when PROJ rejects it.
std::string crsDefinitionToWkt(const std::string& definition);

} // namespace gnssray
