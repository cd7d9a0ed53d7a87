// Signal models: the published formulas and thresholds, spec parsing and its errors, and the
// per-satellite prediction through a synthetic street canyon.
#include "gnssray/core/error.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

namespace {

RayStats stats(std::uint32_t building, std::uint32_t foliage, double foliageM = 0.0) {
  RayStats s;
  s[Layer::Building].voxels = building;
  s[Layer::Building].lengthM = 0.5 * building;
  s[Layer::Foliage].voxels = foliage;
  s[Layer::Foliage].lengthM = foliageM;
  return s;
}

} // namespace

TEST(SignalModel, VoxelSumFollowsThePaper) {
  const VoxelSumModel m;
  // alpha = 1.0 * building + 0.1 * foliage; grey < 0.1 <= yellow < 0.4 <= orange < 1.0 <= red.
  EXPECT_DOUBLE_EQ(m.alpha(stats(2, 3)), 2.3);
  EXPECT_EQ(m.colour(0.0), AlphaColour::Grey);
  EXPECT_EQ(m.colour(0.0999), AlphaColour::Grey);
  EXPECT_EQ(m.colour(0.1), AlphaColour::Yellow);
  EXPECT_EQ(m.colour(0.3999), AlphaColour::Yellow);
  EXPECT_EQ(m.colour(0.4), AlphaColour::Orange);
  EXPECT_EQ(m.colour(0.9999), AlphaColour::Orange);
  EXPECT_EQ(m.colour(1.0), AlphaColour::Red);
  const auto clear = m.evaluate(stats(0, 0), 45.0);
  EXPECT_EQ(clear.status, SignalStatus::Clear);
  EXPECT_TRUE(clear.usable);
  EXPECT_TRUE(std::isnan(clear.cn0DbHz));
  const auto leafy = m.evaluate(stats(0, 3), 45.0);
  EXPECT_EQ(leafy.status, SignalStatus::Attenuated);
  EXPECT_NEAR(leafy.attenuation, 0.3, 1e-12);
  EXPECT_FALSE(leafy.usable); // usable only below alpha 0.1
  EXPECT_EQ(m.evaluate(stats(1, 0), 45.0).status, SignalStatus::Blocked);
  EXPECT_EQ(m.evaluate(stats(0, 10), 45.0).status, SignalStatus::Blocked); // alpha may reach 1.0 in foliage
  // The paper's pessimistic forecast: 100 % per foliage voxel.
  const auto pessimistic = makeSignalModel("voxel-sum:af=1.0");
  EXPECT_EQ(pessimistic->evaluate(stats(0, 1), 45.0).status, SignalStatus::Blocked);
  const auto lenient = makeSignalModel("voxel-sum:usable=0.5");
  EXPECT_TRUE(lenient->evaluate(stats(0, 4), 45.0).usable);
}

