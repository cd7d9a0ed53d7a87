// MeshScene over Embree 3 (one triangle geometry, robust intersection flag so that rays grazing
// shared edges do not leak) and the single-bounce reflection search.
#include "gnssray/mesh/mesh_scene.hpp"

#include "gnssray/core/error.hpp"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace gnssray {

const char* pathVerdictName(PathVerdict verdict) {
  switch (verdict) {
  case PathVerdict::Los: return "LOS";
  case PathVerdict::Nlos: return "NLOS";
  case PathVerdict::LosMultipath: return "LOS+multipath";
  case PathVerdict::NlosReflected: return "NLOS-reflected";
  }
  return "?";
}

/// One BVH over the triangles of one role, and the mesh triangle of each of its primitives.
struct RoleScene {
  RTCScene scene = nullptr;
  std::vector<std::uint32_t> triangles; ///< primitive -> CityMesh triangle; empty: the identity
  std::uint32_t triangle(std::uint32_t prim) const { return triangles.empty() ? prim : triangles[prim]; }
};

struct MeshScene::Impl {
  RTCDevice device = nullptr;
  std::array<RoleScene, kObjectRoleCount> roles;
  ~Impl() {
    for (auto& r : roles) {
      if (r.scene) rtcReleaseScene(r.scene);
    }
    if (device) rtcReleaseDevice(device);
  }
  const RoleScene& of(ObjectRole role) const { return roles[static_cast<std::size_t>(role)]; }
};

namespace {

constexpr double kLegMarginM = 1e-3; // keeps the reflection legs off the reflecting facet itself (m)

RTCRay makeRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tNear, double tFar) {
  RTCRay ray{};
  ray.org_x = static_cast<float>(o.x());
  ray.org_y = static_cast<float>(o.y());
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(tNear);
  ray.tfar = static_cast<float>(std::min(tFar, 1e30));
  ray.mask = 0xFFFFFFFFU;
  return ray;
}

/// A BVH over the triangles `which` of the mesh (all of them when `all`).
RTCScene buildScene(RTCDevice device, const CityMesh& mesh, const std::vector<std::uint32_t>& which, bool all) {
  const std::size_t count = all ? mesh.triangles.size() : which.size();
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.vertices.size()));
  auto* t = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), count));
  if (!v || !t) {
    rtcReleaseGeometry(geom);
    rtcReleaseScene(scene);
    throw ProcessingError("Embree: cannot allocate the mesh buffers (" + std::to_string(count) + " triangles)");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    v[3 * i] = mesh.vertices[i].x();
    v[3 * i + 1] = mesh.vertices[i].y();
    v[3 * i + 2] = mesh.vertices[i].z();
  }
  for (std::size_t i = 0; i < count; ++i) {
    const auto& tri = mesh.triangles[all ? i : which[i]];
    for (int k = 0; k < 3; ++k)
      t[3 * i + static_cast<std::size_t>(k)] = tri[static_cast<std::size_t>(k)];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  return scene;
}

std::optional<MeshScene::Hit> intersect(const RoleScene& role, const CityMesh& mesh, const Eigen::Vector3d& origin,
                                        const Eigen::Vector3d& dir, double tFar, double tNear) {
  if (!role.scene) return std::nullopt;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray = makeRay(origin, dir, tNear, tFar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(role.scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const std::uint32_t tri = role.triangle(rh.hit.primID);
  return MeshScene::Hit{rh.ray.tfar, tri, mesh.triangleFacet[tri]};
}

} // namespace

MeshScene::MeshScene(const CityMesh& mesh) : m_impl(std::make_unique<Impl>()), m_mesh(&mesh) {
  m_impl->device = rtcNewDevice(nullptr);
  if (!m_impl->device) throw ProcessingError("Embree: cannot create a device");
  std::array<std::vector<std::uint32_t>, kObjectRoleCount> byRole;
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const ObjectRole role = t < mesh.triangleFacet.size() && mesh.triangleFacet[t] < mesh.facets.size()
                                ? mesh.facets[mesh.triangleFacet[t]].role
                                : ObjectRole::Obstacle;
    byRole[static_cast<std::size_t>(role)].push_back(t);
  }
  for (std::size_t r = 0; r < kObjectRoleCount; ++r) {
    // The obstacles of a model of obstacles alone are every triangle in order: the same BVH as
    // before roles existed, so such models give the same answers bit for bit.
    const bool all = byRole[r].size() == mesh.triangles.size();
    if (byRole[r].empty() && !(r == 0 && mesh.triangles.empty())) continue;
    m_impl->roles[r].scene = buildScene(m_impl->device, mesh, byRole[r], all);
    if (!all) m_impl->roles[r].triangles = std::move(byRole[r]);
  }
  if (rtcGetDeviceError(m_impl->device) != RTC_ERROR_NONE) throw ProcessingError("Embree: building the scene failed");
}

