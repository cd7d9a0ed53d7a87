// Footprint extrusion against closed forms: boxes from GeoJSON written here (heights from an
// attribute, from levels, holes, multipolygons, the order of the sources), KML altitude modes,
// the skipped footprints and their reasons, the Ramat Gan towers against the KML's own numbers,
// and the model loaded on the fly equal to the one written by the extrusion.
#include "test_config.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/mesh/footprints.hpp>
#include <gnssray/mesh/mesh.hpp>

#include "support/errors.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include "core/json.hpp"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

using namespace gnssray;
using gnssray::test::inputErrorOf;
using gnssray::test::TempDir;

namespace {

// UTM 32N near Zurich; 2-D, so heights are orthometric (EGM96) in the output.
constexpr double kX = 465000.0, kY = 5247000.0;

std::string ring(const std::vector<std::array<double, 2>>& pts) {
  std::ostringstream s;
  s.precision(12);
  s << "[";
  for (std::size_t k = 0; k <= pts.size(); ++k) {
    const auto& p = pts[k % pts.size()];
    s << (k ? "," : "") << "[" << kX + p[0] << "," << kY + p[1] << "]";
  }
  s << "]";
  return s.str();
}

std::string rect(double x0, double y0, double x1, double y1) { return ring({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}); }

std::string feature(const std::string& properties, const std::string& geometry) {
  return "{\"type\":\"Feature\",\"properties\":{" + properties + "},\"geometry\":" + geometry + "}";
}

std::string polygon(const std::vector<std::string>& rings) {
  std::string s = "{\"type\":\"Polygon\",\"coordinates\":[";
  for (std::size_t k = 0; k < rings.size(); ++k)
    s += (k ? "," : "") + rings[k];
  return s + "]}";
}

std::string collection(const std::vector<std::string>& features) {
  std::string s = "{\"type\":\"FeatureCollection\",\"crs\":{\"type\":\"name\",\"properties\":{\"name\":"
                  "\"urn:ogc:def:crs:EPSG::32632\"}},\"features\":[";
  for (std::size_t k = 0; k < features.size(); ++k)
    s += (k ? "," : "") + features[k];
  return s + "]}";
}

/// One building of the written CityJSON: its base and top (the lowest and highest vertex z in the
/// file's datum, after the transform) and its attributes.
struct Block {
  double base = 0, top = 0;
  Json attributes;
  std::string geometryType;
};

std::map<std::string, Block> blocksOf(const std::string& cityJson) {
  const Json doc = parseJson(cityJson, "city.json");
  const auto& s = doc["transform"]["scale"];
  const auto& t = doc["transform"]["translate"];
  std::map<std::string, Block> out;
  for (const auto& [id, obj] : doc["CityObjects"].items()) {
    Block b;
    b.base = 1e300;
    b.top = -1e300;
    b.attributes = obj["attributes"];
    b.geometryType = obj["geometry"][0]["type"];
    std::function<void(const Json&)> walk = [&](const Json& j) {
      if (j.is_number_integer()) {
        const double z = j.get<double>(); // an index: look the vertex up
        const double zv =
            doc["vertices"][static_cast<std::size_t>(z)][2].get<double>() * s[2].get<double>() + t[2].get<double>();
        b.base = std::min(b.base, zv);
        b.top = std::max(b.top, zv);
        return;
      }
      for (const auto& e : j)
        walk(e);
    };
    walk(obj["geometry"][0]["boundaries"]);
    out[id] = b;
  }
  return out;
}

/// The true area of a UTM 32N area A (m^2) near kX lifted to an ellipsoidal height h (m): the
/// transverse Mercator scale k = k0 (1 + x^2 / 2R^2) at x from the central meridian, and the
/// growth of lengths with height (1 + h / R)^2.
double utmAreaInFrame(double a, double heightM) {
  constexpr double kR = 6381000.0; // mean radius of curvature at 47 N (m)
  const double k = 0.9996 * (1.0 + std::pow(kX - 500000.0, 2) / (2.0 * kR * kR));
  return a / (k * k) * std::pow(1.0 + heightM / kR, 2);
}

double roofArea(const CityMesh& m) {
  double a = 0.0;
  for (const auto& f : m.facets) {
    if (f.kind == SurfaceKind::Roof) a += f.areaM2;
  }
  return a;
}

} // namespace

