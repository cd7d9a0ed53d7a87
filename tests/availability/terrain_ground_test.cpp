// A model in the manner of 3dfier: its ground is LandUse, Road and WaterBody objects without
// GroundSurface semantics, its buildings LoD1 blocks. Every grid point outside the buildings gets
// a result (before roles they were NaN: the first surface down was no GroundSurface), standing on
// the terrain object below it; the points inside a building stay NaN; and the same model with
// those objects typed GenericCityObject (an obstacle) is NaN everywhere, as before.
#include <gnssray/availability/availability.hpp>
#include <gnssray/orbits/orbits.hpp>
#include <gnssray/scene/scene.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace gnssray;

namespace {

const Geodetic kOrigin{52.0, 4.36, 0.0}; // Delft

/// Four ground tiles covering x, y in [-60, 60] m (LandUse, Road, WaterBody, LandUse) at z 0 and a
/// 25 x 25 x 15 m building at the centre (a Solid with no semantics).
std::string model(const std::string& groundType) {
  std::ostringstream v, objects;
  int n = 0;
  const auto vertex = [&](double x, double y, double z) {
    v << (n ? "," : "") << "[" << x << "," << y << "," << z << "]";
    return n++;
  };
  const char* types[] = {"LandUse", "Road", "WaterBody", "LandUse"};
  for (int k = 0; k < 4; ++k) {
    const double x0 = (k % 2) ? 0 : -60, y0 = (k / 2) ? 0 : -60;
    const int a = vertex(x0, y0, 0), b = vertex(x0 + 60, y0, 0), c = vertex(x0 + 60, y0 + 60, 0),
              d = vertex(x0, y0 + 60, 0);
    objects << "\"g" << k << "\":{\"type\":\"" << (groundType.empty() ? types[k] : groundType)
            << "\",\"geometry\":[{\"type\":\"MultiSurface\",\"lod\":\"1\",\"boundaries\":[[[" << a << "," << b << ","
            << c << "," << d << "]]]}]},";
  }
  int c[8];
  for (int k = 0; k < 8; ++k)
    c[k] = vertex((k & 1) ? 12.5 : -12.5, (k & 2) ? 12.5 : -12.5, (k & 4) ? 15 : 0);
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  objects << "\"house\":{\"type\":\"Building\",\"geometry\":[{\"type\":\"Solid\",\"lod\":\"1.2\",\"boundaries\":[[";
  for (int q = 0; q < 6; ++q)
    objects << (q ? "," : "") << "[[" << c[f[q][0]] << "," << c[f[q][1]] << "," << c[f[q][2]] << "," << c[f[q][3]]
            << "]]";
  objects << "]]}]}";
  return R"({"type":"CityJSON","version":"2.0","CityObjects":{)" + objects.str() + R"(},"vertices":[)" + v.str() + "]}";
}

} // namespace

TEST(AvailabilityTerrain, EveryPointOutsideTheBuildingsHasAResult) {
  MeshOptions mo;
  mo.crs.crsOverride = enuFrameString(kOrigin);
  const EnuFrame enu(kOrigin);
  const Geodetic sw = ecefToGeodetic(enu.toEcef({-50.0, -50.0, 0.0}));
  const Geodetic ne = ecefToGeodetic(enu.toEcef({50.0, 50.0, 0.0}));
  AvailabilityGrid grid;
  grid.rows = grid.cols = 11; // 10 m apart: the 3 x 3 points within 10 m of the centre lie in the building
  grid.southDeg = sw.latDeg;
  grid.westDeg = sw.lonDeg;
  grid.northDeg = ne.latDeg;
  grid.eastDeg = ne.lonDeg;
  AvailabilityOptions opt;
  opt.systemSets = {"GE"};
  opt.start = parseIso8601("2024-06-01T00:00:00Z");
  opt.durationS = 3600.0;
  opt.stepS = 600.0;
  opt.threads = 1;
  const auto eph = loadOrbits({"nominal:GE"});
  for (const std::string type : {"", "GenericCityObject"}) {
    const CityMesh mesh = loadCityJsonText(model(type), "3dfier-like.json", mo);
    const MeshScene scene(mesh);
    const ReflectionFinder finder(scene);
    const AvailabilityResult r = computeAvailability(*eph, scene, finder, grid, opt);
    int nan = 0, inside = 0;
    for (int row = 0; row < grid.rows; ++row) {
      for (int col = 0; col < grid.cols; ++col) {
        const Eigen::Vector3d p = enu.toEnu(geodeticToEcef({grid.lat(row), grid.lon(col), 0.0}));
        const bool inBuilding = std::abs(p.x()) < 12.5 && std::abs(p.y()) < 12.5;
        const float v = r.bands[0].values[static_cast<std::size_t>(row * grid.cols + col)];
        inside += inBuilding ? 1 : 0;
        nan += std::isnan(v) ? 1 : 0;
        if (type.empty()) {
          EXPECT_EQ(std::isnan(v), inBuilding) << "row " << row << " col " << col;
        }
      }
    }
    EXPECT_EQ(inside, 9);
    EXPECT_EQ(nan, type.empty() ? inside : grid.rows * grid.cols) << type;
  }
}
