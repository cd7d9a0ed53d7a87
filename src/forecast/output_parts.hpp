#pragma once
// Internal: the forecast documents of output.cpp cut into their envelope and their per-waypoint
// body, so that a streamed sweep (stream.cpp) can write a block of waypoints at a time. The
// whole document of a result is header + body(result) + footer; the body of a result is the
// concatenation of the bodies of its waypoints in order (GeoJSON features joined by commas).

#include "gnssray/forecast/forecast.hpp"
#include "gnssray/forecast/writers.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace gnssray {

std::string forecastCsvHeader(const ForecastResult& r);
std::string forecastCsvRows(const ForecastResult& r);
std::string summaryCsvHeader(const ForecastResult& r);
std::string summaryCsvRows(const ForecastResult& r);
/// The GeoJSON FeatureCollection without its features: (text before the first feature, text
/// after the last one).
std::pair<std::string, std::string> forecastGeoJsonEnvelope(const ForecastResult& r);
/// The result's features, compact, joined by commas (no leading or trailing comma).
std::string forecastGeoJsonFeatures(const ForecastResult& r);
std::string forecastKmlHeader(const ForecastResult& r);
std::string forecastKmlFolders(const ForecastResult& r);
std::string forecastKmlFooter();

/// Removes from `outDir` the outputs of an earlier forecast that the run which wrote `written`
/// (file names in `outDir`) did not rewrite, so that the folder holds this run's results only:
/// every file some output kind owns (ForecastOutputKind::owns). Nothing else is touched: other
/// files, folders, temporary files. Returns the names removed, sorted. Throws Error naming the
/// folder or the file that cannot be listed or removed.
std::vector<std::string> removeStaleForecastOutputs(const std::filesystem::path& outDir,
                                                    const std::vector<std::string>& written);

/// Opens the writers of `kinds` that apply to `target` (its folder created when missing), feeds
/// them every block that `blocks` produces (it calls its argument once per block, in plan order),
/// commits them in order and removes stale outputs. The one path of writeForecastOutputs and
/// streamForecast.
ForecastOutputReport writeOutputs(const std::vector<const ForecastOutputKind*>& kinds,
                                  const ForecastOutputTarget& target,
                                  const std::function<void(const std::function<void(const ForecastResult&)>&)>& blocks);

} // namespace gnssray
