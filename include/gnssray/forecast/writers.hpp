#pragma once
// The outputs of a forecast, listed once (forecastOutputKinds): each kind says what it writes,
// whether it can be streamed, when it applies and which files of an earlier run are its own, and
// opens a writer. A writer takes the sweep's results in blocks of whole waypoints in plan order
// (writeForecastOutputs gives it the whole result as one block, streamForecast one block at a
// time) and writes its files atomically: temporary files, renamed into place by commit(). The
// bytes are the same whatever the blocks. A new output is one writer and one line of the list
// (src/forecast/writers.cpp); both paths and the command pick it up.

#include "gnssray/forecast/output.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gnssray {

/// Where a forecast's outputs go and what they may need beyond the results.
struct ForecastOutputTarget {
  std::filesystem::path outDir;
  const Plan* plan = nullptr;     ///< the whole plan (the rasters of a grid need every row)
  std::vector<double> altitudesM; ///< the forecast's altitudes (m, in its altitude mode)
  RasterOptions rasters;
};

class ForecastWriter {
public:
  virtual ~ForecastWriter() = default;
  /// The results of the next waypoints, in plan order; the first block opens the files.
  virtual void add(const ForecastResult& block) = 0;
  /// Completes the files and renames them into place; called once, after the last block.
  virtual void commit() = 0;
  /// The files' names in the output folder.
  virtual std::vector<std::string> files() const = 0;
  /// Bytes written so far (0 for files whose bytes another library writes, the GeoTIFFs).
  virtual std::uint64_t bytes() const { return 0; }
};

/// One kind of forecast output.
struct ForecastOutputKind {
  std::string name;    ///< "csv", "summary", "geojson", "kml", "html", "rasters"
  std::string summary; ///< its files and what they hold, one line
  /// False when the output needs the whole forecast in one block (the page).
  bool streamable = true;
  /// Whether it applies to a forecast (the rasters: grid plans with RasterOptions::write).
  std::function<bool(const ForecastOutputTarget&)> applies;
  std::function<std::unique_ptr<ForecastWriter>(const ForecastOutputTarget&)> open;
  /// Whether a file in an output folder is one this output writes (so that a later run that does
  /// not write it removes it as stale): its fixed names, or for the rasters the names and the
  /// GDAL metadata a forecast writes.
  std::function<bool(const std::filesystem::path& file)> owns;
};

/// Every output kind, in the order their files are written and listed.
const std::vector<ForecastOutputKind>& forecastOutputKinds();
/// The kind called `name`; ConfigurationError naming the kinds for an unknown one.
const ForecastOutputKind& forecastOutputKind(const std::string& name);

} // namespace gnssray
