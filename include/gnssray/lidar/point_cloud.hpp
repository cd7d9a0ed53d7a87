#pragma once
// Streaming point-cloud input: LAS/LAZ/PCD/PLY/XYZ readers behind one interface, and the
// transformation of the cloud's coordinates (any CRS PROJ knows, or a local ENU frame) to ECEF.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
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
  std::uint64_t pointCount = 0; ///< from the header; 0 when the format does not say (XYZ)
  Eigen::Vector3d minXyz = Eigen::Vector3d::Zero(); ///< header bounds, file CRS units (LAS only)
  Eigen::Vector3d maxXyz = Eigen::Vector3d::Zero();
  bool hasBounds = false;
  /// The file's CRS as a definition PROJ accepts: the OGC WKT of the WKT VLR, or "EPSG:n" /
  /// "EPSG:h+v" built from GeoTIFF keys; empty when the file has none (an empty WKT counts as none).
  std::string crsWkt;
  /// Where crsWkt came from, for messages: "WKT VLR", "WKT EVLR", "GeoTIFF keys", "gnssray ENU
  /// VLR" (LAS), "metadata.referenceSystem" (CityJSON), ...; "" when the file has none.
  std::string crsSource;
  /// EPSG unit codes the file declares with that CRS (LAS GeoTIFF keys ProjLinearUnitsGeoKey 3076
  /// and VerticalUnitsGeoKey 4099): 9001 metre, 9002 foot, 9003 US survey foot; 0 when not
  /// declared. They override the units of the EPSG CRS (writers pair e.g. a metric state plane
  /// code with US survey feet); a --crs override drops them.
  int horizontalUnitCode = 0;
  int verticalUnitCode = 0;
  /// What only a LAS/LAZ file has: version, point data format (0-10), point record length
  /// (bytes, extra bytes included), compression.
  struct Las {
    int versionMajor = 0;
    int versionMinor = 0;
    int pointFormat = -1;
    int pointRecordLength = 0;
    bool compressed = false; ///< LAZ
  };
  std::optional<Las> las; ///< set by the LAS/LAZ reader only
  /// Things about the file the user should know (an empty WKT VLR, an unusable GeoTIFF key, two
  /// disagreeing point counts); never fatal.
  std::vector<std::string> notes;
};

/// A LAS VLR of gnssray's own (user id "gnssray", record 1) whose payload is "enu:LAT,LON,H":
/// the cloud is in that local ENU frame. Written by the synthetic-scene writer; read as the CRS
/// of a file that has no WKT or GeoTIFF CRS.
inline constexpr const char* kGnssrayVlrUserId = "gnssray";
inline constexpr std::uint16_t kEnuFrameVlrRecordId = 1;

/// Reads points chunk by chunk; never holds the whole file in memory twice.
class PointReader {
public:
  virtual ~PointReader() = default;
  virtual const CloudInfo& info() const = 0;
  /// Fills up to out.size() points; returns how many were read, 0 at the end. Throws InputError
  /// naming the file and the point record on corrupt data (truncated file, NaN coordinates).
  virtual std::size_t read(std::span<LidarPoint> out) = 0;
};

/// One point-cloud format the library reads: its name, its file extensions, how its content is
/// recognised, and its reader. Listed once (src/lidar/point_cloud.cpp); openPointCloud and every
/// message about formats ask the list.
struct PointCloudFormat {
  std::string name;                    ///< "LAS/LAZ", "PLY", "PCD", "XYZ text"
  std::vector<std::string> extensions; ///< lower case with the dot, e.g. ".las", ".laz"
  /// Whether a file's first bytes (up to 16) are this format's signature; always false for a
  /// format without one (text).
  std::function<bool(std::string_view head)> sniff;
  std::function<std::unique_ptr<PointReader>(const std::filesystem::path& path)> open;
};

/// Every format, in the order content is tried.
const std::vector<PointCloudFormat>& pointCloudFormats();

/// Opens a point cloud: the first format whose signature the file's first bytes carry (so a LAS
/// file is read as LAS whatever its name), else the format of its extension (text has none: .xyz,
/// .txt, .csv, .pts read "x y z" or "x,y,z[,class]", an optional header line naming the columns,
/// '#' comments). Throws InputError naming the file and the formats and extensions it knows (also
/// for a cloud without points).
std::unique_ptr<PointReader> openPointCloud(const std::filesystem::path& path);

