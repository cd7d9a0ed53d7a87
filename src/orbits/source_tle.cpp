// Orbit source: two-line element sets of GNSS satellites (SGP4), merged into one TleEphemeris.
#include "gnssray/orbits/tle.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions&,
                                      OrbitSourceReport& r) {
  TleFile f = parseTle(text, source);
  r.format = "two-line elements (SGP4)";
  r.timeSystem = "UTC";
  r.coordinateFrame = "TEME, rotated to ECEF";
  r.records = f.records.size();
  if (f.skipped > 0) {
    r.skippedKinds["element sets without a GNSS satellite"] = f.skipped;
  }
  r.warnings = f.warnings;
  if (!f.records.empty()) {
    describeStoreInReport(TleEphemeris({f}), r);
  }
  return std::make_unique<SourceValue<TleFile>>(std::move(f));
}

std::unique_ptr<Ephemeris> build(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport&) {
  return std::make_unique<TleEphemeris>(sourceValues<TleFile>(data));
}

} // namespace

OrbitSourceDriver tleSourceDriver() {
  return {{"tle", "two-line element sets of GNSS satellites (SGP4)", OrbitClass::Tle, true},
          nullptr,
          looksLikeTle,
          read,
          build};
}

} // namespace gnssray
