#include "terrain_options.hpp"

#include "mesh_options.hpp"

#include "gnssray/core/text.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

namespace gnssray::app {

std::vector<OptionSpec> demOptionSpecs() {
  return {
      {"dem", "RASTER",
       "terrain raster (any GDAL raster: DTM GeoTIFF, SRTM, Copernicus DEM) for AGL altitudes and footprint bases; "
       "replaces a map's terrain"},
      {"dem-crs", "CRS", "CRS of the DEM, overriding its own (e.g. EPSG:4326+3855 for the Copernicus DEM's EGM2008)"},
      {"dem-heights", "MODE", "DEM values are ellipsoidal, orthometric or auto from the CRS (default)"},
  };
}

std::vector<OptionSpec> canopyOptionSpecs() {
  return {
      {"canopy", "RASTER",
       "canopy height raster (m above the ground) as a foliage layer of columns (docs/footprints.md)"},
      {"canopy-crs", "CRS", "CRS of the canopy raster, overriding its own"},
      {"crown-base", "F", "crown base as a fraction of the canopy height, 0 to below 1 (default 0.3)"},
      {"canopy-min", "M", "lower canopy values hold no foliage (m, default 1)"},
      {"canopy-voxel", "M", "voxel edge of the canopy layer without --map (m, default 0.5)"},
  };
}

LatLonBox boxAround(const std::vector<Geodetic>& positions, double marginM) {
  LatLonBox box{90.0, 180.0, -90.0, -180.0};
  for (const auto& p : positions)
    box = box.united({p.latDeg, p.lonDeg, p.latDeg, p.lonDeg});
  return box.grown(marginM);
}

double demTerrainCellM(const ElevationRaster& dem) {
  return std::clamp(std::round(dem.pixelSizeM() * 100.0) / 100.0, 0.1, 1000.0);
}

namespace {

void warn(const std::vector<std::string>& warnings, const std::string& command, bool quiet) {
  if (quiet) return;
  for (const auto& w : warnings)
    std::cerr << "gnssray " << command << ": warning: " << w << "\n";
}

} // namespace

std::optional<ElevationRaster> demOption(const Args& args, const LatLonBox& region, const std::string& command,
                                         bool quiet) {
  if (!args.has("dem")) return std::nullopt;
  ElevationOptions eo;
  eo.crs.crsOverride = args.get("dem-crs");
  eo.crs.heights = heightModeOption(args, "dem-heights");
  eo.region = region;
  ElevationRaster dem(args.get("dem"), RasterValues::Elevation, eo);
  warn(dem.warnings(), command, quiet);
  return dem;
}

void applyTerrainRasters(const Args& args, std::optional<VoxelMap>& map, const LatLonBox& region,
                         const std::string& command, bool quiet) {
  if (!args.has("dem") && !args.has("canopy")) {
    if (args.has("crown-base") || args.has("canopy-min") || args.has("canopy-voxel") || args.has("canopy-crs")) {
      throw UsageError("--crown-base, --canopy-min, --canopy-voxel and --canopy-crs need --canopy RASTER");
    }
    return;
  }
  CanopyOptions co;
  co.crownBase = args.number("crown-base", {0.0, 0.99, ""}, co.crownBase);
  co.minHeightM = args.number("canopy-min", {0.0, 200.0, "m"}, co.minHeightM);
  const double voxel = args.number("canopy-voxel", {0.05, 10.0, "m"}, 0.5);
  const auto dem = demOption(args, region, command, quiet);
  if (!map) {
    const double h =
        dem ? dem->sample(0.5 * (region.southDeg + region.northDeg), 0.5 * (region.westDeg + region.eastDeg))
                  .value_or(0.0)
            : 0.0;
    map = emptyMapFor(region, h, voxel);
  }
  if (dem) {
    const double cell = demTerrainCellM(*dem);
    map->terrain = terrainFromDem(*dem, map->anchorGeodetic(), cell, region);
    if (!quiet) {
      std::cerr << "gnssray " << command << ": terrain from " << dem->description() << " (" << map->terrain.columns()
                << " x " << map->terrain.rows() << " cells of " << formatFixed(cell, 2) << " m)\n";
    }
  }
  if (!args.has("canopy")) return;
  ElevationOptions eo;
  eo.crs.crsOverride = args.get("canopy-crs");
  eo.region = region;
  const ElevationRaster canopy(args.get("canopy"), RasterValues::HeightAboveGround, eo);
  warn(canopy.warnings(), command, quiet);
  if (map->layers.size() >= kMaxLayers) {
    throw UsageError("--canopy: the map already holds " + std::to_string(kMaxLayers) + " layers, the most a map holds");
  }
  if (map->find(co.layerName)) co.layerName = "canopy_raster";
  CanopySummary summary;
  map->layers.push_back(canopyLayer(canopy, map->terrain, map->frame, co, &summary));
  if (!quiet) {
    std::cerr << "gnssray " << command << ": canopy from " << canopy.description() << ": " << summary.columns
              << " columns of foliage (" << summary.voxels << " voxels of " << formatFixed(map->frame.voxelSizeM, 2)
              << " m, crown base " << formatFixed(co.crownBase, 2) << " of the height), " << summary.withoutGround
              << " pixels outside the terrain\n";
  }
}

} // namespace gnssray::app
