// Orbit source: GPS (and QZSS) YUMA almanacs; with SEM and Galileo XML, one AlmanacEphemeris.
#include "gnssray/orbits/almanac.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions& options,
                                      OrbitSourceReport& r) {
  return almanacSourceData(parseYuma(text, source, {options.near}), r);
}

} // namespace

std::unique_ptr<OrbitSourceData> almanacSourceData(AlmanacFile f, OrbitSourceReport& r) {
  r.format = f.format + " almanac";
  r.timeSystem = "GPS";
  r.records = f.entries.size();
  r.weekNote = f.weekNote;
  r.warnings = f.warnings;
  const AlmanacEphemeris one({f});
  describeStoreInReport(one, r);
  for (const auto& sat : one.unhealthy()) {
    r.unhealthy.push_back(sat.str());
  }
  return std::make_unique<SourceValue<AlmanacFile>>(std::move(f));
}

std::unique_ptr<Ephemeris> buildAlmanacStore(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport&) {
  return std::make_unique<AlmanacEphemeris>(sourceValues<AlmanacFile>(data));
}

OrbitSourceDriver yumaSourceDriver() {
  return {{"yuma", "YUMA almanacs (GPS, QZSS; NAVCEN layout)", OrbitClass::Almanac, true},
          nullptr,
          looksLikeYuma,
          read,
          buildAlmanacStore};
}

} // namespace gnssray
