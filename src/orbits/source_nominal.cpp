// Orbit source: the built-in nominal constellations, named nominal[:GREC] (not a file).
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/nominal.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

bool claims(const std::string& source) { return isNominalSource(source); }

std::unique_ptr<OrbitSourceData> read(std::string_view, const std::string& source, const OrbitLoadOptions&,
                                      OrbitSourceReport& r) {
  const auto colon = source.find(':');
  const std::string letters = colon == std::string::npos ? std::string(kNominalSystems) : source.substr(colon + 1);
  if (letters.empty()) {
    throw ConfigurationError("'" + source + "': expected nominal or nominal:SYSTEMS with letters of " +
                             std::string(kNominalSystems) + ", e.g. nominal:GE");
  }
  const NominalConstellation check(letters); // validates the letters (ConfigurationError)
  r.source = "nominal:" + check.systems();
  r.nominal = true;
  r.format = "nominal";
  r.timeSystem = "GPS";
  describeStoreInReport(check, r);
  return std::make_unique<SourceValue<std::string>>(check.systems());
}

std::unique_ptr<Ephemeris> build(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport&) {
  std::string systems;
  for (const auto& s : sourceValues<std::string>(data)) {
    systems += s;
  }
  return std::make_unique<NominalConstellation>(systems);
}

} // namespace

bool isNominalSource(const std::string& source) {
  const auto l = toLower(source);
  return l == "nominal" || l.rfind("nominal:", 0) == 0;
}

OrbitSourceDriver nominalSourceDriver() {
  return {{"nominal", "nominal[:GREC]: built-in nominal constellations (approximate)", OrbitClass::Nominal, false},
          claims,
          nullptr,
          read,
          build};
}

} // namespace gnssray
