#pragma once
// A city model as an occluder beside (or instead of) the voxel map: per satellite, whether the
// mesh blocks the direct path, what blocked it (mesh, building or foliage voxels), and with
// reflections the verdict of Nagai et al. (LOS, NLOS, LOS+multipath, NLOS-reflected). The integrity
// mode of Nagai et al. ("Evaluating GNSS Navigation Availability in 3-D Mapped Urban Environments") excludes every
// satellite that is blocked or has a reflected path, and DOP is computed on the rest.

#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/nav/dop.hpp"
#include "gnssray/reception/sky_rays.hpp"

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// Where the city model's skyline is at the azimuth of a direction: the satellite's elevation
/// minus the skyline's (degrees; positive when the direction clears it), and the distance (m) from
/// the origin to the edge; both NaN when nothing stands at that azimuth down to the horizon, the
/// margin alone (elevation - 90) under an overhang. Found by bisection of the elevation with
/// occlusion queries, to 0.002 deg, assuming (as for buildings standing on the ground) that a
/// direction below a blocked one is blocked too. `origin` and unit `dir` in the model's frame.
struct SkylineEdge {
  double marginDeg = std::numeric_limits<double>::quiet_NaN();
  double distanceM = std::numeric_limits<double>::quiet_NaN();
};

/// One satellite seen through the mesh.
struct MeshSatellite {
  bool meshBlocked = false; ///< the mesh blocks the direct path
  /// With reflections: the path verdict, reflection point and extra path. Without, only the
  /// direct-path part (Los / Nlos) is meaningful.
  PathResult path;
  bool excluded = false; ///< integrity mode: left out of the DOP (blocked, or reflected)
  SkylineEdge edge;      ///< the skyline at its azimuth, when a model that reads the path asked for it
};

/// Rays with a satellite each and no voxel statistics: for a mesh without a map (the model sees
/// an empty ray).
std::vector<SatelliteRay> unobstructedSatelliteRays(const SignalModel& model, const std::vector<SatelliteView>& views);

/// A mesh's foliage (PlantCover, SolitaryVegetationObject) counts as foliage voxels of this edge
/// (m) for the models that count voxels: a crossing of depth d adds ceil(d / 0.5 m - 0.001) voxels (the
/// spec's voxel size) and d metres to the foliage role of the ray's statistics.
inline constexpr double kMeshFoliageVoxelM = 0.5;

/// Adds a mesh foliage crossing to a ray and re-evaluates it with `model`, so that a model sees the
/// mesh's foliage as it sees foliage voxels: the depth goes into ray[Layer::Foliage] (lengthM,
/// voxels as above, firstM) and the model evaluates the ray again. `fullStats`: the ray's
/// statistics are complete (false where a first-hit model left them empty; its verdict is then
/// evaluateHit(true) when it counts foliage). Models that judge the whole sky from the map
/// (skymap) keep their verdict. Nothing changes for a crossing of no surface.
void addMeshFoliage(const SignalModel& model, const MeshFoliageCrossing& crossing, double elevationDeg, bool fullStats,
                    RayStats& ray, SignalResult& signal);

/// Applies the mesh to rays from castSatelliteRays (or unobstructedSatelliteRays): a satellite
/// the mesh's obstacles block becomes blocked and unusable; the mesh's foliage attenuates as
/// addMeshFoliage says (through `model`, the one the rays were evaluated with). With
/// `reflections`, each satellite also gets the single-bounce verdict; with `integrity`,
/// satellites with a reflected path become unusable too. When `model` reads the path class
/// (SignalModel::readsPath), each ray is judged again by it with its PathContext (verdict, extra
/// path, skylineEdge), and a blocked satellite is usable when that model says so. `receiverEcef` in m.
std::vector<MeshSatellite> applyMesh(std::vector<SatelliteRay>& rays, const MeshScene& scene,
                                     const ReflectionFinder* reflections, const Eigen::Vector3d& receiverEcef,
                                     bool integrity, const SignalModel& model);

SkylineEdge skylineEdge(const MeshScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir);

