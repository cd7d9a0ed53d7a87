#pragma once
// A streaming LAS 1.4 writer, point format 6, with per-point float "extra bytes" (LAS 1.4 R15,
// section 2.5.2: an Extra Bytes VLR, user id "LASF_Spec", record 4, one 192-byte descriptor per
// field, data type 9 = float). Used by `gnssray classify` to store the geometry features next to
// the classes. Coordinates are written in the source file's own CRS and units.

#include "gnssray/lidar/point_cloud.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

struct ExtraBytesField {
  std::string name;        ///< at most 32 characters
  std::string description; ///< at most 32 characters
};

struct Las14WriterOptions {
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.001); ///< file units per integer step
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();         ///< file units
  std::string crsWkt; ///< OGC WKT written as a WKT VLR (record 2112); empty writes none
  std::vector<ExtraBytesField> extraFloats;
  std::string systemIdentifier = "gnssray classify";
  std::string generatingSoftware = "gnssray";
};

/// The OGC WKT (WKT1, as LAS 1.4 readers expect) of a CRS definition PROJ accepts ("EPSG:2994",
/// WKT, PROJJSON, a PROJ string); "" for "" and for gnssray's "enu:LAT,LON,H" frames. Throws
/// InputError naming the definition when PROJ rejects it.
std::string crsDefinitionToWkt(const std::string& definition);

/// Writes points as they come; finish() completes the header and renames the file into place.
/// Destroyed without finish(), it leaves no file behind.
class Las14Writer {
public:
  /// Throws ConfigurationError for a bad scale or a name longer than 32 characters.
  Las14Writer(const std::filesystem::path& path, const Las14WriterOptions& options);
  ~Las14Writer();
  Las14Writer(const Las14Writer&) = delete;
  Las14Writer& operator=(const Las14Writer&) = delete;
  /// `extras` holds one value per extra field (NaN where undefined). Throws ProcessingError when a
  /// coordinate does not fit the scaled 32-bit integers.
  void add(const LidarPoint& point, std::span<const float> extras);
  void finish();
  std::uint64_t pointCount() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
