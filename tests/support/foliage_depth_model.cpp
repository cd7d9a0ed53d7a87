// A signal model defined outside the library, as an application or plugin would add one: the
// proof (docs/architecture.md, "Where to add") that a model is one file plus one registry line.
// This file is compiled into test_forecast, into a copy of the gnssray command
// (gnssray_with_test_model) and into a copy of the Python module; none of them names the model
// anywhere else, yet each gets it: makeSignalModel and every --model, the coherent sweep of grid
// forecasts, gnssray.forecast in Python.
//
// foliage-depth[:max=M]: a building voxel on the ray blocks it; otherwise the foliage depth D
// (m, the ray's length inside foliage voxels) is its attenuation, clear when D = 0, attenuated up
// to max (default 2 m), blocked beyond; usable when not blocked. It reads neither the elevation
// nor the map beyond the ray, so its verdicts are per ray and a first building hit decides a ray.
#include "gnssray/reception/signal_model.hpp"

#include <limits>
#include <memory>

namespace gnssray::test {

namespace {

class FoliageDepthModel final : public SignalModel {
public:
  explicit FoliageDepthModel(double maxDepthM) : m_max(maxDepthM) {}
  std::string_view name() const override { return "foliage-depth"; }
  std::string_view attenuationUnit() const override { return "m"; }
  std::string spec() const override { return "foliage-depth:max=" + specNumber(m_max); }
  SignalResult evaluate(const RayStats& ray, double) const override {
    SignalResult r;
    const double depth = ray[Layer::Foliage].lengthM;
    r.attenuation = ray[Layer::Building].voxels > 0 ? std::numeric_limits<double>::infinity() : depth;
    r.status = r.attenuation > m_max ? SignalStatus::Blocked
               : depth > 0.0         ? SignalStatus::Attenuated
                                     : SignalStatus::Clear;
    r.usable = r.status != SignalStatus::Blocked;
    return r;
  }
  bool usesElevation() const override { return false; }
  bool blockedByAnyBuildingVoxel() const override { return true; }

private:
  double m_max;
};

// The registry line.
[[maybe_unused]] const bool kRegistered = [] {
  registerSignalModel({"foliage-depth", "test model: blocked by buildings or by more than max m of foliage",
                       [](std::string_view params) -> std::unique_ptr<SignalModel> {
                         const ModelParams p("foliage-depth", params, {"max"});
                         return std::make_unique<FoliageDepthModel>(p.number("max", 2.0, 0.0, false));
                       }});
  return true;
}();

} // namespace

} // namespace gnssray::test
