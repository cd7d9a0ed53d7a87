// Wall planes from the exposed faces of building voxels: per-face normals by principal component
// analysis of the face centres around each face, region growing over face-adjacent faces against
// the region's refitted least-squares plane, a polygon of rectangles per plane. docs/mesh.md.
#include "gnssray/reception/wall_planes.hpp"

#include "gnssray/core/error.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

namespace gnssray {

namespace {

constexpr std::int64_t kKeyOffset = 1 << 21;

std::uint64_t voxelKey(std::int64_t i, std::int64_t j, std::int64_t k) {
  return static_cast<std::uint64_t>(i + kKeyOffset) | (static_cast<std::uint64_t>(j + kKeyOffset) << 22U) |
         (static_cast<std::uint64_t>(k + kKeyOffset) << 44U);
}

/// The six grid directions: -x, +x, -y, +y, -z, +z.
constexpr std::array<std::array<int, 3>, 6> kDirs{
    {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}}};

struct Face {
  VoxelIndex voxel;
  int dir = 0;                                      ///< index into kDirs
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(); ///< ENU of the planes' frame (m)
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();   ///< the face's outward grid normal in ENU (unit)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(); ///< estimated surface normal, out of the building (unit)
  double roughness = 0.0;                           ///< rms distance of the neighbourhood from its plane (m)
  bool wall = false;                                ///< near-vertical estimated normal
};

/// Running sums of points for a least-squares plane.
struct PlaneSums {
  double n = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  Eigen::Vector3d axisSum = Eigen::Vector3d::Zero(); ///< sum of the faces' outward grid normals
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& axis) {
    n += 1.0;
    sum += p;
    outer += p * p.transpose();
    axisSum += axis;
  }
  Eigen::Vector3d mean() const { return sum / n; }
  /// Unit normal of the least-squares plane turned toward axisSum (out of the building), and the
  /// rms residual (m). A neighbourhood spread along a line only (a wall one voxel high) leaves the
  /// plane free to turn about it: the normal is then the outward direction square to the line.
  std::pair<Eigen::Vector3d, double> fit() const {
    const Eigen::Vector3d m = mean();
    const Eigen::Matrix3d cov = outer / n - m * m.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d normal = eig.eigenvectors().col(0);
    const Eigen::Vector3d out = axisSum.norm() > 0.0 ? axisSum.normalized() : normal;
    if (std::abs(normal.dot(out)) < 0.5) {
      const Eigen::Vector3d line = eig.eigenvectors().col(2);
      normal = out - out.dot(line) * line;
      normal = normal.norm() > 1e-9 ? normal.normalized() : out;
    }
    if (normal.dot(out) < 0.0) normal = -normal;
    return {normal, std::sqrt(std::max(eig.eigenvalues()(0), 0.0))};
  }
  /// The least-squares vertical plane (normal horizontal, z up), by the same rules in the
  /// horizontal plane: a line fitted to the points' horizontal positions.
  Eigen::Vector3d fitVertical() const {
    const Eigen::Vector2d m = mean().head<2>();
    const Eigen::Matrix2d cov = outer.topLeftCorner<2, 2>() / n - m * m.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    Eigen::Vector2d normal = eig.eigenvectors().col(0);
    const Eigen::Vector2d outH = axisSum.head<2>();
    const Eigen::Vector2d out = outH.norm() > 1e-9 ? outH.normalized() : normal;
    if (std::abs(normal.dot(out)) < 0.5) {
      const Eigen::Vector2d line = eig.eigenvectors().col(1);
      normal = out - out.dot(line) * line;
      normal = normal.norm() > 1e-9 ? normal.normalized() : out;
    }
    if (normal.dot(out) < 0.0) normal = -normal;
    return {normal.x(), normal.y(), 0.0};
  }
};

