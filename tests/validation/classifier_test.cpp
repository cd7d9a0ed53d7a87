// The classifier scores, receiver placement and tracks, the receiver's own directions, the
// path-class model and the SP3 edge, each against an independent truth stated in the test.
#include "gnssray/core/error.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"
#include "gnssray/reception/path_class_model.hpp"
#include "gnssray/validation/receiver_track.hpp"
#include "gnssray/validation/validation.hpp"

#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

using namespace gnssray;

TEST(Classifier, AucEqualsThePairwiseCountWithTiesAsHalves) {
  // Truth: the Mann-Whitney statistic counted pair by pair (exact in rationals; 1e-12 covers the
  // trapezoid sum's rounding). Scores on a 0.5 dB grid so that ties occur.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 4.0);
  std::vector<double> scores;
  std::vector<bool> strong, predicted;
  for (int k = 0; k < 600; ++k) {
    const bool s = k % 3 != 0;
    scores.push_back(std::round((s ? 40.0 : 35.0) + noise(rng)) / 2.0 * 2.0);
    strong.push_back(s);
    predicted.push_back(scores.back() >= 37.0);
  }
  double pairs = 0.0, wins = 0.0;
  for (std::size_t i = 0; i < scores.size(); ++i)
    for (std::size_t j = 0; j < scores.size(); ++j)
      if (strong[i] && !strong[j]) {
        pairs += 1.0;
        wins += scores[i] > scores[j] ? 1.0 : scores[i] == scores[j] ? 0.5 : 0.0;
      }
  const ClassifierScore c = scoreClassifier(scores, strong, predicted, "test");
  EXPECT_NEAR(c.auc, wins / pairs, 1e-12);
  EXPECT_EQ(c.roc.front(), std::make_pair(0.0, 0.0));
  EXPECT_NEAR(c.roc.back().first, 1.0, 1e-15);
  EXPECT_NEAR(c.roc.back().second, 1.0, 1e-15);
  // Balanced accuracy by hand: TPR and TNR of `predicted`.
  double tp = 0, p = 0, tn = 0, n = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    (strong[i] ? p : n) += 1;
    tp += strong[i] && predicted[i];
    tn += !strong[i] && !predicted[i];
  }
  EXPECT_NEAR(c.balancedAccuracy, (tp / p + tn / n) / 2.0, 1e-15);
}

TEST(Classifier, OneClassGivesNoCurve) {
  const ClassifierScore c = scoreClassifier({1.0, 2.0}, {true, true}, {true, true}, "x");
  EXPECT_TRUE(std::isnan(c.auc));
  EXPECT_TRUE(c.roc.empty());
}

TEST(ReceiverTrack, RouteSnapsTheFixToTheNearestPointOfTheLine) {
  // A route due east along latitude 32 deg (two points 200 m apart) and a fix 10 m north of its
  // middle: the snapped point is 10 m south of the fix (the local East-North plane; 1 cm covers
  // the curvature of a 200 m line), at the fix's height; a fix 20 m off with --snap-max 15 is left out.
  const double lat = 32.0, lon = 34.8;
  const double mPerDegLon = 6378137.0 * std::cos(lat * M_PI / 180.0) * M_PI / 180.0;
  ReceiverPlacement pl;
  pl.mode = ReceiverPlacement::Mode::Route;
  pl.track.points = {{std::nullopt, lat, lon, std::nullopt},
                     {std::nullopt, lat, lon + 200.0 / mPerDegLon, std::nullopt}};
  pl.snapMaxM = 15.0;
  const EnuFrame frame(Geodetic{lat, lon, 0.0});
  const Eigen::Vector3d fix = frame.toEcef(Eigen::Vector3d(100.0, 10.0, 3.0));
  const Placement p = placeReceiver(pl, GpsTime{}, fix);
  ASSERT_TRUE(p.ecef.has_value());
  EXPECT_NEAR(p.snapDistanceM, 10.0, 0.01);
  const Eigen::Vector3d enu = frame.toEnu(*p.ecef);
  EXPECT_NEAR(enu.x(), 100.0, 0.01);
  EXPECT_NEAR(enu.y(), 0.0, 0.01);
  EXPECT_NEAR(ecefToGeodetic(*p.ecef).heightM, ecefToGeodetic(fix).heightM, 1e-6);
  const Placement far = placeReceiver(pl, GpsTime{}, frame.toEcef(Eigen::Vector3d(50.0, 20.0, 0.0)));
  EXPECT_FALSE(far.ecef.has_value());
  EXPECT_EQ(far.skipReason, "fix farther than --snap-max from the route");
  // --agl over a fixed ground: the height is exactly ground + agl.
  pl.aglM = 1.2;
  pl.ground = [](const Geodetic&) { return std::optional<double>(50.0); };
  EXPECT_NEAR(ecefToGeodetic(*placeReceiver(pl, GpsTime{}, fix).ecef).heightM, 51.2, 1e-6);
}

