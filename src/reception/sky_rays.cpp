#include "gnssray/reception/sky_rays.hpp"

#include "gnssray/core/text.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include "core/json.hpp"
#include "reception/rays_json.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gnssray {

namespace {

// The NASA alpha of the rays table: the model's own attenuation when that is an alpha
// (voxel-sum with its ab and af), else the paper's defaults (ab 1, af 0.1) as a geometry figure.
double voxelSumAlpha(const SignalModel& model, const RayStats& ray, const SignalResult& verdict) {
  return model.attenuationUnit() == "alpha" ? verdict.attenuation : VoxelSumModel().alpha(ray);
}

bool showsProbability(const SignalModel& model) { return model.probabilityKind() != ProbabilityKind::None; }

std::string attenDb(const SignalModel& model, const SatelliteRay& r) {
  if (model.attenuationUnit() != "dB") {
    return "";
  }
  return std::isfinite(r.signal.attenuation) ? formatFixed(r.signal.attenuation, 2) : "inf";
}

void header(std::ostringstream& out, GpsTime t, const Geodetic& rx, const std::string& orbits, bool approximate,
            const SignalModel& model) {
  out << formatIso8601Utc(t, 3) << " (" << formatGpst(t, 3) << ")\nreceiver " << formatFixed(rx.latDeg, 7) << ", "
      << formatFixed(rx.lonDeg, 7) << ", " << formatFixed(rx.heightM, 2) << " m (WGS84 ellipsoidal)\norbits: " << orbits
      << (approximate ? "  [APPROXIMATE: " + orbitApproximateReason(orbits) + "]" : "") << "\nmodel: " << model.spec()
      << "\n";
}

} // namespace

std::vector<SatelliteRay> castSatelliteRays(const VoxelRaycaster& caster, const SignalModel& model,
                                            const Eigen::Vector3d& receiverEcef,
                                            const std::vector<SatelliteView>& views) {
  std::vector<Ray> rays;
  rays.reserve(views.size());
  for (const auto& v : views) {
    const Eigen::Vector3d d = v.apparentEcef - receiverEcef;
    rays.push_back({receiverEcef, d, d.norm()});
  }
  std::vector<RayStats> stats(rays.size());
  caster.cast(rays, stats, 1);
  std::vector<SignalResult> sky;
  if (model.judgesSky()) { // skymap: the rays are reported, the verdicts come from the whole sky
    std::vector<Eigen::Vector3d> targets;
    targets.reserve(views.size());
    for (const auto& v : views) {
      targets.push_back(v.apparentEcef);
    }
    sky = model.evaluateSky(receiverEcef, targets);
  }
  std::vector<SatelliteRay> out;
  out.reserve(views.size());
  for (std::size_t n = 0; n < views.size(); ++n) {
    SatelliteRay r;
    r.view = views[n];
    r.ray = stats[n];
    r.signal = sky.empty() ? model.evaluate(stats[n], views[n].look.elevationDeg) : sky[n];
    r.alpha = voxelSumAlpha(model, stats[n], r.signal);
    out.push_back(r);
  }
  return out;
}

std::string formatRaysCsv(const std::vector<SatelliteRay>& rays, const SignalModel& model) {
  // The probabilistic and skymap models add the probability (fraction) received (column p).
  const bool prob = showsProbability(model);
  std::string out = "sat,az_deg,el_deg,building_voxels,foliage_voxels,building_depth_m,foliage_depth_m,alpha,atten_db,"
                    "status,usable";
  out += prob ? ",p\n" : "\n";
  for (const auto& r : rays) {
    out += r.view.sat.str() + "," + formatFixed(r.view.look.azimuthDeg, 4) + "," +
           formatFixed(r.view.look.elevationDeg, 4) + "," + std::to_string(r.ray[Layer::Building].voxels) + "," +
           std::to_string(r.ray[Layer::Foliage].voxels) + "," + formatFixed(r.ray[Layer::Building].lengthM, 3) + "," +
           formatFixed(r.ray[Layer::Foliage].lengthM, 3) + "," + formatFixed(r.alpha, 3) + "," + attenDb(model, r) +
           "," + std::string(signalStatusName(r.signal.status)) + "," + (r.signal.usable ? "1" : "0") +
           (prob ? "," + formatFixed(r.signal.probability, 4) : std::string()) + "\n";
  }
  return out;
}

