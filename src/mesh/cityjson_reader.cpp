// CityJSON 1.0, 1.1 and 2.0 through simdjson's DOM: vertices (with the transform), the surface
// geometries (MultiSurface, CompositeSurface, Solid, MultiSolid, CompositeSolid), their semantic
// surfaces, geometry templates, and the LoD choice. simdjson's errors carry no line, so a syntax
// error is re-parsed with parseJson() to report its line and column.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "core/json.hpp"
#include "mesh/polygon.hpp"

#include <simdjson.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace gnssray {

namespace {

using simdjson::dom::array;
using simdjson::dom::element;
using simdjson::dom::object;

struct Reader {
  std::string file;
  MeshBuilder& builder;
  CityMesh& mesh;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(file, 0, where + ": " + what);
  }

  array arrayAt(element e, const std::string& where) const {
    array a;
    if (e.get(a) != simdjson::SUCCESS) fail(where, "expected an array");
    return a;
  }

  double number(element e, const std::string& where) const {
    double v = 0.0;
    if (e.get(v) != simdjson::SUCCESS || !std::isfinite(v)) fail(where, "expected a number");
    return v;
  }

  /// One ring: vertex indices, checked against `count` vertices, shifted by `offset`.
  std::vector<std::uint32_t> ring(element e, std::size_t count, std::uint32_t offset, const std::string& where) const {
    std::vector<std::uint32_t> out;
    std::size_t k = 0;
    for (element v : arrayAt(e, where)) {
      std::int64_t idx = -1;
      if (v.get(idx) != simdjson::SUCCESS) fail(where + "[" + std::to_string(k) + "]", "expected a vertex index");
      if (idx < 0 || static_cast<std::uint64_t>(idx) >= count) {
        fail(where + "[" + std::to_string(k) + "]",
             "vertex index " + std::to_string(idx) + " out of range (the file has " + std::to_string(count) +
                 " vertices, indices 0 to " + std::to_string(count == 0 ? 0 : count - 1) + ")");
      }
      out.push_back(static_cast<std::uint32_t>(idx) + offset);
      ++k;
    }
    if (out.size() < 3) fail(where, "a ring needs at least 3 vertices, got " + std::to_string(out.size()));
    return out;
  }
};

SurfaceKind kindOf(std::string_view type) {
  if (type == "WallSurface") return SurfaceKind::Wall;
  if (type == "RoofSurface") return SurfaceKind::Roof;
  if (type == "GroundSurface") return SurfaceKind::Ground;
  return SurfaceKind::Other;
}

/// The LoD of a geometry as text: strings as they are ("1.2"), numbers (CityJSON 1.0) shortest.
std::string lodText(element geometry) {
  element lod;
  if (geometry["lod"].get(lod) != simdjson::SUCCESS) return "";
  std::string_view s;
  if (lod.get(s) == simdjson::SUCCESS) return std::string(s);
  double v = 0.0;
  if (lod.get(v) == simdjson::SUCCESS) {
    std::ostringstream out;
    out << v;
    return out.str();
  }
  return "";
}

/// The semantic kind of surface `path` (indices below the geometry's top) from "semantics".
SurfaceKind semanticKind(element geometry, const std::vector<std::size_t>& path) {
  element semantics;
  if (geometry["semantics"].get(semantics) != simdjson::SUCCESS) return SurfaceKind::Unknown;
  array surfaces;
  element values;
  if (semantics["surfaces"].get(surfaces) != simdjson::SUCCESS ||
      semantics["values"].get(values) != simdjson::SUCCESS) {
    return SurfaceKind::Unknown;
  }
  element v = values;
  for (std::size_t idx : path) {
    array a;
    if (v.get(a) != simdjson::SUCCESS || a.at(idx).get(v) != simdjson::SUCCESS) return SurfaceKind::Unknown;
  }
  std::int64_t s = -1;
  if (v.get(s) != simdjson::SUCCESS || s < 0) return SurfaceKind::Unknown; // null: no semantics
  element surface;
  std::string_view type;
  if (surfaces.at(static_cast<std::size_t>(s)).get(surface) != simdjson::SUCCESS ||
      surface["type"].get(type) != simdjson::SUCCESS) {
    return SurfaceKind::Unknown;
  }
  return kindOf(type);
}

