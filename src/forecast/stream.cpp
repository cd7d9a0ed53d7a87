#include "gnssray/forecast/stream.hpp"

#include "forecast/output_parts.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#include <algorithm>

namespace gnssray {

StreamStats streamForecast(const ForecastRequest& request, const VoxelMap* map, const Ephemeris& eph,
                           const SignalModel& model, const std::filesystem::path& outDir, const StreamOptions& options,
                           const ProgressFn& progress) {
  if (request.plan.waypoints.empty() || request.altitudesM.empty() || request.times.empty()) {
    throw ConfigurationError("a forecast needs at least one waypoint, one altitude and one time");
  }
  requireOutputFolder(outDir); // before any work, so that a wrong folder fails at once
  for (const auto& name : options.outputs) {
    if (!forecastOutputKind(name).streamable) {
      throw ConfigurationError("forecast output " + name + " holds the whole forecast and cannot be streamed");
    }
  }
  std::vector<const ForecastOutputKind*> kinds; // in the registry's order
  for (const auto& k : forecastOutputKinds()) {
    if (std::find(options.outputs.begin(), options.outputs.end(), k.name) != options.outputs.end()) {
      kinds.push_back(&k);
    }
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

  const ForecastOutputTarget target{outDir, &request.plan, request.altitudesM, options.rasters};
  const ForecastOutputReport report = writeOutputs(kinds, target, [&](const auto& add) {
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
      }
      add(r);
      done += r.estimates.size();
      ++stats.blocks;
    }
  });
  stats.bytesWritten = report.bytesWritten;
  stats.written = report.written;
  stats.removedStale = report.removedStale;
  return stats;
}

} // namespace gnssray
