#pragma once
// The files a forecast writes into its output folder, each written atomically. Formats are
// documented in docs/forecast.md.

#include "gnssray/forecast/forecast.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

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

/// The GeoTIFF rasters of a grid forecast (Plan::gridColumns > 0), one pixel per grid point:
/// summary_<ALT>m.tif per altitude with the bands of summary.csv (min_usable, mean_usable,
/// frac_usable_ge_N, frac_hdop_lt_H: the values of summary.csv, rounded as there) and, with
/// `epochs`, usable_<ALT>m.tif with the usable count of each epoch, one band per epoch. NaN
/// (the nodata) at grid points outside the map's footprint. docs/forecast.md.
struct RasterOptions {
  bool write = true;   ///< write them for grid plans (other plans never have rasters)
  int epsg = 0;        ///< CRS of the rasters by EPSG code; 0: WGS 84 / UTM zone of the grid's centre
  bool epochs = false; ///< also usable_<ALT>m.tif
};

/// The EPSG code the rasters of a grid plan are written in: options.epsg when given, else
/// 326zz/327zz, the UTM zone (WGS 84) of the centre of the grid points' latitude/longitude box.
/// Throws ConfigurationError for a plan that is not a grid, a polar grid (no UTM zone) without an
/// explicit code, or a code GDAL/PROJ does not know; ProcessingError when GDAL cannot be loaded.
int forecastRasterEpsg(const Plan& plan, const RasterOptions& options);

/// The raster file names of an altitude list: "summary_<ALT>m.tif" (and "usable_<ALT>m.tif" with
/// `epochs`), ALT the altitude in metres with at most 2 decimals and no trailing zeros, in
/// altitude order. Throws ConfigurationError when two altitudes give the same name.
std::vector<std::string> forecastRasterNames(const std::vector<double>& altitudesM, bool epochs);

/// What a forecast wrote into its output folder.
struct ForecastOutputReport {
  std::vector<std::string> written;      ///< the files' names, in the order of forecastOutputKinds()
  std::vector<std::string> removedStale; ///< files of an earlier forecast removed (see below), sorted
  std::uint64_t bytesWritten = 0;        ///< over the text documents (not the GeoTIFFs)
};

/// Writes every output of forecastOutputKinds() that applies (writers.hpp: forecast.csv,
/// summary.csv, forecast.geojson, forecast.kml, forecast.html, and for a grid plan the rasters of
/// `rasters`) into `outDir` (created when missing); each file appears complete or not at all.
/// Once they are in place, the outputs of an earlier forecast in `outDir` that this one did not
/// rewrite are removed, so that none is taken for a result of this one: the documents of the
/// kinds not written, and rasters summary_<ALT>m.tif and usable_<ALT>m.tif whose GDAL metadata
/// says a forecast wrote them (other altitudes, or a grid before a plan). No other file is
/// touched (docs/forecast.md).
ForecastOutputReport writeForecastOutputs(const ForecastResult& r, const std::filesystem::path& outDir,
                                          const RasterOptions& rasters = {});

} // namespace gnssray
