#pragma once
// Streaming point-cloud input: LAS/LAZ/PCD/PLY/XYZ readers behind one interface, and the
// transformation of the cloud's coordinates (any CRS PROJ knows, or a local ENU frame) to ECEF.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// One point as stored in the file, scale and offset applied (double precision), in the file's
/// own CRS and units (metres, feet or US survey feet; heights as the file has them).
struct LidarPoint {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  std::uint8_t classification = 0; ///< ASPRS class (0-255 for point formats 6-10)
  std::uint8_t returnNumber = 0;
  std::uint8_t numberOfReturns = 0;
  std::uint16_t intensity = 0;
};

/// What a reader knows about its file before reading the points.
struct CloudInfo {
  std::filesystem::path path;
  std::string format;           ///< e.g. "LAS 1.4 point format 6", "LAZ 1.2 point format 1", "PCD", "XYZ"
  std::uint64_t pointCount = 0; ///< from the header; 0 when the format does not say
  Eigen::Vector3d minXyz = Eigen::Vector3d::Zero(); ///< header bounds, file CRS units (LAS only)
  Eigen::Vector3d maxXyz = Eigen::Vector3d::Zero();
  bool hasBounds = false;
  std::string crsWkt;    ///< from the OGC WKT VLR, or built from GeoTIFF keys; empty if none
  std::string crsSource; ///< "WKT VLR", "GeoTIFF keys", or "" when the file has none
};

/// Reads points chunk by chunk; never holds the whole file in memory twice.
class PointReader {
public:
  virtual ~PointReader() = default;
  virtual const CloudInfo& info() const = 0;
  /// Fills up to out.size() points; returns how many were read, 0 at the end. Throws InputError
  /// naming the file and the point record on corrupt data (truncated file, NaN coordinates).
  virtual std::size_t read(std::span<LidarPoint> out) = 0;
};

/// Opens a point cloud by content and extension: .las, .laz, .pcd, .ply, .xyz/.txt/.csv.
/// Throws InputError naming the file and what was expected.
std::unique_ptr<PointReader> openPointCloud(const std::filesystem::path& path);

/// How to read the heights (z) of a cloud.
enum class HeightMode {
  Auto,        ///< orthometric when the CRS has a vertical datum or is a projected national grid
  Ellipsoidal, ///< z is height above the ellipsoid of the CRS's datum
  Orthometric, ///< z is height above a geoid: converted through the CRS's geoid or EGM96
};

/// Options for a cloud's coordinates.
struct CrsOptions {
  /// Overrides the file's CRS: an EPSG code ("EPSG:2154"), WKT, PROJJSON, a PROJ string, or
  /// "enu:LAT,LON,H" for a local metric frame (x east, y north, z up about that WGS84 origin).
  std::string crsOverride;
  HeightMode heights = HeightMode::Auto;
};

/// Transforms one cloud's file coordinates to ECEF (WGS84, metres).
class CrsTransformer {
public:
  /// Builds the transformation for a cloud. Throws InputError when the file has no CRS and none
  /// is given (naming both fixes: a CRS in the file, or --crs), or when PROJ rejects the CRS.
  CrsTransformer(const CloudInfo& info, const CrsOptions& options);
  ~CrsTransformer();
  CrsTransformer(CrsTransformer&&) noexcept;
  CrsTransformer& operator=(CrsTransformer&&) noexcept;

  /// Converts points in place order: ecef[n] is the ECEF position (m) of points[n].
  /// Throws InputError for points PROJ cannot transform.
  void toEcef(std::span<const LidarPoint> points, std::span<Eigen::Vector3d> ecef) const;

  /// Human-readable description of the source CRS and of the height handling.
  std::string description() const;
  /// Warnings to show the user (EGM96 fallback and its typical error, ballpark replaced, ...).
  const std::vector<std::string>& warnings() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
