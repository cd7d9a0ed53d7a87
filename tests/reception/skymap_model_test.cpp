// The sky-map model over a voxel map: closed forms on a cluster of voxels inside one cell, a
// brute-force check against skyMapVisibility with directions from lookAngles, the ground-normal
// frame on a tilted terrain plane, spec parsing, and the dispatch through predictSignals.
#include "gnssray/core/error.hpp"
#include "gnssray/features/skymap.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/reception/skymap_model.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace gnssray;

namespace {

const Geodetic kRx{47.0, 8.0, 500.0};

// A map on a 0.5 m grid anchored 100 m west, south and below the receiver.
VoxelMap emptyMap() {
  VoxelMap m;
  m.frame.voxelSizeM = 0.5;
  m.frame.anchorEcef = EnuFrame(kRx).toEcef({-100.0, -100.0, -100.0});
  m.layers = VoxelMap::standardLayers();
  return m;
}

// The voxels holding the points at `distance` (m) toward (az, el) and within `spread` voxels.
std::vector<VoxelIndex> cluster(const VoxelMap& m, double az, double el, double distance, int spread) {
  const EnuFrame enu(kRx);
  const VoxelIndex c = m.frame.indexOf(enu.toEcef(enuUnitVector(az, el) * distance));
  std::vector<VoxelIndex> out;
  for (int di = -spread; di <= spread; ++di) {
    for (int dj = -spread; dj <= spread; ++dj) {
      for (int dk = -spread; dk <= spread; ++dk) {
        out.push_back({c.i + di, c.j + dj, c.k + dk});
      }
    }
  }
  return out;
}

VoxelLayer layerOf(const std::vector<VoxelIndex>& voxels) {
  VoxelLayerBuilder b;
  for (const auto& v : voxels) {
    b.add(v);
  }
  return b.build();
}

// The direction of a voxel centre from the receiver by the geodesy module's look angles.
SkyDirection lookOf(const VoxelMap& m, const VoxelIndex& v) {
  const LookAngles look = lookAngles(EnuFrame(kRx), m.frame.centerEcef(v));
  return {look.azimuthDeg, look.elevationDeg};
}

Eigen::Vector3d satelliteAt(double az, double el) { return EnuFrame(kRx).toEcef(enuUnitVector(az, el) * 2.0e7); }

std::unique_ptr<SignalModel> attached(const std::string& spec, const VoxelMap* map) {
  auto model = makeSignalModel(spec);
  model->attachMap(map);
  return model;
}

} // namespace

TEST(SkyMapModel, OneSatelliteInAnEmptySkyIsReceivedWhole) {
  const VoxelMap map = emptyMap();
  const auto model = attached("skymap", &map);
  const Eigen::Vector3d rx = geodeticToEcef(kRx);
  const std::vector<Eigen::Vector3d> sats{satelliteAt(123.0, 47.0)};
  const auto r = model->evaluateSky(rx, sats);
  ASSERT_EQ(r.size(), 1U);
  EXPECT_DOUBLE_EQ(r[0].probability, 1.0); // v_hat = 1: nothing reduces the sky
  EXPECT_EQ(r[0].status, SignalStatus::Clear);
  EXPECT_TRUE(r[0].usable);
  // No map at all (nullptr): an open sky too.
  EXPECT_DOUBLE_EQ(attached("skymap", nullptr)->evaluateSky(rx, sats)[0].probability, 1.0);
}