bool isSurfaceGeometry(std::string_view type) {
  return type == "MultiSurface" || type == "CompositeSurface" || type == "Solid" || type == "MultiSolid" ||
         type == "CompositeSolid";
}

/// Adds the surfaces of one geometry; vertex indices < count, shifted by offset.
void addGeometry(const Reader& r, element geometry, std::string_view type, std::size_t count, std::uint32_t offset,
                 std::uint32_t object, const std::string& where) {
  const std::string bw = where + ".boundaries";
  element boundaries;
  if (geometry["boundaries"].get(boundaries) != simdjson::SUCCESS) r.fail(where, "has no \"boundaries\"");
  auto surface = [&](element s, const std::vector<std::size_t>& path, const std::string& sw,
                     std::vector<std::vector<std::uint32_t>>* shell) {
    std::vector<std::vector<std::uint32_t>> rings;
    std::size_t k = 0;
    for (element ringElem : r.arrayAt(s, sw)) {
      rings.push_back(r.ring(ringElem, count, offset, sw + "[" + std::to_string(k++) + "]"));
    }
    if (rings.empty()) r.fail(sw, "a surface needs an outer ring");
    if (shell) shell->insert(shell->end(), rings.begin(), rings.end());
    r.builder.addPolygon(rings, object, semanticKind(geometry, path));
  };
  auto shellOf = [&](element sh, std::vector<std::size_t> path, const std::string& sw) {
    std::vector<std::vector<std::uint32_t>> shellRings;
    std::size_t i = 0;
    for (element s : r.arrayAt(sh, sw)) {
      path.push_back(i);
      surface(s, path, sw + "[" + std::to_string(i) + "]", &shellRings);
      path.pop_back();
      ++i;
    }
    r.builder.checkShell(shellRings);
  };
  auto solidOf = [&](element so, std::vector<std::size_t> path, const std::string& sw) {
    std::size_t i = 0;
    for (element sh : r.arrayAt(so, sw)) {
      path.push_back(i);
      shellOf(sh, path, sw + "[" + std::to_string(i) + "]");
      path.pop_back();
      ++i;
    }
  };
  std::size_t i = 0;
  if (type == "MultiSurface" || type == "CompositeSurface") {
    for (element s : r.arrayAt(boundaries, bw)) {
      surface(s, {i}, bw + "[" + std::to_string(i) + "]", nullptr);
      ++i;
    }
  } else if (type == "Solid") {
    solidOf(boundaries, {}, bw);
  } else {
    for (element so : r.arrayAt(boundaries, bw)) {
      solidOf(so, {i}, bw + "[" + std::to_string(i) + "]");
      ++i;
    }
  }
}

std::string typeOf(const Reader& r, element geometry, const std::string& where) {
  std::string_view type;
  if (geometry["type"].get(type) != simdjson::SUCCESS) r.fail(where, "has no \"type\"");
  return std::string(type);
}

/// "EPSG:n" (or "EPSG:h+v") from a referenceSystem URL/URN (OGC crs-compound URLs and compound
/// URNs included); the text itself when it names no EPSG code.
std::string epsgOf(std::string_view text) {
  std::vector<std::string> codes;
  std::size_t pos = text.find("EPSG");
  while (pos != std::string_view::npos) {
    const std::size_t next = text.find("EPSG", pos + 4);
    // The code is the last run of digits before the next CRS (after separators and a version,
    // "/0/" or "::").
    std::string digits;
    for (std::size_t i = pos + 4; i < std::min(next, text.size()) && text[i] != ',' && text[i] != '&'; ++i) {
      if (std::isdigit(static_cast<unsigned char>(text[i]))) {
        digits.push_back(text[i]);
      } else {
        digits.clear();
      }
    }
    if (!digits.empty()) codes.push_back(digits);
    pos = next;
  }
  if (codes.empty()) return std::string(text);
  return "EPSG:" + join(codes, "+");
}

