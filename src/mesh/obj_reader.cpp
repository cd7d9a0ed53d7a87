// Wavefront OBJ: "v x y z" vertices in the CRS given with --crs, "f" faces (v, v/vt, v//vn,
// v/vt/vn; negative indices count back from the last vertex), "g"/"o" groups as objects and
// "usemtl" materials. A group or material name containing "wall", "roof" or "ground" sets the
// faces' semantic kind. Other statements (vt, vn, mtllib, s, l, p) are ignored.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "mesh/polygon.hpp"

#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace gnssray {

namespace {

SurfaceKind kindFromName(const std::string& name) {
  const std::string lower = toLower(name);
  if (lower.find("wall") != std::string::npos) return SurfaceKind::Wall;
  if (lower.find("roof") != std::string::npos) return SurfaceKind::Roof;
  if (lower.find("ground") != std::string::npos) return SurfaceKind::Ground;
  return SurfaceKind::Unknown;
}

} // namespace

void readObj(const std::filesystem::path& path, CityMesh& mesh, MeshBuilder& builder) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, 0, "cannot open the file");
  mesh.format = "OBJ";
  std::map<std::string, std::uint32_t> objectIndex;
  std::set<std::string> materials;
  std::string group = "default";
  std::string material;
  std::string line;
  std::uint64_t lineNo = 0;
  auto currentObject = [&]() {
    auto [it, inserted] = objectIndex.emplace(group, static_cast<std::uint32_t>(mesh.objects.size()));
    if (inserted) {
      mesh.objects.push_back(group);
      mesh.objectTypes.emplace_back(); // OBJ groups have no type: obstacles
      mesh.objectRoles.push_back(ObjectRole::Obstacle);
    }
    return it->second;
  };
  while (std::getline(in, line)) {
    ++lineNo;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string key;
    if (!(fields >> key)) continue;
    if (key == "v") {
      std::string sx;
      std::string sy;
      std::string sz;
      fields >> sx >> sy >> sz;
      const auto x = parseDouble(sx);
      const auto y = parseDouble(sy);
      const auto z = parseDouble(sz);
      if (!x || !y || !z || !std::isfinite(*x) || !std::isfinite(*y) || !std::isfinite(*z)) {
        throw InputError(file, lineNo, "expected a vertex \"v x y z\" with three finite numbers");
      }
      builder.fileVertices.emplace_back(*x, *y, *z);
    } else if (key == "f") {
      std::vector<std::uint32_t> ring;
      std::string token;
      while (fields >> token) {
        const auto slash = token.find('/');
        const auto idx = parseInt(token.substr(0, slash));
        const auto count = static_cast<long long>(builder.fileVertices.size());
        if (!idx || *idx == 0) {
          throw InputError(file, lineNo, "face vertex '" + token + "': expected a vertex index (1-based, or negative)");
        }
        const long long resolved = *idx > 0 ? *idx - 1 : count + *idx;
        if (resolved < 0 || resolved >= count) {
          throw InputError(file, lineNo,
                           "face vertex index " + std::to_string(*idx) + " out of range (" + std::to_string(count) +
                               " vertices defined so far)");
        }
        ring.push_back(static_cast<std::uint32_t>(resolved));
      }
      if (ring.size() < 3) {
        throw InputError(file, lineNo, "a face needs at least 3 vertices, got " + std::to_string(ring.size()));
      }
      SurfaceKind kind = kindFromName(material);
      if (kind == SurfaceKind::Unknown) kind = kindFromName(group);
      builder.addPolygon({ring}, currentObject(), kind);
    } else if (key == "g" || key == "o") {
      std::string name;
      std::getline(fields >> std::ws, name);
      group = name.empty() ? "default" : std::string(trim(name));
    } else if (key == "usemtl") {
      fields >> material;
      materials.insert(material);
    }
  }
  mesh.materials.assign(materials.begin(), materials.end());
}

} // namespace gnssray
