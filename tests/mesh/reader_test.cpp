// CityJSON and OBJ readers: models written by the test with known counts, areas and places
// (a unit-scaled cube through the transform, a template instance, LoD choice, semantics), the
// errors bad input must give, and every shared model loading where its metadata says it lies.
#include "test_config.hpp"

#include <gnssray/core/error.hpp>
#include <gnssray/mesh/mesh.hpp>

#include "support/errors.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include "core/json.hpp"

#include <fstream>
#include <sstream>

#include <cmath>

using namespace gnssray;
using gnssray::test::inputErrorOf;
using gnssray::test::TempDir;

namespace {

const MeshOptions kFileCrs; // the CRS of the file itself

MeshOptions enuOptions(const std::string& lod = "best") {
  MeshOptions o;
  o.crs.crsOverride = "enu:47.0,8.0,400";
  o.lod = lod;
  return o;
}

double totalArea(const CityMesh& m) {
  double a = 0.0;
  for (const auto& f : m.facets)
    a += f.areaM2;
  return a;
}

// A 10 x 10 x 10 m cube as a Solid (vertices in millimetres through the transform), its roof
// and walls labelled, plus an LoD1 block 3 m high of the same footprint.
const char* kCube = R"({
 "type": "CityJSON", "version": "2.0",
 "transform": {"scale": [0.001, 0.001, 0.001], "translate": [100.0, 200.0, 0.0]},
 "CityObjects": {"b1": {"type": "Building", "geometry": [
  {"type": "Solid", "lod": "2.2", "boundaries": [[
    [[0,3,2,1]], [[4,5,6,7]], [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]]]],
   "semantics": {"surfaces": [{"type": "GroundSurface"}, {"type": "RoofSurface"}, {"type": "WallSurface"}],
                 "values": [[0, 1, 2, 2, 2, null]]}},
  {"type": "Solid", "lod": "1.2", "boundaries": [[
    [[0,3,2,1]], [[8,9,10,11]], [[0,1,9,8]], [[1,2,10,9]], [[2,3,11,10]], [[3,0,8,11]]]]}]}},
 "vertices": [[0,0,0],[10000,0,0],[10000,10000,0],[0,10000,0],
              [0,0,10000],[10000,0,10000],[10000,10000,10000],[0,10000,10000],
              [0,0,3000],[10000,0,3000],[10000,10000,3000],[0,10000,3000]]
})";

} // namespace

TEST(CityJson, CubeThroughTransformWithSemanticsAndBestLod) {
  TempDir dir;
  const CityMesh m = loadMesh(dir.write("cube.json", kCube), enuOptions());
  EXPECT_EQ(m.format, "CityJSON 2.0");
  EXPECT_EQ(m.objects.size(), 1u);
  EXPECT_EQ(m.facets.size(), 6u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.lods, (std::vector<std::string>{"1.2", "2.2"}));
  EXPECT_EQ(m.lodsUsed, (std::vector<std::string>{"2.2"}));
  EXPECT_NEAR(totalArea(m), 600.0, 1e-3); // float vertices: sub-mm
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Wall)], 6u);
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Roof)], 2u);
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Ground)], 2u);
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Unknown)], 2u);
  EXPECT_EQ(m.repairs.openShells, 0u);
  EXPECT_NEAR(m.fileMin.x(), 100.0, 1e-9);
  EXPECT_NEAR(m.fileMax.y(), 210.0, 1e-9);
  EXPECT_NEAR(m.fileMax.z(), 10.0, 1e-9);
  // Outward normals: the roof faces up, the ground down.
  for (const auto& f : m.facets) {
    if (f.kind == SurfaceKind::Roof) {
      EXPECT_GT(f.normal.z(), 0.999);
    }
    if (f.kind == SurfaceKind::Ground) {
      EXPECT_LT(f.normal.z(), -0.999);
    }
  }
}

