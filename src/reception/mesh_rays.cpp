#include "gnssray/reception/mesh_rays.hpp"

#include "gnssray/core/text.hpp"
#include "gnssray/reception/wall_planes.hpp"

#include "reception/rays_json.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gnssray {

std::vector<SatelliteRay> unobstructedSatelliteRays(const SignalModel& model, const std::vector<SatelliteView>& views) {
  std::vector<SatelliteRay> out;
  out.reserve(views.size());
  for (const auto& v : views) {
    SatelliteRay r;
    r.view = v;
    r.signal = model.evaluate(r.ray, v.look.elevationDeg);
    r.alpha = 0.0;
    out.push_back(r);
  }
  return out;
}

namespace {

// A satellite the mesh blocks is blocked (and, unless a model that reads the path class decided,
// unusable); with integrity, one with a reflected path is unusable.
void settle(SatelliteRay& r, MeshSatellite& m, bool integrity, bool modelDecided) {
  if (m.meshBlocked) {
    r.signal.status = SignalStatus::Blocked;
    if (!modelDecided) r.signal.usable = false;
  }
  m.excluded = !r.signal.usable || (integrity && m.path.reflected);
  if (integrity && m.path.reflected) r.signal.usable = false;
}

PathContext::Verdict contextVerdict(PathVerdict v) {
  switch (v) {
  case PathVerdict::Los: return PathContext::Verdict::Los;
  case PathVerdict::LosMultipath: return PathContext::Verdict::LosMultipath;
  case PathVerdict::NlosReflected: return PathContext::Verdict::NlosReflected;
  case PathVerdict::Nlos: return PathContext::Verdict::Nlos;
  }
  return PathContext::Verdict::Los;
}

// The model that reads the path class re-judges the ray with what the mesh says.
void judgePath(SatelliteRay& r, MeshSatellite& m, const SignalModel& model, const MeshScene* scene,
               const Eigen::Vector3d& rxLocal, const Eigen::Vector3d& dirLocal) {
  PathContext ctx;
  ctx.verdict = contextVerdict(m.path.verdict);
  if (m.path.reflected) ctx.extraPathM = m.path.extraPathM;
  if (scene) {
    m.edge = skylineEdge(*scene, rxLocal, dirLocal);
    ctx.edgeMarginDeg = m.edge.marginDeg;
    ctx.edgeDistanceM = m.edge.distanceM;
  }
  ctx.system = r.view.sat.system;
  r.signal = model.evaluatePath(r.ray, r.view.look.elevationDeg, ctx);
}

} // namespace

SkylineEdge skylineEdge(const MeshScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const double horizontal = std::hypot(dir.x(), dir.y());
  const double el = std::atan2(dir.z(), horizontal) / kRad;
  const Eigen::Vector2d h = horizontal > 0.0 ? Eigen::Vector2d(dir.x(), dir.y()) / horizontal : Eigen::Vector2d(1, 0);
  const auto at = [&](double e) {
    return Eigen::Vector3d(h.x() * std::cos(e * kRad), h.y() * std::cos(e * kRad), std::sin(e * kRad));
  };
  const bool blocked = scene.occluded(origin, dir);
  // Bisection between a blocked and a clear elevation of the same azimuth: 16 halvings of at
  // most 90 deg leave the edge within 0.002 deg.
  double lo = blocked ? el : 0.0;   // blocked side
  double hi = blocked ? 89.99 : el; // clear side
  SkylineEdge out;
  if (blocked && scene.occluded(origin, at(hi))) {
    out.marginDeg = el - 90.0; // under an overhang: no edge above
    return out;
  }
  if (!blocked && !scene.occluded(origin, at(lo))) {
    return out; // nothing at this azimuth down to the horizon: no edge
  }
  for (int k = 0; k < 16; ++k) {
    const double mid = 0.5 * (lo + hi);
    (scene.occluded(origin, at(mid)) ? lo : hi) = mid;
  }
  out.marginDeg = el - 0.5 * (lo + hi);
  if (const auto hit = scene.firstHit(origin, at(lo))) out.distanceM = hit->distanceM;
  return out;
}