/// The transform and the vertices (into builder.fileVertices).
void readVertices(const Reader& r, element doc) {
  Eigen::Vector3d scale(1, 1, 1);
  Eigen::Vector3d translate(0, 0, 0);
  element transform;
  if (doc["transform"].get(transform) == simdjson::SUCCESS) {
    for (int k = 0; k < 3; ++k) {
      element s;
      element t;
      if (transform["scale"].at(static_cast<std::size_t>(k)).get(s) != simdjson::SUCCESS ||
          transform["translate"].at(static_cast<std::size_t>(k)).get(t) != simdjson::SUCCESS) {
        r.fail("transform", "expected \"scale\" and \"translate\" with 3 numbers each");
      }
      scale[k] = r.number(s, "transform.scale");
      translate[k] = r.number(t, "transform.translate");
    }
  }
  std::size_t k = 0;
  element verticesElem;
  if (doc["vertices"].get(verticesElem) != simdjson::SUCCESS) r.fail("vertices", "expected an array of vertices");
  for (element v : r.arrayAt(verticesElem, "vertices")) {
    const std::string where = "vertices[" + std::to_string(k++) + "]";
    array xyz = r.arrayAt(v, where);
    if (xyz.size() != 3) r.fail(where, "expected [x, y, z], got " + std::to_string(xyz.size()) + " values");
    Eigen::Vector3d p;
    int c = 0;
    for (element n : xyz) {
      p[c] = r.number(n, where) * scale[c] + translate[c];
      ++c;
    }
    r.builder.fileVertices.push_back(p);
  }
}

/// Geometry templates: their geometries, and their vertices in real coordinates (no transform).
struct Templates {
  std::vector<element> geometries;
  std::vector<Eigen::Vector3d> vertices;
};

Templates readTemplates(const Reader& r, element doc) {
  Templates out;
  element tpl;
  if (doc["geometry-templates"].get(tpl) != simdjson::SUCCESS) return out;
  element list;
  if (tpl["templates"].get(list) == simdjson::SUCCESS) {
    for (element t : r.arrayAt(list, "geometry-templates.templates"))
      out.geometries.push_back(t);
  }
  element tv;
  if (tpl["vertices-templates"].get(tv) == simdjson::SUCCESS) {
    std::size_t j = 0;
    for (element v : r.arrayAt(tv, "geometry-templates.vertices-templates")) {
      const std::string where = "geometry-templates.vertices-templates[" + std::to_string(j++) + "]";
      Eigen::Vector3d p;
      int c = 0;
      for (element n : r.arrayAt(v, where)) {
        if (c < 3) p[c] = r.number(n, where);
        ++c;
      }
      if (c != 3) r.fail(where, "expected [x, y, z]");
      out.vertices.push_back(p);
    }
  }
  return out;
}

/// A geometry of a city object, resolved through its template when it is an instance.
struct Candidate {
  element geometry;
  std::string type;
  std::string lod;
  double lodValue;
  bool instance;
  element instanceElem;
  std::string where;
};

/// The surface geometries of one city object (MultiPoint/MultiLineString skipped).
std::vector<Candidate> candidatesOf(const Reader& r, element geometries, const Templates& templates,
                                    const std::string& owhere, std::set<std::string>& lodsInFile) {
  std::vector<Candidate> candidates;
  std::size_t g = 0;
  for (element geometry : r.arrayAt(geometries, owhere + ".geometry")) {
    const std::string where = owhere + ".geometry[" + std::to_string(g++) + "]";
    const std::string gtype = typeOf(r, geometry, where);
    Candidate c{geometry, gtype, lodText(geometry), 0.0, false, geometry, where};
    if (gtype == "GeometryInstance") {
      std::int64_t t = -1;
      if (geometry["template"].get(t) != simdjson::SUCCESS || t < 0 ||
          static_cast<std::size_t>(t) >= templates.geometries.size()) {
        r.fail(where + ".template", "expected the index of one of the " + std::to_string(templates.geometries.size()) +
                                        " geometry templates");
      }
      c.geometry = templates.geometries[static_cast<std::size_t>(t)];
      c.type = typeOf(r, c.geometry, "geometry-templates.templates[" + std::to_string(t) + "]");
      c.lod = lodText(c.geometry);
      c.instance = true;
    }
    if (!isSurfaceGeometry(c.type)) {
      if (c.type != "MultiPoint" && c.type != "MultiLineString") {
        r.fail(where + ".type", "unknown geometry type \"" + c.type +
                                    "\" (expected MultiSurface, CompositeSurface, Solid, MultiSolid, CompositeSolid, "
                                    "GeometryInstance, MultiPoint or MultiLineString)");
      }
      continue;
    }
    c.lodValue = parseDouble(c.lod).value_or(0.0);
    if (!c.lod.empty()) lodsInFile.insert(c.lod);
    candidates.push_back(c);
  }
  return candidates;
}