// Heights from an attribute, levels and a default; bases from one height: the blocks' tops and
// bases to the millimetre of the transform, the roof areas to the UTM scale (0.04 % here).
TEST(Footprints, BoxesFromAttributesLevelsAndDefault) {
  TempDir dir;
  const auto path = dir.write("f.geojson", collection({
                                               feature("\"id\":\"a\",\"h\":12", polygon({rect(0, 0, 10, 20)})),
                                               feature("\"id\":\"b\",\"lv\":5", polygon({rect(30, 0, 40, 10)})),
                                               feature("\"id\":\"c\"", polygon({rect(60, 0, 65, 5)})),
                                           }));
  FootprintOptions o;
  o.heightField = "h";
  o.levelsField = "lv";
  o.levelHeightM = 3.2;
  o.defaultHeightM = 7.0;
  o.groundHeightM = 400.0;
  const ExtrudedCity city = extrudeFootprints({path}, o);
  EXPECT_EQ(city.report.written, 3u);
  EXPECT_EQ(city.report.heights[static_cast<std::size_t>(HeightSource::Attribute)], 1u);
  EXPECT_EQ(city.report.heights[static_cast<std::size_t>(HeightSource::Levels)], 1u);
  EXPECT_EQ(city.report.heights[static_cast<std::size_t>(HeightSource::Default)], 1u);
  EXPECT_EQ(city.report.outputCrs, "EPSG:32632+5773");
  const auto blocks = blocksOf(city.cityJson);
  ASSERT_EQ(blocks.size(), 3u);
  EXPECT_NEAR(blocks.at("a").base, 400.0, 1e-9);
  EXPECT_NEAR(blocks.at("a").top, 412.0, 1e-9);
  EXPECT_NEAR(blocks.at("b").top, 416.0, 1e-9);
  EXPECT_NEAR(blocks.at("c").top, 407.0, 1e-9);
  EXPECT_EQ(blocks.at("a").attributes["h"], 12);
  EXPECT_EQ(blocks.at("a").attributes["gnssray_height_source"], "attribute");
  EXPECT_EQ(blocks.at("b").attributes["measuredHeight"], 16.0);

  const CityMesh mesh = loadMesh(path, [&] {
    MeshOptions m;
    m.footprints = o;
    return m;
  }());
  EXPECT_EQ(mesh.objects.size(), 3u);
  EXPECT_EQ(mesh.repairs.openShells, 0u); // every block is a closed shell
  // Roofs at 407-416 m (orthometric) above a 47.5 m geoid: about 460 m above the ellipsoid (10 m
  // of height is 3e-6 of the area; the tolerance, 1e-4, is the formula's neglected terms).
  EXPECT_NEAR(roofArea(mesh), utmAreaInFrame(325.0, 460.0), 325.0 * 1e-4);
}

