#pragma once
// Synthetic lidar scenes with known geometry, for tests with closed-form answers and for
// benchmarks: a wall, a street canyon, a foliage slab, a gantry like the NASA lander facility,
// a forest corridor like the NASA pipeline site, and a large forest at the NASA forecast scale.
//
// Points are classified (ASPRS: 2 ground, 5 high vegetation, 6 building) and given in a local
// frame `enu:LAT,LON,H`: x east, y north, z up, metres, about a WGS84 origin (default
// defaultSceneOrigin()). Every solid is sampled on one regular lattice of spacing `spacingM`
// (points at (n + 1/2) * spacing on each axis), keeping each lattice point inside the solid
// (foliage: with probability `fill`, decided by a hash of the lattice point and the seed, so a
// scene is reproducible and overlapping crowns never duplicate a point). With spacing <= voxel/2
// the lattice's covering radius (sqrt(3)/2 * spacing) is below a voxel's inradius, so every
// voxel whose inscribed ball lies inside a solid (fill 1) holds a point: that is what makes the
// tests' closed-form bounds rigorous.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/voxel/voxel_layer.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

inline constexpr std::uint8_t kClassGround = 2;
inline constexpr std::uint8_t kClassHighVegetation = 5;
inline constexpr std::uint8_t kClassBuilding = 6;

/// A synthetic point in the scene's ENU frame (m): x east, y north, z up.
struct ScenePoint {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  std::uint8_t classification = 0;
};

/// Receives generated points in batches (the generators never hold a whole scene).
class PointSink {
public:
  virtual ~PointSink() = default;
  virtual void add(std::span<const ScenePoint> points) = 0;
};

/// Collects points in memory.
class PointCollector : public PointSink {
public:
  void add(std::span<const ScenePoint> points) override {
    m_points.insert(m_points.end(), points.begin(), points.end());
  }
  const std::vector<ScenePoint>& points() const { return m_points; }

private:
  std::vector<ScenePoint> m_points;
};

/// One parameter of a scene kind.
struct SceneParam {
  std::string name; ///< e.g. "height"
  double value;     ///< default
  std::string help; ///< meaning and unit
};

/// A scene kind and its parameters.
struct SceneKind {
  std::string name;
  std::string summary;
  std::vector<SceneParam> params;
};

/// Every kind: wall, canyon, slab, gantry, corridor, large.
const std::vector<SceneKind>& sceneKinds();
/// The kind of that name. Throws ConfigurationError listing the kinds.
const SceneKind& sceneKind(std::string_view name);

/// The default ENU origin: NASA Langley Research Center, Hampton VA (37.0861 N, 76.3799 W,
/// 0 m above the ellipsoid); any origin may be given.
Geodetic defaultSceneOrigin();

/// What to generate.
struct SceneRequest {
  std::string kind;
  std::map<std::string, double> params; ///< overrides of the kind's defaults
  double spacingM = 0.25;               ///< sample lattice spacing (m) for solids; <= voxel / 2
  double groundSpacingM = 0.5;          ///< spacing (m) of the ground points (class 2, z = 0)
  bool ground = true;                   ///< emit ground points
  std::uint64_t seed = 1;               ///< tree placement and foliage thinning
};

/// What was generated.
struct SceneSummary {
  std::uint64_t points = 0;
  std::map<std::uint8_t, std::uint64_t> perClass;
  Eigen::Vector3d minEnu = Eigen::Vector3d::Zero(); ///< bounds of the points (m)
  Eigen::Vector3d maxEnu = Eigen::Vector3d::Zero();
};

/// Generates a scene into a sink, column by column. Throws ConfigurationError for an unknown kind, an
/// unknown parameter or a value out of range.
SceneSummary generateScene(const SceneRequest& request, PointSink& sink);

/// "enu:LAT,LON,H" for an origin (degrees to 9 decimals, metres to 4, trailing zeros removed).
std::string enuFrameString(const Geodetic& origin);
/// Parses "enu:LAT,LON,H" (the "enu:" prefix optional). Throws ConfigurationError.
Geodetic parseEnuFrameString(const std::string& text);

/// The layer a scene class goes to: 6 building; 3, 4, 5 (vegetation) foliage; others none
/// (ground is terrain, not an obstacle layer).
std::optional<Layer> sceneLayerOfClass(std::uint8_t classification);

/// The grid used for voxelized scenes: ECEF-aligned, anchored at the ENU origin's ECEF position.
GridFrame sceneGrid(const Geodetic& origin, double voxelSizeM);

/// Voxelizes scene points (ENU about `origin`) into the layers of a grid, streaming.
class SceneVoxelizer : public PointSink {
public:
  SceneVoxelizer(const Geodetic& origin, const GridFrame& frame);
  void add(std::span<const ScenePoint> points) override;
  /// Finishes the map's standard layers (building, foliage); the voxelizer is left empty.
  std::vector<MapLayer> build();

private:
  EnuFrame m_enu;
  GridFrame m_frame;
  std::array<VoxelLayerBuilder, kLayerRoleCount> m_builders; ///< one per role
};

/// A scene voxelized directly, without a file (tests and benchmarks).
struct SceneLayers {
  Geodetic origin;
  EnuFrame enu;
  GridFrame frame;
  std::vector<MapLayer> layers; ///< the standard layers
  SceneSummary summary;
  /// The layer of a role.
  const VoxelLayer& layer(Layer role) const;
};
SceneLayers voxelizeScene(const SceneRequest& request, const Geodetic& origin, double voxelSizeM);

} // namespace gnssray
