#pragma once
// Private: footprints as the readers give them to the extrusion (footprints.hpp), and the
// readers: KML (our own XML reading, kml_reader.cpp) and every vector format of GDAL/OGR
// (vector_footprints.cpp).
#include "gnssray/mesh/footprints.hpp"
#include "gnssray/raster/vector_file.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

/// One polygon of a footprint: outer ring then holes, vertices in the file's CRS (x east, y
/// north, z as the file has it or NaN), each vertex once (no closing repeat).
struct FootprintPolygon {
  std::vector<std::vector<Eigen::Vector3d>> rings;
  /// The KML altitude mode of the polygon ("absolute", "relativeToGround", "clampToGround", or a
  /// gx: mode); "" for formats without one.
  std::string altitudeMode;
};

struct Footprint {
  std::string id;    ///< from the id attribute/field or the record number (made unique later)
  std::string where; ///< "FILE:LINE (Placemark N)" or "FILE: layer 'L' FID N", for reports
  std::vector<VectorField> attributes;
  std::vector<FootprintPolygon> polygons;
  std::vector<std::string> otherGeometries; ///< geometry types that are not polygons (skipped)
};

struct FootprintFile {
  std::filesystem::path path;
  std::string format; ///< "KML", or the GDAL driver ("GPKG", "GeoJSON", ...)
  std::string crs;    ///< the CRS as PROJ takes it ("EPSG:9707" for KML); "" when none
  std::string crsSource;
  /// Whether the polygons' altitude modes say what their z means (KML, LIBKML): the geometry
  /// source applies to them without being asked for.
  bool altitudeModes = false;
  std::vector<Footprint> footprints;
};

/// KML (OGC KML 2.2): Placemarks with Polygon or MultiGeometry of Polygons (outer and inner
/// boundaries, altitudeMode on the Polygon or, as some exporters write it, on the MultiGeometry
/// or the LinearRing), their name and ExtendedData (Data/value, SchemaData/SimpleData) as
/// attributes, the Placemark's id attribute as its id. Coordinates lon,lat[,alt] in WGS 84 with
/// altitudes above the EGM96 geoid: CRS EPSG:9707. Throws InputError naming the file and line for
/// malformed XML or coordinates.
FootprintFile readKmlFootprints(const std::filesystem::path& path);
/// The same from KML text in memory (`file` names it in errors).
FootprintFile parseKmlFootprints(std::string_view text, const std::string& file);

/// Every layer's polygon features through GDAL/OGR (or options.layer only); ids from
/// options.idField, else gml_id, else id, else "layer.FID". A field named altitudeMode (LIBKML's
/// KMZ) gives the polygons their KML altitude mode.
FootprintFile readVectorFootprints(const std::filesystem::path& path, const FootprintOptions& options);

} // namespace gnssray