TEST(CityJson, LodChoice) {
  TempDir dir;
  const auto path = dir.write("cube.json", kCube);
  const CityMesh lod1 = loadMesh(path, enuOptions("1.2"));
  EXPECT_EQ(lod1.lodsUsed, (std::vector<std::string>{"1.2"}));
  EXPECT_NEAR(totalArea(lod1), 2 * 100.0 + 4 * 30.0, 1e-3);
  EXPECT_THROW(loadMesh(path, enuOptions("high")), ConfigurationError);
  // No object has LoD 3: nothing to load, said so.
  EXPECT_NE(inputErrorOf([&] { loadMesh(path, enuOptions("3")); }).find("no surfaces to load at LoD 3"),
            std::string::npos);
}

TEST(CityJson, NoCrsNamesTheFix) {
  TempDir dir;
  const auto msg = inputErrorOf([&] { loadMesh(dir.write("cube.json", kCube), kFileCrs); });
  EXPECT_NE(msg.find("has no CRS"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--crs"), std::string::npos) << msg;
}

TEST(CityJson, BadInputGetsClearErrors) {
  TempDir dir;
  std::string bad = kCube;
  bad.replace(bad.find("[[4,5,6,7]]"), 11, "[[4,5,6,99]]");
  auto msg = inputErrorOf([&] { loadMesh(dir.write("bad.json", bad), enuOptions()); });
  EXPECT_NE(msg.find("CityObjects[\"b1\"].geometry[0].boundaries[0][1][0][3]: vertex index 99 out of range (the file "
                     "has 12 vertices"),
            std::string::npos)
      << msg;
  msg = inputErrorOf([&] { loadMesh(dir.write("cut.json", std::string(kCube).substr(0, 200)), enuOptions()); });
  EXPECT_NE(msg.find("cut.json:"), std::string::npos) << msg; // parseJson names the line
  std::string v3 = kCube;
  v3.replace(v3.find("\"2.0\""), 5, "\"3.0\"");
  msg = inputErrorOf([&] { loadMesh(dir.write("v3.json", v3), enuOptions()); });
  EXPECT_NE(msg.find("unsupported CityJSON version \"3.0\""), std::string::npos) << msg;
  std::string type = kCube;
  type.replace(type.find("\"Solid\""), 7, "\"Cylinder\"");
  msg = inputErrorOf([&] { loadMesh(dir.write("type.json", type), enuOptions()); });
  EXPECT_NE(msg.find("unknown geometry type \"Cylinder\""), std::string::npos) << msg;
}

TEST(CityJson, OpenShellAndDegenerateFaceAreCounted) {
  TempDir dir;
  std::string open = kCube;
  open.replace(open.find(", [[3,0,4,7]]"), 13, ", [[3,0,0,0]]"); // a wall missing, a zero-area face instead
  const CityMesh m = loadMesh(dir.write("open.json", open), enuOptions("2.2"));
  EXPECT_EQ(m.repairs.openShells, 1u);
  EXPECT_EQ(m.repairs.degenerateTriangles, 1u);
  EXPECT_EQ(m.facets.size(), 5u);
}

TEST(CityJson, GeometryTemplateIsPlacedByItsMatrixAndReferencePoint) {
  // A 2 x 2 m square template, scaled by 3 and placed at vertex 1 (50, 60, 5).
  const char* doc = R"({"type": "CityJSON", "version": "1.1",
   "transform": {"scale": [1, 1, 1], "translate": [0, 0, 0]},
   "geometry-templates": {"templates": [{"type": "MultiSurface", "lod": "2", "boundaries": [[[0, 1, 2, 3]]]}],
     "vertices-templates": [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]]},
   "CityObjects": {"t": {"type": "SolitaryVegetationObject", "geometry": [{"type": "GeometryInstance",
     "template": 0, "boundaries": [1], "transformationMatrix": [3,0,0,0, 0,3,0,0, 0,0,3,0, 0,0,0,1]}]}},
   "vertices": [[0, 0, 0], [50, 60, 5]]})";
  TempDir dir;
  const CityMesh m = loadMesh(dir.write("tpl.json", doc), enuOptions());
  EXPECT_EQ(m.geometryInstances, 1u);
  EXPECT_NEAR(totalArea(m), 36.0, 1e-3);
  EXPECT_NEAR(m.fileMax.x(), 56.0, 1e-9);
  EXPECT_NEAR(m.fileMax.y(), 66.0, 1e-9);
}