/// An instance: its reference point (one vertex) and 4x4 row-major matrix applied to the template.
void addInstance(const Reader& r, const Candidate& c, const Templates& templates, std::size_t vertexCount,
                 std::uint32_t objectIndex) {
  element refs;
  std::int64_t ref = -1;
  if (c.instanceElem["boundaries"].get(refs) != simdjson::SUCCESS || refs.at(0).get(ref) != simdjson::SUCCESS ||
      ref < 0 || static_cast<std::size_t>(ref) >= vertexCount) {
    r.fail(c.where + ".boundaries",
           "expected [index of the reference vertex] within the " + std::to_string(vertexCount) + " vertices");
  }
  element matrixElem;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (c.instanceElem["transformationMatrix"].get(matrixElem) == simdjson::SUCCESS) {
    array values = r.arrayAt(matrixElem, c.where + ".transformationMatrix");
    if (values.size() != 16) r.fail(c.where + ".transformationMatrix", "expected 16 numbers (4x4, row-major)");
    int n = 0;
    for (element v : values) {
      m(n / 4, n % 4) = r.number(v, c.where + ".transformationMatrix");
      ++n;
    }
  }
  MeshBuilder& builder = r.builder;
  const Eigen::Vector3d refPoint = builder.fileVertices[static_cast<std::size_t>(ref)];
  const auto offset = static_cast<std::uint32_t>(builder.fileVertices.size());
  for (const auto& tv : templates.vertices) {
    const Eigen::Vector4d p = m * Eigen::Vector4d(tv.x(), tv.y(), tv.z(), 1.0);
    builder.fileVertices.push_back(refPoint + p.head<3>() / p.w());
  }
  addGeometry(r, c.geometry, c.type, templates.vertices.size(), offset, objectIndex, c.where + " (template)");
}

/// The role of a city object type, overrides first.
ObjectRole roleOf(std::string_view type, const MeshOptions& options) {
  for (const auto& [t, role] : options.roles) {
    if (t == type) return role;
  }
  return defaultObjectRole(type);
}