/// Reflections off facets that are not a city model's own, such as planes fitted to the voxel map
/// (WallPlaneReflections): `finder` (over the facets of finder.facetMesh(), with its own
/// occluders) gives each satellite its verdict; `mesh`, when given, blocks satellites as in
/// applyMesh (meshBlocked). The rays keep their voxel status (a satellite the voxels block stays
/// blocked); the mesh's foliage attenuates through `model` as in applyMesh; with `integrity`,
/// satellites with a reflected path become unusable too.
std::vector<MeshSatellite> applyReflections(std::vector<SatelliteRay>& rays, const ReflectionFinder& finder,
                                            const MeshScene* mesh, const Eigen::Vector3d& receiverEcef, bool integrity,
                                            const SignalModel& model);

/// The city model over signals already predicted from the voxels (the sweeps: forecast,
/// visibility-map): a satellite whose direct path meets the mesh becomes blocked and unusable
/// (probability 0 where the model gives one); with a reflection finder (integrity mode), one with
/// a single-bounce reflected path becomes unusable too. The finder may search facets of its own
/// (wall planes in the voxel map's frame): it is then queried in that frame and `scene` is unused.
/// The mesh's foliage attenuates through `model` (the one that predicted the signals), as
/// addMeshFoliage says. `receiverEcef` and `satellitesEcef` (one per signal) in m.
void applyMeshToSignals(const MeshScene* scene, const ReflectionFinder* finder, const Eigen::Vector3d& receiverEcef,
                        std::span<const Eigen::Vector3d> satellitesEcef, std::vector<SatelliteSignal>& signals,
                        const SignalModel& model);
/// The facet a reflection came from as the outputs print it: the index for a city model's facet
/// (as before), "plane:N" for a plane fitted to voxels (CityMesh::format "voxel planes").
std::string facetLabel(const CityMesh& facets, std::uint32_t facet);

/// What blocked a satellite: "mesh" (the city model), "building" or "foliage" (voxels, first
/// along the ray when both), or "" when nothing blocked it.
std::string blockedBy(const SatelliteRay& ray, const MeshSatellite& mesh);

/// Adds the mesh to a sky raster: to the building depth per cell, the length (m) of the ray inside
/// the obstacles' closed solids (entry and exit hits paired along the ray; a ray that meets an
/// unpaired surface, an open wall, counts at least kOpenSurfaceDepthM, so a blocking wall shows);
/// to the foliage depth, the ray's foliageCrossing depth.
inline constexpr float kOpenSurfaceDepthM = 1.0F;
void addMeshToSkyRaster(SkyRaster& raster, const MeshScene& scene, const Eigen::Vector3d& receiverEcef);

/// DOP of the usable satellites (after applyMesh).
Dop usableDop(const std::vector<SatelliteRay>& rays);

/// formatRaysCsv with the columns blocked_by,path,extra_path_m,facet,reflect_e_m,reflect_n_m,
/// reflect_u_m added (reflection point in the ENU frame of the receiver, m; empty without one).
/// `city` is the model whose facets reflected (the voxel planes with WallPlaneReflections); the
/// facet column is facetLabel.
std::string formatMeshRaysCsv(const std::vector<SatelliteRay>& rays, const std::vector<MeshSatellite>& mesh,
                              const SignalModel& model, const CityMesh& city, const Geodetic& receiver);

/// formatRaysJson (the same document) with, per satellite, "blocked_by", "path" and, when reflected,
/// "reflection": {"extra_path_m", "facet", "point_enu_m": [e, n, u]} (ENU of the receiver), and
/// at the top "mesh" (the file) and "usable_hdop" (null when unavailable). With voxel planes the
/// reflection also has "facet_source": "voxel plane", and "mesh" is the path set on the planes.
std::string formatMeshRaysJson(const std::vector<SatelliteRay>& rays, const std::vector<MeshSatellite>& mesh,
                               const SignalModel& model, const CityMesh& city, GpsTime t, const Geodetic& receiver,
                               const std::string& orbitDescription, bool approximate);

} // namespace gnssray
