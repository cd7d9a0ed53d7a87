// voxel-sum: alpha = alpha_b * building voxels + alpha_f * foliage voxels along the ray (Moore et
// al., "Volume Raycasting of GNSS Signals through Ground Structure Lidar"), coloured and judged
// by thresholds on alpha.
#include "gnssray/core/error.hpp"
#include "gnssray/reception/signal_model.hpp"

namespace gnssray {

std::string_view alphaColourName(AlphaColour colour) {
  switch (colour) {
  case AlphaColour::Grey: return "grey";
  case AlphaColour::Yellow: return "yellow";
  case AlphaColour::Orange: return "orange";
  case AlphaColour::Red: return "red";
  }
  return "?";
}

VoxelSumModel::VoxelSumModel(const VoxelSumParams& p) : m_p(p) {
  if (p.alphaBuilding < 0 || p.alphaFoliage < 0 || !(p.yellow > 0) || p.orange < p.yellow || p.red < p.orange ||
      !(p.usableBelow > 0)) {
    throw ConfigurationError(
        "signal model voxel-sum: expected ab >= 0, af >= 0, 0 < yellow <= orange <= red, usable > 0");
  }
}

std::string VoxelSumModel::spec() const {
  return "voxel-sum:ab=" + specNumber(m_p.alphaBuilding) + ",af=" + specNumber(m_p.alphaFoliage) +
         ",yellow=" + specNumber(m_p.yellow) + ",orange=" + specNumber(m_p.orange) + ",red=" + specNumber(m_p.red) +
         ",usable=" + specNumber(m_p.usableBelow);
}

double VoxelSumModel::alpha(const RayStats& ray) const {
  return m_p.alphaBuilding * ray[Layer::Building].voxels + m_p.alphaFoliage * ray[Layer::Foliage].voxels;
}

AlphaColour VoxelSumModel::colour(double a) const {
  return a >= m_p.red      ? AlphaColour::Red
         : a >= m_p.orange ? AlphaColour::Orange
         : a >= m_p.yellow ? AlphaColour::Yellow
                           : AlphaColour::Grey;
}

SignalResult VoxelSumModel::evaluate(const RayStats& ray, double) const {
  SignalResult r;
  r.attenuation = alpha(ray);
  const AlphaColour c = colour(r.attenuation);
  r.status = c == AlphaColour::Red    ? SignalStatus::Blocked
             : c == AlphaColour::Grey ? SignalStatus::Clear
                                      : SignalStatus::Attenuated;
  r.usable = r.attenuation < m_p.usableBelow;
  return r;
}

SignalModelKind voxelSumKind() {
  return {"voxel-sum", "alpha = ab x building voxels + af x foliage voxels along the ray (Moore et al., NASA)",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const ModelParams p("voxel-sum", params, {"ab", "af", "yellow", "orange", "red", "usable"});
            VoxelSumParams v;
            v.alphaBuilding = p.number("ab", v.alphaBuilding, 0.0, false);
            v.alphaFoliage = p.number("af", v.alphaFoliage, 0.0, false);
            v.yellow = p.number("yellow", v.yellow, 0.0, true);
            v.orange = p.number("orange", v.orange, 0.0, true);
            v.red = p.number("red", v.red, 0.0, true);
            v.usableBelow = p.number("usable", v.usableBelow, 0.0, true);
            return std::make_unique<VoxelSumModel>(v);
          }};
}

} // namespace gnssray
