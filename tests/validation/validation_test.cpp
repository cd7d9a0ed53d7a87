// Validation and calibration: counts against a brute-force recount, the fits against synthetic
// observations from a known model plus noise, and the open-sky comparison on a real station.
#include "gnssray/core/error.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/scene/scene.hpp"
#include "gnssray/validation/validation.hpp"

#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

using namespace gnssray;

namespace {

const char* kBadg = "obs/orekit_2016-02-13/badg0440.16o.Z";
const char* kEsa = "orbits/esa18836.sp3";

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace

TEST(Calibrate, FoliageFitRecoversAmAndGammaWithinTwoSigma) {
  // Truth: A_m 30 dB, gamma 2.5 dB/m over the default open-sky curve, noise 2 dB (receivers'
  // C/N0 scatter at one elevation is 1-3 dB). Over 100 independent data sets the 2-sigma
  // interval must hold the truth about 95 % of the time; at least 88 of 100 is asked (the
  // binomial 1st percentile for p = 0.95), and in the first data set for both constants.
  const OpenSkyCn0 open;
  const double am = 30.0;
  const double gamma = 2.5;
  int covered[2] = {0, 0};
  for (int seed = 0; seed < 100; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::uniform_real_distribution<double> depth(0.0, 25.0);
    std::uniform_real_distribution<double> el(15.0, 85.0);
    std::normal_distribution<double> noise(0.0, 2.0);
    std::vector<FoliageSample> samples;
    for (int k = 0; k < 300; ++k) {
      FoliageSample s;
      s.elevationDeg = el(rng);
      s.foliageDepthM = depth(rng);
      s.cn0DbHz = open(s.elevationDeg) - am * (1.0 - std::exp(-s.foliageDepthM * gamma / am)) + noise(rng);
      samples.push_back(s);
    }
    const FoliageFit fit = fitFoliage(samples, open);
    const bool amIn = std::abs(fit.maxAttenuationDb.value - am) <= 2.0 * fit.maxAttenuationDb.stdError;
    const bool gIn = std::abs(fit.gammaDbPerM.value - gamma) <= 2.0 * fit.gammaDbPerM.stdError;
    if (seed == 0) {
      EXPECT_TRUE(amIn) << fit.maxAttenuationDb.value << " +/- " << fit.maxAttenuationDb.stdError;
      EXPECT_TRUE(gIn) << fit.gammaDbPerM.value << " +/- " << fit.gammaDbPerM.stdError;
      EXPECT_NEAR(fit.rmsDb, 2.0, 0.3); // the noise put in
    }
    covered[0] += amIn;
    covered[1] += gIn;
  }
  EXPECT_GE(covered[0], 88);
  EXPECT_GE(covered[1], 88);
}

TEST(Calibrate, OpenSkyFitRecoversTheCurve) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> el(5.0, 89.0);
  std::normal_distribution<double> noise(0.0, 1.5);
  const OpenSkyCn0 truth = OpenSkyCn0::curve(47.0, 15.0, 1.3);
  std::vector<std::pair<double, double>> samples;
  for (int k = 0; k < 2000; ++k) {
    const double e = el(rng);
    samples.push_back({e, truth(e) + noise(rng)});
  }
  const OpenSkyFit fit = fitOpenSky(samples, 'G', "1C");
  EXPECT_LE(std::abs(fit.zenith.value - 47.0), 2.0 * fit.zenith.stdError) << fit.zenith.value;
  EXPECT_LE(std::abs(fit.drop.value - 15.0), 2.0 * fit.drop.stdError) << fit.drop.value;
  EXPECT_LE(std::abs(fit.power.value - 1.3), 2.0 * fit.power.stdError) << fit.power.value;
  EXPECT_LT(fit.zenith.stdError, 0.5); // 2000 samples pin it down
  EXPECT_THROW(fitOpenSky({{10, 40}, {11, 41}}, 'G', "1C"), ProcessingError);
}

