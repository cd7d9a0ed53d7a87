#pragma once
// Internal: the forecast documents of output.cpp cut into their envelope and their per-waypoint
// body, so that a streamed sweep (stream.cpp) can write a block of waypoints at a time. The
// whole document of a result is header + body(result) + footer; the body of a result is the
// concatenation of the bodies of its waypoints in order (GeoJSON features joined by commas).

#include "gnssray/forecast/forecast.hpp"

#include <string>
#include <utility>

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

} // namespace gnssray