void checkOptions(const WallPlaneOptions& o) {
  const auto bad = [](const std::string& what) { throw ConfigurationError("wall planes: " + what); };
  if (!(o.toleranceVoxels > 0.0 && o.toleranceVoxels <= 5.0)) bad("tolerance must be in (0, 5] voxels");
  if (!(o.maxAngleDeg > 0.0 && o.maxAngleDeg <= 90.0)) bad("angle must be in (0, 90] degrees");
  if (!(o.maxTiltDeg >= 0.0 && o.maxTiltDeg < 90.0)) bad("tilt must be in [0, 90) degrees");
  if (!(o.minAreaM2 >= 0.0 && std::isfinite(o.minAreaM2))) bad("minimum area must be >= 0 m^2");
  if (o.normalRadiusVoxels < 1 || o.normalRadiusVoxels > 4) bad("normal radius must be 1 to 4 voxels");
}

/// Builds the facet of one region: rectangles one voxel wide along the wall, each spanning the
/// height range of the face corners that fall in it, consecutive equal ones merged.
void addFacet(CityMesh& mesh, const std::vector<const Face*>& faces, const Eigen::Vector3d& normal,
              const Eigen::Vector3d& point, double size, const std::array<Eigen::Vector3d, 6>& axes) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = up.cross(normal).normalized(); // along the wall, horizontal
  const Eigen::Vector3d v = normal.cross(u);               // up the wall
  std::map<long, std::pair<double, double>> strips;        // strip index -> v range (m)
  double area = 0.0;
  double worst = 0.0;
  for (const Face* f : faces) {
    area += size * size * std::abs(normal.dot(f->axis));
    worst = std::max(worst, std::abs(normal.dot(f->centre - point)));
    // The face's two edge directions: the grid axes other than its own.
    const int a = f->dir / 2;
    const Eigen::Vector3d& t1 = axes[static_cast<std::size_t>(2 * ((a + 1) % 3) + 1)];
    const Eigen::Vector3d& t2 = axes[static_cast<std::size_t>(2 * ((a + 2) % 3) + 1)];
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d corner =
          f->centre + 0.5 * size * ((c & 1) ? 1.0 : -1.0) * t1 + 0.5 * size * ((c & 2) ? 1.0 : -1.0) * t2;
      const Eigen::Vector3d rel = corner - point;
      const double cu = rel.dot(u);
      const double cv = rel.dot(v);
      // A corner on a strip boundary belongs to both strips it touches.
      for (long s :
           {static_cast<long>(std::floor(cu / size - 1e-9)), static_cast<long>(std::floor(cu / size + 1e-9))}) {
        auto [it, fresh] = strips.try_emplace(s, cv, cv);
        if (!fresh) it->second = {std::min(it->second.first, cv), std::max(it->second.second, cv)};
      }
    }
  }
  const auto facet = static_cast<std::uint32_t>(mesh.facets.size());
  MeshFacet mf;
  mf.object = 0;
  mf.firstTriangle = static_cast<std::uint32_t>(mesh.triangles.size());
  mf.kind = SurfaceKind::Wall;
  mf.normal = normal;
  mf.point = point;
  mf.areaM2 = area;
  mf.nonPlanarityM = worst;
  const auto addRect = [&](double u0, double u1, double v0, double v1) {
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (const auto& [cu, cv] : {std::pair{u0, v0}, std::pair{u1, v0}, std::pair{u1, v1}, std::pair{u0, v1}})
      mesh.vertices.push_back((point + cu * u + cv * v).cast<float>());
    // (u, v, normal) is right-handed: counter-clockwise in (u, v) seen from the front.
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.triangles.push_back({base, base + 2, base + 3});
    mesh.triangleFacet.push_back(facet);
    mesh.triangleFacet.push_back(facet);
    mesh.surfaceTriangles[static_cast<std::size_t>(SurfaceKind::Wall)] += 2;
  };
  bool open = false;
  double u0 = 0.0;
  double uEnd = 0.0;
  std::pair<double, double> range;
  for (const auto& [s, r] : strips) {
    const double lo = static_cast<double>(s) * size;
    if (open && lo == uEnd && r == range) {
      uEnd = lo + size;
      continue;
    }
    if (open) addRect(u0, uEnd, range.first, range.second);
    open = true;
    u0 = lo;
    uEnd = lo + size;
    range = r;
  }
  if (open) addRect(u0, uEnd, range.first, range.second);
  mf.triangleCount = static_cast<std::uint32_t>(mesh.triangles.size()) - mf.firstTriangle;
  mesh.facets.push_back(mf);
}

} // namespace

