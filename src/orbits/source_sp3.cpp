// Orbit source: SP3 precise orbit files (a-d), merged into one Sp3Ephemeris.
#include "gnssray/orbits/sp3.hpp"
#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "orbits/source_registry.hpp"

namespace gnssray {

namespace {

bool sniff(std::string_view text) {
  return text.size() >= 3 && text[0] == '#' && std::string_view("abcd").find(text[1]) != std::string_view::npos &&
         (text[2] == 'P' || text[2] == 'V');
}

std::unique_ptr<OrbitSourceData> read(std::string_view text, const std::string& source, const OrbitLoadOptions&,
                                      OrbitSourceReport& r) {
  Sp3File f = parseSp3(text, source);
  r.format = std::string("SP3-") + f.header.version;
  r.dataType = f.header.dataType;
  r.agency = f.header.agency;
  r.timeSystem = f.header.timeSystemText;
  r.coordinateFrame = f.header.coordinateFrame;
  r.intervalS = f.intervalS;
  r.epochs = f.epochs.size();
  r.coverage = {f.epochs.front().time, f.epochs.back().time};
  for (const auto& [sat, n] : f.satelliteCounts()) {
    ++r.satellitesPerSystem[sat.system];
  }
  r.skippedRecords = f.skippedRecords;
  r.missingPositions = f.missingPositions;
  r.velocityRecords = f.velocityRecords;
  r.records = f.positionRecords;
  r.warnings = f.warnings;
  if (r.satellitesPerSystem.empty()) {
    r.warnings.push_back(f.path + ": no position of a GNSS satellite (G R E C J I S) in the file; it adds nothing");
  }
  return std::make_unique<SourceValue<Sp3File>>(std::move(f));
}

std::unique_ptr<Ephemeris> build(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport& rep) {
  const std::vector<Sp3File> files = sourceValues<Sp3File>(data);
  auto store = std::make_unique<Sp3Ephemeris>(files);
  rep.warnings.insert(rep.warnings.end(), store->mergeNotes().begin(), store->mergeNotes().end());
  for (const auto& f : files) {
    if (f.intervalS > 0.0 && (rep.intervalS == 0.0 || f.intervalS < rep.intervalS)) {
      rep.intervalS = f.intervalS;
    }
    if (f.epochs.size() < static_cast<std::size_t>(store->order() + 1)) {
      rep.warnings.push_back(f.path + ": only " + std::to_string(f.epochs.size()) + " epochs; interpolation of order " +
                             std::to_string(store->order()) + " needs " + std::to_string(store->order() + 1) +
                             " consecutive samples, so its satellites are unavailable unless other files add samples");
    }
  }
  return store;
}

} // namespace

OrbitSourceDriver sp3SourceDriver() {
  return {{"sp3", "SP3-a/b/c/d precise orbits (ECEF positions, optional velocities)", OrbitClass::Precise, true},
          nullptr,
          sniff,
          read,
          build};
}

} // namespace gnssray
