#pragma once
// A forecast too large to hold in memory (a grid x altitudes x times of 10^8 estimates holds
// about 4 GB of Estimate records): the sweep runs a block of waypoints at a time and appends each
// block's rows to the output files as soon as it is done, so memory stays bounded by the block
// whatever the size of the forecast.

#include "gnssray/core/io.hpp"
#include "gnssray/forecast/forecast.hpp"
#include "gnssray/forecast/output.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

class Ephemeris;
class SignalModel;
struct VoxelMap;

struct StreamOptions {
  /// Estimates (waypoints x altitudes x times) computed and held at once; rounded down to whole
  /// waypoints, at least one waypoint.
  std::size_t blockEstimates = 1'000'000;
  /// The outputs written, by name (writers.hpp, forecastOutputKinds); each must be streamable. By
  /// default every streamable one: forecast.csv (about 150 bytes per estimate), summary.csv,
  /// forecast.geojson, forecast.kml (about 500 bytes per estimate) and the rasters of a grid.
  std::vector<std::string> outputs = {"csv", "summary", "geojson", "kml", "rasters"};
  /// The GeoTIFF rasters of a grid plan, filled a grid row at a time (byte-identical to those of
  /// writeForecastOutputs); their bytes are not counted in StreamStats::bytesWritten.
  RasterOptions rasters;
};

struct StreamStats {
  std::uint64_t estimates = 0;
  std::size_t blocks = 0;
  std::size_t waypointsPerBlock = 0;
  std::uint64_t bytesWritten = 0;   ///< over every document written (not the GeoTIFFs)
  std::vector<std::string> written; ///< the files' names, in the order of forecastOutputKinds()
  std::string orbitDescription;     ///< as ForecastResult's
  bool approximate = false;         ///< the orbits are nominal (approximate) ones
  std::string mapDescription;       ///< as ForecastResult's
  std::string modelDescription;     ///< as ForecastResult's
  /// Files of an earlier forecast removed from outDir (its forecast.html, files not chosen,
  /// rasters this run does not write), sorted.
  std::vector<std::string> removedStale;
};

/// Runs the forecast of `request` block by block and writes the chosen files of
/// writeForecastOutputs() into `outDir` (created when missing), byte-identical to what
/// writeForecastOutputs(runForecast(request, ...), outDir) writes. forecast.html is not written:
/// the page holds every estimate in one document (use runForecast for forecasts small enough to
/// view). Once the new files are in place, the outputs of an earlier forecast in outDir that this
/// run did not write are removed as writeForecastOutputs removes them (an older forecast.html, which
/// would show another forecast beside these files, the files of `options` not chosen, rasters of
/// other altitudes). Each file is written to a temporary file in `outDir` and renamed
/// into place once the last block is done: a failure (an error, a full disk) leaves no new file behind. Progress is
/// reported in estimates. Throws what runForecast throws, ConfigurationError for an output that
/// is unknown or cannot be streamed, and Error when a file cannot be written.
StreamStats streamForecast(const ForecastRequest& request, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const std::filesystem::path& outDir,
                           const StreamOptions& options = {}, const ProgressFn& progress = {});

} // namespace gnssray
