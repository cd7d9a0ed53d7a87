// The list of model and footprint readers, and recognising a file by its content and extension.
#include "mesh/model_readers.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/raster/vector_file.hpp"

#include <cctype>
#include <fstream>

namespace gnssray {

namespace {

/// JSON that is GeoJSON (footprints), not CityJSON: its "type" is a GeoJSON one and no
/// "CityJSON" appears in the first bytes.
bool looksGeoJson(const FileProbe& p) {
  if (p.head.find("\"CityJSON\"") != std::string::npos) return false;
  for (const char* type : {"\"FeatureCollection\"", "\"Feature\"", "\"Polygon\"", "\"MultiPolygon\""}) {
    if (p.head.find(type) != std::string::npos) return true;
  }
  return p.extension == ".geojson";
}

bool acceptsCityJson(const FileProbe& p) { return (p.first == '{' || p.extension == ".json") && !looksGeoJson(p); }
bool acceptsObj(const FileProbe& p) { return p.extension == ".obj"; }
bool acceptsKml(const FileProbe& p) { return p.extension == ".kml" || p.head.find("<kml") != std::string::npos; }
bool acceptsVector(const FileProbe& p) { return isVectorFile(p.path); }

FootprintFile kmlFootprints(const std::filesystem::path& path, const FootprintOptions&) {
  return readKmlFootprints(path);
}

FileProbe probe(const std::filesystem::path& path) {
  FileProbe p;
  p.path = path;
  p.extension = toLower(path.extension().string());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open the file");
  p.head.resize(kProbeBytes);
  in.read(p.head.data(), static_cast<std::streamsize>(p.head.size()));
  p.head.resize(static_cast<std::size_t>(in.gcount()));
  for (const char c : p.head) {
    if (!std::isspace(static_cast<unsigned char>(c))) {
      p.first = c;
      break;
    }
  }
  return p;
}

const ModelReader& readerFor(const std::filesystem::path& path) {
  const FileProbe p = probe(path);
  for (const auto& r : modelReaders()) {
    if (r.accepts(p)) return r;
  }
  throw InputError(path.string(), 0,
                   "is neither CityJSON (a JSON object) nor Wavefront OBJ (.obj), nor footprints in KML or a vector "
                   "format GDAL reads (GeoPackage, GeoJSON, Shapefile, FlatGeobuf, ...)");
}

} // namespace

const std::vector<ModelReader>& modelReaders() {
  // Cheap content and extension tests first; GDAL, which loads its libraries, last.
  static const std::vector<ModelReader> readers = {
      {ModelFileKind::CityJson, "CityJSON", acceptsCityJson, nullptr},
      {ModelFileKind::Obj, "Wavefront OBJ", acceptsObj, nullptr},
      {ModelFileKind::KmlFootprints, "KML footprints", acceptsKml, kmlFootprints},
      {ModelFileKind::VectorFootprints, "vector footprints", acceptsVector, readVectorFootprints},
  };
  return readers;
}

const char* modelFileKindName(ModelFileKind kind) {
  for (const auto& r : modelReaders()) {
    if (r.kind == kind) return r.name;
  }
  return "?";
}

ModelFileKind modelFileKind(const std::filesystem::path& path) { return readerFor(path).kind; }

FootprintFile readFootprintFile(const std::filesystem::path& path, const FootprintOptions& options) {
  const ModelReader& r = readerFor(path);
  if (!r.footprints) {
    throw InputError(path.string(), 0,
                     std::string("is a city model (") + r.name +
                         "), not footprints; give footprints (KML, GeoPackage, GeoJSON, Shapefile, ...)");
  }
  return r.footprints(path, options);
}

} // namespace gnssray
