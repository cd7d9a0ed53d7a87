// A PlantCover block attenuates instead of blocking: a 4 m thick canopy block (10 m x 10 m, 5 m
// to 9 m) over a receiver. The satellite at the zenith crosses 4 m of it; every model gives the
// verdict it gives a ray with 4 m of foliage voxels (8 voxels of the spec's 0.5 m), so the mesh
// foliage goes through the models as voxel foliage does; a satellite beside the block is clear;
// typed as an obstacle (--mesh-role PlantCover=obstacle) the block blocks.
#include <gnssray/mesh/mesh_scene.hpp>
#include <gnssray/reception/mesh_rays.hpp>
#include <gnssray/scene/scene.hpp>

#include <gtest/gtest.h>

#include <sstream>

using namespace gnssray;

namespace {

const Geodetic kOrigin{47.0, 8.0, 400.0};

std::string canopyModel() {
  std::ostringstream v, solid;
  for (int k = 0; k < 8; ++k)
    v << (k ? "," : "") << "[" << ((k & 1) ? 5 : -5) << "," << ((k & 2) ? 5 : -5) << "," << ((k & 4) ? 9 : 5) << "]";
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int q = 0; q < 6; ++q)
    solid << (q ? "," : "") << "[[" << f[q][0] << "," << f[q][1] << "," << f[q][2] << "," << f[q][3] << "]]";
  return R"({"type":"CityJSON","version":"2.0","CityObjects":{"tree":{"type":"PlantCover","geometry":[{"type":"Solid","lod":"1","boundaries":[[)" +
         solid.str() + R"(]]}]}},"vertices":[)" + v.str() + "]}";
}

std::vector<SatelliteView> views(const Eigen::Vector3d& rx) {
  const EnuFrame f(ecefToGeodetic(rx));
  std::vector<SatelliteView> out;
  for (const auto& [az, el] : {std::pair{0.0, 89.9}, std::pair{90.0, 20.0}}) {
    SatelliteView v;
    v.sat.system = 'G';
    v.sat.prn = static_cast<int>(out.size()) + 1;
    v.apparentEcef = rx + 2.0e7 * f.directionToEcef(enuUnitVector(az, el));
    v.ecefAtT = v.apparentEcef;
    v.look = lookAngles(f, v.apparentEcef);
    out.push_back(v);
  }
  return out;
}

} // namespace

TEST(MeshFoliage, APlantCoverBlockAttenuatesLikeFoliageVoxels) {
  MeshOptions mo;
  mo.crs.crsOverride = enuFrameString(kOrigin);
  const CityMesh mesh = loadCityJsonText(canopyModel(), "canopy.json", mo);
  const MeshScene scene(mesh);
  const Eigen::Vector3d rx = EnuFrame(kOrigin).toEcef({0.0, 0.0, 1.5});
  RayStats fourMetres;
  fourMetres[Layer::Foliage].voxels = 8;
  fourMetres[Layer::Foliage].lengthM = 4.0;
  for (const char* spec : {"voxel-sum", "itu-p833", "binary"}) {
    SCOPED_TRACE(spec);
    const auto model = makeSignalModel(spec);
    auto rays = unobstructedSatelliteRays(*model, views(rx));
    const auto sats = applyMesh(rays, scene, nullptr, rx, false, *model);
    EXPECT_FALSE(sats[0].meshBlocked);
    EXPECT_NEAR(rays[0].ray[Layer::Foliage].lengthM, 4.0, 1e-3);
    EXPECT_EQ(rays[0].ray[Layer::Foliage].voxels, 8u);
    const SignalResult expected = model->evaluate(fourMetres, rays[0].view.look.elevationDeg);
    EXPECT_EQ(rays[0].signal.status, expected.status);
    EXPECT_NEAR(rays[0].signal.attenuation, expected.attenuation, 1e-6);
    EXPECT_EQ(rays[0].signal.usable, expected.usable);
    EXPECT_EQ(rays[1].ray[Layer::Foliage].voxels, 0u); // beside the block: clear
    EXPECT_TRUE(rays[1].signal.usable);
    EXPECT_EQ(blockedBy(rays[0], sats[0]), expected.status == SignalStatus::Blocked ? "foliage" : "");
  }
  // The NASA thresholds: 8 foliage voxels (alpha 0.8) are orange, attenuated, not blocked.
  const auto sum = makeSignalModel("voxel-sum");
  auto rays = unobstructedSatelliteRays(*sum, views(rx));
  applyMesh(rays, scene, nullptr, rx, false, *sum);
  EXPECT_EQ(rays[0].signal.status, SignalStatus::Attenuated);
  EXPECT_NEAR(rays[0].alpha, 0.8, 1e-9);

  // The forecast's path (predicted signals) gives the same verdicts.
  std::vector<SatelliteSignal> signals(2);
  std::vector<Eigen::Vector3d> targets;
  for (std::size_t k = 0; k < 2; ++k) {
    signals[k].elevationDeg = rays[k].view.look.elevationDeg;
    signals[k].signal = sum->evaluate(RayStats{}, signals[k].elevationDeg);
    targets.push_back(rays[k].view.apparentEcef);
  }
  applyMeshToSignals(&scene, nullptr, rx, targets, signals, *sum);
  EXPECT_EQ(signals[0].signal.status, SignalStatus::Attenuated);
  EXPECT_TRUE(signals[1].signal.usable);

  // As an obstacle it blocks.
  mo.roles = {{"PlantCover", ObjectRole::Obstacle}};
  const CityMesh wall = loadCityJsonText(canopyModel(), "canopy.json", mo);
  const MeshScene wallScene(wall);
  auto blocked = unobstructedSatelliteRays(*sum, views(rx));
  const auto b = applyMesh(blocked, wallScene, nullptr, rx, false, *sum);
  EXPECT_TRUE(b[0].meshBlocked);
  EXPECT_EQ(blocked[0].signal.status, SignalStatus::Blocked);
}
