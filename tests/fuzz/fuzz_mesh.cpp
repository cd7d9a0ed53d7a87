// libFuzzer target for the city-model readers (src/mesh): the input stored with extension
// GNSSRAY_FUZZ_EXT (".json" CityJSON, ".obj" Wavefront OBJ) and read by loadMesh. OBJ has no CRS,
// so it is read in a local ENU frame (as `--crs enu:LAT,LON,H`); CityJSON keeps its own
// referenceSystem (through PROJ) unless it has none, when the same frame is used. Any input must
// give a mesh whose vertex indices are in range and coordinates finite, or throw gnssray::Error;
// anything else is a finding.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  const auto path = fuzz::writeInput(data, size, GNSSRAY_FUZZ_EXT);
  MeshOptions options;
  options.maxMemoryBytes = 256ull << 20;
  for (const bool local : {false, true}) {
    if (local) {
      options.crs.crsOverride = "enu:47.37,8.54,400";
    } else if (std::string_view(GNSSRAY_FUZZ_EXT) == ".obj") {
      continue;
    }
    try {
      const CityMesh mesh = loadMesh(path, options);
      for (const auto& t : mesh.triangles) {
        for (const auto v : t) {
          if (v >= mesh.vertices.size()) {
            __builtin_trap(); // a triangle refers to a vertex that does not exist
          }
        }
      }
      for (const auto& v : mesh.vertices) {
        if (!v.allFinite()) {
          __builtin_trap(); // the reader accepted coordinates it should have refused
        }
      }
      // The roles the object types gave: each role's scene answers, its figures finite.
      const MeshScene scene(mesh);
      const Eigen::Vector3d above(0.0, 0.0, 1000.0);
      const auto foliage = scene.foliageCrossing(above, -Eigen::Vector3d::UnitZ());
      if (!(foliage.depthM >= 0.0) || foliage.depthM > 1e7) {
        __builtin_trap(); // a foliage depth no ray can have
      }
      if (const auto hit = scene.firstSurfaceHit(above, -Eigen::Vector3d::UnitZ())) {
        if (hit->facet >= mesh.facets.size()) __builtin_trap();
      }
      return 0;
    } catch (const Error&) {
      // Rejected with a message naming the file and the record; try the local frame next.
    }
  }
  return 0;
}