TEST(SignalModel, ItuP833FoliageLossAndCn0) {
  const ItuP833Model l1; // gnss-l1: A_m 35 dB, gamma 3 dB/m
  EXPECT_DOUBLE_EQ(l1.foliageLossDb(0.0), 0.0);
  EXPECT_NEAR(l1.foliageLossDb(5.0), 35.0 * (1.0 - std::exp(-15.0 / 35.0)), 1e-12);
  EXPECT_NEAR(l1.foliageLossDb(0.01), 0.03, 1e-4); // slope gamma at small depth
  EXPECT_NEAR(l1.foliageLossDb(1e4), 35.0, 1e-9);  // saturates at A_m
  // The continuous-wave 1.5 GHz curve saturates near 27 dB at about 200 m of foliage (ITU-R
  // P.833 as described by Moore et al.).
  const auto cw = makeSignalModel("itu-p833:preset=itu-cw-1.5ghz");
  const auto* cwModel = dynamic_cast<const ItuP833Model*>(cw.get());
  ASSERT_NE(cwModel, nullptr);
  EXPECT_NEAR(cwModel->foliageLossDb(200.0), 26.5, 3.0);
  // Open sky: 48 dB-Hz at zenith, 48 - 12 (1 - sin el) below.
  const OpenSkyCn0 sky;
  EXPECT_DOUBLE_EQ(sky(90.0), 48.0);
  EXPECT_DOUBLE_EQ(sky(30.0), 42.0);
  EXPECT_DOUBLE_EQ(sky(0.0), 36.0);
  const auto clear = l1.evaluate(stats(0, 0), 30.0);
  EXPECT_EQ(clear.status, SignalStatus::Clear);
  EXPECT_DOUBLE_EQ(clear.cn0DbHz, 42.0);
  EXPECT_TRUE(clear.usable);
  // 2 m of foliage at 30 deg: 35 (1 - exp(-6/35)) = 5.52 dB, C/N0 36.5 dB-Hz: still usable.
  const auto thin = l1.evaluate(stats(0, 4, 2.0), 30.0);
  EXPECT_EQ(thin.status, SignalStatus::Attenuated);
  EXPECT_NEAR(thin.cn0DbHz, 42.0 - 35.0 * (1.0 - std::exp(-6.0 / 35.0)), 1e-12);
  EXPECT_TRUE(thin.usable);
  EXPECT_FALSE(l1.evaluate(stats(0, 8, 4.0), 30.0).usable); // 9.5 dB: 32.5 dB-Hz
  const auto wall = l1.evaluate(stats(1, 0), 80.0);
  EXPECT_EQ(wall.status, SignalStatus::Blocked);
  EXPECT_TRUE(std::isinf(wall.attenuation));
  EXPECT_FALSE(wall.usable);
  // Overrides on top of a preset, and a table for the open sky.
  const auto custom = makeSignalModel("itu-p833:preset=gnss-l2,am=33,threshold=30,cn0-table=5:37;30:44;90:48");
  const auto* c = dynamic_cast<const ItuP833Model*>(custom.get());
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->params().maxAttenuationDb, 33.0);
  EXPECT_DOUBLE_EQ(c->params().gammaDbPerM, 3.0);
  EXPECT_DOUBLE_EQ(c->params().openSky(17.5), 40.5);
  EXPECT_DOUBLE_EQ(c->params().openSky(0.0), 37.0);
  EXPECT_DOUBLE_EQ(c->params().openSky(90.0), 48.0);
}

TEST(SignalModel, SpecsRoundTrip) {
  for (const char* spec : {"voxel-sum", "voxel-sum:af=0.25,orange=0.5", "itu-p833", "itu-p833:preset=gnss-l2,am=30.5",
                           "itu-p833:cn0-table=0:30;90:50", "itu-p833:cn0-zenith=50,cn0-power=2", "binary"}) {
    const auto m = makeSignalModel(spec);
    const auto again = makeSignalModel(m->spec());
    EXPECT_EQ(again->spec(), m->spec()) << spec;
    const RayStats s = stats(0, 3, 1.2);
    EXPECT_EQ(again->evaluate(s, 20.0).attenuation, m->evaluate(s, 20.0).attenuation) << spec;
  }
  EXPECT_EQ(makeSignalModel("voxel-sum")->spec(), "voxel-sum:ab=1,af=0.1,yellow=0.1,orange=0.4,red=1,usable=0.1");
  EXPECT_EQ(makeSignalModel(" itu-p833:preset=gnss-l1, am=33 ")->spec(),
            "itu-p833:preset=gnss-l1,am=33,gamma=3,threshold=35,cn0-zenith=48,cn0-drop=12,cn0-power=1");
}

