// Polygon features through OGR's C API (raster/gdal_api.hpp).
#include "gnssray/raster/vector_file.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "raster/gdal_api.hpp"

#include <cmath>
#include <limits>

namespace gnssray {

const VectorField* VectorFeature::field(const std::string& name) const {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

namespace {

const GdalApi& api() { return gdalApi("reading vector files"); }

/// An open vector dataset, closed when it goes.
class VectorDataset {
public:
  explicit VectorDataset(const std::filesystem::path& path) : m_api(api()) {
    const QuietGdalErrors quiet(m_api);
    m_api.errorReset();
    m_ds = m_api.openEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
  }
  ~VectorDataset() {
    if (m_ds) m_api.close(m_ds);
  }
  VectorDataset(const VectorDataset&) = delete;
  VectorDataset& operator=(const VectorDataset&) = delete;
  GDALDatasetH handle() const { return m_ds; }

private:
  const GdalApi& m_api;
  GDALDatasetH m_ds = nullptr;
};

std::vector<Eigen::Vector3d> ringOf(const GdalApi& g, OGRGeometryH ring, bool hasZ) {
  std::vector<Eigen::Vector3d> out;
  const int n = g.pointCount(ring);
  out.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) {
    double x = 0.0, y = 0.0, z = 0.0;
    g.point(ring, i, &x, &y, &z);
    out.emplace_back(x, y, hasZ ? z : std::numeric_limits<double>::quiet_NaN());
  }
  if (out.size() > 1 && out.front() == out.back()) out.pop_back(); // the closing vertex
  if (out.size() > 1 && !hasZ && out.front().head<2>() == out.back().head<2>()) out.pop_back();
  return out;
}

const char* typeName(OGRwkbGeometryType flat) {
  switch (flat) {
  case wkbPoint: return "Point";
  case wkbLineString: return "LineString";
  case wkbPolygon: return "Polygon";
  case wkbMultiPoint: return "MultiPoint";
  case wkbMultiLineString: return "MultiLineString";
  case wkbMultiPolygon: return "MultiPolygon";
  case wkbGeometryCollection: return "GeometryCollection";
  case wkbCircularString: return "CircularString";
  case wkbCompoundCurve: return "CompoundCurve";
  case wkbCurvePolygon: return "CurvePolygon";
  case wkbMultiCurve: return "MultiCurve";
  case wkbMultiSurface: return "MultiSurface";
  case wkbPolyhedralSurface: return "PolyhedralSurface";
  case wkbTIN: return "TIN";
  case wkbTriangle: return "Triangle";
  default: return "unknown geometry";
  }
}

/// Appends the polygons of a geometry (recursing into multi-geometries and collections).
void collect(const GdalApi& g, OGRGeometryH geom, VectorFeature& f, int depth) {
  const OGRwkbGeometryType flat = g.flattenType(g.geometryType(geom));
  const bool hasZ = g.coordinateDimension(geom) == 3;
  if (flat == wkbPolygon) {
    VectorPolygon poly;
    const int rings = g.geometryCount(geom);
    for (int r = 0; r < rings; ++r)
      poly.rings.push_back(ringOf(g, g.geometryRef(geom, r), hasZ));
    if (!poly.rings.empty()) f.polygons.push_back(std::move(poly));
    return;
  }
  constexpr int kMaxDepth = 8; // collections of collections: far deeper than any real file
  if ((flat == wkbMultiPolygon || flat == wkbGeometryCollection || flat == wkbMultiSurface) && depth < kMaxDepth) {
    const int parts = g.geometryCount(geom);
    for (int k = 0; k < parts; ++k)
      collect(g, g.geometryRef(geom, k), f, depth + 1);
    return;
  }
  f.skippedGeometries.emplace_back(typeName(flat));
}

VectorFeature featureOf(const GdalApi& g, OGRFeatureH h) {
  VectorFeature f;
  f.fid = g.featureFid(h);
  const int fields = g.fieldCount(h);
  for (int k = 0; k < fields; ++k) {
    if (!g.fieldSetAndNotNull(h, k)) continue;
    OGRFieldDefnH defn = g.fieldDefn(h, k);
    VectorField field;
    field.name = g.fieldName(defn);
    const char* text = g.fieldAsString(h, k);
    field.text = text ? text : "";
    const OGRFieldType type = g.fieldType(defn);
    if (type == OFTInteger || type == OFTInteger64 || type == OFTReal) field.number = g.fieldAsDouble(h, k);
    f.fields.push_back(std::move(field));
  }
  if (OGRGeometryH geom = g.featureGeometry(h)) {
    f.geometryType = typeName(g.flattenType(g.geometryType(geom)));
    collect(g, geom, f, 0);
  }
  return f;
}

} // namespace

bool isVectorFile(const std::filesystem::path& path) {
  try {
    return VectorDataset(path).handle() != nullptr;
  } catch (const ProcessingError&) {
    return false;
  }
}

void readVectorFile(const std::filesystem::path& path, const std::string& layer,
                    const std::function<void(const VectorLayerInfo&)>& onLayer,
                    const std::function<void(VectorFeature&&)>& onFeature) {
  const GdalApi& g = api();
  const VectorDataset ds(path);
  if (!ds.handle()) {
    throw InputError(path.string(), 0, "GDAL cannot open it as a vector file: " + gdalLastError(g));
  }
  std::string driver;
  if (GDALDriverH d = g.datasetDriver(ds.handle())) {
    if (const char* name = g.driverShortName(d)) driver = name;
  }
  const int layers = g.layerCount(ds.handle());
  std::vector<std::string> names;
  bool found = false;
  for (int k = 0; k < layers; ++k) {
    OGRLayerH l = g.layer(ds.handle(), k);
    VectorLayerInfo info;
    info.name = g.layerName(l);
    names.push_back(info.name);
    if (!layer.empty() && info.name != layer) continue;
    found = true;
    info.driver = driver;
    info.crs = srsDefinition(g, g.layerSrs(l));
    if (const char* fid = g.layerFidColumn(l)) info.fidColumn = fid;
    info.featureCount = g.layerFeatureCount(l, 0);
    onLayer(info);
    g.resetReading(l);
    const QuietGdalErrors quiet(g);
    while (OGRFeatureH h = g.nextFeature(l)) {
      VectorFeature f;
      try {
        f = featureOf(g, h);
      } catch (...) {
        g.destroyFeature(h);
        throw;
      }
      g.destroyFeature(h);
      onFeature(std::move(f));
    }
  }
  if (!layer.empty() && !found) {
    throw InputError(path.string(), 0, "has no layer '" + layer + "' (its layers: " + join(names, ", ") + ")");
  }
}

} // namespace gnssray
