// loadMesh: the readers fill a MeshBuilder with polygons in file coordinates; the builder takes
// them through the CRS (lidar's CrsTransformer, geoid included) into a local ENU frame and
// triangulates them.
#include "gnssray/mesh/mesh.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "mesh/model_readers.hpp"
#include "mesh/polygon.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace gnssray {

const char* surfaceKindName(SurfaceKind kind) {
  switch (kind) {
  case SurfaceKind::Wall: return "wall";
  case SurfaceKind::Roof: return "roof";
  case SurfaceKind::Ground: return "ground";
  case SurfaceKind::Other: return "other";
  case SurfaceKind::Unknown: break;
  }
  return "unclassified";
}

const char* objectRoleName(ObjectRole role) {
  switch (role) {
  case ObjectRole::Obstacle: return "obstacle";
  case ObjectRole::Foliage: return "foliage";
  case ObjectRole::Terrain: return "terrain";
  }
  return "?";
}

std::optional<ObjectRole> objectRoleFromName(std::string_view name) {
  for (std::size_t k = 0; k < kObjectRoleCount; ++k) {
    if (name == objectRoleName(static_cast<ObjectRole>(k))) return static_cast<ObjectRole>(k);
  }
  return std::nullopt;
}

ObjectRole defaultObjectRole(std::string_view type) {
  static constexpr std::string_view kFoliage[] = {"PlantCover", "SolitaryVegetationObject"};
  static constexpr std::string_view kTerrain[] = {"LandUse",  "Road",      "Railway",  "TransportSquare",
                                                  "Waterway", "WaterBody", "TINRelief"};
  if (std::find(std::begin(kFoliage), std::end(kFoliage), type) != std::end(kFoliage)) return ObjectRole::Foliage;
  if (std::find(std::begin(kTerrain), std::end(kTerrain), type) != std::end(kTerrain)) return ObjectRole::Terrain;
  return ObjectRole::Obstacle;
}

std::pair<std::string, ObjectRole> parseRoleOverride(std::string_view text) {
  const auto eq = text.find('=');
  const std::string_view type = trim(text.substr(0, eq == std::string_view::npos ? 0 : eq));
  const auto role = eq == std::string_view::npos ? std::nullopt : objectRoleFromName(trim(text.substr(eq + 1)));
  if (type.empty() || !role) {
    throw ConfigurationError("object role '" + printable(text) +
                             "': expected TYPE=ROLE with a CityJSON type and a role obstacle, foliage or terrain "
                             "(e.g. PlantCover=obstacle)");
  }
  return {std::string(type), *role};
}

void MeshBuilder::addPolygon(const std::vector<std::vector<std::uint32_t>>& rings, std::uint32_t object,
                             SurfaceKind kind) {
  m_polygons.push_back({rings, object, kind});
}

void MeshBuilder::checkShell(const std::vector<std::vector<std::uint32_t>>& rings) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& ring : rings) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const std::uint32_t a = ring[i];
      const std::uint32_t b = ring[(i + 1) % ring.size()];
      if (a == b) continue;
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [edge, count] : uses) {
    if (count != 2) {
      ++m_openShells;
      return;
    }
  }
}

