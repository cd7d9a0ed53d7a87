// The registry of orbit sources: one line per kind (source_registry.hpp says how to add one).
#include "orbits/source_registry.hpp"

namespace gnssray {

const std::vector<OrbitSourceDriver>& orbitSourceDrivers() {
  static const std::vector<OrbitSourceDriver> drivers{
      sp3SourceDriver(),            // SP3-a..d: "#a".."#d"
      rinexNavSourceDriver(),       // "RINEX VERSION / TYPE" of a navigation file
      yumaSourceDriver(),           // "******** Week N almanac for PRN-XX"
      galileoAlmanacSourceDriver(), // XML with <svAlmanac>
      tleSourceDriver(),            // lines "1 ..." and "2 ..." of 69 columns
      semSourceDriver(),            // "N NAME", "WEEK TOA", "PRN": the loosest test, last
      nominalSourceDriver(),        // nominal[:GREC], not a file
  };
  return drivers;
}

std::vector<OrbitSourceKind> orbitSourceKinds() {
  std::vector<OrbitSourceKind> out;
  for (const auto& d : orbitSourceDrivers()) {
    out.push_back(d.kind);
  }
  return out;
}

void describeStoreInReport(const Ephemeris& store, OrbitSourceReport& report) {
  report.coverage = store.coverage();
  for (const auto& sat : store.satellites()) {
    ++report.satellitesPerSystem[sat.system];
  }
}

} // namespace gnssray
