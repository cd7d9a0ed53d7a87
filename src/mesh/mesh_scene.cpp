// MeshScene over Embree 3 (one triangle geometry, robust intersection flag so that rays grazing
// shared edges do not leak) and the single-bounce reflection search.
#include "gnssray/mesh/mesh_scene.hpp"

#include "gnssray/core/error.hpp"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>

#include <algorithm>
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

struct MeshScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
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

} // namespace

MeshScene::MeshScene(const CityMesh& mesh) : m_impl(std::make_unique<Impl>()), m_mesh(&mesh) {
  m_impl->device = rtcNewDevice(nullptr);
  if (!m_impl->device) throw ProcessingError("Embree: cannot create a device");
  m_impl->scene = rtcNewScene(m_impl->device);
  rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.vertices.size()));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                           3 * sizeof(unsigned), mesh.triangles.size()));
  if (!v || !t) {
    rtcReleaseGeometry(geom);
    throw ProcessingError("Embree: cannot allocate the mesh buffers (" + std::to_string(mesh.triangles.size()) +
                          " triangles)");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    v[3 * i] = mesh.vertices[i].x();
    v[3 * i + 1] = mesh.vertices[i].y();
    v[3 * i + 2] = mesh.vertices[i].z();
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      t[3 * i + static_cast<std::size_t>(k)] = mesh.triangles[i][static_cast<std::size_t>(k)];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(m_impl->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m_impl->scene);
  if (rtcGetDeviceError(m_impl->device) != RTC_ERROR_NONE) throw ProcessingError("Embree: building the scene failed");
}

MeshScene::~MeshScene() = default;

bool MeshScene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar, double tNear) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray = makeRay(origin, dir, tNear, tFar);
  rtcOccluded1(m_impl->scene, &ctx, &ray);
  return ray.tfar < 0.0F; // Embree marks a hit by setting tfar to -inf
}

std::optional<MeshScene::Hit> MeshScene::firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                                  double tFar, double tNear) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray = makeRay(origin, dir, tNear, tFar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_impl->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return Hit{rh.ray.tfar, rh.hit.primID, m_mesh->triangleFacet[rh.hit.primID]};
}

void MeshScene::occludedMany(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& dirs,
                             std::vector<std::uint8_t>& blocked) const {
  blocked.assign(dirs.size(), 0);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    RTCRay ray = makeRay(origin, dirs[i].cast<double>(), 0.0, 1e30);
    rtcOccluded1(m_impl->scene, &ctx, &ray);
    blocked[i] = ray.tfar < 0.0F ? 1 : 0;
  }
}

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
