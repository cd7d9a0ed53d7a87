// Footprints from any vector format GDAL/OGR reads (raster module's readVectorFile).
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "mesh/footprint_source.hpp"

namespace gnssray {

namespace {

/// The CityObject id of a feature: the chosen field, else gml_id, else id, else layer.FID.
std::string featureId(const VectorFeature& f, const VectorLayerInfo& layer, const FootprintOptions& options) {
  if (!options.idField.empty()) {
    if (const VectorField* v = f.field(options.idField); v && !v->text.empty()) return v->text;
  } else {
    for (const char* name : {"gml_id", "id"}) {
      if (const VectorField* v = f.field(name); v && !v->text.empty()) return v->text;
    }
  }
  return layer.name + "." + std::to_string(f.fid);
}

} // namespace

FootprintFile readVectorFootprints(const std::filesystem::path& path, const FootprintOptions& options) {
  FootprintFile out;
  out.path = path;
  const VectorLayerInfo* first = nullptr;
  VectorLayerInfo current;
  VectorLayerInfo firstLayer;
  readVectorFile(
      path, options.layer,
      [&](const VectorLayerInfo& layer) {
        current = layer;
        if (!first) {
          firstLayer = layer;
          first = &firstLayer;
          out.format = layer.driver;
          out.crs = layer.crs;
          out.crsSource = "layer '" + layer.name + "' (" + layer.driver + ")";
          // KML read by GDAL (KMZ): WGS 84 with altitudes above EGM96, as for our own KML reader.
          if (layer.driver == "LIBKML" || layer.driver == "KML") {
            out.crs = "EPSG:9707";
            out.altitudeModes = true;
          }
        } else if (layer.crs != first->crs) {
          throw InputError(path.string(), 0,
                           "layer '" + layer.name + "' is in another CRS than layer '" + first->name +
                               "'; give one layer with --layer, or convert them to one CRS (ogr2ogr -t_srs)");
        }
      },
      [&](VectorFeature&& f) {
        Footprint fp;
        fp.id = featureId(f, current, options);
        fp.where = path.string() + ": layer '" + current.name + "' FID " + std::to_string(f.fid);
        const VectorField* mode = f.field("altitudeMode");
        if (out.altitudeModes && f.field("icon")) {
          f.polygons.clear(); // LIBKML gives a GroundOverlay as a polygon with its image: not a footprint
          f.skippedGeometries = {"GroundOverlay"};
        }
        for (auto& poly : f.polygons) {
          FootprintPolygon p;
          p.rings = std::move(poly.rings);
          if (out.altitudeModes) p.altitudeMode = mode ? mode->text : "clampToGround";
          fp.polygons.push_back(std::move(p));
        }
        fp.otherGeometries = std::move(f.skippedGeometries);
        if (f.polygons.empty() && fp.otherGeometries.empty() && !f.geometryType.empty()) {
          fp.otherGeometries.push_back(f.geometryType);
        }
        fp.attributes = std::move(f.fields);
        out.footprints.push_back(std::move(fp));
      });
  if (!first) throw InputError(path.string(), 0, "holds no vector layer");
  return out;
}

} // namespace gnssray
