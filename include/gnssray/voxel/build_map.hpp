#pragma once
// Building a voxel map from point clouds in one streaming pass: points are read chunk by chunk,
// transformed to ECEF and binned in parallel (one layer builder per thread, merged at the end),
// so memory follows the number of occupied voxels, not the number of points.

#include "gnssray/core/io.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/voxel/class_map.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// How the points of one input are assigned.
enum class SourceRole : std::uint8_t {
  Classified, ///< by class, through the ClassMap
  Building,   ///< every point to the building layer, except ground-class points (to the terrain)
  Foliage,    ///< every point to the foliage layer, except ground-class points (to the terrain)
};
std::string_view sourceRoleName(SourceRole role); ///< "classified", "building", "foliage"

/// File coordinates -> ECEF (m): out[n] is the ECEF position of in[n]; firstRecord is the 0-based
/// index of in[0] in its source, for error messages. Throws InputError for points that cannot be
/// transformed.
using PointTransform =
    std::function<void(std::span<const LidarPoint> in, std::span<Eigen::Vector3d> out, std::uint64_t firstRecord)>;

/// One input of buildMap(): a serial reader of points in the file's own coordinates and a
/// factory of transformations to ECEF. openLidarSource() makes one from a file; tests make them
/// from synthetic points.
struct MapSource {
  std::string name;   ///< file path or label, for provenance and error messages
  std::string format; ///< e.g. "LAS 1.4 point format 6"
  std::string crsDescription;
  std::string crsText; ///< WKT, EPSG code or override text of the source CRS
  SourceRole role = SourceRole::Classified;
  std::uint64_t pointCount = 0; ///< from the header; 0 when unknown (progress and memory estimate)
  /// ECEF (m) of the corners of the header's bounding box (8 of them), empty when unknown.
  /// Used for the anchor and the memory estimate before any point is read.
  std::vector<Eigen::Vector3d> cornersEcef;
  std::vector<std::string> warnings; ///< from the CRS set-up, passed on to the summary
  /// Fills up to out.size() points; returns how many, 0 at the end. Called from one thread at a
  /// time, in order.
  std::function<std::size_t(std::span<LidarPoint> out)> read;
  /// Makes a transformation; called once per worker thread, each result used by one thread.
  std::function<PointTransform()> makeTransform;
  /// Starts reading again from the first point; empty when the source cannot be re-read. Used
  /// for a second pass when the first found outliers or a header whose bounds mislead.
  std::function<void()> rewind;
};

/// Parameters of buildMap().
struct BuildOptions {
  double voxelSizeM = 0.5;   ///< voxel edge (m), 0.05 to 10
  double terrainCellM = 1.0; ///< terrain cell edge (m), 0.1 to 100
  ClassMap classMap = ClassMap::asprsDefault();
  /// Memory budget (bytes); nullopt: MemAvailable from /proc/meminfo (no check when unknown).
  std::optional<std::uint64_t> maxMemoryBytes;
  unsigned threads = 0;              ///< worker threads, 0 for all cores (at most the core count)
  std::size_t chunkPoints = 1 << 16; ///< points per chunk handed to a worker
  std::size_t stagingKeys = 1 << 20; ///< per-thread, per-layer staging buffer (8 bytes each)
  /// Forces the anchor (ECEF, m), e.g. to align two maps; nullopt: the data's lower centre
  /// snapped to a multiple of the voxel size on each axis.
  std::optional<Eigen::Vector3d> anchorEcef;
  ProgressFn progress; ///< points read so far / total from the headers (0 when unknown)
  /// Outliers: points are grouped into clusters of cubes of this edge (m, local ENU frame at the
  /// data) that touch (26 neighbours), so two clusters are at least this far apart. A cluster
  /// other than the largest holding at most outlierMaxFraction of all points, and holding
  /// points for a layer or the terrain, is an outlier cluster: reported, and left out of the
  /// layers, the terrain and the anchor unless keepOutliers.
  double outlierDistanceM = 50.0;
  double outlierMaxFraction = 0.001; ///< of the points read (0 to 1)
  bool keepOutliers = false;
};

