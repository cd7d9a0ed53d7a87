// Object roles: a model of a Building, a PlantCover block and a LandUse surface, in a local frame
// where every answer is a closed form: the obstacles block, the foliage gives its path length,
// the terrain is what a ray down meets; overrides move a type to another role; a model of
// obstacles only keeps every triangle in its obstacle scene.
#include <gnssray/core/error.hpp>
#include <gnssray/mesh/mesh.hpp>
#include <gnssray/mesh/mesh_scene.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace gnssray;
using gnssray::test::TempDir;

namespace {

/// Vertices of an axis-aligned box and its six outward faces (CityJSON Solid boundaries).
void box(std::ostringstream& v, std::ostringstream& solid, int& count, double x0, double y0, double z0, double x1,
         double y1, double z1) {
  const int b = count;
  for (int k = 0; k < 8; ++k) {
    v << (count ? "," : "") << "[" << ((k & 1) ? x1 : x0) << "," << ((k & 2) ? y1 : y0) << "," << ((k & 4) ? z1 : z0)
      << "]";
    ++count;
  }
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  solid << "[[";
  for (int q = 0; q < 6; ++q) {
    solid << (q ? "," : "") << "[[";
    for (int k = 0; k < 4; ++k)
      solid << (k ? "," : "") << b + f[q][k];
    solid << "]]";
  }
  solid << "]]";
}

/// Building 10 x 10 x 10 m at the origin, PlantCover 4 x 4 m from 2 to 8 m at x 20-24, LandUse a
/// 200 m square at z 0 (no semantics: 3dfier writes none).
std::string model(const std::string& plantType = "PlantCover") {
  std::ostringstream v, building, plant;
  int n = 0;
  box(v, building, n, 0, 0, 0, 10, 10, 10);
  box(v, plant, n, 20, 0, 2, 24, 4, 8);
  v << ",[-100,-100,0],[100,-100,0],[100,100,0],[-100,100,0]";
  std::ostringstream doc;
  doc << R"({"type":"CityJSON","version":"2.0","transform":{"scale":[1,1,1],"translate":[0,0,0]},"CityObjects":{)"
      << R"("b":{"type":"Building","geometry":[{"type":"Solid","lod":"1","boundaries":)" << building.str() << "}]},"
      << R"("t":{"type":")" << plantType << R"(","geometry":[{"type":"Solid","lod":"1","boundaries":)" << plant.str()
      << "}]},"
      << R"("g":{"type":"LandUse","geometry":[{"type":"MultiSurface","lod":"1","boundaries":[[[)" << n << "," << n + 1
      << "," << n + 2 << "," << n + 3 << "]]]}]}},"
      << R"("vertices":[)" << v.str() << "]}";
  return doc.str();
}

MeshOptions local() {
  MeshOptions o;
  o.crs.crsOverride = "enu:47.0,8.0,400";
  return o;
}

} // namespace

TEST(MeshRoles, TypesHaveRolesAndOverridesMoveThem) {
  const CityMesh m = loadCityJsonText(model(), "roles.json", local());
  EXPECT_EQ(m.objectTypes, (std::vector<std::string>{"Building", "PlantCover", "LandUse"}));
  EXPECT_EQ(m.roleObjects, (std::array<std::uint64_t, kObjectRoleCount>{1, 1, 1}));
  EXPECT_EQ(m.roleTriangles, (std::array<std::uint64_t, kObjectRoleCount>{12, 12, 2}));
  EXPECT_NE(meshInfoText(m).find("roles (objects / triangles): obstacle 1 / 12 foliage 1 / 12 terrain 1 / 2"),
            std::string::npos)
      << meshInfoText(m);
  MeshOptions o = local();
  o.roles = {parseRoleOverride("PlantCover=obstacle"), parseRoleOverride("LandUse=obstacle")};
  const CityMesh all = loadCityJsonText(model(), "roles.json", o);
  EXPECT_EQ(all.roleObjects, (std::array<std::uint64_t, kObjectRoleCount>{3, 0, 0}));
  EXPECT_THROW(parseRoleOverride("PlantCover=tree"), ConfigurationError);
  EXPECT_THROW(parseRoleOverride("=foliage"), ConfigurationError);
  EXPECT_EQ(defaultObjectRole("SolitaryVegetationObject"), ObjectRole::Foliage);
  EXPECT_EQ(defaultObjectRole("WaterBody"), ObjectRole::Terrain);
  EXPECT_EQ(defaultObjectRole("Bridge"), ObjectRole::Obstacle);
  EXPECT_EQ(defaultObjectRole("+Noise"), ObjectRole::Obstacle);
}