TEST(ReceiverTrack, TrajectoryIsInterpolatedInTime) {
  ReceiverPlacement pl;
  pl.mode = ReceiverPlacement::Mode::Trajectory;
  const GpsTime t0 = parseIso8601("2025-10-05T08:32:00Z");
  pl.track.points = {{t0, 32.0, 34.8, 50.0}, {t0 + 2.0, 32.0, 34.8, 54.0}};
  const Placement mid = placeReceiver(pl, t0 + 0.5, std::nullopt);
  ASSERT_TRUE(mid.ecef.has_value());
  EXPECT_NEAR(ecefToGeodetic(*mid.ecef).heightM, 51.0, 1e-6); // linear in ECEF along the vertical
  EXPECT_FALSE(placeReceiver(pl, t0 + 60.0, std::nullopt).ecef.has_value());
}

TEST(ReceiverTrack, ReadsKmlPointsGpxAndCsv) {
  const Track kml = parseTrack("<kml><Document><Placemark><Point><altitudeMode>relativeToGround</altitudeMode>"
                               "<coordinates>34.802510,32.083704,1.8</coordinates></Point></Placemark>"
                               "<Placemark><Point><coordinates>34.8026,32.0838,1.8</coordinates></Point></Placemark>"
                               "</Document></kml>",
                               "r.kml");
  ASSERT_EQ(kml.points.size(), 2u);
  EXPECT_DOUBLE_EQ(kml.points[0].lonDeg, 34.802510);
  EXPECT_DOUBLE_EQ(kml.points[0].latDeg, 32.083704);
  EXPECT_FALSE(kml.points[0].heightM.has_value()); // above the ground, not the ellipsoid
  EXPECT_FALSE(kml.timed());
  const Track gpx = parseTrack("<?xml version='1.0'?><gpx><trk><trkseg><trkpt lat=\"32.1\" lon=\"34.7\"><ele>55.5</ele>"
                               "<time>2025-10-05T08:32:00Z</time></trkpt><trkpt lat='32.2' lon='34.6'>"
                               "<time>2025-10-05T08:32:01Z</time></trkpt></trkseg></trk></gpx>",
                               "t.gpx");
  ASSERT_EQ(gpx.points.size(), 2u);
  EXPECT_TRUE(gpx.timed());
  EXPECT_DOUBLE_EQ(*gpx.points[0].heightM, 55.5);
  EXPECT_DOUBLE_EQ(gpx.points[1].lonDeg, 34.6);
  const Track csv =
      parseTrack("time,lat,lon,h\n2025-10-05T08:32:00Z,32.1,34.7,50\n2025-10-05T08:32:01Z,32.1,34.7,51\n", "t.csv");
  EXPECT_TRUE(csv.timed());
  EXPECT_DOUBLE_EQ(*csv.points[1].heightM, 51.0);
  try {
    parseTrack("lat,lon\n32.1,north\n", "bad.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
}

TEST(ReceiverDirections, ViewsPointWhereTheReceiverSaid) {
  const Geodetic rx{32.08, 34.80, 50.0};
  const Eigen::Vector3d rxEcef = geodeticToEcef(rx);
  ObservationEpoch e;
  SatelliteObservation a;
  a.sat = {'G', 5};
  a.elevationDeg = 30.0;
  a.azimuthDeg = 120.0;
  SatelliteObservation b;
  b.sat = {'E', 7}; // no direction: counted
  e.satellites = {a, b};
  long long without = 0;
  const auto views = receiverViews(e, rxEcef, "GE", &without);
  ASSERT_EQ(views.size(), 1u);
  EXPECT_EQ(without, 1);
  // Independent: the look angles of the view's point recomputed from the receiver's ENU frame.
  const LookAngles look = lookAngles(EnuFrame(rx), views[0].apparentEcef);
  EXPECT_NEAR(look.elevationDeg, 30.0, 1e-9);
  EXPECT_NEAR(look.azimuthDeg, 120.0, 1e-9);
  EXPECT_NEAR(look.rangeM, 2.0e7, 1e-3);
}

TEST(PathClass, LossesFollowTheirClosedForms) {
  // ITU-R P.526: J(0) = 6.9 + 20 log10(sqrt(1.01) - 0.1) = 6.0267 dB; J(-0.78) = 0 below.
  EXPECT_NEAR(knifeEdgeLossDb(0.0), 6.9 + 20.0 * std::log10(std::sqrt(1.01) - 0.1), 1e-12);
  EXPECT_DOUBLE_EQ(knifeEdgeLossDb(-0.8), 0.0);
  PathClassParams p;
  p.openSky = OpenSkyCn0::curve(45.0, 10.0, 1.0);
  p.systemOffsetDb['E'] = -2.0;
  p.multipathLossDb = 1.5;
  p.reflectedLossDb = 6.0;
  p.reflectedLossPerM = 0.1;
  p.nlosLossDb = 14.0;
  p.diffractionScale = 1.0;
  const PathClassModel m(p);
  PathContext ctx;
  ctx.system = 'E';
  const RayStats none;
  // LOS at 30 deg: 45 - 10 (1 - 0.5) - 2 = 38 dB-Hz.
  EXPECT_NEAR(m.evaluatePath(none, 30.0, ctx).cn0DbHz, 38.0, 1e-12);
  ctx.verdict = PathContext::Verdict::LosMultipath;
  EXPECT_NEAR(m.evaluatePath(none, 30.0, ctx).cn0DbHz, 36.5, 1e-12);
  ctx.verdict = PathContext::Verdict::NlosReflected;
  ctx.extraPathM = 20.0; // 6 + 0.1 * 20 = 8 dB, smaller than the deep shadow
  EXPECT_NEAR(m.evaluatePath(none, 30.0, ctx).cn0DbHz, 30.0, 1e-12);
  ctx.verdict = PathContext::Verdict::Nlos;
  EXPECT_NEAR(m.evaluatePath(none, 30.0, ctx).cn0DbHz, 24.0, 1e-12); // no edge known: deep shadow
  // An edge 30 m away, the ray 1 deg inside its shadow: h = 30 tan 1 deg, v = h sqrt(2 / (lambda 30)).
  ctx.edgeMarginDeg = -1.0;
  ctx.edgeDistanceM = 30.0;
  const double v = 30.0 * std::tan(M_PI / 180.0) * std::sqrt(2.0 / (0.1903 * 30.0));
  EXPECT_NEAR(m.evaluatePath(none, 30.0, ctx).cn0DbHz, 38.0 - knifeEdgeLossDb(v), 1e-9);
  EXPECT_FALSE(m.evaluatePath(none, 30.0, ctx).cn0DbHz < 24.0);
}

TEST(PathClass, CalibrateParameterFileIsAModelAsItIs) {
  test::TempDir dir;
  const auto file = dir.path() / "params.json";
  std::ofstream(file) << "{\"model_spec\": \"path-class:threshold=30,cn0-zenith=44,nlos=12\"}";
  const auto model = makeSignalModel(file.string());
  EXPECT_EQ(model->name(), "path-class");
  EXPECT_NE(model->spec().find("threshold=30"), std::string::npos);
  EXPECT_NE(model->spec().find("nlos=12"), std::string::npos);
  std::ofstream(dir.path() / "none.json") << "{\"x\": 1}";
  EXPECT_THROW(makeSignalModel((dir.path() / "none.json").string()), InputError);
}

TEST(Sp3Edge, LagrangeWindowHoldsOneSecondOutsideItsSamples) {
  // Truth: the store of the whole file interpolates at t (samples on both sides); the store without
  // the first epoch evaluates its edge window at the same t, 1 s before its own first epoch. Their
  // difference is the extrapolation error at the margin: within 1 mm for every satellite (it is a
  // few micrometres), far below the metres a direction error of 1e-7 rad would need.
  GNSSRAY_REQUIRE_SHARED("orbits/esa18836.sp3");
  const Sp3File full = readSp3(test::sharedData() / "orbits/esa18836.sp3");
  Sp3File cut = full;
  cut.epochs.erase(cut.epochs.begin(), cut.epochs.begin() + 2);
  const Sp3Ephemeris whole({full});
  const Sp3Ephemeris edge({cut});
  const GpsTime t = edge.coverage().first + (-Sp3Ephemeris::kEdgeMarginS);
  ASSERT_TRUE(edge.covers(t));
  EXPECT_FALSE(edge.covers(t + (-0.01)));
  int compared = 0;
  for (const auto& sat : edge.satellites()) {
    const auto a = whole.state(sat, t);
    const auto b = edge.state(sat, t);
    if (!a || !b) continue;
    EXPECT_LT((a->positionM - b->positionM).norm(), 1e-3) << sat.str();
    ++compared;
  }
  EXPECT_GT(compared, 40);
}

TEST(Sp3Edge, DailyRinexStartingAtTheSp3FirstEpochIsValidatedFromItsFirstEpoch) {
  // The shared BADG file shifted so that its first epoch is exactly the SP3's first epoch (the
  // commonest pair: a daily RINEX and the SP3 of its day): its signals left the satellites about
  // 0.07 s before the SP3 begins. Every epoch is compared; shifted 2 s earlier it is refused.
  GNSSRAY_REQUIRE_SHARED("obs/orekit_2016-02-13/badg0440.16o.Z");
  GNSSRAY_REQUIRE_SHARED("orbits/esa18836.sp3");
  ObservationSet obs = readRinexObservations(test::sharedData() / "obs/orekit_2016-02-13/badg0440.16o.Z");
  obs.epochs.resize(20);
  const auto eph = loadOrbits({(test::sharedData() / "orbits/esa18836.sp3").string()});
  const double shift = eph->coverage().first - obs.epochs.front().time;
  for (auto& e : obs.epochs)
    e.time = e.time + shift;
  const ValidationResult r = validateObservations(obs, *eph, nullptr, nullptr, validationPreset("mask15-35dbhz"));
  EXPECT_EQ(r.epochs.size(), 20u);
  EXPECT_EQ(r.epochs.front().time, eph->coverage().first);
  for (auto& e : obs.epochs)
    e.time = e.time + (-2.0);
  EXPECT_THROW(validateObservations(obs, *eph, nullptr, nullptr, validationPreset("mask15-35dbhz")), ProcessingError);
}