/// Every city object's geometries of the chosen LoD.
void readCityObjects(const Reader& r, element doc, const MeshOptions& options, const Templates& templates) {
  CityMesh& mesh = r.mesh;
  const std::size_t vertexCount = r.builder.fileVertices.size();
  const bool best = toLower(options.lod) == "best";
  const double wanted = best ? 0.0 : parseDouble(options.lod).value_or(0.0); // checked by loadMesh
  object cityObjects;
  if (doc["CityObjects"].get(cityObjects) != simdjson::SUCCESS) r.fail("CityObjects", "expected an object");
  std::set<std::string> lodsInFile;
  std::set<std::string> lodsUsed;
  for (auto [id, obj] : cityObjects) {
    const std::string owhere = "CityObjects[\"" + std::string(id) + "\"]";
    element geometries;
    if (obj["geometry"].get(geometries) != simdjson::SUCCESS) continue; // e.g. a Building with only parts
    const std::vector<Candidate> candidates = candidatesOf(r, geometries, templates, owhere, lodsInFile);
    if (candidates.empty()) continue;
    double chosen = wanted;
    if (best) {
      chosen = -1.0;
      for (const auto& c : candidates)
        chosen = std::max(chosen, c.lodValue);
    }
    std::string_view type;
    if (obj["type"].get(type) != simdjson::SUCCESS) type = "";
    const auto objectIndex = static_cast<std::uint32_t>(mesh.objects.size());
    bool any = false;
    for (const auto& c : candidates) {
      if (std::abs(c.lodValue - chosen) > 1e-6) continue;
      if (!any) {
        mesh.objects.emplace_back(id);
        mesh.objectTypes.emplace_back(type);
        mesh.objectRoles.push_back(roleOf(type, options));
      }
      any = true;
      if (!c.lod.empty()) lodsUsed.insert(c.lod);
      if (!c.instance) {
        addGeometry(r, c.geometry, c.type, vertexCount, 0, objectIndex, c.where);
        continue;
      }
      addInstance(r, c, templates, vertexCount, objectIndex);
      ++mesh.geometryInstances;
    }
    if (!any) ++mesh.repairs.objectsWithoutLod;
  }
  mesh.lods.assign(lodsInFile.begin(), lodsInFile.end());
  mesh.lodsUsed.assign(lodsUsed.begin(), lodsUsed.end());
}

/// The document: type, version, CRS, vertices, templates, materials, city objects.
void readDocument(element doc, const std::string& file, const MeshOptions& options, CityMesh& mesh,
                  MeshBuilder& builder, std::string& crsDef) {
  Reader r{file, builder, mesh};
  std::string_view type;
  if (doc["type"].get(type) != simdjson::SUCCESS || type != "CityJSON") {
    r.fail("type", "expected \"CityJSON\" (not a CityJSON file)");
  }
  std::string_view version;
  if (doc["version"].get(version) != simdjson::SUCCESS) r.fail("version", "expected a version string");
  if (version != "1.0" && version != "1.1" && version != "2.0") {
    r.fail("version", "unsupported CityJSON version \"" + std::string(version) + "\" (supported: 1.0, 1.1, 2.0)");
  }
  mesh.format = "CityJSON " + std::string(version);
  std::string_view refsys;
  if (doc["metadata"]["referenceSystem"].get(refsys) == simdjson::SUCCESS) crsDef = epsgOf(refsys);
  readVertices(r, doc);
  const Templates templates = readTemplates(r, doc);
  element materials;
  if (doc["appearance"]["materials"].get(materials) == simdjson::SUCCESS) {
    for (element m : r.arrayAt(materials, "appearance.materials")) {
      std::string_view name;
      if (m["name"].get(name) == simdjson::SUCCESS) mesh.materials.emplace_back(name);
    }
  }
  readCityObjects(r, doc, options, templates);
}

} // namespace

void readCityJson(const std::filesystem::path& path, const MeshOptions& options, CityMesh& mesh, MeshBuilder& builder,
                  std::string& crsDef) {
  const std::string file = path.string();
  simdjson::dom::parser parser;
  element doc;
  if (auto err = parser.load(file).get(doc); err != simdjson::SUCCESS) {
    if (err == simdjson::IO_ERROR) throw InputError(file, 0, "cannot read the file");
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    (void)parseJson(text.str(), file); // throws with the line and column
    throw InputError(file, 0, std::string("invalid JSON: ") + simdjson::error_message(err));
  }
  readDocument(doc, file, options, mesh, builder, crsDef);
}

void readCityJsonText(const std::string& text, const std::string& file, const MeshOptions& options, CityMesh& mesh,
                      MeshBuilder& builder, std::string& crsDef) {
  simdjson::dom::parser parser;
  element doc;
  const simdjson::padded_string padded(text);
  if (auto err = parser.parse(padded).get(doc); err != simdjson::SUCCESS) {
    (void)parseJson(text, file); // throws with the line and column
    throw InputError(file, 0, std::string("invalid JSON: ") + simdjson::error_message(err));
  }
  readDocument(doc, file, options, mesh, builder, crsDef);
}

} // namespace gnssray
