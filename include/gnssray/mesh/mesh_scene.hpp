#pragma once
// A city model as an Embree 3 scene (occlusion and first hit) and the single-bounce specular
// reflection test of Nagai et al. ("Evaluating GNSS Navigation Availability in 3-D Mapped Urban
// Environments"). Everything is in the model's local ENU frame (CityMesh::frame, m).

#include "gnssray/mesh/mesh.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace gnssray {

/// What a ray crosses of the foliage objects of a mesh.
struct MeshFoliageCrossing {
  double depthM = 0.0;                                     ///< path length inside foliage (m)
  double firstM = std::numeric_limits<double>::infinity(); ///< distance to the first foliage surface (m)
  std::uint32_t surfaces = 0;                              ///< foliage surfaces crossed
};

/// A ray that meets an unpaired foliage surface (a canopy given as an open surface) counts at
/// least this depth (m), as addMeshToSkyRaster counts open walls.
inline constexpr double kOpenFoliageDepthM = 1.0;

/// The triangles of a CityMesh in Embree BVHs, one per object role: the obstacles (every
/// triangle of a model whose objects are all obstacles, as before roles existed) answer
/// occluded, firstHit and occludedMany; the foliage answers foliageCrossing; the terrain joins the
/// obstacles in firstSurfaceHit. Thread-safe for queries after construction.
class MeshScene {
public:
  /// Builds the BVHs (the mesh must outlive the scene). Throws ProcessingError when Embree fails.
  explicit MeshScene(const CityMesh& mesh);
  ~MeshScene();
  MeshScene(const MeshScene&) = delete;
  MeshScene& operator=(const MeshScene&) = delete;

  const CityMesh& mesh() const { return *m_mesh; }

  /// Whether the segment origin + t dir, tNear < t < tFar (m, dir a unit vector in the local
  /// frame), meets any triangle.
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar = 1e30,
                double tNear = 0.0) const;

  struct Hit {
    double distanceM = 0.0;     ///< along the ray (m)
    std::uint32_t triangle = 0; ///< index into CityMesh::triangles
    std::uint32_t facet = 0;    ///< index into CityMesh::facets
  };
  /// The nearest triangle along the ray, if any.
  std::optional<Hit> firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar = 1e30,
                              double tNear = 0.0) const;

  /// Occlusion of many rays from one origin (dirs unit vectors, unbounded): blocked[i] is 1 when
  /// dirs[i] meets a triangle, else 0.
  void occludedMany(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& dirs,
                    std::vector<std::uint8_t>& blocked) const;

  /// The nearest obstacle or terrain triangle along the ray: what a receiver stands on, seen from
  /// above (a roof or wall of an obstacle, a GroundSurface, a terrain object).
  std::optional<Hit> firstSurfaceHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar = 1e30,
                                     double tNear = 0.0) const;

  /// The foliage along origin + t dir, 0 < t < tFar (dir a unit vector, local frame): surfaces
  /// met in order, each entering the foliage when the ray runs against its facet's (outward)
  /// normal and leaving it otherwise; a ray that starts inside counts from 0, an entry without an
  /// exit counts kOpenFoliageDepthM. At most 64 surfaces are followed.
  MeshFoliageCrossing foliageCrossing(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                      double tFar = 1e30) const;

  /// Whether the mesh has foliage or terrain triangles (foliageCrossing, firstSurfaceHit differ
  /// from the obstacles' answers only then).
  bool hasFoliage() const;
  bool hasTerrain() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  const CityMesh* m_mesh;
};

/// How a satellite's signal reaches the receiver, one bounce considered.
enum class PathVerdict : std::uint8_t {
  Los,           ///< direct path clear, no specular reflection reaches the receiver
  Nlos,          ///< direct path blocked, no reflection
  LosMultipath,  ///< direct path clear and a reflected path too
  NlosReflected, ///< direct path blocked, a reflected path arrives
};
const char* pathVerdictName(PathVerdict verdict);

struct ReflectionOptions {
  /// Facets whose reflection point is farther than this from the receiver are not candidates (m).
  double maxDistanceM = 300.0;
  /// Only facets within this angle of vertical (deg) reflect: walls, not roofs or ground.
  double maxWallTiltDeg = 30.0;
  /// Cell size of the horizontal grid indexing facets (m).
  double gridCellM = 25.0;
};

