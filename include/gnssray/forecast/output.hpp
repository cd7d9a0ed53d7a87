#pragma once
// The files a forecast writes into its output folder, each written atomically. Formats are
// documented in docs/forecast.md.

#include "gnssray/forecast/forecast.hpp"

#include <filesystem>
#include <string>

namespace gnssray {

/// forecast.csv: one row per estimate. Columns start with exactly
/// waypoint,lat_deg,lon_deg,alt_m,height_m,time,n_above_mask,n_clear,n_attenuated,n_blocked,n_usable,gdop,pdop,hdop,vdop,class
/// followed by n_above_<letter> for each requested system.
std::string forecastCsv(const ForecastResult& r);

/// summary.csv: one row per (waypoint, altitude) with the window statistics.
std::string summaryCsv(const ForecastResult& r);

/// forecast.geojson: a Point per (waypoint, altitude) (lon, lat, ellipsoidal height) with the
/// time series as properties.
std::string forecastGeoJson(const ForecastResult& r);

/// forecast.kml: a Placemark per (waypoint, altitude, time) with a TimeStamp, extruded to its
/// altitude (absolute: ellipsoidal height minus the EGM96 undulation, as Google Earth expects
/// heights above mean sea level), styled by class.
std::string forecastKml(const ForecastResult& r);

/// forecast.html: one self-contained page (data and script inline, nothing fetched).
std::string forecastHtml(const ForecastResult& r);

/// Writes forecast.csv, summary.csv, forecast.geojson, forecast.kml and forecast.html into
/// `outDir` (created when missing); each file appears complete or not at all.
void writeForecastOutputs(const ForecastResult& r, const std::filesystem::path& outDir);

} // namespace gnssray