void MeshBuilder::finish(CityMesh& mesh, const std::string& crsDef, const std::string& crsSource) {
  if (fileVertices.empty() || m_polygons.empty()) {
    throw InputError(mesh.path.string(), 0,
                     "holds no surfaces to load" + std::string(mesh.lods.empty() ? "" : " at LoD " + m_options.lod) +
                         " (expected at least one polygon)");
  }
  CloudInfo info;
  info.path = mesh.path;
  info.crsWkt = crsDef;
  info.crsSource = crsSource;
  const CrsTransformer crs(info, m_options.crs);
  mesh.crs = m_options.crs.crsOverride.empty() ? crsDef : m_options.crs.crsOverride;
  mesh.crsDescription = crs.description();
  mesh.warnings = crs.warnings();

  std::vector<LidarPoint> pts(fileVertices.size());
  mesh.fileMin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  mesh.fileMax = -mesh.fileMin;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].x = fileVertices[i].x();
    pts[i].y = fileVertices[i].y();
    pts[i].z = fileVertices[i].z();
    mesh.fileMin = mesh.fileMin.cwiseMin(fileVertices[i]);
    mesh.fileMax = mesh.fileMax.cwiseMax(fileVertices[i]);
  }
  std::vector<Eigen::Vector3d> ecef(pts.size());
  crs.toEcef(pts, ecef);
  // A vertex the CRS puts nowhere near the Earth (a huge or wrongly scaled coordinate, found by
  // fuzz_mesh_obj) would make the local frame and its float vertices meaningless: refuse it.
  constexpr double kEarthRadiusM = 6371000.0, kMaxOffEarthM = 1.0e6;
  for (std::size_t i = 0; i < ecef.size(); ++i) {
    if (!ecef[i].allFinite() || std::abs(ecef[i].norm() - kEarthRadiusM) > kMaxOffEarthM) {
      throw InputError(mesh.path.string(), 0,
                       "vertex " + std::to_string(i + 1) + " (" + formatFixed(fileVertices[i].x(), 3) + ", " +
                           formatFixed(fileVertices[i].y(), 3) + ", " + formatFixed(fileVertices[i].z(), 3) +
                           ") is not within 1000 km of the Earth's surface in " + crs.description() +
                           " (a wrong CRS or unit, or a corrupt coordinate)");
    }
  }
  Eigen::Vector3d lo = ecef.front();
  Eigen::Vector3d hi = ecef.front();
  for (const auto& e : ecef) {
    lo = lo.cwiseMin(e);
    hi = hi.cwiseMax(e);
  }
  Geodetic centre = ecefToGeodetic(0.5 * (lo + hi));
  mesh.frame = EnuFrame(centre);
  std::vector<Eigen::Vector3d> local(ecef.size());
  mesh.geodeticMin = {90.0, 180.0, std::numeric_limits<double>::infinity()};
  mesh.geodeticMax = {-90.0, -180.0, -std::numeric_limits<double>::infinity()};
  mesh.vertices.resize(ecef.size());
  for (std::size_t i = 0; i < ecef.size(); ++i) {
    local[i] = mesh.frame.toEnu(ecef[i]);
    mesh.vertices[i] = local[i].cast<float>();
    const Geodetic g = ecefToGeodetic(ecef[i]);
    mesh.geodeticMin = {std::min(mesh.geodeticMin.latDeg, g.latDeg), std::min(mesh.geodeticMin.lonDeg, g.lonDeg),
                        std::min(mesh.geodeticMin.heightM, g.heightM)};
    mesh.geodeticMax = {std::max(mesh.geodeticMax.latDeg, g.latDeg), std::max(mesh.geodeticMax.lonDeg, g.lonDeg),
                        std::max(mesh.geodeticMax.heightM, g.heightM)};
  }

  constexpr double kMinTriangleArea = 1e-8; // m^2: below this a triangle is a sliver of rounding
  for (const auto& poly : m_polygons) {
    std::vector<std::uint32_t> index;
    std::vector<Eigen::Vector3d> outer;
    std::vector<std::vector<Eigen::Vector3d>> holes;
    for (std::size_t r = 0; r < poly.rings.size(); ++r) {
      std::vector<Eigen::Vector3d> ring;
      for (std::size_t k = 0; k < poly.rings[r].size(); ++k) {
        const std::uint32_t v = poly.rings[r][k];
        if (k > 0 && v == poly.rings[r][k - 1]) {
          ++mesh.repairs.duplicateVertices;
          continue;
        }
        index.push_back(v);
        ring.push_back(local[v]);
      }
      if (r == 0) {
        outer = std::move(ring);
      } else {
        holes.push_back(std::move(ring));
      }
    }
    const Eigen::Vector3d newell = newellNormal(outer);
    if (outer.size() < 3 || newell.norm() < 2.0 * kMinTriangleArea) {
      ++mesh.repairs.degenerateTriangles;
      continue;
    }
    bool fan = false;
    const auto tris = triangulatePolygon(outer, holes, &fan);
    if (fan) ++mesh.repairs.failedPolygons;
    MeshFacet facet;
    facet.object = poly.object;
    facet.kind = poly.kind;
    facet.role = mesh.objectRoles[poly.object];
    facet.normal = newell.normalized();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : outer)
      centroid += p;
    facet.point = centroid / static_cast<double>(outer.size());
    for (const auto& p : outer)
      facet.nonPlanarityM = std::max(facet.nonPlanarityM, std::abs(facet.normal.dot(p - facet.point)));
    for (const auto& ring : holes) {
      for (const auto& p : ring)
        facet.nonPlanarityM = std::max(facet.nonPlanarityM, std::abs(facet.normal.dot(p - facet.point)));
    }
    if (facet.nonPlanarityM > m_options.planarToleranceM) ++mesh.repairs.nonPlanarFaces;
    facet.firstTriangle = static_cast<std::uint32_t>(mesh.triangles.size());
    const auto facetIndex = static_cast<std::uint32_t>(mesh.facets.size());
    for (const auto& t : tris) {
      const std::array<std::uint32_t, 3> tri{index[t[0]], index[t[1]], index[t[2]]};
      const double area = 0.5 * (local[tri[1]] - local[tri[0]]).cross(local[tri[2]] - local[tri[0]]).norm();
      if (area < kMinTriangleArea) {
        ++mesh.repairs.degenerateTriangles;
        continue;
      }
      facet.areaM2 += area;
      mesh.triangles.push_back(tri);
      mesh.triangleFacet.push_back(facetIndex);
      ++mesh.surfaceTriangles[static_cast<std::size_t>(poly.kind)];
      ++mesh.roleTriangles[static_cast<std::size_t>(facet.role)];
    }
    facet.triangleCount = static_cast<std::uint32_t>(mesh.triangles.size()) - facet.firstTriangle;
    if (facet.triangleCount > 0) mesh.facets.push_back(facet);
  }
  mesh.repairs.openShells = m_openShells;
  for (const ObjectRole role : mesh.objectRoles)
    ++mesh.roleObjects[static_cast<std::size_t>(role)];
  if (mesh.triangles.empty()) {
    throw InputError(mesh.path.string(), 0, "every polygon is degenerate (zero area); no triangles to load");
  }
}

