// Orbit source: RINEX navigation files (2.x, 3.0x, 4.0x), merged into one BroadcastEphemeris.
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/broadcast.hpp"
#include "gnssray/orbits/rinex_nav.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions&,
                                      OrbitSourceReport& r) {
  NavFile f = parseRinexNav(text, source);
  const std::string sys = f.systemLetter == 'M' ? "mixed" : std::string(systemName(f.systemLetter));
  r.format = "RINEX " + formatFixed(f.version, 2) + " navigation (" + sys + ")";
  r.timeSystem = "of each system (GLONASS: UTC)";
  r.records = f.records.size();
  r.skippedKinds = f.skipped;
  r.warnings = f.warnings;
  if (f.records.empty()) {
    r.warnings.push_back(source + ": no ephemeris record gnssray uses (GPS/QZSS LNAV, Galileo I/NAV or F/NAV, "
                                  "BeiDou D1/D2, GLONASS FDMA); it adds nothing");
  } else {
    const BroadcastEphemeris one({f});
    describeStoreInReport(one, r);
    for (const auto& [sat, n] : one.unhealthy()) {
      r.unhealthy.push_back(sat.str() + " (" + std::to_string(n) + (n == 1 ? " record)" : " records)"));
    }
    r.warnings.insert(r.warnings.end(), one.notes().begin(), one.notes().end());
  }
  return std::make_unique<SourceValue<NavFile>>(std::move(f));
}

std::unique_ptr<Ephemeris> build(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport& rep) {
  auto store = std::make_unique<BroadcastEphemeris>(sourceValues<NavFile>(data));
  if (data.size() > 1) {
    rep.warnings.insert(rep.warnings.end(), store->notes().begin(), store->notes().end());
  }
  return store;
}

} // namespace

OrbitSourceDriver rinexNavSourceDriver() {
  return {{"rinex-nav", "RINEX navigation 2.x/3.0x/4.0x (GPS/QZSS LNAV, Galileo I/NAV F/NAV, BeiDou D1/D2, GLONASS)",
           OrbitClass::Broadcast, true},
          nullptr,
          looksLikeRinexNav,
          read,
          build};
}

} // namespace gnssray