Json raysJsonDocument(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t, const Geodetic& rx,
                      const std::string& orbitDescription, bool approximate) {
  Json sats = Json::array();
  for (const auto& r : rays) {
    Json o = {{"sat", r.view.sat.str()},
              {"az_deg", jsonRounded(r.view.look.azimuthDeg, 4)},
              {"el_deg", jsonRounded(r.view.look.elevationDeg, 4)}};
    for (Layer l : {Layer::Building, Layer::Foliage}) {
      const auto& s = r.ray[l];
      o[std::string(layerName(l))] = {{"voxels", static_cast<unsigned long long>(s.voxels)},
                                      {"depth_m", jsonRounded(s.lengthM, 3)},
                                      {"points", static_cast<unsigned long long>(s.points)},
                                      {"first_m", jsonRounded(s.firstM, 3)}}; // null when the ray crosses none
    }
    o["alpha"] = jsonRounded(r.alpha, 4);
    o["attenuation"] = jsonRounded(r.signal.attenuation, 3);
    o["cn0_dbhz"] = jsonRounded(r.signal.cn0DbHz, 2);
    o["status"] = signalStatusName(r.signal.status);
    o["usable"] = r.signal.usable;
    if (showsProbability(model)) {
      o["p"] = jsonRounded(r.signal.probability, 4);
    }
    sats.push_back(std::move(o));
  }
  const Json doc = {
      {"time_utc", formatIso8601Utc(t, 3)},
      {"receiver_lla", Json::array({jsonRounded(rx.latDeg, 8), jsonRounded(rx.lonDeg, 8), jsonRounded(rx.heightM, 3)})},
      {"orbits", orbitDescription},
      {"approximate", approximate},
      {"model", model.spec()},
      {"attenuation_unit", model.attenuationUnit()},
      {"satellites", std::move(sats)}};
  return doc;
}

std::string formatRaysJson(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t,
                           const Geodetic& rx, const std::string& orbitDescription, bool approximate) {
  return jsonText(raysJsonDocument(rays, model, t, rx, orbitDescription, approximate), 2);
}

std::string formatRaysTable(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t,
                            const Geodetic& rx, const std::string& orbitDescription, bool approximate) {
  std::ostringstream out;
  header(out, t, rx, orbitDescription, approximate, model);
  int usable = 0;
  double vHat = 0.0;
  for (const auto& r : rays) {
    usable += r.signal.usable ? 1 : 0;
    vHat += r.signal.probability;
  }
  out << rays.size() << " satellites above the mask, " << usable << " usable";
  // A model of received fractions (skymap) predicts the count as their sum.
  const bool fractions = model.probabilityKind() == ProbabilityKind::ReceivedFraction;
  out << (fractions ? ", v_hat " + formatFixed(vHat, 3) : std::string()) << "\n\n";
  out << "sat     az_deg  el_deg  bld_vox  fol_vox  bld_m   fol_m   alpha  atten   status      usable\n";
  for (const auto& r : rays) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-5s %8s %7s %8u %8u %6s %7s %7s %6s  %-11s %s\n", r.view.sat.str().c_str(),
                  formatFixed(r.view.look.azimuthDeg, 2).c_str(), formatFixed(r.view.look.elevationDeg, 2).c_str(),
                  r.ray[Layer::Building].voxels, r.ray[Layer::Foliage].voxels,
                  formatFixed(r.ray[Layer::Building].lengthM, 2).c_str(),
                  formatFixed(r.ray[Layer::Foliage].lengthM, 2).c_str(), formatFixed(r.alpha, 2).c_str(),
                  attenDb(model, r).c_str(), std::string(signalStatusName(r.signal.status)).c_str(),
                  r.signal.usable ? "yes" : "no");
    out << buf;
  }
  return out.str();
}

SkyRaster skyRaster(const VoxelRaycaster& caster, const EnuFrame& receiver, unsigned threads) {
  constexpr int nA = SkyRaster::kAzCells, nE = SkyRaster::kElCells;
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(nA * nE));
  for (int e = 0; e < nE; ++e) {
    for (int a = 0; a < nA; ++a) {
      rays.push_back(
          {receiver.originEcef(), receiver.directionToEcef(enuUnitVector(a + 0.5, e + 0.5)), kInfiniteRange});
    }
  }
  std::vector<RayStats> stats(rays.size());
  caster.cast(rays, stats, threads);
  SkyRaster out;
  out.buildingDepthM.resize(rays.size());
  out.foliageDepthM.resize(rays.size());
  for (std::size_t n = 0; n < rays.size(); ++n) {
    out.buildingDepthM[n] = static_cast<float>(stats[n][Layer::Building].lengthM);
    out.foliageDepthM[n] = static_cast<float>(stats[n][Layer::Foliage].lengthM);
  }
  return out;
}

} // namespace gnssray