CityMesh fitWallPlanes(const VoxelMap& map, const WallPlaneOptions& options, WallPlaneStats* statsOut) {
  checkOptions(options);
  WallPlaneStats stats;
  CityMesh mesh;
  mesh.format = kWallPlaneFormat;
  mesh.frame = EnuFrame(map.anchorGeodetic());
  mesh.objects = {"building voxels"};
  const GridFrame& grid = map.frame;
  const double size = grid.voxelSizeM;

  std::vector<const VoxelLayer*> layers;
  for (const auto& l : map.layers) {
    if (l.role == Layer::Building) layers.push_back(&l.voxels);
  }
  std::vector<VoxelIndex> voxels;
  for (const VoxelLayer* l : layers)
    l->forEach([&](const VoxelIndex& v, std::uint16_t) { voxels.push_back(v); });
  std::sort(voxels.begin(), voxels.end());
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  stats.buildingVoxels = voxels.size();
  const auto occupied = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    const VoxelIndex v{static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), static_cast<std::int32_t>(k)};
    return std::any_of(layers.begin(), layers.end(), [&](const VoxelLayer* l) { return l->occupied(v); });
  };

  // The grid axes in ENU (grid axes are ECEF axes).
  std::array<Eigen::Vector3d, 6> axes;
  for (std::size_t d = 0; d < 6; ++d) {
    axes[d] = mesh.frame.directionToEnu(Eigen::Vector3d(kDirs[d][0], kDirs[d][1], kDirs[d][2]));
  }
  // Exposed faces in voxel order; a voxel's faces are contiguous, found through the key map.
  std::vector<Face> faces;
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> byVoxel; // first face, count
  byVoxel.reserve(voxels.size() / 2 + 16);
  for (const auto& v : voxels) {
    const auto first = static_cast<std::uint32_t>(faces.size());
    for (int d = 0; d < 6; ++d) {
      const auto& e = kDirs[static_cast<std::size_t>(d)];
      if (occupied(std::int64_t{v.i} + e[0], std::int64_t{v.j} + e[1], std::int64_t{v.k} + e[2])) continue;
      Face f;
      f.voxel = v;
      f.dir = d;
      const Eigen::Vector3d c = grid.centerEcef(v) + 0.5 * size * Eigen::Vector3d(e[0], e[1], e[2]);
      f.centre = mesh.frame.toEnu(c);
      f.axis = axes[static_cast<std::size_t>(d)];
      faces.push_back(f);
    }
    const auto count = static_cast<std::uint32_t>(faces.size()) - first;
    if (count > 0) byVoxel.emplace(voxelKey(v.i, v.j, v.k), std::pair{first, count});
  }
  stats.exposedFaces = faces.size();
  const auto forNeighbours = [&](const Face& f, int radius, auto&& fn) {
    for (int dk = -radius; dk <= radius; ++dk) {
      for (int dj = -radius; dj <= radius; ++dj) {
        for (int di = -radius; di <= radius; ++di) {
          const auto it = byVoxel.find(
              voxelKey(std::int64_t{f.voxel.i} + di, std::int64_t{f.voxel.j} + dj, std::int64_t{f.voxel.k} + dk));
          if (it == byVoxel.end()) continue;
          for (std::uint32_t n = it->second.first; n < it->second.first + it->second.second; ++n)
            fn(n);
        }
      }
    }
  };

  // Normals: the least-squares plane of the faces around each face that look the same way
  // (outward grid normals not opposed), one face per task: independent of the thread count.
  const double maxUp = std::sin(options.maxTiltDeg * M_PI / 180.0);
  tbb::parallel_for(std::size_t{0}, faces.size(), [&](std::size_t i) {
    Face& f = faces[i];
    PlaneSums sums;
    forNeighbours(f, options.normalRadiusVoxels, [&](std::uint32_t n) {
      if (faces[n].axis.dot(f.axis) >= -1e-9) sums.add(faces[n].centre, faces[n].axis);
    });
    const auto [normal, rms] = sums.fit();
    f.normal = normal;
    f.roughness = rms;
    f.wall = std::abs(normal.z()) <= maxUp;
  });

  // Region growing from the smoothest faces first (ties by face order).
  std::vector<std::uint32_t> order;
  for (std::uint32_t i = 0; i < faces.size(); ++i) {
    if (faces[i].wall) order.push_back(i);
  }
  stats.wallFaces = order.size();
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return faces[a].roughness < faces[b].roughness; });
  const double tolerance = options.toleranceVoxels * size;
  const double minCos = std::cos(options.maxAngleDeg * M_PI / 180.0);
  std::vector<std::int32_t> region(faces.size(), -1);
  std::int32_t regions = 0;
  for (std::uint32_t seed : order) {
    if (region[seed] >= 0) continue;
    const std::int32_t id = regions++;
    PlaneSums sums;
    sums.add(faces[seed].centre, faces[seed].axis);
    Eigen::Vector3d normal = Eigen::Vector3d(faces[seed].normal.x(), faces[seed].normal.y(), 0.0).normalized();
    Eigen::Vector3d point = faces[seed].centre;
    double refitAt = 8.0;
    std::vector<std::uint32_t> members{seed};
    std::deque<std::uint32_t> queue{seed};
    region[seed] = id;
    while (!queue.empty()) {
      const std::uint32_t cur = queue.front();
      queue.pop_front();
      forNeighbours(faces[cur], 1, [&](std::uint32_t n) {
        const Face& g = faces[n];
        if (region[n] >= 0 || !g.wall) return;
        if (g.axis.dot(normal) <= 0.0 || g.normal.dot(normal) < minCos) return;
        if (std::abs(normal.dot(g.centre - point)) > tolerance) return;
        region[n] = id;
        members.push_back(n);
        queue.push_back(n);
        sums.add(g.centre, g.axis);
        if (sums.n >= refitAt) { // refit as the region doubles: the plane settles as it grows
          refitAt *= 2.0;
          normal = sums.fitVertical();
          point = sums.mean();
        }
      });
    }
    if (members.size() >= 3) {
      normal = sums.fitVertical();
      point = sums.mean();
    }
    std::vector<const Face*> fs;
    double area = 0.0;
    for (auto m : members) {
      fs.push_back(&faces[m]);
      area += size * size * std::abs(normal.dot(faces[m].axis));
    }
    if (area < options.minAreaM2) continue;
    addFacet(mesh, fs, normal, point, size, axes);
    stats.facesInPlanes += members.size();
  }
  stats.regions = static_cast<std::uint64_t>(regions);
  stats.planes = mesh.facets.size();
  if (statsOut) *statsOut = stats;
  return mesh;
}