std::uint64_t estimateMeshMemory(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return 0;
  // Text (padded copy) + simdjson tape and string buffer (measured ~2.5x on the shared models)
  // + file-coordinate vertices, polygons and the triangulated mesh (under 1x).
  return static_cast<std::uint64_t>(static_cast<double>(size) * 4.5);
}

namespace {

void checkOptions(const MeshOptions& options) {
  if (toLower(options.lod) != "best") {
    const auto v = parseDouble(options.lod);
    if (!v || *v < 0.0 || *v > 4.0) {
      throw ConfigurationError("--lod: expected best or a level of detail from 0 to 4 such as 1.2 or 2.2, got '" +
                               options.lod + "'");
    }
  }
}

void checkMemory(const std::string& name, std::uint64_t estimate, const MeshOptions& options) {
  if (estimate > options.maxMemoryBytes) {
    throw ProcessingError(name + ": reading it needs about " + std::to_string(estimate >> 20) +
                          " MiB (4.5 times its size), more than the limit of " +
                          std::to_string(options.maxMemoryBytes >> 20) +
                          " MiB; raise --max-memory or split the model (cjio subset)");
  }
}

} // namespace

CityMesh loadCityJsonText(const std::string& text, const std::filesystem::path& name, const MeshOptions& options) {
  checkOptions(options);
  checkMemory(name.string() + " (as CityJSON)", static_cast<std::uint64_t>(static_cast<double>(text.size()) * 4.5),
              options);
  CityMesh mesh;
  mesh.path = name;
  MeshBuilder builder(options);
  std::string crsDef;
  readCityJsonText(text, name.string(), options, mesh, builder, crsDef);
  builder.finish(mesh, crsDef, "metadata.referenceSystem");
  return mesh;
}

CityMesh loadMesh(const std::filesystem::path& path, const MeshOptions& options) {
  checkOptions(options);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), 0, "is a directory, not a mesh file");
  if (!std::ifstream(path, std::ios::binary)) throw InputError(path.string(), 0, "cannot open the file");
  checkMemory(path.string(), estimateMeshMemory(path), options);
  const ModelFileKind kind = modelFileKind(path);
  if (kind == ModelFileKind::KmlFootprints || kind == ModelFileKind::VectorFootprints) {
    // The same CityJSON `gnssray extrude` writes, read as that file would be: the footprints' CRS
    // override applied to the footprints, the model's own referenceSystem to the model.
    const ExtrudedCity city = extrudeFootprints({path}, options.footprints, options.crs);
    MeshOptions asModel = options;
    asModel.crs.crsOverride.clear();
    CityMesh mesh = loadCityJsonText(city.cityJson, path, asModel);
    mesh.format += std::string(" (extruded from ") + modelFileKindName(kind) + ")";
    mesh.extrusionSummary = city.report.summary();
    return mesh;
  }
  CityMesh mesh;
  mesh.path = path;
  MeshBuilder builder(options);
  std::string crsDef;
  std::string crsSource;
  if (kind == ModelFileKind::Obj) {
    readObj(path, mesh, builder);
  } else {
    readCityJson(path, options, mesh, builder, crsDef);
    crsSource = "metadata.referenceSystem";
  }
  builder.finish(mesh, crsDef, crsSource);
  return mesh;
}

