#pragma once
// Translucent foliage (Lohani and Kumar, "A Model for GPS-GDOP
// Prediction in Urban Environment Using LiDAR Data"): a satellite behind a building is lost,
// one behind nothing is kept, and one behind trees is kept with a probability. Two sources of
// that probability:
//   trees  the paper: each tree i crossed has P_L,i = p_thin when its canopy ratio (points in the
//          canopy / points in and below it) is <= ratio, else p_dense (0.80 / 0.68 / 0.25 in the
//          paper); the satellite survives with prod P_L,i over the trees crossed.
//   itu    beyond the paper: the ITU-R P.833 foliage loss A(D) = A_m (1 - exp(-D gamma / A_m)) of
//          the ray's foliage depth D gives a C/N0 margin m = C/N0_open(el) - A(D) - threshold; the
//          received C/N0 is taken as normal around the prediction with spread sigma (dB), so
//          P = Phi(m / sigma), which falls with the foliage depth.
// Spec: "probabilistic[:p_thin=0.80,p_dense=0.68,ratio=0.25]" or
// "probabilistic:source=itu[,sigma=3,preset=...,am=...,gamma=...,threshold=...,cn0-...]".

#include "gnssray/reception/signal_model.hpp"

#include <span>

namespace gnssray {

enum class SurvivalSource : std::uint8_t { Trees, Itu };

struct ProbabilisticParams {
  SurvivalSource source = SurvivalSource::Trees;
  double pThin = 0.80;  ///< P_L of a thin-canopy tree ("p_thin", in [0, 1])
  double pDense = 0.68; ///< P_L of a dense-canopy tree ("p_dense", in [0, 1])
  double ratio = 0.25;  ///< canopy ratio up to which a tree is thin ("ratio", in [0, 1])
  double sigmaDb = 3.0; ///< spread of the received C/N0 around the prediction ("sigma", dB, > 0)
  ItuP833Params itu;    ///< foliage loss and threshold of the itu source
};

/// Standard normal distribution function Phi(x).
double standardNormalCdf(double x);

class ProbabilisticModel final : public SignalModel {
public:
  /// Throws ConfigurationError for a probability or ratio outside [0, 1] or sigma <= 0.
  explicit ProbabilisticModel(const ProbabilisticParams& params = {});
  std::string_view name() const override { return "probabilistic"; }
  /// "P-lost" (1 - P) for the trees source, "dB" (foliage loss) for itu.
  std::string_view attenuationUnit() const override;
  std::string spec() const override;
  /// Without tree identities: the foliage crossed counts as one tree of dense canopy (p_dense),
  /// the conservative choice of the paper's two classes. usable is P >= 0.5.
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  /// With the P_L of each distinct tree the ray crosses (trees source; ignored by itu). Foliage
  /// crossed with an empty list (voxels outside every tree) counts as one dense tree.
  SignalResult evaluateTrees(const RayStats& ray, double elevationDeg, std::span<const double> treeProbabilities) const;
  ProbabilityKind probabilityKind() const override { return ProbabilityKind::Survival; }
  /// The trees source judges each tree crossed (needsTrees); the itu source only the depth.
  bool needsTrees() const override { return m_p.source == SurvivalSource::Trees; }
  /// evaluateTrees with each tree's P_L from its canopy ratio (treeProbability).
  SignalResult evaluateCrossedTrees(const RayStats& ray, double elevationDeg,
                                    std::span<const double> canopyRatios) const override;
  /// P_L of a tree from its canopy ratio (dimensionless).
  double treeProbability(double canopyRatio) const;
  /// Probability of the itu source for a foliage depth (m) at an elevation (deg).
  double ituProbability(double foliageDepthM, double elevationDeg) const;
  const ProbabilisticParams& params() const { return m_p; }

private:
  ProbabilisticParams m_p;
  ItuP833Model m_itu;
};

} // namespace gnssray
