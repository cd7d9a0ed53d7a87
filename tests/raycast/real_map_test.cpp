// The raycaster on a map voxelized from a real lidar survey (autzen_class.las: Oregon, buildings
// and high vegetation classified), against the brute-force slab test of every occupied voxel.
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/voxel/build_map.hpp"

#include "test_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <random>
#include <tuple>

using namespace gnssray;

TEST(RealMap, RaycasterMatchesBruteForceOnAutzen) {
  GNSSRAY_REQUIRE_SHARED("lidar/autzen_class.las");
  BuildOptions options;
  options.voxelSizeM = 0.5;
  options.threads = 2;
  const BuildResult built =
      buildMap({openLidarSource(test::sharedData() / "lidar/autzen_class.las", SourceRole::Classified, {})}, options);
  const VoxelMap& map = built.map;
  ASSERT_GT(map.layer(Layer::Building).voxelCount(), 1000U);
  ASSERT_GT(map.layer(Layer::Foliage).voxelCount(), 1000U);
  const VoxelRaycaster rc(map.frame, map.layer(Layer::Building), map.layer(Layer::Foliage));

  // Receivers beside occupied voxels (1-10 m away, so rays start among the buildings and trees),
  // directions uniform over the sky above 5 deg of the local vertical.
  std::vector<VoxelIndex> occupied;
  map.layer(Layer::Building).forEach([&](const VoxelIndex& v, std::uint16_t) { occupied.push_back(v); });
  map.layer(Layer::Foliage).forEach([&](const VoxelIndex& v, std::uint16_t) { occupied.push_back(v); });
  const EnuFrame enu(ecefToGeodetic(map.frame.centerEcef(occupied[occupied.size() / 2])));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, occupied.size() - 1);
  const double s5 = std::sin(5.0 * std::numbers::pi / 180.0);
  std::size_t crossings = 0;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d near = map.frame.centerEcef(occupied[pick(rng)]);
    const Eigen::Vector3d offset = enu.directionToEcef(
        Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.2).normalized() * (1.0 + 9.0 * u(rng)));
    const double z = s5 + (1.0 - s5) * u(rng);
    const double az = 2.0 * std::numbers::pi * u(rng);
    const Eigen::Vector3d dir(std::sqrt(1 - z * z) * std::sin(az), std::sqrt(1 - z * z) * std::cos(az), z);
    const Ray ray{near + offset, enu.directionToEcef(dir)};

    const GridRay r(map.frame, ray);
    std::vector<OccupiedCrossing> truth;
    for (std::size_t l = 0; l < map.layers.size(); ++l) {
      const MapLayer& layer = map.layers[l];
      layer.voxels.forEach([&](const VoxelIndex& v, std::uint16_t c) {
        const RayInterval iv = r.clip(v);
        if (iv.crossed()) {
          truth.push_back({v, layer.role, static_cast<std::uint8_t>(l), iv.lo, iv.hi, c});
        }
      });
    }
    std::sort(truth.begin(), truth.end(), [](const OccupiedCrossing& a, const OccupiedCrossing& b) {
      return std::tie(a.enterM, a.voxel, a.layer) < std::tie(b.enterM, b.voxel, b.layer);
    });
    std::vector<OccupiedCrossing> listed;
    rc.list(ray, listed);
    ASSERT_EQ(listed.size(), truth.size()) << "ray " << n;
    for (std::size_t c = 0; c < truth.size(); ++c) {
      ASSERT_EQ(listed[c], truth[c]) << "ray " << n << " crossing " << c;
    }
    EXPECT_TRUE(rc.cast(ray) == rc.castPlain(ray)) << "ray " << n;
    const FirstHit hit = rc.firstHit(ray);
    ASSERT_EQ(hit.hit, !truth.empty());
    if (hit.hit) {
      EXPECT_EQ(hit.voxel, truth.front().voxel);
    }
    crossings += truth.size();
  }
  EXPECT_GT(crossings, 150U); // the rays do run through the survey's buildings and trees
}