TEST(Validate, CountsEqualABruteForceRecount) {
  // Nominal GPS orbits; the "receiver" tracks every satellite above 15 deg except two, one of
  // them weak: predicted counts are all satellites above the mask, observed two fewer.
  const auto eph = loadOrbits({"nominal:G"});
  const Geodetic rx{45.0, 7.0, 300.0};
  const Eigen::Vector3d ecef = geodeticToEcef(rx);
  ObservationSet obs;
  obs.source = "synthetic";
  obs.positionEcef = ecef;
  const GpsTime t0 = parseIso8601("2026-01-01T00:00:00Z");
  SkyOptions sky;
  sky.elevationMaskDeg = 15.0;
  sky.systems = "G";
  std::vector<int> expectPredicted;
  for (int k = 0; k < 10; ++k) {
    ObservationEpoch e;
    e.time = t0 + 600.0 * k;
    const auto views = visibleSatellites(*eph, ecef, e.time, sky);
    expectPredicted.push_back(static_cast<int>(views.size()));
    for (std::size_t j = 0; j < views.size(); ++j) {
      if (j == 0) {
        continue; // not tracked
      }
      SatelliteObservation s;
      s.sat = views[j].sat;
      s.signals.push_back({"1C", j == 1 ? 30.0 : 45.0}); // j == 1 weak
      e.satellites.push_back(s);
    }
    obs.epochs.push_back(e);
  }
  ValidationOptions o = validationPreset("mask15-35dbhz");
  o.systems = "G";
  const auto r = validateObservations(obs, *eph, nullptr, nullptr, o);
  ASSERT_EQ(r.epochs.size(), 10u);
  long long pairs = 0;
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(r.epochs[k].predicted, expectPredicted[k]);
    EXPECT_EQ(r.epochs[k].observed, expectPredicted[k] - 2);
    pairs += expectPredicted[k];
  }
  EXPECT_EQ(r.agreement[0], 0.0);
  EXPECT_EQ(r.agreement[1], 0.0);
  EXPECT_EQ(r.agreement[2], 1.0);
  EXPECT_EQ(r.confusion.usableStrong, pairs - 20);
  EXPECT_EQ(r.confusion.usableWeak, 20);
  EXPECT_EQ(r.confusion.blockedStrong + r.confusion.blockedWeak, 0);
  EXPECT_EQ(r.trackedBelowHorizon, 0);
  EXPECT_THROW(validationPreset("nope"), ConfigurationError);
}

TEST(Validate, OpenSkyStationsTrackSatellitesTheOrbitsPutAboveTheHorizon) {
  // The five IGS stations of 2016-02-13 against the ESA final orbit of that day. BRMU, HNPT, IRKM
  // and USN7 track nothing the orbits put below the refracted horizon (BRMU tracks two satellites
  // at -0.17 and -0.10 deg geometric, +0.34 and +0.40 deg after refraction); BADG's receiver reports
  // G03, G23 and R17 at -4 to -70 deg in 22 observations (wrong identities: R17 shares its
  // frequency channel with R21, its antipode, which it tracks at the same time) and G04, which
  // the orbit file does not carry. Bound: below the horizon in under 0.5 % of observations.
  GNSSRAY_REQUIRE_SHARED(kBadg);
  GNSSRAY_REQUIRE_SHARED(kEsa);
  const auto eph = loadOrbits({(test::sharedData() / kEsa).string()});
  for (const char* station : {"badg", "brmu", "hnpt", "irkm", "usn7"}) {
    SCOPED_TRACE(station);
    const auto obs =
        readRinexObservations(test::sharedData() / "obs/orekit_2016-02-13" / (std::string(station) + "0440.16o.Z"));
    const auto r = validateObservations(obs, *eph, nullptr, nullptr, validationPreset("mask15-35dbhz"));
    EXPECT_EQ(r.systems, std::string(station) == "irkm" || std::string(station) == "usn7" ? "G" : "GR");
    EXPECT_EQ(r.epochs.size(), obs.epochs.size());
    long long tracked = 0;
    for (const auto& e : obs.epochs) {
      tracked += static_cast<long long>(e.satellites.size());
    }
    EXPECT_LT(static_cast<double>(r.trackedBelowHorizon), 0.005 * static_cast<double>(tracked));
    if (std::string(station) != "badg") {
      EXPECT_EQ(r.trackedBelowHorizon, 0);
      EXPECT_EQ(r.trackedNotInOrbits, 0);
    }
    // Open sky above 15 deg: the counts agree within 4 in nearly every epoch.
    EXPECT_GT(r.agreement[3], 0.9) << r.agreement[0] << " " << r.agreement[1] << " " << r.agreement[2];
  }
}

