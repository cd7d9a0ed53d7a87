// binary: any occupied voxel on the ray blocks it (the point-cloud baseline of Maier and Kleiner).
#include "gnssray/reception/signal_model.hpp"

namespace gnssray {

SignalResult BinaryModel::evaluate(const RayStats& ray, double elevationDeg) const {
  return evaluateHit(ray[Layer::Building].voxels + ray[Layer::Foliage].voxels > 0, elevationDeg);
}

SignalResult BinaryModel::evaluateHit(bool hit, double) const {
  SignalResult r;
  r.status = hit ? SignalStatus::Blocked : SignalStatus::Clear;
  r.attenuation = hit ? 1.0 : 0.0;
  r.usable = !hit;
  return r;
}

SignalModelKind binaryKind() {
  return {"binary", "any occupied voxel blocks (the baseline of Maier and Kleiner)",
          [](std::string_view params) -> std::unique_ptr<SignalModel> {
            const ModelParams p("binary", params, {});
            return std::make_unique<BinaryModel>();
          }};
}

} // namespace gnssray
