// The probabilistic (translucent-tree) signal model: the survival rules of the paper, the ITU
// source against its closed form, and the option checks.
#include "gnssray/core/error.hpp"
#include "gnssray/reception/probabilistic_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace gnssray;

namespace {
RayStats rayThrough(std::uint32_t building, std::uint32_t foliage, double foliageDepthM) {
  RayStats r;
  r[Layer::Building].voxels = building;
  r[Layer::Foliage].voxels = foliage;
  r[Layer::Foliage].lengthM = foliageDepthM;
  return r;
}
} // namespace

TEST(ProbabilisticModel, SurvivalRulesOfThePaper) {
  const auto m = makeSignalModel("probabilistic");
  const auto& pm = dynamic_cast<const ProbabilisticModel&>(*m);
  EXPECT_EQ(m->spec(), "probabilistic:p_thin=0.8,p_dense=0.68,ratio=0.25");
  // Behind a building (even with trees in front): lost. Behind nothing: kept.
  const auto b = pm.evaluateTrees(rayThrough(1, 3, 1.5), 40.0, std::vector<double>{0.8});
  EXPECT_EQ(b.status, SignalStatus::Blocked);
  EXPECT_EQ(b.probability, 0.0);
  EXPECT_FALSE(b.usable);
  const auto c = pm.evaluate(rayThrough(0, 0, 0.0), 40.0);
  EXPECT_EQ(c.status, SignalStatus::Clear);
  EXPECT_EQ(c.probability, 1.0);
  // Below the horizon: behind the ground.
  EXPECT_EQ(pm.evaluate(rayThrough(0, 0, 0.0), -1.0).probability, 0.0);
  // Two trees crossed, one thin and one dense: 0.8 * 0.68 (exact in double: one product).
  const std::vector<double> trees = {pm.treeProbability(0.2), pm.treeProbability(0.4)};
  EXPECT_EQ(trees[0], 0.8);
  EXPECT_EQ(trees[1], 0.68);
  EXPECT_EQ(pm.treeProbability(0.25), 0.8); // ratio <= 0.25 is thin
  const auto t = pm.evaluateTrees(rayThrough(0, 5, 2.5), 40.0, trees);
  EXPECT_EQ(t.status, SignalStatus::Attenuated);
  EXPECT_EQ(t.probability, 0.8 * 0.68);
  EXPECT_TRUE(t.usable); // 0.544 >= 0.5
  // Foliage without tree identities: one dense tree.
  EXPECT_EQ(pm.evaluate(rayThrough(0, 5, 2.5), 40.0).probability, 0.68);
  // Options, and a spec that rebuilds the same model.
  const auto o = makeSignalModel("probabilistic:p_thin=0.9,p_dense=0.5,ratio=0.3");
  EXPECT_EQ(makeSignalModel(o->spec())->spec(), o->spec());
  EXPECT_EQ(dynamic_cast<const ProbabilisticModel&>(*o).treeProbability(0.31), 0.5);
}

// P = Phi((C/N0_open(el) - A_m (1 - exp(-D gamma / A_m)) - threshold) / sigma), computed here
// from the defaults (48 dB-Hz at zenith, 12 dB drop linear in 1 - sin el; gnss-l1 A_m 35 dB,
// gamma 3 dB/m; threshold 35 dB-Hz).
TEST(ProbabilisticModel, ItuSourceFollowsFoliageDepth) {
  const auto m = makeSignalModel("probabilistic:source=itu,sigma=2");
  const auto& pm = dynamic_cast<const ProbabilisticModel&>(*m);
  EXPECT_EQ(makeSignalModel(m->spec())->spec(), m->spec());
  const double el = 30.0;
  const double open = 48.0 - 12.0 * (1.0 - std::sin(el * M_PI / 180.0)); // 42 dB-Hz
  double previous = 1.0;
  for (const double depth : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    const double loss = 35.0 * (1.0 - std::exp(-depth * 3.0 / 35.0));
    const double want = 0.5 * std::erfc(-((open - loss - 35.0) / 2.0) / std::sqrt(2.0));
    const auto r = pm.evaluate(rayThrough(0, 4, depth), el);
    // 1e-12: the same formula evaluated in another order.
    EXPECT_NEAR(r.probability, want, 1e-12) << depth;
    EXPECT_NEAR(r.attenuation, loss, 1e-12);
    EXPECT_LT(r.probability, previous);
    previous = r.probability;
  }
  // A margin of zero gives one half: depth where the loss is exactly 7 dB.
  const double d7 = -35.0 / 3.0 * std::log(1.0 - 7.0 / 35.0);
  EXPECT_NEAR(pm.ituProbability(d7, el), 0.5, 1e-12);
  EXPECT_NEAR(standardNormalCdf(1.0), 0.8413447460685429, 1e-15);
  EXPECT_EQ(pm.evaluate(rayThrough(0, 0, 0.0), el).probability, 1.0);
  EXPECT_EQ(pm.evaluate(rayThrough(2, 0, 0.0), el).probability, 0.0);
}

TEST(ProbabilisticModel, BadOptionsAreConfigurationErrors) {
  for (const char* spec :
       {"probabilistic:p_thin=1.2", "probabilistic:p_dense=-0.1", "probabilistic:ratio=2", "probabilistic:p_thin=abc",
        "probabilistic:source=itu,sigma=0", "probabilistic:source=forest", "probabilistic:source=itu,p_thin=0.5",
        "probabilistic:sigma=3", "probabilistic:p_thin=0.5,p_thin=0.6", "probabilistic:depth=1"}) {
    EXPECT_THROW(makeSignalModel(spec), ConfigurationError) << spec;
  }
  ProbabilisticParams p;
  p.pThin = 1.5;
  EXPECT_THROW(ProbabilisticModel{p}, ConfigurationError);
}