void addMeshFoliage(const SignalModel& model, const MeshFoliageCrossing& crossing, double elevationDeg, bool fullStats,
                    RayStats& ray, SignalResult& signal) {
  if (crossing.surfaces == 0 || model.judgesSky()) return;
  if (!fullStats && model.firstHitMask() != 0) {
    if ((model.firstHitMask() & layerBit(Layer::Foliage)) != 0) signal = model.evaluateHit(true, elevationDeg);
    return;
  }
  LayerRayStats& f = ray[Layer::Foliage];
  f.lengthM += crossing.depthM;
  // A thousandth of a voxel (0.5 mm) of slack: the float vertices put a 4 m block at 4.0001 m.
  f.voxels += static_cast<std::uint32_t>(std::max(1.0, std::ceil(crossing.depthM / kMeshFoliageVoxelM - 1e-3)));
  f.firstM = std::min(f.firstM, crossing.firstM);
  signal = model.evaluate(ray, elevationDeg);
}

namespace {

// The mesh's foliage on one satellite's ray (rx, dir in the mesh's frame), its alpha kept as
// castSatelliteRays sets it.
void foliageOnRay(const SignalModel& model, const MeshScene& scene, const Eigen::Vector3d& rx,
                  const Eigen::Vector3d& dir, SatelliteRay& r) {
  if (!scene.hasFoliage()) return;
  addMeshFoliage(model, scene.foliageCrossing(rx, dir), r.view.look.elevationDeg, true, r.ray, r.signal);
  r.alpha = model.attenuationUnit() == "alpha" ? r.signal.attenuation : VoxelSumModel().alpha(r.ray);
}

} // namespace

std::vector<MeshSatellite> applyMesh(std::vector<SatelliteRay>& rays, const MeshScene& scene,
                                     const ReflectionFinder* reflections, const Eigen::Vector3d& receiverEcef,
                                     bool integrity, const SignalModel& model) {
  const bool pathModel = model.readsPath();
  const CityMesh& mesh = scene.mesh();
  const Eigen::Vector3d rx = mesh.toLocal(receiverEcef);
  ReflectionCandidates candidates;
  if (reflections) candidates = reflections->candidates(rx);
  std::vector<MeshSatellite> out(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    SatelliteRay& r = rays[i];
    const Eigen::Vector3d dir = mesh.frame.directionToEnu(r.view.apparentEcef - receiverEcef).normalized();
    MeshSatellite& m = out[i];
    if (reflections) {
      m.path = reflections->classify(candidates, dir);
    } else {
      m.path.directBlocked = scene.occluded(rx, dir);
      m.path.verdict = m.path.directBlocked ? PathVerdict::Nlos : PathVerdict::Los;
    }
    m.meshBlocked = m.path.directBlocked;
    if (!m.meshBlocked) foliageOnRay(model, scene, rx, dir, r);
    if (pathModel) judgePath(r, m, model, &scene, rx, dir);
    settle(r, m, integrity, pathModel);
  }
  return out;
}

std::vector<MeshSatellite> applyReflections(std::vector<SatelliteRay>& rays, const ReflectionFinder& finder,
                                            const MeshScene* mesh, const Eigen::Vector3d& receiverEcef, bool integrity,
                                            const SignalModel& model) {
  const bool pathModel = model.readsPath();
  const CityMesh& facets = finder.facetMesh();
  const ReflectionCandidates candidates = finder.candidates(facets.toLocal(receiverEcef));
  std::vector<MeshSatellite> out(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    SatelliteRay& r = rays[i];
    const Eigen::Vector3d toSat = r.view.apparentEcef - receiverEcef;
    MeshSatellite& m = out[i];
    m.path = finder.classify(candidates, facets.frame.directionToEnu(toSat).normalized());
    if (mesh) {
      const CityMesh& city = mesh->mesh();
      const Eigen::Vector3d rx = city.toLocal(receiverEcef), dir = city.frame.directionToEnu(toSat).normalized();
      m.meshBlocked = mesh->occluded(rx, dir);
      if (!m.meshBlocked) foliageOnRay(model, *mesh, rx, dir, r);
    }
    if (pathModel) {
      const CityMesh* city = mesh ? &mesh->mesh() : nullptr;
      judgePath(r, m, model, mesh, city ? city->toLocal(receiverEcef) : Eigen::Vector3d::Zero(),
                city ? Eigen::Vector3d(city->frame.directionToEnu(toSat).normalized()) : Eigen::Vector3d::UnitZ());
    }
    settle(r, m, integrity, pathModel);
  }
  return out;
}