// Saemundsson's refraction against the published values of the standard atmosphere (e.g. the
// Astronomical Almanac: about 29-35 arcmin at the geometric horizon, 5 arcmin at 10 deg), to
// 0.5 arcmin (the formula's own accuracy is about 0.1 arcmin above 0 deg).
TEST(Validate, RefractionLiftsTheHorizonByHalfADegree) {
  EXPECT_NEAR((apparentElevationDeg(0.0) - 0.0) * 60.0, 29.0, 0.5);  // 1.02 / tan(2.016 deg)
  EXPECT_NEAR((apparentElevationDeg(10.0) - 10.0) * 60.0, 5.3, 0.5); // 1.02 / tan(10.68 deg)
  EXPECT_NEAR((apparentElevationDeg(90.0) - 90.0) * 60.0, 0.0, 0.01);
  EXPECT_GT(apparentElevationDeg(-0.17), 0.3); // BRMU's lowest tracked satellite
  EXPECT_EQ(apparentElevationDeg(-4.0), -4.0); // outside the formula's range: unchanged
}

TEST(Calibrate, OpenSkyFitReproducesARealStationsMedianAt30To60Degrees) {
  GNSSRAY_REQUIRE_SHARED(kBadg);
  GNSSRAY_REQUIRE_SHARED(kEsa);
  const auto eph = loadOrbits({(test::sharedData() / kEsa).string()});
  const auto obs = readRinexObservations(test::sharedData() / kBadg);
  ValidationOptions o;
  o.systems = "G";
  const auto fits = fitOpenSkyCurves(obs, *eph, o, 5.0);
  const auto it = std::find_if(fits.begin(), fits.end(), [](const OpenSkyFit& f) { return f.signal == "1"; });
  ASSERT_NE(it, fits.end());
  // The station's own median C/N0 between 30 and 60 deg against the fitted curve's median there.
  SkyOptions sky;
  sky.elevationMaskDeg = 30.0;
  sky.systems = "G";
  std::vector<double> observed;
  std::vector<double> fitted;
  const OpenSkyCn0 curve = it->curve();
  for (const auto& e : obs.epochs) {
    for (const auto& v : visibleSatellites(*eph, *obs.positionEcef, e.time, sky)) {
      const auto* s = e.find(v.sat);
      if (v.look.elevationDeg <= 60.0 && s && s->cn0("1")) {
        observed.push_back(*s->cn0("1"));
        fitted.push_back(curve(v.look.elevationDeg));
      }
    }
  }
  ASSERT_GT(observed.size(), 1000u);
  EXPECT_NEAR(median(fitted), median(observed), 2.0);
}

namespace {

// A foliage slab 5 m thick, its underside 5 m above a receiver 1 m above the ground, and a
// receiver that saw C/N0 = open sky(el) - A_m (1 - exp(-D gamma / A_m)) + noise, D being the
// foliage depth of its ray through the voxelized slab (the quantity calibration fits, as in
// Moore et al.), over 6 h of nominal GPS+GLONASS orbits.
struct SlabFixture {
  SceneLayers scene = voxelizeScene(SceneRequest{"slab", {}, 0.25, 0.5, false, 1}, defaultSceneOrigin(), 0.5);
  VoxelRaycaster caster{scene.frame, scene.layer(Layer::Building), scene.layer(Layer::Foliage)};
  Eigen::Vector3d rx = scene.enu.toEcef({0.0, 0.0, 1.0});
  std::unique_ptr<Ephemeris> eph = loadOrbits({"nominal:GR"});
  ObservationSet obs;
  OpenSkyCn0 open;
  double am = 35.0;
  double gamma = 3.0;
  double noiseDb = 1.5;

  SlabFixture() {
    obs.source = "slab";
    obs.positionEcef = rx;
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, noiseDb);
    SkyOptions sky;
    sky.elevationMaskDeg = 15.0;
    sky.systems = "GR";
    const VoxelSumModel any;
    const GpsTime t0 = parseIso8601("2026-03-01T00:00:00Z");
    for (int k = 0; k < 72; ++k) {
      ObservationEpoch e;
      e.time = t0 + 300.0 * k;
      for (const auto& ray : castSatelliteRays(caster, any, rx, visibleSatellites(*eph, rx, e.time, sky))) {
        const double d = ray.ray[Layer::Foliage].lengthM;
        SatelliteObservation s;
        s.sat = ray.view.sat;
        s.signals.push_back(
            {"1C", open(ray.view.look.elevationDeg) - am * (1.0 - std::exp(-d * gamma / am)) + noise(rng)});
        e.satellites.push_back(s);
      }
      obs.epochs.push_back(e);
    }
  }
};

} // namespace