namespace {

/// The building voxels of a map as an occluder in the planes' frame.
class VoxelOccluder : public SegmentOccluder {
public:
  VoxelOccluder(const VoxelRaycaster& caster, const EnuFrame& frame) : m_caster(caster), m_frame(frame) {}
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar) const override {
    const Ray ray{m_frame.toEcef(origin), m_frame.directionToEcef(dir), std::isfinite(tFar) ? tFar : kInfiniteRange};
    return m_caster.firstHit(ray, layerBit(Layer::Building)).hit;
  }

private:
  const VoxelRaycaster& m_caster;
  const EnuFrame& m_frame;
};

/// A city model in its own frame as an occluder in the planes' frame.
class MeshOccluder : public SegmentOccluder {
public:
  MeshOccluder(const MeshScene& scene, const EnuFrame& frame) : m_scene(scene), m_frame(frame) {}
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tFar) const override {
    const CityMesh& mesh = m_scene.mesh();
    const Eigen::Vector3d o = mesh.toLocal(m_frame.toEcef(origin));
    const Eigen::Vector3d d = mesh.frame.directionToEnu(m_frame.directionToEcef(dir)).normalized();
    return m_scene.occluded(o, d, tFar);
  }

private:
  const MeshScene& m_scene;
  const EnuFrame& m_frame;
};

} // namespace

