#include "gnssray/forecast/stream.hpp"

#include "forecast/output_parts.hpp"
#include "forecast/output_raster.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <memory>
#include <optional>

namespace gnssray {

namespace {

/// One output file being streamed: the temporary file, and the bytes written so far.
struct StreamedFile {
  std::unique_ptr<AtomicFile> file;
  std::uint64_t bytes = 0;
  void write(const std::string& s) {
    if (file) {
      file->stream().write(s.data(), static_cast<std::streamsize>(s.size()));
      if (!file->stream()) {
        throw Error(file->path().string() + ": write failed (disk full?)");
      }
      bytes += s.size();
    }
  }
};

StreamedFile open(bool wanted, const std::filesystem::path& path) {
  StreamedFile f;
  if (wanted) {
    f.file = std::make_unique<AtomicFile>(path, true);
  }
  return f;
}

} // namespace

StreamStats streamForecast(const ForecastRequest& request, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const std::filesystem::path& outDir, const StreamOptions& options,
                           const ProgressFn& progress) {
  if (request.plan.waypoints.empty() || request.altitudesM.empty() || request.times.empty()) {
    throw ConfigurationError("a forecast needs at least one waypoint, one altitude and one time");
  }
  std::error_code ec;
  std::filesystem::create_directories(outDir, ec);
  if (ec || !std::filesystem::is_directory(outDir)) {
    throw Error(outDir.string() + ": cannot create the output folder: " + ec.message());
  }
  const std::size_t nW = request.plan.waypoints.size();
  const std::size_t perWaypoint = request.altitudesM.size() * request.times.size();
  StreamStats stats;
  stats.waypointsPerBlock = std::clamp<std::size_t>(options.blockEstimates / perWaypoint, 1, nW);
  stats.estimates = static_cast<std::uint64_t>(nW) * perWaypoint;

  ForecastRequest block = request;
  block.skyReferenceEcef = request.skyReferenceEcef
                               ? *request.skyReferenceEcef
                               : forecastSkyReference(request.plan, request.altitudesM, request.altitudeMode, map);
  block.mapPicture = false; // only the page shows it, and the page is not written here
  block.keepSkiesUpTo = 0;  // likewise the sky plots
  block.plan.waypoints.clear();

  StreamedFile csv = open(options.csv, outDir / "forecast.csv");
  StreamedFile summary = open(options.summary, outDir / "summary.csv");
  StreamedFile geojson = open(options.geojson, outDir / "forecast.geojson");
  StreamedFile kml = open(options.kml, outDir / "forecast.kml");
  std::optional<ForecastRasterSink> rasters;
  if (options.rasters.write && request.plan.gridColumns > 0) {
    rasters.emplace(request.plan, request.altitudesM, options.rasters, outDir);
  }
  std::string geojsonTail;
  std::uint64_t done = 0;
  for (std::size_t first = 0; first < nW; first += stats.waypointsPerBlock) {
    const std::size_t last = std::min(nW, first + stats.waypointsPerBlock);
    block.plan.waypoints.assign(request.plan.waypoints.begin() + static_cast<std::ptrdiff_t>(first),
                                request.plan.waypoints.begin() + static_cast<std::ptrdiff_t>(last));
    ProgressFn blockProgress;
    if (progress) {
      blockProgress = [&](std::uint64_t d, std::uint64_t) { progress(done + d, stats.estimates); };
    }
    const ForecastResult r = runForecast(block, map, eph, model, blockProgress);
    if (first == 0) {
      stats.orbitDescription = r.orbitDescription;
      stats.approximate = r.approximate;
      stats.mapDescription = r.mapDescription;
      stats.modelDescription = r.modelDescription;
      csv.write(forecastCsvHeader(r));
      summary.write(summaryCsvHeader(r));
      auto [head, tail] = forecastGeoJsonEnvelope(r);
      geojson.write(head);
      geojsonTail = std::move(tail);
      kml.write(forecastKmlHeader(r));
    } else {
      geojson.write(",");
    }
    csv.write(forecastCsvRows(r));
    summary.write(summaryCsvRows(r));
    geojson.write(forecastGeoJsonFeatures(r));
    kml.write(forecastKmlFolders(r));
    if (rasters) {
      rasters->add(r);
    }
    done += r.estimates.size();
    ++stats.blocks;
  }
  geojson.write(geojsonTail);
  kml.write(forecastKmlFooter());
  if (rasters) {
    rasters->commit();
  }
  std::vector<std::string> written;
  for (StreamedFile* f : {&csv, &summary, &geojson, &kml}) {
    if (f->file) {
      f->file->commit();
      stats.bytesWritten += f->bytes;
      written.push_back(f->file->path().filename().string());
    }
  }
  if (rasters) {
    written.insert(written.end(), rasters->names().begin(), rasters->names().end());
  }
  stats.removedStale = removeStaleForecastOutputs(outDir, written);
  return stats;
}

} // namespace gnssray