struct PathResult {
  PathVerdict verdict = PathVerdict::Los;
  bool directBlocked = false;
  /// Best (shortest extra path) reflection, when one exists.
  bool reflected = false;
  std::uint32_t facet = 0;                         ///< reflecting facet (CityMesh::facets)
  Eigen::Vector3d point = Eigen::Vector3d::Zero(); ///< reflection point, local ENU (m)
  double extraPathM = 0.0;                         ///< reflected minus direct path length (m)
  int reflections = 0;                             ///< how many facets give a valid reflection
};

/// The facets that may reflect toward one receiver (ReflectionFinder::candidates).
struct ReflectionCandidates {
  Eigen::Vector3d receiver = Eigen::Vector3d::Zero(); ///< local ENU (m)
  struct Facet {
    std::uint32_t index = 0;                           ///< CityMesh::facets
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< unit normal turned toward the receiver
    double distanceM = 0.0;                            ///< receiver's distance to the facet's plane (m)
    Eigen::Vector3d boxMin = Eigen::Vector3d::Zero();  ///< the facet's bounding box (m)
    Eigen::Vector3d boxMax = Eigen::Vector3d::Zero();
  };
  std::vector<Facet> facets;
  std::size_t size() const { return facets.size(); }
};

/// Something besides a MeshScene that blocks straight segments (the building voxels of a map, or a
/// city model in another frame), queried in the local ENU frame of the facets a ReflectionFinder
/// searches (m).
class SegmentOccluder {
public:
  virtual ~SegmentOccluder() = default;
  /// Whether origin + t dir, 0 < t < tFar (dir a unit vector; tFar may be infinite), is blocked.
  virtual bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar) const = 0;
};

/// Single-bounce specular reflections (Nagai et al.): for each candidate facet the receiver is
/// mirrored across the facet's plane; the reflection point is where the line from the mirrored
/// receiver toward the satellite meets the plane; it counts when it lies inside the facet and
/// both legs (receiver -> point, point -> satellite) are unobstructed. The satellite is taken as
/// infinitely far (parallel incoming rays; the error is below 1e-6 of the extra path at GNSS
/// ranges). Candidate facets come from a horizontal grid, gathered once per receiver.
class ReflectionFinder {
public:
  ReflectionFinder(const MeshScene& scene, const ReflectionOptions& options = {});

  /// Facets from `facets` (planes fitted to a voxel map: fitWallPlanes in reception), which do not
  /// occlude themselves: the direct path and both legs are tested against `occluders` only (they
  /// must outlive the finder). The legs are tested up to and from the point `clearanceM` (m) in
  /// front of the reflection point along the facet's normal, so that the occluder's own surface at
  /// the facet (voxels cut by the fitted plane) does not block its reflection.
  ReflectionFinder(const CityMesh& facets, std::vector<const SegmentOccluder*> occluders, double clearanceM,
                   const ReflectionOptions& options = {});

  /// The model whose facets are searched (CityMesh::facets indexes PathResult::facet).
  const CityMesh& facetMesh() const { return m_mesh; }

  /// Facets that may reflect toward a receiver at `receiver` (local ENU, m), gathered once per
  /// receiver with their planes turned toward it.
  ReflectionCandidates candidates(const Eigen::Vector3d& receiver) const;

  /// How much classify() searches.
  enum class Search {
    Best,      ///< every candidate: the shortest reflection and the count of valid ones
    Exclusion, ///< only what integrity exclusion needs: no search when the direct path is blocked
               ///< (the satellite is out anyway), else stop at the first valid reflection
  };
  /// The verdict for a satellite in unit direction `toSatellite` (local ENU) from the receiver
  /// the candidates were gathered for.
  PathResult classify(const ReflectionCandidates& candidates, const Eigen::Vector3d& toSatellite,
                      Search search = Search::Best) const;

  /// Facets indexed (walls within the tilt limit).
  std::size_t facetCount() const { return m_facets.size(); }

private:
  void indexFacets();
  bool blocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar) const;

  const CityMesh& m_mesh;
  const MeshScene* m_scene = nullptr;              ///< occludes when the facets are its own
  std::vector<const SegmentOccluder*> m_occluders; ///< with facets from elsewhere
  double m_clearanceM = 0.0;
  ReflectionOptions m_options;
  std::vector<std::uint32_t> m_facets;
  Eigen::Vector2d m_gridMin = Eigen::Vector2d::Zero();
  int m_nx = 0;
  int m_ny = 0;
  std::vector<std::vector<std::uint32_t>> m_cells;
  std::vector<Eigen::Vector3d> m_boxMin;
  std::vector<Eigen::Vector3d> m_boxMax;
};

} // namespace gnssray