// Rays along +x at z 5 (local frame = ENU about the model centre; the model is small, so the
// frame's axes are the file's to 1e-5): through the building, then 4 m of foliage.
TEST(MeshRoles, ObstaclesBlockFoliageHasADepthTerrainIsGround) {
  const CityMesh m = loadCityJsonText(model(), "roles.json", local());
  const MeshScene scene(m);
  ASSERT_TRUE(scene.hasFoliage());
  ASSERT_TRUE(scene.hasTerrain());
  const auto at = [&](double x, double y, double z) {
    // The file's ENU (about 47, 8, 400) to the mesh frame.
    const EnuFrame file(Geodetic{47.0, 8.0, 400.0});
    return m.toLocal(file.toEcef(Eigen::Vector3d(x, y, z)));
  };
  const Eigen::Vector3d east = (at(1, 0, 0) - at(0, 0, 0)).normalized();
  const Eigen::Vector3d down = (at(0, 0, -1) - at(0, 0, 0)).normalized();
  // Beside the building, eastward at 5 m through the plant block (y 2): not occluded, 4 m of foliage.
  const auto c = scene.foliageCrossing(at(15, 2, 5), east);
  EXPECT_FALSE(scene.occluded(at(15, 2, 5), east));
  EXPECT_EQ(c.surfaces, 2u);
  EXPECT_NEAR(c.depthM, 4.0, 1e-3);
  EXPECT_NEAR(c.firstM, 5.0, 1e-3);
  // From inside the block: the way out.
  EXPECT_NEAR(scene.foliageCrossing(at(21, 2, 5), east).depthM, 3.0, 1e-3);
  // Westward from x 15: the building blocks; no foliage that way.
  EXPECT_TRUE(scene.occluded(at(15, 5, 5), -east));
  EXPECT_EQ(scene.foliageCrossing(at(15, 5, 5), -east).surfaces, 0u);
  // Down from 50 m: on the building's roof (an obstacle), beside it on the LandUse (terrain).
  const auto onRoof = scene.firstSurfaceHit(at(5, 5, 50), down);
  ASSERT_TRUE(onRoof);
  EXPECT_EQ(m.facets[onRoof->facet].role, ObjectRole::Obstacle);
  EXPECT_NEAR(onRoof->distanceM, 40.0, 1e-3);
  const auto onGround = scene.firstSurfaceHit(at(50, 50, 50), down);
  ASSERT_TRUE(onGround);
  EXPECT_EQ(m.facets[onGround->facet].role, ObjectRole::Terrain);
  EXPECT_NEAR(onGround->distanceM, 50.0, 1e-2);       // the 200 m square's frame tilt: under 1 cm
  EXPECT_FALSE(scene.firstHit(at(50, 50, 50), down)); // terrain is no obstacle
  // Overridden to an obstacle, the plant blocks.
  MeshOptions o = local();
  o.roles = {{"PlantCover", ObjectRole::Obstacle}};
  const CityMesh blocked = loadCityJsonText(model(), "roles.json", o);
  const MeshScene blockedScene(blocked);
  EXPECT_TRUE(blockedScene.occluded(at(15, 2, 5), east));
  EXPECT_FALSE(blockedScene.hasFoliage());
}

// Walls of foliage and terrain do not reflect: the reflection finder indexes the building only.
TEST(MeshRoles, OnlyObstaclesReflect) {
  const CityMesh m = loadCityJsonText(model(), "roles.json", local());
  const MeshScene scene(m);
  const ReflectionFinder finder(scene);
  EXPECT_EQ(finder.facetCount(), 4u);
  const CityMesh asObstacles = loadCityJsonText(model("GenericCityObject"), "roles.json", local());
  const MeshScene s2(asObstacles);
  EXPECT_EQ(ReflectionFinder(s2).facetCount(), 8u);
}