MeshScene::~MeshScene() = default;

bool MeshScene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar, double tNear) const {
  const RoleScene& obstacles = m_impl->of(ObjectRole::Obstacle);
  if (!obstacles.scene) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray = makeRay(origin, dir, tNear, tFar);
  rtcOccluded1(obstacles.scene, &ctx, &ray);
  return ray.tfar < 0.0F; // Embree marks a hit by setting tfar to -inf
}

std::optional<MeshScene::Hit> MeshScene::firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                                  double tFar, double tNear) const {
  return intersect(m_impl->of(ObjectRole::Obstacle), *m_mesh, origin, dir, tFar, tNear);
}

void MeshScene::occludedMany(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& dirs,
                             std::vector<std::uint8_t>& blocked) const {
  blocked.assign(dirs.size(), 0);
  const RoleScene& obstacles = m_impl->of(ObjectRole::Obstacle);
  if (!obstacles.scene) return;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    RTCRay ray = makeRay(origin, dirs[i].cast<double>(), 0.0, 1e30);
    rtcOccluded1(obstacles.scene, &ctx, &ray);
    blocked[i] = ray.tfar < 0.0F ? 1 : 0;
  }
}

std::optional<MeshScene::Hit> MeshScene::firstSurfaceHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                                         double tFar, double tNear) const {
  const auto obstacle = firstHit(origin, dir, tFar, tNear);
  const auto terrain = intersect(m_impl->of(ObjectRole::Terrain), *m_mesh, origin, dir, tFar, tNear);
  if (!terrain) return obstacle;
  if (!obstacle) return terrain;
  return terrain->distanceM < obstacle->distanceM ? terrain : obstacle;
}

MeshFoliageCrossing MeshScene::foliageCrossing(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                               double tFar) const {
  MeshFoliageCrossing out;
  const RoleScene& foliage = m_impl->of(ObjectRole::Foliage);
  if (!foliage.scene) return out;
  constexpr int kMaxSurfaces = 64;
  constexpr double kStepM = 1e-3; // past a surface before looking for the next
  double t = 0.0;
  double enteredAt = 0.0;
  bool inside = false;
  for (int k = 0; k < kMaxSurfaces; ++k) {
    const auto hit = intersect(foliage, *m_mesh, origin, dir, tFar, t);
    if (!hit) break;
    if (out.surfaces == 0) out.firstM = hit->distanceM;
    ++out.surfaces;
    const bool entering = m_mesh->facets[hit->facet].normal.dot(dir) < 0.0;
    if (entering) {
      if (!inside) enteredAt = hit->distanceM;
      inside = true;
    } else if (inside || out.surfaces == 1) {
      // Leaving: from the entry, or from the receiver when the ray started inside (its first
      // surface is an exit). A second exit in a row (a doubled face) adds nothing.
      out.depthM += hit->distanceM - (inside ? enteredAt : 0.0);
      inside = false;
    }
    t = hit->distanceM + kStepM;
  }
  if (inside) out.depthM += kOpenFoliageDepthM;
  return out;
}

bool MeshScene::hasFoliage() const { return m_impl->of(ObjectRole::Foliage).scene != nullptr; }
bool MeshScene::hasTerrain() const { return m_impl->of(ObjectRole::Terrain).scene != nullptr; }

ReflectionFinder::ReflectionFinder(const MeshScene& scene, const ReflectionOptions& options)
    : m_mesh(scene.mesh()), m_scene(&scene), m_options(options) {
  indexFacets();
}

ReflectionFinder::ReflectionFinder(const CityMesh& facets, std::vector<const SegmentOccluder*> occluders,
                                   double clearanceM, const ReflectionOptions& options)
    : m_mesh(facets), m_occluders(std::move(occluders)), m_clearanceM(clearanceM), m_options(options) {
  indexFacets();
}