TEST(Calibrate, FoliageFitThroughAMapRecoversAmAndGamma) {
  const SlabFixture f;
  ValidationOptions o;
  const auto samples = foliageSamples(f.obs, *f.eph, f.caster, o, 'G', "1C");
  ASSERT_GT(samples.size(), 200u);
  double dMin = 1e9;
  double dMax = 0.0;
  for (const auto& s : samples) {
    dMin = std::min(dMin, s.foliageDepthM);
    dMax = std::max(dMax, s.foliageDepthM);
  }
  EXPECT_GT(dMax - dMin, 8.0); // 5 m / sin(el): from about 5 m overhead to 19 m at 15 deg
  const FoliageFit fit = fitFoliage(samples, f.open);
  EXPECT_LE(std::abs(fit.maxAttenuationDb.value - f.am), 2.0 * fit.maxAttenuationDb.stdError)
      << fit.maxAttenuationDb.value << " +/- " << fit.maxAttenuationDb.stdError;
  EXPECT_LE(std::abs(fit.gammaDbPerM.value - f.gamma), 2.0 * fit.gammaDbPerM.stdError)
      << fit.gammaDbPerM.value << " +/- " << fit.gammaDbPerM.stdError;
}

TEST(Validate, WithAMapTheModelsPredictionLeavesOnlyTheNoise) {
  const SlabFixture f;
  ItuP833Params p;
  p.maxAttenuationDb = f.am;
  p.gammaDbPerM = f.gamma;
  p.thresholdDbHz = 25.0;
  const ItuP833Model model(p);
  ValidationOptions o;
  o.thresholdDbHz = 25.0;
  const auto r = validateObservations(f.obs, *f.eph, &model, &f.caster, o);
  ASSERT_GT(r.residualCount, 200);
  // Residuals are the noise put in: mean within 4 standard errors of 0, RMS near 1.5 dB.
  EXPECT_LT(std::abs(r.residualMeanDb), 4.0 * f.noiseDb / std::sqrt(static_cast<double>(r.residualCount)));
  EXPECT_NEAR(r.residualRmsDb, f.noiseDb, 0.2);
  // Every ray crosses foliage: all attenuated, and the model's usable verdict is its C/N0 >= 25.
  for (const auto& e : r.epochs) {
    for (const auto& s : e.satellites) {
      EXPECT_EQ(s.status, SignalStatus::Attenuated);
      EXPECT_EQ(s.predictedUsable, s.predictedCn0 >= 25.0);
    }
  }
  // Disagreements come only from satellites whose predicted C/N0 is within a few noise sigma of
  // the threshold, so most epochs agree within 2.
  EXPECT_GT(r.agreement[2], 0.8);
  // Open sky (no map) on the same observations: every satellite predicted usable.
  const auto openSky = validateObservations(f.obs, *f.eph, &model, nullptr, o);
  EXPECT_EQ(openSky.confusion.blockedStrong + openSky.confusion.blockedWeak, 0);
}

TEST(Calibrate, ParameterFileFeedsTheItuModel) {
  // The file calibrate writes, read back by --model itu-p833:params=FILE; keys given in the spec
  // win over the file's.
  OpenSkyFit c;
  c.system = 'G';
  c.signal = "1C";
  c.zenith = {50.5, 0.1};
  c.drop = {14.25, 0.2};
  c.power = {1.5, 0.01};
  FoliageFit f;
  f.maxAttenuationDb = {28.0, 1.0};
  f.gammaDbPerM = {1.75, 0.1};
  const auto path = std::filesystem::temp_directory_path() / "gnssray_calibrate_params_test.json";
  {
    std::ofstream out(path);
    out << formatCalibrationJson({c}, f, "synthetic", 33.0);
  }
  const auto model = makeSignalModel("itu-p833:params=" + path.string());
  const auto* itu = dynamic_cast<const ItuP833Model*>(model.get());
  ASSERT_NE(itu, nullptr);
  EXPECT_EQ(itu->params().maxAttenuationDb, 28.0);
  EXPECT_EQ(itu->params().gammaDbPerM, 1.75);
  EXPECT_EQ(itu->params().thresholdDbHz, 33.0);
  EXPECT_EQ(itu->params().openSky(90.0), 50.5);
  EXPECT_EQ(itu->params().openSky(0.0), 50.5 - 14.25);
  const auto over = makeSignalModel("itu-p833:params=" + path.string() + ",am=20");
  EXPECT_EQ(dynamic_cast<const ItuP833Model*>(over.get())->params().maxAttenuationDb, 20.0);
  std::filesystem::remove(path);
  EXPECT_THROW(makeSignalModel("itu-p833:params=/no/such/file.json"), InputError);
}

