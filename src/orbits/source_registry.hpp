#pragma once
// The registry of orbit sources (the shape of GDAL's driver manager and PDAL's StageFactory):
// each kind is one file src/orbits/source_<kind>.cpp defining its driver and one line in
// orbitSourceDrivers() (orbit_sources.cpp). A driver says what it is (OrbitSourceKind: name,
// formats, accuracy class), recognises its sources (a name such as nominal:GE, or a file's
// content), reads one source into its own data with a report, and builds one store from every
// source it and the drivers sharing its build function read. loadOrbits() asks the drivers, never
// a concrete type.

#include "gnssray/orbits/almanac.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// What a driver read from one source; only its own build function looks inside.
class OrbitSourceData {
public:
  virtual ~OrbitSourceData() = default;
};

/// A driver's data of type T.
template <typename T>
struct SourceValue final : OrbitSourceData {
  explicit SourceValue(T v) : value(std::move(v)) {}
  T value;
};

/// The values of type T of `data` (every element holds one: they come from one build group).
template <typename T>
std::vector<T> sourceValues(const std::vector<const OrbitSourceData*>& data) {
  std::vector<T> out;
  for (const auto* d : data) {
    out.push_back(static_cast<const SourceValue<T>*>(d)->value);
  }
  return out;
}

struct OrbitSourceDriver {
  OrbitSourceKind kind;
  /// Sources that are not files: whether `source` names this kind. nullptr for file drivers.
  bool (*claims)(const std::string& source) = nullptr;
  /// File drivers: whether the decompressed content is this kind. nullptr for the others.
  bool (*sniff)(std::string_view text) = nullptr;
  /// Reads one source (`text`: the file's decompressed content, or the source itself when not
  /// a file) and fills `report`. Throws InputError or ConfigurationError.
  std::unique_ptr<OrbitSourceData> (*read)(std::string_view text, const std::string& source,
                                           const OrbitLoadOptions& options, OrbitSourceReport& report) = nullptr;
  /// One store from the data of every source read by the drivers sharing this function, in the
  /// order given; notes about the merge go to `report.warnings`.
  std::unique_ptr<Ephemeris> (*build)(const std::vector<const OrbitSourceData*>& data,
                                      OrbitLoadReport& report) = nullptr;
};

/// Every driver, in the order their content tests are tried (the loosest last).
const std::vector<OrbitSourceDriver>& orbitSourceDrivers();

// The drivers, one file each.
OrbitSourceDriver sp3SourceDriver();
OrbitSourceDriver rinexNavSourceDriver();
OrbitSourceDriver yumaSourceDriver();
OrbitSourceDriver galileoAlmanacSourceDriver();
OrbitSourceDriver tleSourceDriver();
OrbitSourceDriver semSourceDriver();
OrbitSourceDriver nominalSourceDriver();

/// The almanac drivers' common reading step: the report of an almanac file and its data.
std::unique_ptr<OrbitSourceData> almanacSourceData(AlmanacFile f, OrbitSourceReport& report);

/// The build function the almanac drivers share (YUMA, SEM, Galileo XML: one store).
std::unique_ptr<Ephemeris> buildAlmanacStore(const std::vector<const OrbitSourceData*>& data, OrbitLoadReport& report);

/// Fills the fields every report has from a store built of one source: coverage, satellites per
/// system, and the unhealthy satellites given.
void describeStoreInReport(const Ephemeris& store, OrbitSourceReport& report);

} // namespace gnssray