std::string facetLabel(const CityMesh& facets, std::uint32_t facet) {
  return facets.format == kWallPlaneFormat ? "plane:" + std::to_string(facet) : std::to_string(facet);
}

std::string blockedBy(const SatelliteRay& ray, const MeshSatellite& mesh) {
  if (mesh.meshBlocked) return "mesh";
  if (ray.signal.status != SignalStatus::Blocked) return "";
  const auto& b = ray.ray[Layer::Building];
  const auto& f = ray.ray[Layer::Foliage];
  if (b.voxels > 0 && (f.voxels == 0 || b.firstM <= f.firstM)) return "building";
  return f.voxels > 0 ? "foliage" : "building";
}

void addMeshToSkyRaster(SkyRaster& raster, const MeshScene& scene, const Eigen::Vector3d& receiverEcef) {
  const CityMesh& mesh = scene.mesh();
  const EnuFrame rx(ecefToGeodetic(receiverEcef));
  const Eigen::Vector3d origin = mesh.toLocal(receiverEcef);
  constexpr int kMaxHits = 64;
  for (int el = 0; el < SkyRaster::kElCells; ++el) {
    for (int az = 0; az < SkyRaster::kAzCells; ++az) {
      const Eigen::Vector3d dir =
          mesh.frame.directionToEnu(rx.directionToEcef(enuUnitVector(az + 0.5, el + 0.5))).normalized();
      double depth = 0.0;
      double enter = 0.0;
      bool inside = false;
      bool any = false;
      double t = 0.0;
      for (int k = 0; k < kMaxHits; ++k) {
        const auto hit = scene.firstHit(origin, dir, 1e30, t);
        if (!hit) break;
        any = true;
        if (inside) depth += hit->distanceM - enter;
        enter = hit->distanceM;
        inside = !inside;
        t = hit->distanceM + 1e-3;
      }
      const auto index = static_cast<std::size_t>(el * SkyRaster::kAzCells + az);
      if (scene.hasFoliage())
        raster.foliageDepthM[index] += static_cast<float>(scene.foliageCrossing(origin, dir).depthM);
      if (!any) continue;
      float& cell = raster.buildingDepthM[index];
      cell += std::max(static_cast<float>(depth), kOpenSurfaceDepthM);
    }
  }
}

Dop usableDop(const std::vector<SatelliteRay>& rays) {
  std::vector<LineOfSight> los;
  for (const auto& r : rays) {
    if (r.signal.usable) los.push_back({r.view.sat.system, r.view.look.azimuthDeg, r.view.look.elevationDeg});
  }
  return computeDop(los);
}

std::string formatMeshRaysCsv(const std::vector<SatelliteRay>& rays, const std::vector<MeshSatellite>& mesh,
                              const SignalModel& model, const CityMesh& city, const Geodetic& receiver) {
  const std::string base = formatRaysCsv(rays, model);
  std::istringstream lines(base);
  std::string line;
  std::getline(lines, line);
  std::string out = line + ",blocked_by,path,extra_path_m,facet,reflect_e_m,reflect_n_m,reflect_u_m\n";
  const EnuFrame enu(receiver);
  for (std::size_t i = 0; std::getline(lines, line) && i < rays.size(); ++i) {
    const MeshSatellite& m = mesh[i];
    out += line + "," + blockedBy(rays[i], m) + "," + pathVerdictName(m.path.verdict) + ",";
    if (m.path.reflected) {
      const Eigen::Vector3d p = enu.toEnu(city.toEcef(m.path.point));
      out += formatFixed(m.path.extraPathM, 3) + "," + facetLabel(city, m.path.facet) + "," + formatFixed(p.x(), 3) +
             "," + formatFixed(p.y(), 3) + "," + formatFixed(p.z(), 3);
    } else {
      out += ",,,,";
    }
    out += "\n";
  }
  return out;
}