TEST(Obj, GroupsMaterialsAndNegativeIndices) {
  const char* obj = "# two walls\nmtllib city.mtl\nv 0 0 0\nv 10 0 0\nv 10 0 5\nv 0 0 5\n"
                    "g house_1\nusemtl brick_wall\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
                    "v 0 5 0\nv 10 5 0\nv 10 5 5\nv 0 5 5\n"
                    "g house_2\nusemtl roof_tiles\nf -4 -3 -2 -1\n";
  TempDir dir;
  const CityMesh m = loadMesh(dir.write("two.obj", obj), enuOptions());
  EXPECT_EQ(m.format, "OBJ");
  EXPECT_EQ(m.objects, (std::vector<std::string>{"house_1", "house_2"}));
  EXPECT_EQ(m.materials, (std::vector<std::string>{"brick_wall", "roof_tiles"}));
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_NEAR(totalArea(m), 100.0, 1e-3);
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Wall)], 2u);
  EXPECT_EQ(m.surfaceTriangles[static_cast<int>(SurfaceKind::Roof)], 2u);
}

TEST(Obj, NonPlanarFaceIsCountedAndStillTriangulated) {
  // A 10 x 5 m wall quad with one corner pushed 0.4 m out of plane: 0.1 m from the best-fit plane, over the 0.05 m
  // tolerance.
  TempDir dir;
  const CityMesh m =
      loadMesh(dir.write("warp.obj", "v 0 0 0\nv 10 0 0\nv 10 0.4 5\nv 0 0 5\nf 1 2 3 4\n"), enuOptions());
  EXPECT_EQ(m.repairs.nonPlanarFaces, 1u);
  EXPECT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.facets.size(), 1u);
  EXPECT_NEAR(m.facets[0].nonPlanarityM, 0.1, 0.01); // the Newell plane through the centroid splits the warp four ways
}