bool ReflectionFinder::blocked(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar) const {
  return std::any_of(m_occluders.begin(), m_occluders.end(),
                     [&](const SegmentOccluder* o) { return o->occluded(origin, dir, tFar); });
}

void ReflectionFinder::indexFacets() {
  const CityMesh& mesh = m_mesh;
  const ReflectionOptions& options = m_options;
  const double maxUp = std::sin(options.maxWallTiltDeg * M_PI / 180.0);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  m_boxMin.resize(mesh.facets.size());
  m_boxMax.resize(mesh.facets.size());
  for (std::uint32_t f = 0; f < mesh.facets.size(); ++f) {
    const MeshFacet& facet = mesh.facets[f];
    Eigen::Vector3d bmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d bmax = -bmin;
    for (std::uint32_t t = facet.firstTriangle; t < facet.firstTriangle + facet.triangleCount; ++t) {
      for (auto v : mesh.triangles[t]) {
        bmin = bmin.cwiseMin(mesh.vertices[v].cast<double>());
        bmax = bmax.cwiseMax(mesh.vertices[v].cast<double>());
      }
    }
    m_boxMin[f] = bmin;
    m_boxMax[f] = bmax;
    if (std::abs(facet.normal.z()) > maxUp) continue; // roofs and ground do not reflect toward the street
    if (facet.role != ObjectRole::Obstacle) continue; // foliage scatters, terrain lies flat: no walls
    m_facets.push_back(f);
    lo = lo.cwiseMin(bmin.head<2>());
    hi = hi.cwiseMax(bmax.head<2>());
  }
  if (m_facets.empty()) return;
  m_gridMin = lo;
  const double cell = options.gridCellM;
  m_nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)));
  m_ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)));
  m_cells.resize(static_cast<std::size_t>(m_nx) * static_cast<std::size_t>(m_ny));
  for (auto f : m_facets) {
    const int x0 = std::clamp(static_cast<int>((m_boxMin[f].x() - lo.x()) / cell), 0, m_nx - 1);
    const int x1 = std::clamp(static_cast<int>((m_boxMax[f].x() - lo.x()) / cell), 0, m_nx - 1);
    const int y0 = std::clamp(static_cast<int>((m_boxMin[f].y() - lo.y()) / cell), 0, m_ny - 1);
    const int y1 = std::clamp(static_cast<int>((m_boxMax[f].y() - lo.y()) / cell), 0, m_ny - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x)
        m_cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(m_nx) + static_cast<std::size_t>(x)].push_back(
            f);
    }
  }
}

ReflectionCandidates ReflectionFinder::candidates(const Eigen::Vector3d& receiver) const {
  ReflectionCandidates out;
  out.receiver = receiver;
  if (m_cells.empty()) return out;
  const double r = m_options.maxDistanceM;
  const double cell = m_options.gridCellM;
  const int x0 = std::clamp(static_cast<int>(std::floor((receiver.x() - r - m_gridMin.x()) / cell)), 0, m_nx - 1);
  const int x1 = std::clamp(static_cast<int>(std::floor((receiver.x() + r - m_gridMin.x()) / cell)), 0, m_nx - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor((receiver.y() - r - m_gridMin.y()) / cell)), 0, m_ny - 1);
  const int y1 = std::clamp(static_cast<int>(std::floor((receiver.y() + r - m_gridMin.y()) / cell)), 0, m_ny - 1);
  std::vector<std::uint32_t> found;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      for (auto f :
           m_cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(m_nx) + static_cast<std::size_t>(x)]) {
        // Horizontal distance from the receiver to the facet's box.
        const Eigen::Vector2d p = receiver.head<2>();
        const Eigen::Vector2d q = p.cwiseMax(m_boxMin[f].head<2>()).cwiseMin(m_boxMax[f].head<2>());
        if ((p - q).norm() <= r) found.push_back(f);
      }
    }
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  const CityMesh& mesh = m_mesh;
  for (auto f : found) {
    ReflectionCandidates::Facet c;
    c.index = f;
    c.normal = mesh.facets[f].normal;
    c.distanceM = c.normal.dot(receiver - mesh.facets[f].point);
    if (c.distanceM < 0.0) {
      c.normal = -c.normal; // facets reflect on both sides; the receiver's side counts
      c.distanceM = -c.distanceM;
    }
    if (c.distanceM <= kLegMarginM) continue; // the receiver is on the plane: no mirror image
    c.boxMin = m_boxMin[f];
    c.boxMax = m_boxMax[f];
    out.facets.push_back(c);
  }
  return out;
}