/// Reads every remaining point of a reader (convenience for small clouds and tests).
std::vector<LidarPoint> readAllPoints(PointReader& reader);

/// Whether this build reads LAZ (CMake option GNSSRAY_WITH_LAZ).
bool lazSupported();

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

/// What a CRS definition is, as PROJ reads it (for writers that must name a CRS's parts).
struct CrsSummary {
  std::string name;        ///< PROJ's name of the CRS
  bool geographic = false; ///< its horizontal part is geographic (degrees)
  std::string horizontal;  ///< the horizontal part: "EPSG:n" when identified, else WKT2
  std::string vertical;    ///< the vertical part ("EPSG:n" or WKT2), "" when it has none
};
/// Describes a CRS given as --crs takes it (EPSG code, "EPSG:h+v", WKT, PROJJSON, PROJ string).
/// Throws InputError when PROJ does not read it as a CRS. "enu:..." frames are not CRSs here.
CrsSummary describeCrs(const std::string& definition);
/// A compound CRS of a horizontal and a vertical one (each as describeCrs gives them): "EPSG:h+v"
/// for two EPSG codes, else its WKT2. Throws InputError when PROJ cannot combine them.
std::string compoundCrs(const std::string& horizontal, const std::string& vertical);

/// Transforms one cloud's file coordinates to ECEF (WGS84, metres).
///
/// Source CRS: CrsOptions::crsOverride, else the file's. Projected and geographic CRSs, compound
/// CRSs with a vertical part, geocentric CRSs and "enu:LAT,LON,H" are accepted; x, y and z may
/// be in metres, feet or US survey feet (z in the horizontal unit unless a vertical CRS or a
/// GeoTIFF vertical unit key says otherwise). Orthometric heights go through the CRS's geoid when
/// PROJ has its grid, else through EGM96 with a warning; never silently as ellipsoidal.
///
/// toEcef() may be called from several threads at once: each concurrent call works on its own
/// PROJ context and operation (cloned from the first, kept in a pool), since PROJ objects are not
/// thread-safe.
class CrsTransformer {
public:
  /// Builds the transformation for a cloud. Throws InputError when the file has no CRS and none
  /// is given (naming both fixes: a CRS in the file, or --crs), or when PROJ rejects the CRS.
  CrsTransformer(const CloudInfo& info, const CrsOptions& options);
  ~CrsTransformer();
  CrsTransformer(CrsTransformer&&) noexcept;
  CrsTransformer& operator=(CrsTransformer&&) noexcept;

  /// Converts points in order: ecef[n] is the ECEF position (m) of points[n]; the spans must have
  /// the same size. `firstRecord` is the 0-based index of points[0] in the file, used to name the
  /// point record in errors. Throws InputError for non-finite coordinates and for points PROJ
  /// cannot transform. Thread-safe; spans of more than 65,536 points are converted in chunks on
  /// the TBB workers (the same positions), and an error names a bad record of the first chunk
  /// that has one.
  void toEcef(std::span<const LidarPoint> points, std::span<Eigen::Vector3d> ecef, std::uint64_t firstRecord = 0) const;

  /// The inverse: fileXyz[n] is the position of ecef[n] (m) in the file's own coordinates and
  /// units (x, y, z as toEcef reads them, heights as heights() reads them), through the inverse of
  /// the same PROJ operation. Thread-safe like toEcef. Throws ProcessingError for a point PROJ
  /// cannot transform (outside the CRS's domain or a grid it needs).
  void fromEcef(std::span<const Eigen::Vector3d> ecef, std::span<Eigen::Vector3d> fileXyz) const;

  /// The heights actually used after resolving HeightMode::Auto and fallbacks.
  HeightMode heights() const;

  /// Human-readable description of the source CRS and of the height handling.
  std::string description() const;
  /// Warnings to show the user (EGM96 fallback and its typical error, ballpark replaced, ...).
  const std::vector<std::string>& warnings() const;

private:
  // toEcef on the calling thread: every coordinate checked, then one PROJ call for the span.
  void toEcefInOrder(std::span<const LidarPoint> points, std::span<Eigen::Vector3d> ecef,
                     std::uint64_t firstRecord) const;

  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
