#pragma once
// City models as triangle meshes: CityJSON 1.0/1.1/2.0 and Wavefront OBJ read into one local
// metric frame (East-North-Up about a double-precision ECEF origin), with the planar polygons
// (facets) they came from kept for reflections. Building footprints (KML, or any vector format
// GDAL reads) are read too: extruded into LoD1 CityJSON (footprints.hpp) and loaded as such.
// Each city object has a role: obstacles block rays, foliage attenuates them, terrain is the
// ground receivers stand on.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/mesh/footprints.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gnssray {

/// What a city object does. Obstacles (buildings, bridges, tunnels, city furniture, every type
/// not named below) block rays and reflect off their walls; foliage (PlantCover,
/// SolitaryVegetationObject) attenuates rays by the path length through it, as foliage voxels do;
/// terrain (LandUse, Road, Railway, TransportSquare, Waterway, WaterBody, TINRelief) is the
/// ground receivers stand on and rays leave from: it neither blocks nor reflects.
enum class ObjectRole : std::uint8_t { Obstacle, Foliage, Terrain };
inline constexpr std::size_t kObjectRoleCount = 3;
const char* objectRoleName(ObjectRole role); ///< "obstacle", "foliage", "terrain"
/// The role of that name; nullopt for any other text.
std::optional<ObjectRole> objectRoleFromName(std::string_view name);
/// The role of a CityJSON city object type (see ObjectRole); "" (OBJ groups) is an obstacle.
ObjectRole defaultObjectRole(std::string_view cityObjectType);

/// Semantic class of a surface (CityJSON semantics, or an OBJ group/material name containing
/// "wall", "roof" or "ground").
enum class SurfaceKind : std::uint8_t { Unknown, Wall, Roof, Ground, Other };
const char* surfaceKindName(SurfaceKind kind);

/// One planar polygon of the model (a CityJSON surface or an OBJ face), triangulated.
struct MeshFacet {
  std::uint32_t object = 0;        ///< index into CityMesh::objects
  std::uint32_t firstTriangle = 0; ///< its triangles are [firstTriangle, firstTriangle + triangleCount)
  std::uint32_t triangleCount = 0;
  SurfaceKind kind = SurfaceKind::Unknown;
  ObjectRole role = ObjectRole::Obstacle; ///< its object's role
  /// Best-fit plane in the local frame: unit normal (Newell, following the outer ring's
  /// orientation) and a point on it (m). Points x of the plane satisfy normal.dot(x - point) = 0.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double areaM2 = 0.0;        ///< area of its triangles (m^2)
  double nonPlanarityM = 0.0; ///< largest distance of a ring vertex from the best-fit plane (m)
};

/// What reading a model repaired or noticed; every count is of things kept going past, not errors.
struct MeshRepairs {
  std::uint64_t degenerateTriangles = 0; ///< zero-area triangles (or polygons) dropped
  std::uint64_t duplicateVertices = 0;   ///< repeated consecutive ring vertices dropped
  std::uint64_t nonPlanarFaces = 0;      ///< faces farther than MeshOptions::planarToleranceM from their plane
  std::uint64_t failedPolygons = 0;      ///< polygons whose ear clipping found no ear; fan-triangulated
  std::uint64_t openShells = 0;          ///< Solid shells with an edge not shared by exactly two faces
  std::uint64_t objectsWithoutLod = 0;   ///< city objects with no geometry at the requested LoD
};

/// A model in gnssray's local frame.
struct CityMesh {
  std::filesystem::path path;
  std::string format;                ///< "CityJSON 2.0", "OBJ", ...
  std::string crs;                   ///< the CRS definition used (from the file or --crs)
  std::string crsDescription;        ///< CrsTransformer::description()
  std::vector<std::string> warnings; ///< CRS warnings (EGM96 fallback, ...)
  /// The local frame: East-North-Up about this origin (the model's centre on the ellipsoid).
  EnuFrame frame;
  std::vector<Eigen::Vector3f> vertices;               ///< local ENU (m); float is 0.1 mm at 2 km
  std::vector<std::array<std::uint32_t, 3>> triangles; ///< counter-clockwise seen along -normal
  std::vector<std::uint32_t> triangleFacet;            ///< facet of each triangle
  std::vector<MeshFacet> facets;
  std::vector<std::string> objects;                          ///< CityObject ids or OBJ group names
  std::vector<std::string> objectTypes;                      ///< CityObject types ("Building", ...), "" for OBJ groups
  std::vector<ObjectRole> objectRoles;                       ///< role of each object (type, or an override)
  std::array<std::uint64_t, kObjectRoleCount> roleObjects{}; ///< objects per ObjectRole
  std::array<std::uint64_t, kObjectRoleCount> roleTriangles{}; ///< triangles per ObjectRole
  /// For a model extruded from footprints: what the extrusion did (footprints per height and base
  /// source, skipped ones), as FootprintReport::summary() prints it; empty otherwise.
  std::string extrusionSummary;
  std::vector<std::string> lods;                   ///< LoDs present in the file (sorted), "" for OBJ
  std::vector<std::string> lodsUsed;               ///< LoDs actually loaded
  std::array<std::uint64_t, 5> surfaceTriangles{}; ///< triangles per SurfaceKind
  std::vector<std::string> materials;              ///< OBJ usemtl names / CityJSON material names
  std::uint64_t geometryInstances = 0;             ///< CityJSON template instances expanded
  /// Extent in the file's own coordinates (after the CityJSON transform), and geodetic extent.
  Eigen::Vector3d fileMin = Eigen::Vector3d::Zero();
  Eigen::Vector3d fileMax = Eigen::Vector3d::Zero();
  Geodetic geodeticMin;
  Geodetic geodeticMax;
  MeshRepairs repairs;

