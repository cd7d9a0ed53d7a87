// CityJSON 2.0 text for extruded footprints, written piece by piece (a city of 100,000 blocks
// holds no document tree in memory).
#include "mesh/cityjson_writer.hpp"

#include "gnssray/core/text.hpp"

#include "core/json.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace gnssray {

namespace {

std::string quoted(const std::string& s) { return Json(s).dump(-1, ' ', false, Json::error_handler_t::replace); }

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Vertices quantised by the transform, appended as they come (each building's own).
class VertexList {
public:
  VertexList(const Eigen::Vector3d& scale, const Eigen::Vector3d& translate) : m_scale(scale), m_translate(translate) {}
  std::size_t add(double x, double y, double z) {
    const Eigen::Vector3d q((x - m_translate.x()) / m_scale.x(), (y - m_translate.y()) / m_scale.y(),
                            (z - m_translate.z()) / m_scale.z());
    m_text += m_count == 0 ? "[" : ",[";
    m_text += std::to_string(std::llround(q.x())) + "," + std::to_string(std::llround(q.y())) + "," +
              std::to_string(std::llround(q.z())) + "]";
    return m_count++;
  }
  const std::string& text() const { return m_text; }

private:
  Eigen::Vector3d m_scale, m_translate;
  std::string m_text;
  std::size_t m_count = 0;
};

std::string ringText(const std::vector<std::size_t>& ring) {
  return "[" + join(ring, ",", [](std::size_t v) { return std::to_string(v); }) + "]";
}

/// One polygon's closed shell: floor (reversed rings), roof, a wall per ring edge; semantic values.
void shellOf(const std::vector<std::vector<Eigen::Vector2d>>& rings, double baseZ, double topZ, VertexList& vertices,
             std::string& shell, std::string& values) {
  std::vector<std::vector<std::size_t>> base(rings.size()), top(rings.size());
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (const auto& p : rings[r]) {
      base[r].push_back(vertices.add(p.x(), p.y(), baseZ));
      top[r].push_back(vertices.add(p.x(), p.y(), topZ));
    }
  }
  std::vector<std::string> surfaces, kinds;
  std::vector<std::string> floor, roof;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    std::vector<std::size_t> reversed(base[r].rbegin(), base[r].rend());
    floor.push_back(ringText(reversed));
    roof.push_back(ringText(top[r]));
  }
  surfaces.push_back("[" + join(floor, ",") + "]");
  kinds.push_back("0");
  surfaces.push_back("[" + join(roof, ",") + "]");
  kinds.push_back("1");
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const std::size_t n = rings[r].size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      surfaces.push_back("[" + ringText({base[r][i], base[r][j], top[r][j], top[r][i]}) + "]");
      kinds.push_back("2");
    }
  }
  shell = "[[" + join(surfaces, ",") + "]]";
  values = "[[" + join(kinds, ",") + "]]";
}

std::string attributesText(const ExtrudedBuilding& b) {
  std::vector<std::string> members;
  for (const auto& f : b.attributes) {
    const bool numeric = f.number && std::isfinite(*f.number);
    members.push_back(quoted(f.name) + ":" + (numeric ? number(*f.number) : quoted(f.text)));
  }
  members.push_back("\"measuredHeight\":" + number(std::round((b.topZ - b.baseZ) * 1000.0) / 1000.0));
  for (const auto& [k, v] : b.gnssrayAttributes)
    members.push_back(quoted(k) + ":" + quoted(v));
  return "{" + join(members, ",") + "}";
}

} // namespace

std::string referenceSystemUrl(const std::string& crs) {
  const std::string prefix = "https://www.opengis.net/def/crs/EPSG/0/";
  if (crs.rfind("EPSG:", 0) != 0) return crs;
  const std::string codes = crs.substr(5);
  const auto plus = codes.find('+');
  if (plus == std::string::npos) return prefix + codes;
  return "https://www.opengis.net/def/crs-compound?1=" + prefix + codes.substr(0, plus) + "&2=" + prefix +
         codes.substr(plus + 1);
}

std::string writeCityJson(const std::vector<ExtrudedBuilding>& buildings, const std::string& crs, bool geographic,
                          const std::string& title) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& b : buildings) {
    for (const auto& poly : b.polygons) {
      for (const auto& ring : poly) {
        for (const auto& p : ring)
          lo = lo.cwiseMin(Eigen::Vector3d(p.x(), p.y(), b.baseZ));
      }
    }
  }
  if (!lo.allFinite()) lo.setZero();
  // The translate: whole units below the data (so the integers stay small and positive).
  const Eigen::Vector3d translate(std::floor(lo.x()), std::floor(lo.y()), std::floor(lo.z()));
  const double xy = geographic ? 1e-9 : 1e-3;
  const Eigen::Vector3d scale(xy, xy, 1e-3);
  VertexList vertices(scale, translate);
  std::string objects;
  for (std::size_t k = 0; k < buildings.size(); ++k) {
    const ExtrudedBuilding& b = buildings[k];
    std::vector<std::string> shells, values;
    for (const auto& poly : b.polygons) {
      std::string shell, value;
      shellOf(poly, b.baseZ, b.topZ, vertices, shell, value);
      shells.push_back(shell);
      values.push_back(value);
    }
    const bool multi = shells.size() > 1;
    const std::string boundaries = multi ? "[" + join(shells, ",") + "]" : shells.front();
    const std::string semanticValues = multi ? "[" + join(values, ",") + "]" : values.front();
    objects += (k == 0 ? "" : ",") + quoted(b.id) + ":{\"type\":\"Building\",\"attributes\":" + attributesText(b) +
               ",\"geometry\":[{\"type\":\"" + (multi ? "MultiSolid" : "Solid") +
               "\",\"lod\":\"1\",\"boundaries\":" + boundaries +
               ",\"semantics\":{\"surfaces\":[{\"type\":\"GroundSurface\"},{\"type\":\"RoofSurface\"},"
               "{\"type\":\"WallSurface\"}],\"values\":" +
               semanticValues + "}}]}";
  }
  return "{\"type\":\"CityJSON\",\"version\":\"2.0\",\"transform\":{\"scale\":[" + number(scale.x()) + "," +
         number(scale.y()) + "," + number(scale.z()) + "],\"translate\":[" + number(translate.x()) + "," +
         number(translate.y()) + "," + number(translate.z()) +
         "]},\"metadata\":{\"referenceSystem\":" + quoted(referenceSystemUrl(crs)) + ",\"title\":" + quoted(title) +
         "},\"CityObjects\":{" + objects + "},\"vertices\":[" + vertices.text() + "]}\n";
}

} // namespace gnssray