// A hole (4 m x 6 m) and a multipolygon: the roof area is the shoelace area, walls line the hole,
// the multipolygon is one Building with a MultiSolid of two shells.
TEST(Footprints, HolesAndMultipolygons) {
  TempDir dir;
  const std::string multi =
      "{\"type\":\"MultiPolygon\",\"coordinates\":[[" + rect(50, 0, 60, 10) + "],[" + rect(70, 0, 75, 8) + "]]}";
  const auto path =
      dir.write("f.geojson", collection({
                                 feature("\"id\":\"court\"", polygon({rect(0, 0, 20, 20), rect(8, 7, 12, 13)})),
                                 feature("\"id\":\"pair\"", multi),
                             }));
  FootprintOptions o;
  o.defaultHeightM = 10.0;
  o.groundHeightM = 0.0;
  MeshOptions m;
  m.footprints = o;
  const CityMesh mesh = loadMesh(path, m);
  EXPECT_EQ(mesh.objects.size(), 2u);
  EXPECT_EQ(mesh.repairs.openShells, 0u);
  EXPECT_NEAR(roofArea(mesh), utmAreaInFrame(516.0, 57.5), 516.0 * 1e-4); // roofs at 10 m over a 47.5 m geoid
  std::size_t walls = 0;
  for (const auto& f : mesh.facets)
    walls += f.kind == SurfaceKind::Wall ? 1 : 0;
  EXPECT_EQ(walls, 4u + 4u + 4u + 4u); // outer ring, hole, two parts
  const auto blocks = blocksOf(extrudeFootprints({path}, o).cityJson);
  EXPECT_EQ(blocks.at("court").geometryType, "Solid");
  EXPECT_EQ(blocks.at("pair").geometryType, "MultiSolid");
}

// The order of the sources decides: levels before the attribute, or the attribute first.
TEST(Footprints, SourcesInTheOrderGiven) {
  TempDir dir;
  const auto path =
      dir.write("f.geojson", collection({feature("\"id\":\"x\",\"h\":10,\"lv\":4", polygon({rect(0, 0, 10, 10)}))}));
  FootprintOptions o;
  o.heightField = "h";
  o.levelsField = "lv";
  o.groundHeightM = 0.0;
  o.heightOrder = {HeightSource::Levels, HeightSource::Attribute};
  EXPECT_NEAR(blocksOf(extrudeFootprints({path}, o).cityJson).at("x").top, 12.0, 1e-9);
  o.heightOrder = {HeightSource::Attribute, HeightSource::Levels};
  EXPECT_NEAR(blocksOf(extrudeFootprints({path}, o).cityJson).at("x").top, 10.0, 1e-9);
  o.heightOrder = {HeightSource::Lidar};
  EXPECT_THROW(extrudeFootprints({path}, o), ConfigurationError); // lidar listed, none given
  o.heightOrder.clear();
  o.groundHeightM.reset();
  EXPECT_THROW(extrudeFootprints({path}, o), ConfigurationError); // no base source at all
}

// Self-intersecting, empty, non-polygon and heightless footprints are skipped, each with its reason.
TEST(Footprints, SkippedFootprintsSayWhy) {
  TempDir dir;
  const auto path = dir.write(
      "f.geojson", collection({
                       feature("\"id\":\"ok\",\"h\":5", polygon({rect(0, 0, 10, 10)})),
                       feature("\"id\":\"bowtie\",\"h\":5", polygon({ring({{20, 0}, {30, 10}, {30, 0}, {22, 8}})})),
                       feature("\"id\":\"pin\",\"h\":5", "{\"type\":\"Point\",\"coordinates\":[" + std::to_string(kX) +
                                                             "," + std::to_string(kY) + "]}"),
                       feature("\"id\":\"flat\"", polygon({rect(40, 0, 50, 10)})),
                       feature("\"id\":\"outside\",\"h\":5", polygon({rect(60, 0, 70, 10), rect(80, 0, 82, 2)})),
                   }));
  FootprintOptions o;
  o.heightField = "h";
  o.groundHeightM = 0.0;
  const ExtrudedCity city = extrudeFootprints({path}, o);
  EXPECT_EQ(city.report.footprints, 5u);
  EXPECT_EQ(city.report.written, 1u);
  std::map<std::string, std::string> why;
  for (const auto& s : city.report.skipped)
    why[s.id] = s.reason;
  EXPECT_NE(why["bowtie"].find("intersects itself"), std::string::npos) << why["bowtie"];
  EXPECT_NE(why["pin"].find("no polygon (its geometry: Point)"), std::string::npos) << why["pin"];
  EXPECT_NE(why["flat"].find("no height (attribute: no attribute 'h')"), std::string::npos) << why["flat"];
  EXPECT_NE(why["outside"].find("hole 1 lies outside the outer ring"), std::string::npos) << why["outside"];
  EXPECT_NE(city.report.summary().find("skipped bowtie"), std::string::npos);
  // No footprint left: an error naming the file and the first reason.
  const auto only = dir.write("g.geojson", collection({feature("\"id\":\"flat\"", polygon({rect(0, 0, 9, 9)}))}));
  const std::string e = inputErrorOf([&] { extrudeFootprints({only}, o); });
  EXPECT_NE(e.find("g.geojson: no footprint could be extruded"), std::string::npos) << e;
}

