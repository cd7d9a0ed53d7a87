// Orbit source: GPS SEM almanacs (NAVCEN layout), in the almanac store with YUMA and Galileo XML.
#include "gnssray/orbits/almanac.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions& options,
                                      OrbitSourceReport& r) {
  return almanacSourceData(parseSem(text, source, {options.near}), r);
}

} // namespace

OrbitSourceDriver semSourceDriver() {
  return {{"sem", "SEM almanacs (GPS; NAVCEN layout)", OrbitClass::Almanac, true},
          nullptr,
          looksLikeSem,
          read,
          buildAlmanacStore};
}

} // namespace gnssray