std::string formatMeshRaysJson(const std::vector<SatelliteRay>& rays, const std::vector<MeshSatellite>& mesh,
                               const SignalModel& model, const CityMesh& city, GpsTime t, const Geodetic& receiver,
                               const std::string& orbitDescription, bool approximate) {
  Json doc = raysJsonDocument(rays, model, t, receiver, orbitDescription, approximate);
  const EnuFrame enu(receiver);
  Json& sats = doc["satellites"];
  for (std::size_t i = 0; i < rays.size() && i < sats.size(); ++i) {
    const MeshSatellite& m = mesh[i];
    sats[i]["blocked_by"] = blockedBy(rays[i], m);
    sats[i]["path"] = pathVerdictName(m.path.verdict);
    if (m.path.reflected) {
      const Eigen::Vector3d p = enu.toEnu(city.toEcef(m.path.point));
      sats[i]["reflection"] = {
          {"extra_path_m", jsonRounded(m.path.extraPathM, 3)},
          {"facet", m.path.facet},
          {"point_enu_m", Json::array({jsonRounded(p.x(), 3), jsonRounded(p.y(), 3), jsonRounded(p.z(), 3)})}};
      if (city.format == kWallPlaneFormat) sats[i]["reflection"]["facet_source"] = "voxel plane";
    }
  }
  doc["mesh"] = city.path.empty() ? Json(nullptr) : Json(city.path.string()); // voxel planes without a model: null
  const Dop dop = usableDop(rays);
  doc["usable_hdop"] = jsonRounded(dop.available ? dop.hdop : std::nan(""), 3);
  return jsonText(doc, 2);
}

void applyMeshToSignals(const MeshScene* scene, const ReflectionFinder* finder, const Eigen::Vector3d& receiverEcef,
                        std::span<const Eigen::Vector3d> satellitesEcef, std::vector<SatelliteSignal>& signals,
                        const SignalModel& model) {
  const CityMesh& mesh = finder ? finder->facetMesh() : scene->mesh();
  const Eigen::Vector3d rx = mesh.toLocal(receiverEcef);
  ReflectionCandidates candidates;
  if (finder) {
    candidates = finder->candidates(rx);
  }
  for (std::size_t n = 0; n < signals.size(); ++n) {
    const Eigen::Vector3d dir = mesh.frame.directionToEnu(satellitesEcef[n] - receiverEcef).normalized();
    bool blocked = false;
    bool reflected = false;
    if (finder) {
      const PathResult path = finder->classify(candidates, dir, ReflectionFinder::Search::Exclusion);
      blocked = path.directBlocked;
      reflected = path.reflected;
    } else {
      blocked = scene->occluded(rx, dir);
    }
    SignalResult& s = signals[n].signal;
    if (!blocked && scene && scene->hasFoliage()) {
      const CityMesh& city = scene->mesh();
      const Eigen::Vector3d cityDir = city.frame.directionToEnu(satellitesEcef[n] - receiverEcef).normalized();
      addMeshFoliage(model, scene->foliageCrossing(city.toLocal(receiverEcef), cityDir), signals[n].elevationDeg,
                     model.firstHitMask() == 0, signals[n].ray, s);
    }
    if (blocked) {
      s.status = SignalStatus::Blocked;
      s.usable = false;
      if (!std::isnan(s.probability)) {
        s.probability = 0.0;
      }
    } else if (reflected) {
      s.usable = false;
      if (!std::isnan(s.probability)) {
        s.probability = 0.0;
      }
    }
  }
}

} // namespace gnssray
