// Orbit source: the Galileo almanac XML of the GSC, in the almanac store with YUMA and SEM.
#include "gnssray/orbits/almanac.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions& options,
                                      OrbitSourceReport& r) {
  auto data = almanacSourceData(parseGalileoAlmanacXml(text, source, {options.near}), r);
  r.timeSystem = "GST";
  return data;
}

} // namespace

OrbitSourceDriver galileoAlmanacSourceDriver() {
  return {{"galileo-almanac", "Galileo almanac XML (European GNSS Service Centre)", OrbitClass::Almanac, true},
          nullptr,
          looksLikeGalileoAlmanacXml,
          read,
          buildAlmanacStore};
}

} // namespace gnssray