namespace {

/// Whether p (on the triangle's plane) lies inside triangle abc (boundary included, eps in
/// barycentric units).
bool insideTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d v0 = b - a;
  const Eigen::Vector3d v1 = c - a;
  const Eigen::Vector3d v2 = p - a;
  const double d00 = v0.dot(v0);
  const double d01 = v0.dot(v1);
  const double d11 = v1.dot(v1);
  const double d20 = v2.dot(v0);
  const double d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (den <= 0.0) return false;
  const double v = (d11 * d20 - d01 * d21) / den;
  const double w = (d00 * d21 - d01 * d20) / den;
  constexpr double kEps = 1e-9;
  return v >= -kEps && w >= -kEps && v + w <= 1.0 + kEps;
}

} // namespace

PathResult ReflectionFinder::classify(const ReflectionCandidates& candidates, const Eigen::Vector3d& toSatellite,
                                      Search search) const {
  const CityMesh& mesh = m_mesh;
  const Eigen::Vector3d& receiver = candidates.receiver;
  PathResult result;
  result.directBlocked = m_scene ? m_scene->occluded(receiver, toSatellite)
                                 : blocked(receiver, toSatellite, std::numeric_limits<double>::infinity());
  if (search == Search::Exclusion && result.directBlocked) {
    result.verdict = PathVerdict::Nlos; // reflections not searched: see Search::Exclusion
    return result;
  }
  const double maxDistance2 = m_options.maxDistanceM * m_options.maxDistanceM;
  for (const auto& c : candidates.facets) {
    const Eigen::Vector3d& n = c.normal;
    const double d = c.distanceM;
    const double ns = n.dot(toSatellite);
    if (ns <= 0.0) continue; // satellite behind the plane: no specular path
    const Eigen::Vector3d mirrored = receiver - 2.0 * d * n;
    const Eigen::Vector3d point = mirrored + (d / ns) * toSatellite; // on the plane
    if ((point - receiver).squaredNorm() > maxDistance2) continue;
    constexpr double kBoxMarginM = 1e-3; // the box test only rejects; the triangles decide
    if ((point.array() < c.boxMin.array() - kBoxMarginM).any() ||
        (point.array() > c.boxMax.array() + kBoxMarginM).any()) {
      continue;
    }
    const MeshFacet& facet = mesh.facets[c.index];
    bool inside = false;
    for (std::uint32_t t = facet.firstTriangle; t < facet.firstTriangle + facet.triangleCount && !inside; ++t) {
      const auto& tri = mesh.triangles[t];
      inside = insideTriangle(point, mesh.vertices[tri[0]].cast<double>(), mesh.vertices[tri[1]].cast<double>(),
                              mesh.vertices[tri[2]].cast<double>());
    }
    if (!inside) continue;
    if (m_scene) {
      const Eigen::Vector3d leg = point - receiver;
      const double legLength = leg.norm();
      if (m_scene->occluded(receiver, leg / legLength, legLength - kLegMarginM)) continue;
      if (m_scene->occluded(point + kLegMarginM * n, toSatellite)) continue;
    } else {
      // Both legs meet at the point clearanceM in front of the facet; a receiver closer to the
      // plane than that sees the point directly.
      const Eigen::Vector3d front = point + std::min(m_clearanceM, d) * n;
      const Eigen::Vector3d leg = front - receiver;
      const double legLength = leg.norm();
      if (legLength > 0.0 && blocked(receiver, leg / legLength, legLength)) continue;
      if (blocked(front, toSatellite, std::numeric_limits<double>::infinity())) continue;
    }
    const double extra = 2.0 * d * ns; // |P - r| - (P - r).s for a satellite at infinity
    ++result.reflections;
    if (!result.reflected || extra < result.extraPathM) {
      result.reflected = true;
      result.facet = c.index;
      result.point = point;
      result.extraPathM = extra;
    }
    if (search == Search::Exclusion) break;
  }
  if (result.directBlocked) {
    result.verdict = result.reflected ? PathVerdict::NlosReflected : PathVerdict::Nlos;
  } else {
    result.verdict = result.reflected ? PathVerdict::LosMultipath : PathVerdict::Los;
  }
  return result;
}

} // namespace gnssray