TEST(SignalModel, BadSpecsAreConfigurationErrors) {
  const auto message = [](const char* spec) {
    try {
      makeSignalModel(spec);
    } catch (const ConfigurationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("itu").find("expected one of: voxel-sum, itu-p833, binary"), std::string::npos);
  EXPECT_NE(message("itu-p833:foo=1").find("unknown parameter 'foo'"), std::string::npos);
  EXPECT_NE(message("itu-p833:am=1,am=2").find("given twice"), std::string::npos);
  EXPECT_NE(message("itu-p833:am=abc").find("am: expected a number > 0, got 'abc'"), std::string::npos);
  EXPECT_NE(message("itu-p833:am=-3").find("am: expected a number > 0"), std::string::npos);
  EXPECT_NE(message("itu-p833:preset=gnss-l5").find("unknown preset 'gnss-l5'"), std::string::npos);
  EXPECT_NE(message("itu-p833:cn0-table=5:30,cn0-zenith=40").find("either cn0-table"), std::string::npos);
  EXPECT_NE(message("itu-p833:cn0-table=30:40;5:30").find("must increase"), std::string::npos);
  EXPECT_NE(message("itu-p833:cn0-table=5-30").find("EL:DBHZ"), std::string::npos);
  EXPECT_NE(message("itu-p833:").find("expected key=value"), std::string::npos);
  EXPECT_NE(message("itu-p833:am").find("expected key=value"), std::string::npos);
  EXPECT_NE(message("binary:x=1").find("takes none"), std::string::npos);
  EXPECT_NE(message("voxel-sum:yellow=0.5,orange=0.2").find("yellow <= orange"), std::string::npos);
}

TEST(SignalModel, BinaryBlocksOnAnyVoxel) {
  const BinaryModel m;
  EXPECT_EQ(m.firstHitMask(), kAllLayers);
  EXPECT_EQ(m.evaluate(stats(0, 0), 10.0).status, SignalStatus::Clear);
  EXPECT_EQ(m.evaluate(stats(0, 1), 10.0).status, SignalStatus::Blocked);
  EXPECT_FALSE(m.evaluate(stats(1, 0), 10.0).usable);
  EXPECT_THROW(VoxelSumModel().evaluateHit(true, 10.0), ProcessingError);
}

// Satellites 20200 km away seen from the middle of the canyon (36 m east, 14 m west, 20 m wide):
// east at 30 deg blocked by the building, north at 30 deg clear, west at 60 deg clear (above
// atan(12.5 / 10) = 51 deg plus the voxel band).
TEST(SignalModel, PredictSignalsThroughACanyon) {
  const SceneLayers sc = voxelizeScene({"canyon", {}}, defaultSceneOrigin(), 0.5);
  const VoxelRaycaster rc(sc.frame, sc.layer(Layer::Building), sc.layer(Layer::Foliage));
  const Eigen::Vector3d rx = sc.enu.toEcef({0.0, 0.0, 1.5});
  const auto sat = [&](double az, double el) {
    return Eigen::Vector3d(rx + 20'200'000.0 * sc.enu.directionToEcef(enuUnitVector(az, el)));
  };
  const std::vector<Eigen::Vector3d> sats = {sat(90.0, 30.0), sat(0.0, 30.0), sat(270.0, 60.0), sat(270.0, 40.0)};
  for (const char* spec : {"binary", "itu-p833", "voxel-sum"}) {
    const auto model = makeSignalModel(spec);
    const auto out = predictSignals(rc, *model, rx, sats);
    ASSERT_EQ(out.size(), 4U);
    EXPECT_NEAR(out[0].azimuthDeg, 90.0, 1e-3);
    EXPECT_NEAR(out[0].elevationDeg, 30.0, 1e-3);
    EXPECT_EQ(out[0].signal.status, SignalStatus::Blocked) << spec;
    EXPECT_EQ(out[1].signal.status, SignalStatus::Clear) << spec;
    EXPECT_EQ(out[2].signal.status, SignalStatus::Clear) << spec;
    EXPECT_EQ(out[3].signal.status, SignalStatus::Blocked) << spec;
    EXPECT_FALSE(out[0].signal.usable);
    EXPECT_TRUE(out[1].signal.usable);
  }
}