TEST(Validate, NmeaTrajectoryFromGgaAgreesWithTheReportedSky) {
  // The F9P log against the Wuhan orbit of the same day, the receiver at each epoch's GGA fix:
  // nothing tracked below the horizon, and the elevation the receiver reported in GSV (integer
  // degrees, from broadcast orbits) within 1.5 deg of the one validate predicts (0.5 deg of
  // rounding plus the receiver's own orbit and position).
  const char* log = "nmea/ublox-zed-f9p-nmea.log";
  const char* orbit = "orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3";
  GNSSRAY_REQUIRE_SHARED(log);
  GNSSRAY_REQUIRE_SHARED(orbit);
  const auto eph = loadOrbits({(test::sharedData() / orbit).string()});
  const auto obs = readNmea(test::sharedData() / log);
  ValidationOptions o = validationPreset("mask15-35dbhz");
  const auto r = validateObservations(obs, *eph, nullptr, nullptr, o);
  EXPECT_EQ(r.systems, "GREC");
  EXPECT_EQ(r.epochs.size(), 29u);
  EXPECT_EQ(r.trackedBelowHorizon, 0);
  std::size_t compared = 0;
  for (std::size_t k = 0; k < r.epochs.size(); ++k) {
    for (const auto& s : r.epochs[k].satellites) {
      const auto* seen = obs.epochs[k].find(s.sat);
      if (seen && seen->elevationDeg) {
        EXPECT_NEAR(*seen->elevationDeg, s.elevationDeg, 1.5) << s.sat.str();
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 400u);
}

TEST(Calibrate, VoxelSumLogisticFitRecoversTheFiftyPercentPoint) {
  // Truth: half the signals strong at 12 foliage voxels, slope -0.8 per voxel; 2000 rays with
  // 0-30 voxels. Over 100 data sets the 2-sigma interval of n50 must hold 12 at least 88 times.
  int covered = 0;
  for (int seed = 0; seed < 100; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(1000 + seed));
    std::uniform_int_distribution<int> voxels(0, 30);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::pair<double, bool>> samples;
    for (int k = 0; k < 2000; ++k) {
      const double n = voxels(rng);
      const double p = 1.0 / (1.0 + std::exp(0.8 * (n - 12.0)));
      samples.push_back({n, u(rng) < p});
    }
    const VoxelSumFit fit = fitVoxelSum(samples, 0.1);
    covered += std::abs(fit.n50.value - 12.0) <= 2.0 * fit.n50.stdError;
    if (seed == 0) {
      EXPECT_LE(std::abs(fit.slope.value + 0.8), 2.0 * fit.slope.stdError) << fit.slope.value;
      EXPECT_NEAR(fit.alphaFoliage.value, 0.1 / fit.n50.value, 1e-12);
    }
  }
  EXPECT_GE(covered, 88);
  // Perfectly separated data determine no 50 % point.
  std::vector<std::pair<double, bool>> separated;
  for (int n = 0; n < 30; ++n) {
    separated.push_back({static_cast<double>(n), n < 10});
  }
  EXPECT_THROW(fitVoxelSum(separated, 0.1), ProcessingError);
}

TEST(Calibrate, VoxelSumSamplesThroughAMap) {
  // The foliage slab: every ray crosses foliage and no building; strong as the threshold says.
  const SlabFixture f;
  ValidationOptions o;
  o.thresholdDbHz = 25.0;
  const auto samples = voxelSumSamples(f.obs, *f.eph, f.caster, o);
  ASSERT_GT(samples.size(), 200u);
  for (const auto& [n, strong] : samples) {
    EXPECT_GT(n, 0.0);
  }
  const VoxelSumFit fit = fitVoxelSum(samples, 0.1);
  EXPECT_LT(fit.slope.value, 0.0); // more foliage, fewer strong signals
}

// validate --mesh: a closed-form city of one building, an axis-aligned box east of the receiver
// (x 5..60 m, y -40..40 m, z 0..35 m in the receiver's ENU frame), written as OBJ. Every GPS
// satellite above the mask is tracked strongly, so observed counts are all of them, and a
// satellite must be predicted blocked exactly when its direction from the receiver (a slab test
// on the box, computed here from the orbits' azimuth and elevation) enters the box. Directions
// within 0.05 deg of a box edge are skipped (the mesh is float, the slab test double).
TEST(Validate, CityModelBlocksExactlyTheSatellitesBehindTheBuilding) {
  const auto eph = loadOrbits({"nominal:G"});
  const Geodetic rx{47.38, 8.53, 450.0};
  const Eigen::Vector3d ecef = geodeticToEcef(rx);
  const std::string obj = "g box\n"
                          "v 5 -40 0\nv 60 -40 0\nv 60 40 0\nv 5 40 0\nv 5 -40 35\nv 60 -40 35\nv 60 40 35\nv 5 40 35\n"
                          "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  test::TempDir dir;
  MeshOptions mo;
  mo.crs.crsOverride = enuFrameString(rx);
  const CityMesh city = loadMesh(dir.write("box.obj", obj), mo);
  const MeshScene scene(city);
  ObservationSet obs;
  obs.source = "synthetic";
  obs.positionEcef = ecef;
  const GpsTime t0 = parseIso8601("2026-01-01T00:00:00Z");
  SkyOptions sky;
  sky.elevationMaskDeg = 5.0;
  sky.systems = "G";
  for (int k = 0; k < 48; ++k) {
    ObservationEpoch e;
    e.time = t0 + 1800.0 * k;
    for (const auto& v : visibleSatellites(*eph, ecef, e.time, sky)) {
      SatelliteObservation s;
      s.sat = v.sat;
      s.signals.push_back({"1C", 45.0});
      e.satellites.push_back(s);
    }
    obs.epochs.push_back(e);
  }
  ValidationOptions o;
  o.maskDeg = 5.0;
  o.thresholdDbHz = 35.0;
  o.systems = "G";
  const auto model = makeSignalModel("binary");
  const auto r = validateObservations(obs, *eph, model.get(), nullptr, o, &scene);
  // Slab test of the ray t * d (t > 0) against the box; a direction is near an edge when the
  // verdict changes within 0.05 deg of it.
  const Eigen::Vector3d lo(5, -40, 0), hi(60, 40, 35);
  auto hits = [&](double azDeg, double elDeg) {
    const double az = azDeg * std::numbers::pi / 180.0, el = elDeg * std::numbers::pi / 180.0;
    const Eigen::Vector3d d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    double t0s = 0.0, t1s = 1e12;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        if (0.0 < lo[a] || 0.0 > hi[a]) return false;
        continue;
      }
      double ta = lo[a] / d[a], tb = hi[a] / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0s = std::max(t0s, ta);
      t1s = std::min(t1s, tb);
    }
    return t0s <= t1s;
  };
  int blocked = 0, clear = 0;
  for (const auto& ec : r.epochs) {
    EXPECT_EQ(ec.observed, static_cast<int>(ec.satellites.size()));
    for (const auto& c : ec.satellites) {
      const bool h = hits(c.azimuthDeg, c.elevationDeg);
      bool nearEdge = false;
      for (double da : {-0.05, 0.05}) {
        nearEdge =
            nearEdge || hits(c.azimuthDeg + da, c.elevationDeg) != h || hits(c.azimuthDeg, c.elevationDeg + da) != h;
      }
      if (nearEdge) {
        continue;
      }
      EXPECT_EQ(c.predictedUsable, !h) << c.sat.str() << " az " << c.azimuthDeg << " el " << c.elevationDeg;
      (h ? blocked : clear) += 1;
    }
  }
  EXPECT_GT(blocked, 10); // the building hides part of the eastern sky below ~32 deg
  EXPECT_GT(clear, 100);
  EXPECT_NE(r.model.find("box.obj"), std::string::npos);
  EXPECT_EQ(r.confusion.blockedWeak, 0);
  EXPECT_GE(r.confusion.blockedStrong, blocked); // tracked strongly, predicted blocked
  EXPECT_THROW(validateObservations(obs, *eph, nullptr, nullptr, o, &scene), ConfigurationError);
}