TEST(SkyMapModel, AClusterInOneCellRemovesThatCellsWeight) {
  VoxelMap map = emptyMap();
  // Cell band 5 (37.5-45 deg), sector 4 (36-45 deg): 27 voxels about its centre, 20 m away.
  const auto voxels = cluster(map, 40.5, 41.25, 20.0, 1);
  const SkyMapParams params;
  const int cell = 5 * 40 + 4;
  for (const auto& v : voxels) {
    ASSERT_EQ(skyCellOf(lookOf(map, v), params), cell); // the closed form below needs one cell
  }
  map.layers[0].voxels = layerOf(voxels); // building voxels: delta -1
  const Eigen::Vector3d rx = geodeticToEcef(kRx);
  const std::vector<SkyDirection> satDirs{{45.0, 40.0}};
  const std::vector<Eigen::Vector3d> sats{satelliteAt(45.0, 40.0)};
  const double w = skyMapVisibility(satDirs, {}, {}, params).weight[static_cast<std::size_t>(cell)];
  ASSERT_GT(w, 0.03);
  // Binary baseline: the cell's whole weight goes (1e-9: directions through a rotation matrix).
  EXPECT_NEAR(attached("skymap:binary=1", &map)->evaluateSky(rx, sats)[0].probability, 1.0 - w, 1e-9);
  // The paper's model: p = sigmoid(4 (-1 - 0.25)) exp(-1e-10 * 27), b = 0 (27 >= 5).
  const double p = 1.0 / (1.0 + std::exp(5.0)) * std::exp(-27e-10);
  const auto model = attached("skymap", &map);
  EXPECT_NEAR(model->evaluateSky(rx, sats)[0].probability, 1.0 - w * (1.0 - p), 1e-9);
  const auto red = dynamic_cast<const SkyMapModel&>(*model).reductionAt(rx);
  EXPECT_EQ(red->voxels[static_cast<std::size_t>(cell)], 27);
  // m_occ = 28: too few voxels to mask (b = 1), nothing is lost.
  EXPECT_NEAR(attached("skymap:m_occ=28", &map)->evaluateSky(rx, sats)[0].probability, 1.0, 1e-12);
  // A radius shorter than the cluster's distance leaves it out.
  EXPECT_NEAR(attached("skymap:radius=15", &map)->evaluateSky(rx, sats)[0].probability, 1.0, 1e-12);

  // As foliage with a delta channel: the median of the 27 values decides p.
  VoxelMap leafy = emptyMap();
  leafy.layers[1].voxels = layerOf(voxels);
  std::vector<float> deltas(27);
  for (std::size_t n = 0; n < deltas.size(); ++n) {
    deltas[n] = -0.9F + 0.05F * static_cast<float>(n); // median: the 14th value, -0.9 + 0.65
  }
  leafy.layers[1].channels.push_back(
      VoxelChannel::of<float>("delta", 1, std::span<const float>(deltas), "median delta, dimensionless"));
  const double median = -0.9F + 0.05F * 13.0F;
  const double pf = 1.0 / (1.0 + std::exp(-4.0 * (median - 0.25))) * std::exp(-27e-10);
  EXPECT_NEAR(attached("skymap", &leafy)->evaluateSky(rx, sats)[0].probability, 1.0 - w * (1.0 - pf), 1e-6);
  // Without the channel, foliage voxels count as diffuse (delta +1).
  leafy.layers[1].channels.clear();
  const double p1 = 1.0 / (1.0 + std::exp(-3.0)) * std::exp(-27e-10);
  EXPECT_NEAR(attached("skymap", &leafy)->evaluateSky(rx, sats)[0].probability, 1.0 - w * (1.0 - p1), 1e-9);
}

TEST(SkyMapModel, MatchesBruteForceOverRandomVoxels) {
  VoxelMap map = emptyMap();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-40.0, 40.0), h(-5.0, 25.0), d(-1.0, 1.0);
  const EnuFrame enu(kRx);
  std::vector<VoxelIndex> building, foliage;
  for (int n = 0; n < 3000; ++n) {
    (n % 3 ? foliage : building).push_back(map.frame.indexOf(enu.toEcef({u(rng), u(rng), h(rng)})));
  }
  map.layers[0].voxels = layerOf(building);
  map.layers[1].voxels = layerOf(foliage);
  std::vector<float> deltas(map.layers[1].voxels.voxelCount());
  for (auto& v : deltas) {
    v = static_cast<float>(d(rng));
  }
  map.layers[1].channels.push_back(VoxelChannel::of<float>("delta", 1, std::span<const float>(deltas), "delta"));
  // Brute force: every voxel of each layer, its direction by look angles, within 30 m, above
  // the horizon; its delta from the channel by rank (building: -1).
  std::vector<SkyDirection> dirs;
  std::vector<float> ds;
  for (std::size_t l = 0; l < 2; ++l) {
    const VoxelLayer& layer = map.layers[l].voxels;
    layer.forEach([&](const VoxelIndex& v, std::uint16_t) {
      const LookAngles look = lookAngles(enu, map.frame.centerEcef(v));
      if (look.rangeM <= 30.0 && look.elevationDeg > 0.0) {
        dirs.push_back({look.azimuthDeg, look.elevationDeg});
        ds.push_back(l == 0 ? -1.0F : deltas[static_cast<std::size_t>(layer.rankOf(v))]);
      }
    });
  }
  ASSERT_GT(dirs.size(), 300U);
  const std::vector<SkyDirection> satDirs{{10.0, 15.0}, {100.0, 35.0}, {200.0, 60.0}, {300.0, 80.0}, {250.0, 8.0}};
  std::vector<Eigen::Vector3d> sats;
  for (const auto& s : satDirs) {
    sats.push_back(satelliteAt(s.azimuthDeg, s.elevationDeg));
  }
  const Eigen::Vector3d rx = geodeticToEcef(kRx);
  for (const char* spec : {"skymap:radius=30", "skymap:radius=30,binary=1"}) {
    SkyMapParams params;
    params.binary = std::string(spec).find("binary") != std::string::npos;
    const double truth = skyMapVisibility(satDirs, dirs, ds, params).vHat;
    double vHat = 0.0;
    for (const auto& r : attached(spec, &map)->evaluateSky(rx, sats)) {
      vHat += r.probability;
    }
    EXPECT_NEAR(vHat, truth, 1e-9) << spec; // same cells, same formula; rounding of the directions only
    EXPECT_LT(vHat, 5.0 - 0.1) << spec;     // the scene does reduce the sky
  }
}