// KML: absolute altitudes are the top (above EGM96: the model's datum is EGM96 too),
// relativeToGround ones the height above the base, clampToGround none (the default height then);
// the MultiGeometry's altitudeMode carries to its polygons; inner boundaries are holes.
TEST(Footprints, KmlAltitudeModes) {
  TempDir dir;
  const auto pm = [](const std::string& id, const std::string& mode, const std::string& coords,
                     const std::string& inner = "") {
    return "<Placemark id=\"" + id + "\"><name>" + id + "</name><Polygon><extrude>1</extrude>" +
           (mode.empty() ? "" : "<altitudeMode>" + mode + "</altitudeMode>") +
           "<outerBoundaryIs><LinearRing><coordinates>" + coords + "</coordinates></LinearRing></outerBoundaryIs>" +
           (inner.empty() ? ""
                          : "<innerBoundaryIs><LinearRing><coordinates>" + inner +
                                "</coordinates></LinearRing></innerBoundaryIs>") +
           "</Polygon></Placemark>";
  };
  const std::string sq = "8.54,47.37,Z 8.5402,47.37,Z 8.5402,47.3702,Z 8.54,47.3702,Z 8.54,47.37,Z";
  const auto with = [&](const std::string& z) { return std::regex_replace(sq, std::regex("Z"), z); };
  const std::string kml =
      "<?xml version=\"1.0\"?><kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document><!-- a comment -->" +
      pm("abs", "absolute", with("150")) + pm("rel", "relativeToGround", with("30")) + pm("clamp", "", with("0")) +
      "<Placemark id=\"group\"><MultiGeometry><altitudeMode>relativeToGround</altitudeMode>" +
      "<Polygon><outerBoundaryIs><LinearRing><coordinates>" + with("12") +
      "</coordinates></LinearRing></outerBoundaryIs></Polygon></MultiGeometry></Placemark>" +
      pm("court", "relativeToGround", with("20"),
         "8.54005,47.37005 8.54005,47.37015 8.54015,47.37015 8.54015,47.37005") +
      "</Document></kml>";
  const auto path = dir.write("b.kml", kml);
  FootprintOptions o;
  o.groundHeightM = 100.0;
  o.defaultHeightM = 8.0;
  const ExtrudedCity city = extrudeFootprints({path}, o);
  EXPECT_EQ(city.report.outputCrs, "EPSG:9707");
  const auto blocks = blocksOf(city.cityJson);
  EXPECT_NEAR(blocks.at("abs").top, 150.0, 1e-9);
  EXPECT_NEAR(blocks.at("rel").top, 130.0, 1e-9);
  EXPECT_NEAR(blocks.at("clamp").top, 108.0, 1e-9);
  EXPECT_EQ(blocks.at("clamp").attributes["gnssray_height_source"], "default");
  EXPECT_NEAR(blocks.at("group").top, 112.0, 1e-9);
  EXPECT_NEAR(blocks.at("court").top, 120.0, 1e-9);
  for (const auto& [id, b] : blocks)
    EXPECT_NEAR(b.base, 100.0, 1e-9) << id;
  MeshOptions m;
  m.footprints = o;
  const CityMesh mesh = loadMesh(path, m);
  const double side = 0.0002 * 111320.0; // metres of 0.0002 degree north-south
  EXPECT_GT(roofArea(mesh), 4 * 0.9 * side * side * std::cos(47.37 * M_PI / 180.0));
}

