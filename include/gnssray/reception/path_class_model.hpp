#pragma once
// path-class: a C/N0 prediction for a receiver among buildings, from how each signal arrives (the
// path classes of Nagai et al., "Evaluating GNSS Navigation Availability in 3-D Mapped Urban
// Environments"): predicted C/N0 = open-sky curve(elevation) + offset(system) - loss(path), the
// losses fitted by `gnssray calibrate` (docs/validation.md, docs/signal-models.md).

#include "gnssray/reception/signal_model.hpp"

#include <map>

namespace gnssray {

/// The knife-edge diffraction loss J(v) of ITU-R P.526 (dB) for the Fresnel-Kirchhoff parameter v
/// (dimensionless; positive when the edge blocks the line of sight): 6.9 + 20 log10(sqrt((v -
/// 0.1)^2 + 1) + v - 0.1) for v > -0.78, 0 below (6.0 dB at the grazing v = 0).
double knifeEdgeLossDb(double v);

struct PathClassParams {
  OpenSkyCn0 openSky;                    ///< the open-sky curve of every system ("cn0-zenith", "-drop", "-power")
  std::map<char, double> systemOffsetDb; ///< added to the curve per system letter ("offset-G"...), dB
  double multipathLossDb = 2.0;          ///< LOS with a reflected path too ("multipath"), dB
  double reflectedLossDb = 8.0;          ///< NLOS-reflected, at no extra path ("reflected"), dB
  double reflectedLossPerM = 0.0;        ///< ... plus this per metre of extra path ("reflected-per-m"), dB/m
  double nlosLossDb = 15.0;              ///< the deepest shadow loss ("nlos"), dB
  double diffractionScale = 1.0;         ///< multiplies the knife-edge J(v) ("diffraction")
  double wavelengthM = 0.1903;           ///< of the knife-edge parameter ("wavelength"; L1/E1), m
  double maxAttenuationDb = 35.0;        ///< foliage A_m of ITU-R P.833 ("am"), dB
  double gammaDbPerM = 3.0;              ///< foliage gamma ("gamma"), dB/m
  double thresholdDbHz = 35.0;           ///< usable when the predicted C/N0 is at or above ("threshold"), dB-Hz
};

class PathClassModel final : public SignalModel {
public:
  explicit PathClassModel(const PathClassParams& params = {});
  std::string_view name() const override { return "path-class"; }
  std::string_view attenuationUnit() const override { return "dB"; }
  std::string spec() const override;
  /// Without a city model: LOS, or NLOS (the deep-shadow loss) when the ray meets a building voxel.
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  const OpenSkyCn0* openSkyCn0() const override { return &m_p.openSky; }
  bool readsPath() const override { return true; }
  SignalResult evaluatePath(const RayStats& ray, double elevationDeg, const PathContext& path) const override;

  /// The open-sky C/N0 (dB-Hz) of `system` at `elevationDeg` (deg).
  double openSkyDbHz(double elevationDeg, char system) const;
  /// The loss (dB) of a path without foliage.
  double pathLossDb(const PathContext& path) const;
  /// diffractionScale J(v) of the edge in `path` (dB); infinity when the path names no edge.
  double diffractionLossDb(const PathContext& path) const;
  const PathClassParams& params() const { return m_p; }

private:
  PathClassParams m_p;
};

} // namespace gnssray
