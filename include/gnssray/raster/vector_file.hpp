#pragma once
// Reading polygon features from any vector format GDAL/OGR opens (GeoJSON, Shapefile,
// GeoPackage, SpatiaLite, FlatGeobuf, GML, KMZ, ...): per feature its layer, id, attributes and
// polygons (outer ring, holes; multipolygons as several polygons). GDAL is loaded with dlopen on
// first use, as for the GeoTIFF writer (geotiff.hpp).

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// One attribute of a feature.
struct VectorField {
  std::string name;
  std::string text;             ///< the value as OGR writes it as text
  std::optional<double> number; ///< the value, for Integer, Integer64 and Real fields
};

/// One polygon: the outer ring, then its holes. Each ring lists its vertices once (the closing
/// repeat of the first vertex dropped), in the layer's CRS with x east (easting or longitude)
/// and y north, as OGR's drivers give them; z is NaN when the geometry has no z.
struct VectorPolygon {
  std::vector<std::vector<Eigen::Vector3d>> rings;
};

/// One layer of the file.
struct VectorLayerInfo {
  std::string name;
  std::string driver;             ///< GDAL driver short name, e.g. "GPKG", "GeoJSON", "LIBKML"
  std::string crs;                ///< "EPSG:n" when identified, else WKT2; "" when the layer declares none
  std::string fidColumn;          ///< the layer's id column, "" when the format has none
  std::int64_t featureCount = -1; ///< -1 when the driver does not know it without reading
};

/// One feature.
struct VectorFeature {
  std::int64_t fid = -1;               ///< OGR's feature id (-1 when unset)
  std::vector<VectorField> fields;     ///< set, non-null fields, in the layer's order
  std::vector<VectorPolygon> polygons; ///< from Polygon, MultiPolygon or collections of them
  std::string geometryType;            ///< OGR's name of the geometry type ("" without a geometry)
  /// Geometries of the feature that are not polygons (points, lines, surfaces OGR cannot give as
  /// linear polygons), by type name; the polygons still hold every polygon found.
  std::vector<std::string> skippedGeometries;
  const VectorField* field(const std::string& name) const;
};

/// Reads the features of every layer of a vector file (or of the layer named `layer`), calling
/// `onLayer` before the first feature of each layer and `onFeature` for each feature in order.
/// Throws InputError naming the file when GDAL cannot open it as a vector file or it has no
/// layer of that name (listing the layers), ProcessingError when GDAL cannot be loaded.
void readVectorFile(const std::filesystem::path& path, const std::string& layer,
                    const std::function<void(const VectorLayerInfo&)>& onLayer,
                    const std::function<void(VectorFeature&&)>& onFeature);

/// Whether GDAL opens the file as a vector dataset (false also when GDAL cannot be loaded).
bool isVectorFile(const std::filesystem::path& path);

} // namespace gnssray