TEST(Obj, BadIndicesAndNumbersNameTheLine) {
  TempDir dir;
  auto msg = inputErrorOf([&] { loadMesh(dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n"), enuOptions()); });
  EXPECT_NE(msg.find("a.obj:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("face vertex index 4 out of range (3 vertices"), std::string::npos) << msg;
  msg = inputErrorOf([&] { loadMesh(dir.write("b.obj", "v 0 0 zero\n"), enuOptions()); });
  EXPECT_NE(msg.find("b.obj:1"), std::string::npos) << msg;
  msg = inputErrorOf([&] { loadMesh(dir.write("c.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), enuOptions()); });
  EXPECT_NE(msg.find("degenerate"), std::string::npos) << msg;
  msg = inputErrorOf([&] { loadMesh(dir.write("d.obj", "v 0 0 0\n"), kFileCrs); });
  EXPECT_NE(msg.find("no surfaces"), std::string::npos) << msg;
}

TEST(Mesh, MemoryIsEstimatedBeforeParsing) {
  TempDir dir;
  const auto path = dir.write("cube.json", kCube);
  MeshOptions o = enuOptions();
  o.maxMemoryBytes = 1000; // the file is ~1 kB: its estimate (4.5x) is over
  EXPECT_GT(estimateMeshMemory(path), 1000u);
  EXPECT_THROW(loadMesh(path, o), ProcessingError);
}

TEST(Mesh, TwoGigabyteFileIsRefusedBeforeReading) {
  // A sparse 2 GiB file: its estimate (9 GiB) is over the default 4 GiB limit, so loading stops
  // on the file size alone, naming both figures (a read would take seconds and fail on NULs).
  TempDir dir;
  const auto path = dir.write("huge.json", "{");
  std::filesystem::resize_file(path, 2ull << 30);
  try {
    loadMesh(path, enuOptions());
    FAIL() << "no exception";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("needs about 9216 MiB (4.5 times its size), more than the limit of 4096 MiB"),
              std::string::npos)
        << e.what();
  }
}

// Every shared model loads; the Dutch ones (no CRS in the file) in the Netherlands.
namespace {

struct Extent {
  double lat0, lat1, lon0, lon1;
};

void expectInside(const CityMesh& m, const Extent& e) {
  EXPECT_GT(m.geodeticMin.latDeg, e.lat0);
  EXPECT_LT(m.geodeticMax.latDeg, e.lat1);
  EXPECT_GT(m.geodeticMin.lonDeg, e.lon0);
  EXPECT_LT(m.geodeticMax.lonDeg, e.lon1);
}

/// metadata.geographicalExtent of a CityJSON file, read independently with nlohmann-json.
std::optional<std::array<double, 6>> statedExtent(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  const Json doc = parseJson(text.str(), p.string());
  if (!doc.contains("metadata") || !doc["metadata"].contains("geographicalExtent")) return std::nullopt;
  std::array<double, 6> e{};
  for (std::size_t k = 0; k < 6; ++k)
    e[k] = doc["metadata"]["geographicalExtent"][k].get<double>();
  return e;
}

} // namespace

TEST(SharedModels, DutchModelsLandInTheNetherlandsWithinTheirExtent) {
  // Netherlands (European part): 50.75-53.55 N, 3.35-7.23 E.
  const Extent nl{50.7, 53.6, 3.3, 7.3};
  for (const char* name : {"rotterdam_subset.json", "multi_lod.json", "DH_01_subs.city.json"}) {
    GNSSRAY_REQUIRE_SHARED(std::string("mesh/") + name);
    const auto path = test::sharedData() / "mesh" / name;
    const auto msg = inputErrorOf([&] { loadMesh(path, kFileCrs); });
    EXPECT_NE(msg.find("--crs"), std::string::npos) << name << ": " << msg;
    MeshOptions o;
    o.crs.crsOverride = "EPSG:28992";
    const CityMesh m = loadMesh(path, o);
    SCOPED_TRACE(name);
    EXPECT_GT(m.triangles.size(), 100u);
    expectInside(m, nl);
    if (const auto e = statedExtent(path)) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(m.fileMin[k], (*e)[static_cast<std::size_t>(k)] - 1e-3);
        EXPECT_LE(m.fileMax[k], (*e)[static_cast<std::size_t>(k) + 3] + 1e-3);
      }
    }
  }
}

TEST(SharedModels, ZurichAndTheDummiesLoadWithTheirOwnCrs) {
  GNSSRAY_REQUIRE_SHARED("mesh/zurich_subset_lod2.json");
  const auto zurich = loadMesh(test::sharedData() / "mesh/zurich_subset_lod2.json", kFileCrs);
  EXPECT_EQ(zurich.crs, "EPSG:2056");
  EXPECT_EQ(zurich.objects.size(), 161u);       // the 161 BuildingParts; their 49 parent Buildings have no geometry
  expectInside(zurich, {47.3, 47.5, 8.4, 8.7}); // the city of Zurich
  const auto e = statedExtent(test::sharedData() / "mesh/zurich_subset_lod2.json");
  ASSERT_TRUE(e);
  EXPECT_NEAR(zurich.fileMin.x(), (*e)[0], 1e-3);
  EXPECT_NEAR(zurich.fileMax.y(), (*e)[4], 1e-3);
  for (const char* name : {"dummy_v1.0.json", "dummy_v1.1.json"}) {
    const auto m = loadMesh(test::sharedData() / "mesh" / name, kFileCrs);
    SCOPED_TRACE(name);
    EXPECT_EQ(m.crs, "EPSG:7415");
    EXPECT_GE(m.geometryInstances, 1u);
    EXPECT_GT(m.triangles.size(), 0u);
  }
  const auto cubeMsg = inputErrorOf([&] { loadMesh(test::sharedData() / "mesh/cube_v1.0.json", kFileCrs); });
  EXPECT_NE(cubeMsg.find("--crs"), std::string::npos) << cubeMsg;
  const auto cube = loadMesh(test::sharedData() / "mesh/cube_v1.0.json", enuOptions());
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(cube.repairs.openShells, 0u);
}
