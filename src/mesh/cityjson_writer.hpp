#pragma once
// Private: LoD1 blocks written as CityJSON 2.0 text (the extrusion's output).
#include "gnssray/raster/vector_file.hpp"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace gnssray {

/// One extruded building: polygons in the output CRS's x, y (outer ring counter-clockwise, holes
/// clockwise, seen from above), between two heights of its vertical datum.
struct ExtrudedBuilding {
  std::string id; ///< unique among the buildings
  std::vector<VectorField> attributes;
  std::vector<std::pair<std::string, std::string>> gnssrayAttributes; ///< our own, as text
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> polygons;
  double baseZ = 0.0;
  double topZ = 0.0;
};

/// The CityJSON 2.0 document: a Building per entry with one LoD1 Solid (a MultiSolid for several
/// polygons: floor GroundSurface, roof RoofSurface, one WallSurface per ring edge, outward
/// normals), vertices quantised by the transform (1 mm, or 1e-9 degree when `geographic`),
/// metadata.referenceSystem the OGC URL of `crs` ("EPSG:h+v": the crs-compound URL; a CRS without
/// an EPSG code: its text).
std::string writeCityJson(const std::vector<ExtrudedBuilding>& buildings, const std::string& crs, bool geographic,
                          const std::string& title);

/// The OGC URL naming a CRS for metadata.referenceSystem.
std::string referenceSystemUrl(const std::string& crs);

} // namespace gnssray