std::string meshInfoText(const CityMesh& mesh) {
  std::ostringstream out;
  out << "file: " << mesh.path.string() << "\n";
  out << "format: " << mesh.format << "\n";
  out << "crs: " << (mesh.crs.empty() ? "(none)" : mesh.crs) << "\n";
  out << "transform: " << mesh.crsDescription << "\n";
  for (const auto& w : mesh.warnings)
    out << "warning: " << w << "\n";
  out << "objects: " << mesh.objects.size() << "\n";
  out << "vertices: " << mesh.vertices.size() << "\n";
  out << "facets: " << mesh.facets.size() << "\n";
  out << "triangles: " << mesh.triangles.size() << "\n";
  if (!mesh.lods.empty()) {
    out << "lods in file: " << join(mesh.lods, ", ") << "\n";
    out << "lods loaded: " << join(mesh.lodsUsed, ", ") << "\n";
  }
  out << "semantics (triangles):";
  for (std::size_t k = 0; k < mesh.surfaceTriangles.size(); ++k) {
    out << " " << surfaceKindName(static_cast<SurfaceKind>(k)) << " " << mesh.surfaceTriangles[k];
  }
  out << "\n";
  out << "roles (objects / triangles):";
  for (std::size_t k = 0; k < kObjectRoleCount; ++k) {
    out << " " << objectRoleName(static_cast<ObjectRole>(k)) << " " << mesh.roleObjects[k] << " / "
        << mesh.roleTriangles[k];
  }
  out << "\n";
  std::map<std::string, std::pair<ObjectRole, std::uint64_t>> types;
  for (std::size_t k = 0; k < mesh.objectTypes.size(); ++k) {
    if (mesh.objectTypes[k].empty()) continue;
    auto& t = types[mesh.objectTypes[k]];
    t.first = mesh.objectRoles[k];
    ++t.second;
  }
  if (!types.empty()) {
    out << "object types:";
    for (const auto& [type, t] : types)
      out << " " << type << " " << t.second << " (" << objectRoleName(t.first) << ")";
    out << "\n";
  }
  if (mesh.geometryInstances > 0) out << "template instances: " << mesh.geometryInstances << "\n";
  if (!mesh.materials.empty()) {
    constexpr std::size_t kShown = 4;
    const std::vector<std::string> shown(mesh.materials.begin(),
                                         mesh.materials.begin() +
                                             static_cast<std::ptrdiff_t>(std::min(kShown, mesh.materials.size())));
    out << "materials: " << mesh.materials.size() << " (" << join(shown, ", ")
        << (mesh.materials.size() > kShown ? ", ..." : "") << ")\n";
  }
  out << "extent (file CRS): " << formatFixed(mesh.fileMin.x(), 3) << " " << formatFixed(mesh.fileMin.y(), 3) << " "
      << formatFixed(mesh.fileMin.z(), 3) << " .. " << formatFixed(mesh.fileMax.x(), 3) << " "
      << formatFixed(mesh.fileMax.y(), 3) << " " << formatFixed(mesh.fileMax.z(), 3) << "\n";
  out << "extent (WGS84): lat " << formatFixed(mesh.geodeticMin.latDeg, 7) << " .. "
      << formatFixed(mesh.geodeticMax.latDeg, 7) << ", lon " << formatFixed(mesh.geodeticMin.lonDeg, 7) << " .. "
      << formatFixed(mesh.geodeticMax.lonDeg, 7) << ", h " << formatFixed(mesh.geodeticMin.heightM, 3) << " .. "
      << formatFixed(mesh.geodeticMax.heightM, 3) << " m (ellipsoidal)\n";
  const Geodetic& o = mesh.frame.originGeodetic();
  out << "local frame: ENU about " << formatFixed(o.latDeg, 8) << ", " << formatFixed(o.lonDeg, 8) << ", "
      << formatFixed(o.heightM, 3) << " m\n";
  const MeshRepairs& r = mesh.repairs;
  out << "repairs: degenerate dropped " << r.degenerateTriangles << ", duplicate vertices dropped "
      << r.duplicateVertices << ", non-planar faces " << r.nonPlanarFaces << ", fan-triangulated polygons "
      << r.failedPolygons << ", open shells " << r.openShells << ", objects without the LoD " << r.objectsWithoutLod
      << "\n";
  if (!mesh.extrusionSummary.empty()) out << mesh.extrusionSummary;
  return out.str();
}

} // namespace gnssray