VoxelMap solidBuildings(const VoxelMap& map) {
  VoxelMap out;
  out.frame = map.frame;
  out.terrain = map.terrain;
  out.provenance = map.provenance;
  const GridFrame& grid = map.frame;
  const double size = grid.voxelSizeM;
  const EnuFrame enu(map.anchorGeodetic());
  const Eigen::Vector3d down = -enu.directionToEcef(Eigen::Vector3d::UnitZ());
  double lowest = std::numeric_limits<double>::infinity(); // ellipsoidal height (m)
  std::vector<VoxelIndex> voxels;
  for (const auto& l : map.layers) {
    if (l.role != Layer::Building) continue;
    l.voxels.forEach([&](const VoxelIndex& v, std::uint16_t) { voxels.push_back(v); });
  }
  std::sort(voxels.begin(), voxels.end());
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  std::vector<Geodetic> at(voxels.size());
  for (std::size_t n = 0; n < voxels.size(); ++n) {
    at[n] = ecefToGeodetic(grid.centerEcef(voxels[n]));
    lowest = std::min(lowest, at[n].heightM);
  }
  VoxelLayerBuilder builder;
  for (std::size_t n = 0; n < voxels.size(); ++n) {
    const Eigen::Vector3d c = grid.centerEcef(voxels[n]);
    double ground = lowest;
    if (const auto t = map.terrain.heightAt(at[n].latDeg, at[n].lonDeg)) ground = t->heightM;
    builder.add(voxels[n]);
    // Half-voxel steps down the vertical: a voxel the line only clips at a corner may be
    // skipped, which leaves a pinhole inside the solid, never a gap in its outer faces' rows.
    for (double t = 0.5 * size; at[n].heightM - t >= ground; t += 0.5 * size)
      builder.add(grid.indexOf(c + t * down));
  }
  out.layers.push_back({"building", Layer::Building, builder.build(), {}});
  return out;
}

struct WallPlaneReflections::Impl {
  std::optional<VoxelMap> solid;
  std::unique_ptr<VoxelRaycaster> solidCaster;
  const VoxelRaycaster* caster = nullptr;
  WallPlaneStats stats;
  CityMesh planes;
  std::unique_ptr<VoxelOccluder> voxels;
  std::unique_ptr<MeshOccluder> mesh;
  std::unique_ptr<ReflectionFinder> finder;
};

WallPlaneReflections::WallPlaneReflections(const VoxelMap& map, const VoxelRaycaster& caster, const MeshScene* mesh,
                                           const WallPlaneOptions& planeOptions, const ReflectionOptions& options)
    : m_impl(std::make_unique<Impl>()) {
  const VoxelMap* source = &map;
  m_impl->caster = &caster;
  if (planeOptions.fillToGround) {
    m_impl->solid = solidBuildings(map);
    m_impl->solidCaster = std::make_unique<VoxelRaycaster>(*m_impl->solid);
    source = &*m_impl->solid;
    m_impl->caster = m_impl->solidCaster.get();
  }
  m_impl->planes = fitWallPlanes(*source, planeOptions, &m_impl->stats);
  m_impl->voxels = std::make_unique<VoxelOccluder>(*m_impl->caster, m_impl->planes.frame);
  std::vector<const SegmentOccluder*> occluders{m_impl->voxels.get()};
  if (mesh) {
    m_impl->mesh = std::make_unique<MeshOccluder>(*mesh, m_impl->planes.frame);
    occluders.push_back(m_impl->mesh.get());
  }
  m_impl->finder =
      std::make_unique<ReflectionFinder>(m_impl->planes, std::move(occluders), map.frame.voxelSizeM, options);
}

WallPlaneReflections::~WallPlaneReflections() = default;

const CityMesh& WallPlaneReflections::planes() const { return m_impl->planes; }
void WallPlaneReflections::setPath(const std::filesystem::path& path) { m_impl->planes.path = path; }
const VoxelRaycaster& WallPlaneReflections::occluder() const { return *m_impl->caster; }
const WallPlaneStats& WallPlaneReflections::stats() const { return m_impl->stats; }
const ReflectionFinder& WallPlaneReflections::finder() const { return *m_impl->finder; }

} // namespace gnssray