TEST(SkyMapModel, TheHemisphereFollowsTheGroundNormal) {
  VoxelMap map = emptyMap();
  // A terrain plane rising 0.2 m per m eastward, in the anchor's ENU frame, 1 m cells.
  const Geodetic anchor = map.anchorGeodetic();
  const EnuFrame anchorEnu(anchor);
  std::vector<TerrainCell> cells;
  for (std::uint32_t r = 0; r < 200; ++r) {
    for (std::uint32_t c = 0; c < 200; ++c) {
      cells.push_back({c, r, 0.2 * (c + 0.5)});
    }
  }
  map.terrain = TerrainModel(anchor, 1.0, 0, 0, 200, 200, std::move(cells));
  const auto model = attached("skymap", &map);
  const Eigen::Vector3d rx = geodeticToEcef(kRx);
  const auto red = dynamic_cast<const SkyMapModel&>(*model).reductionAt(rx);
  // Closed form: the plane's normal (-0.2, 0, 1) / |.| in the anchor's ENU, taken to ECEF.
  const Eigen::Vector3d normal = anchorEnu.directionToEcef(Eigen::Vector3d(-0.2, 0.0, 1.0).normalized());
  EXPECT_NEAR((red->ecefToFrame * normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-6);
  // frame=vertical keeps the receiver's ENU.
  const auto vertical = attached("skymap:frame=vertical", &map);
  const auto redV = dynamic_cast<const SkyMapModel&>(*vertical).reductionAt(rx);
  EXPECT_NEAR((redV->ecefToFrame - EnuFrame(kRx).ecefToEnuRotation()).norm(), 0.0, 1e-12);
}

TEST(SkyMapModel, SpecsAndErrors) {
  const auto m = makeSignalModel("skymap");
  EXPECT_EQ(m->spec(), "skymap:sigma=12.5,alpha=4,beta=0.25,gamma=1e-10,m_occ=5,cell_el=7.5,cell_az=9,mask=0,"
                       "radius=50,frame=normal,binary=0,usable=0.5");
  EXPECT_EQ(makeSignalModel(m->spec())->spec(), m->spec());
  EXPECT_EQ(makeSignalModel("skymap:sigma=10,frame=vertical,binary=1")->spec(),
            "skymap:sigma=10,alpha=4,beta=0.25,gamma=1e-10,m_occ=5,cell_el=7.5,cell_az=9,mask=0,radius=50,"
            "frame=vertical,binary=1,usable=0.5");
  EXPECT_THROW(makeSignalModel("skymap:sigma=0"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:m_occ=2.5"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:frame=up"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:radius=-1"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:usable=2"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:cell_el=100"), ConfigurationError);
  EXPECT_THROW(makeSignalModel("skymap:colour=red"), ConfigurationError);
  // Not attached: a clear error, not an open sky by accident.
  const std::vector<Eigen::Vector3d> sats{satelliteAt(0.0, 45.0)};
  EXPECT_THROW(m->evaluateSky(geodeticToEcef(kRx), sats), ProcessingError);
}

TEST(SkyMapModel, PredictSignalsAndCastSatelliteRaysUseTheWholeSky) {
  VoxelMap map = emptyMap();
  map.layers[0].voxels = layerOf(cluster(map, 40.5, 41.25, 20.0, 1));
  const auto model = attached("skymap", &map);
  const VoxelRaycaster caster(map);
  const Eigen::Vector3d rx = geodeticToEcef(kRx);
  const std::vector<Eigen::Vector3d> sats{satelliteAt(45.0, 40.0), satelliteAt(220.0, 30.0)};
  const auto direct = model->evaluateSky(rx, sats);
  const auto signals = predictSignals(caster, *model, rx, sats);
  ASSERT_EQ(signals.size(), 2U);
  for (std::size_t n = 0; n < 2; ++n) {
    EXPECT_DOUBLE_EQ(signals[n].signal.probability, direct[n].probability);
  }
  EXPECT_LT(direct[0].probability, 1.0);
  EXPECT_GT(direct[1].probability, 0.999999); // the far side of the sky keeps its weight
}