/// Upper bound of the memory a build needs, from header point counts and bounds (or, once a pass
/// has measured them, the points' own bounds).
struct MemoryEstimate {
  std::uint64_t points = 0;       ///< sum of header point counts
  std::uint64_t boxCells = 0;     ///< voxels in the data's bounding box (0 when unknown)
  std::uint64_t voxelBound = 0;   ///< min(points, 2 layers x box cells), summed over threads
  std::uint64_t terrainCells = 0; ///< terrain cells in the bounding box (or points when unknown)
  std::uint64_t bytes = 0;        ///< total upper bound (bytes)
};

/// A cluster of points isolated from the rest (see BuildOptions::outlierDistanceM).
struct OutlierCluster {
  std::uint64_t points = 0;     ///< points of the cluster, ignored classes included
  std::uint64_t keptPoints = 0; ///< of which would go to a layer or the terrain
  Geodetic centre;              ///< mean position (WGS84, ellipsoidal height)
  double distanceM = 0.0;       ///< from the centre of the largest cluster (m)
};

/// What a build did, for the voxelize summary.
struct BuildSummary {
  std::uint64_t pointsRead = 0;
  std::array<std::uint64_t, 256> pointsPerClass{};
  std::array<std::uint64_t, kLayerRoleCount> pointsPerLayer{}; ///< points binned into each layer, by role
  std::uint64_t groundPoints = 0;                              ///< points into the terrain model
  std::uint64_t ignoredPoints = 0;
  std::array<std::size_t, kLayerRoleCount> voxelsPerLayer{}; ///< by role
  std::optional<GeodeticBox> pointExtent;                    ///< of the points kept (layers and terrain)
  Eigen::Vector3d anchorEcef = Eigen::Vector3d::Zero();
  Geodetic anchor;
  std::size_t terrainCells = 0;         ///< cells in the terrain extent
  std::size_t terrainMeasuredCells = 0; ///< of which had ground points
  double seconds = 0.0;                 ///< wall-clock time of the build
  std::uint64_t peakRssBytes = 0;       ///< peak resident memory of the process (getrusage)
  MemoryEstimate estimate;
  std::optional<std::uint64_t> availableBytes; ///< the budget checked against
  unsigned threads = 0;
  std::vector<OutlierCluster> outliers; ///< isolated clusters found (left out unless kept)
  std::uint64_t outlierPoints = 0;      ///< points left out as outliers (0 with keepOutliers)
  unsigned passes = 1;                  ///< passes over the points (2 after outliers or a bad header)
  std::vector<std::string> warnings;
};

struct BuildResult {
  VoxelMap map;
  BuildSummary summary;
};

/// Estimates the memory of a build (bytes). See docs/voxelize.md for the terms.
MemoryEstimate estimateBuildMemory(const std::vector<MapSource>& sources, const BuildOptions& options,
                                   unsigned threads);

/// Builds a map from the sources in one pass. Throws ConfigurationError for bad options,
/// ProcessingError when the estimate exceeds the memory budget (with both numbers) or a point
/// lies beyond the grid's index range, and the sources' InputErrors.
BuildResult buildMap(std::vector<MapSource> sources, const BuildOptions& options);

/// MemAvailable from /proc/meminfo (bytes), nullopt when unknown.
std::optional<std::uint64_t> availableMemoryBytes();
/// Peak resident set size of this process so far (bytes, getrusage ru_maxrss).
std::uint64_t peakResidentBytes();

/// The lower centre of a set of ECEF points, snapped to a multiple of the voxel size on each
/// ECEF axis: the mean latitude/longitude at the lowest ellipsoidal height.
Eigen::Vector3d lowerCentreAnchor(std::span<const Eigen::Vector3d> ecef, double voxelSizeM);

/// A source over one lidar file: openPointCloud() and a CrsTransformer per thread. Throws
/// InputError when the file cannot be opened or has no usable CRS (naming --crs).
MapSource openLidarSource(const std::filesystem::path& path, SourceRole role, const CrsOptions& crs);

} // namespace gnssray