TEST(Footprints, KmlErrorsNameTheLine) {
  TempDir dir;
  const auto bad = dir.write("bad.kml", "<kml>\n<Placemark><Polygon><outerBoundaryIs><LinearRing>\n"
                                        "<coordinates>8.5,47.3,1 8.6;47.3</coordinates>"
                                        "</LinearRing></outerBoundaryIs></Polygon></Placemark></kml>");
  FootprintOptions o;
  o.groundHeightM = 0.0;
  std::string e = inputErrorOf([&] { extrudeFootprints({bad}, o); });
  EXPECT_NE(e.find("bad.kml:3: coordinates tuple '8.6;47.3': expected lon,lat[,alt]"), std::string::npos) << e;
  const auto open = dir.write("open.kml", "<kml><Placemark><name>x</name>");
  e = inputErrorOf([&] { extrudeFootprints({open}, o); });
  EXPECT_NE(e.find("the document ends inside <Placemark>"), std::string::npos) << e;
  const auto cross = dir.write("cross.kml", "<kml><Placemark></Polygon></kml>");
  e = inputErrorOf([&] { extrudeFootprints({cross}, o); });
  EXPECT_NE(e.find("cross.kml:1: </Polygon> closes <Placemark>"), std::string::npos) << e;
}

// The Ramat Gan towers: 17 Placemarks (the file's GroundOverlay is no footprint), every altitude
// relativeToGround; each tower's height is its KML altitude, to the millimetre of the transform.
TEST(Footprints, RamatGanTowersHaveTheKmlHeights) {
  GNSSRAY_REQUIRE_SHARED("urban/ramat-gan/building3d.kml");
  const auto kml = test::sharedData() / "urban/ramat-gan/building3d.kml";
  std::ifstream in(kml);
  std::stringstream text;
  text << in.rdbuf();
  // The altitude of each Placemark's first coordinate tuple, read here with a regular expression.
  std::vector<double> expected;
  const std::string s = text.str();
  const std::regex tuple("<Placemark>[\\s\\S]*?<coordinates>\\s*[-0-9.]+,[-0-9.]+,([-0-9.]+)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), tuple); it != std::sregex_iterator(); ++it)
    expected.push_back(std::stod((*it)[1]));
  ASSERT_EQ(expected.size(), 17u);
  FootprintOptions o;
  o.groundHeightM = 31.0;
  const ExtrudedCity city = extrudeFootprints({kml}, o);
  EXPECT_EQ(city.report.written, 17u);
  EXPECT_EQ(city.report.heights[static_cast<std::size_t>(HeightSource::Geometry)], 17u);
  const auto blocks = blocksOf(city.cityJson);
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const std::string id = "building3d." + std::to_string(k + 1);
    ASSERT_TRUE(blocks.count(id)) << id;
    EXPECT_NEAR(blocks.at(id).base, 31.0, 1e-9) << id;
    EXPECT_NEAR(blocks.at(id).top - blocks.at(id).base, expected[k], 1e-3) << id;
  }
}

// Footprints loaded on the fly are the model `gnssray extrude` writes, vertex for vertex.
TEST(Footprints, OnTheFlyEqualsTheWrittenModel) {
  GNSSRAY_REQUIRE_SHARED("urban/ramat-gan/building3d.kml");
  const auto kml = test::sharedData() / "urban/ramat-gan/building3d.kml";
  TempDir dir;
  MeshOptions m;
  m.footprints.groundHeightM = 31.0;
  const auto written = dir.write("towers.json", extrudeFootprints({kml}, m.footprints).cityJson);
  const CityMesh a = loadMesh(kml, m);
  const CityMesh b = loadMesh(written, m);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t k = 0; k < a.vertices.size(); ++k)
    ASSERT_EQ(a.vertices[k], b.vertices[k]) << k; // bit for bit
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.frame.originEcef(), b.frame.originEcef());
  EXPECT_FALSE(a.extrusionSummary.empty());
  EXPECT_EQ(modelFileKind(kml), ModelFileKind::KmlFootprints);
  EXPECT_EQ(modelFileKind(written), ModelFileKind::CityJson);
}
