#pragma once
// Wall planes fitted to the building voxels of a map, so that lidar-only maps get the single-bounce
// reflections of Nagai et al. (docs/mesh.md, "Reflections off voxel walls"). The exposed faces of the
// building voxels (a face whose neighbour across it is empty) get a normal from the faces around
// them; near-vertical ones are grown into planar regions (face-adjacent, within a distance of the
// region's least-squares vertical plane measured in voxels, and an angle); each region becomes one
// facet: its plane, normal out of the building, and a polygon of rectangles covering its faces. The
// facets are returned as a CityMesh (one MeshFacet per plane) in the ENU frame of the map's
// anchor, so the reflection search of the mesh module (ReflectionFinder) takes them unchanged.

#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <cstdint>
#include <memory>

namespace gnssray {

/// What fitWallPlanes does. Distances are in voxel edge lengths where they say so, else metres.
struct WallPlaneOptions {
  /// A face joins a plane when its centre lies within this many voxel edges of the plane. The
  /// faces of a voxelized flat wall lie within half a voxel of it (a face of axis a is at most
  /// size/2 * |n . a| <= size/2 from the surface it approximates), so 0.5 keeps a whole wall and a
  /// little more than 0.5 tolerates noise.
  double toleranceVoxels = 0.6;
  /// ... and its estimated normal within this angle of the plane's (deg).
  double maxAngleDeg = 25.0;
  /// Faces whose estimated normal is farther than this from horizontal are roof or floor faces,
  /// not walls (deg). The planes themselves are vertical: a 0.25 - 1 m grid cannot resolve a
  /// wall's lean, and a 3-D fit lets the staircase of a short wall tilt it.
  double maxTiltDeg = 30.0;
  /// Planes with a smaller area (faces projected on the plane, m^2) are dropped.
  double minAreaM2 = 10.0;
  /// Neighbourhood of a face's normal estimate: faces of voxels within this many voxels
  /// (Chebyshev distance), 1 to 4.
  int normalRadiusVoxels = 2;
  /// WallPlaneReflections only: fit the planes to, and occlude the reflection search with, the
  /// building voxels filled down to the ground (solidBuildings). Airborne lidar samples roofs and
  /// hardly any wall, so its building layer is a sheet at roof height whose edges are the only
  /// vertical faces; filled, every roof edge becomes a wall down to the terrain.
  bool fillToGround = false;
};

/// What fitWallPlanes found.
struct WallPlaneStats {
  std::uint64_t buildingVoxels = 0;
  std::uint64_t exposedFaces = 0; ///< faces of building voxels with an empty neighbour
  std::uint64_t wallFaces = 0;    ///< of those, with a near-vertical estimated normal
  std::uint64_t regions = 0;      ///< planar regions grown
  std::uint64_t planes = 0;       ///< regions kept (area and tilt)
  std::uint64_t facesInPlanes = 0;
};

/// CityMesh::format of the meshes fitWallPlanes makes.
inline constexpr const char* kWallPlaneFormat = "voxel planes";

/// Fits wall planes to the voxels of every Building-role layer of `map`. The result is a CityMesh
/// in the ENU frame of the map's anchor (CityMesh::frame) with one facet (SurfaceKind::Wall,
/// object 0 "building voxels") per plane: MeshFacet::normal points out of the building (toward the
/// empty side of its faces) and is horizontal in that frame, MeshFacet::point is the centroid of its face centres,
/// areaM2 the area of its faces projected on the plane, nonPlanarityM the largest distance of a face centre from the
/// plane. Its triangles cover the faces' extent along the wall in strips one voxel wide (merged where they have the
/// same height range). The same map gives the same planes whatever the number of threads (the normal estimates are
/// computed in parallel, one face each; the growing is sequential in a fixed order). Throws ConfigurationError for
/// options out of range.
CityMesh fitWallPlanes(const VoxelMap& map, const WallPlaneOptions& options = {}, WallPlaneStats* stats = nullptr);

/// A map of one layer, "building": the map's building voxels and, below each, every voxel down to
/// the terrain along the local vertical (the map's terrain model; where it has none, the lowest
/// building voxel's height). Grid and terrain as the map's.
VoxelMap solidBuildings(const VoxelMap& map);

/// Reflections off wall planes fitted to a map: the planes (fitWallPlanes), a ReflectionFinder
/// over them whose direct path and legs are occluded by the map's building voxels and, when
/// given, by a city model. The legs are tested up to and from the point one voxel edge in front
/// of the reflection point (the plane cuts through the outermost voxels of a slanted wall).
/// The map, caster and scene must outlive it.
class WallPlaneReflections {
public:
  WallPlaneReflections(const VoxelMap& map, const VoxelRaycaster& caster, const MeshScene* mesh = nullptr,
                       const WallPlaneOptions& planeOptions = {}, const ReflectionOptions& options = {});
  ~WallPlaneReflections();
  WallPlaneReflections(const WallPlaneReflections&) = delete;
  WallPlaneReflections& operator=(const WallPlaneReflections&) = delete;

  const CityMesh& planes() const;
  /// The building voxels the planes were fitted to and the search is occluded by: the map's, or
  /// solidBuildings(map) with WallPlaneOptions::fillToGround.
  const VoxelRaycaster& occluder() const;
  /// Sets CityMesh::path of the planes (empty by default): formatMeshRaysJson prints it as "mesh".
  void setPath(const std::filesystem::path& path);
  const WallPlaneStats& stats() const;
  const ReflectionFinder& finder() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