  /// Local ENU (m) of an ECEF point (m), and back.
  Eigen::Vector3d toLocal(const Eigen::Vector3d& ecef) const { return frame.toEnu(ecef); }
  Eigen::Vector3d toEcef(const Eigen::Vector3d& local) const { return frame.toEcef(local); }
};

/// Options for reading a model.
struct MeshOptions {
  /// CRS override (as lidar --crs: "EPSG:28992", "EPSG:28992+5709", WKT, "enu:LAT,LON,H"), and
  /// the height handling.
  CrsOptions crs;
  /// CityJSON LoD: "best" (the highest LoD of each city object) or an LoD such as "1.2", "2.2",
  /// "2" (matched numerically against the file's LoD strings or numbers).
  std::string lod = "best";
  /// A face farther than this from its best-fit plane (m) is counted in MeshRepairs::nonPlanarFaces;
  /// it is still triangulated in the best-fit plane with its true 3-D vertices.
  double planarToleranceM = 0.05;
  /// Refuse files whose estimated peak memory (estimateMeshMemory) exceeds this (bytes).
  std::uint64_t maxMemoryBytes = 4ull << 30;
  /// Roles by CityJSON type overriding defaultObjectRole (--mesh-role TYPE=ROLE), e.g.
  /// {"PlantCover", Obstacle} to make trees block. Types the file lacks change nothing.
  std::vector<std::pair<std::string, ObjectRole>> roles;
  /// How a footprint file (KML, GeoPackage, GeoJSON, Shapefile, ...) is extruded when one is
  /// given instead of a model; the CRS of the footprints is `crs` above.
  FootprintOptions footprints;
};

/// Parses "TYPE=ROLE" (a CityJSON type, a role name). Throws ConfigurationError naming the text
/// and the roles for anything else.
std::pair<std::string, ObjectRole> parseRoleOverride(std::string_view text);

/// Peak memory (bytes) reading `path` is expected to need: the file text, the parsed document
/// (about 2.5 times the text for simdjson's tape and strings) and the mesh (about the text size).
/// Computed from the file size before anything is parsed.
std::uint64_t estimateMeshMemory(const std::filesystem::path& path);

/// Reads a model, or footprints extruded on the fly with options.footprints (extrudeFootprints,
/// then the CityJSON it writes, read as a file would be: a model written by `gnssray extrude` and
/// the footprints it came from load to the same mesh). The reader is chosen by modelFileKind.
/// Throws InputError naming the file and the record (CityObject id and geometry, OBJ line, KML
/// line, layer and FID) for malformed input (vertex index out of range, bad numbers, unknown
/// geometry type, no CRS and no --crs), ConfigurationError for a bad LoD or role, ProcessingError
/// when the estimated memory exceeds MeshOptions::maxMemoryBytes.
CityMesh loadMesh(const std::filesystem::path& path, const MeshOptions& options = {});

/// The kinds of file loadMesh reads, in the order they are tried (the one list of them).
enum class ModelFileKind : std::uint8_t {
  CityJson,         ///< a JSON object holding "CityJSON" (or any JSON object that is not GeoJSON)
  Obj,              ///< .obj
  KmlFootprints,    ///< .kml, or text holding "<kml"
  VectorFootprints, ///< anything GDAL/OGR opens as vector data (GeoPackage, GeoJSON, Shapefile, ...)
};
const char* modelFileKindName(ModelFileKind kind);
/// Which reader takes the file, from its first bytes and its extension (GDAL is asked only when
/// none of the others does). Throws InputError naming the file when none takes it.
ModelFileKind modelFileKind(const std::filesystem::path& path);

/// Reads a CityJSON document held in memory as loadMesh reads a file; `name` stands for the file
/// in the mesh and in errors.
CityMesh loadCityJsonText(const std::string& text, const std::filesystem::path& name, const MeshOptions& options = {});

/// Triangulates a planar polygon with holes given in 3-D (m): ear clipping in the best-fit plane
/// (Newell normal of the outer ring), each hole bridged to the outer ring first. Returns indices
/// into the concatenation outer, holes[0], holes[1], ...; triangles are oriented like the outer
/// ring. Collinear/duplicate vertices are tolerated. `fanFallback` is set when no ear could be
/// found in a (self-intersecting) polygon and the rest was fan-triangulated.
std::vector<std::array<std::uint32_t, 3>> triangulatePolygon(const std::vector<Eigen::Vector3d>& outer,
                                                             const std::vector<std::vector<Eigen::Vector3d>>& holes,
                                                             bool* fanFallback = nullptr);

/// A text summary for `gnssray mesh-info`: format, CRS, counts, LoDs, semantics, extent, repairs.
std::string meshInfoText(const CityMesh& mesh);

} // namespace gnssray
