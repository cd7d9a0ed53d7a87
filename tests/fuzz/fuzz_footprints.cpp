// libFuzzer target for footprints (src/mesh): the input stored as a KML file and extruded as
// `gnssray extrude` does (our XML and KML reading, the polygon checks, the LoD1 blocks and the
// CityJSON they are written as, read back by the CityJSON reader), with a default height and a
// ground height so that every valid polygon becomes a block. Any input must give a mesh whose
// vertex indices are in range and coordinates finite, or throw gnssray::Error.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  const auto path = fuzz::writeInput(data, size, ".kml");
  MeshOptions options;
  options.maxMemoryBytes = 256ull << 20;
  options.footprints.defaultHeightM = 10.0;
  options.footprints.groundHeightM = 0.0;
  try {
    const CityMesh mesh = loadMesh(path, options);
    for (const auto& t : mesh.triangles) {
      for (const auto v : t) {
        if (v >= mesh.vertices.size()) __builtin_trap(); // a triangle refers to a vertex that does not exist
      }
    }
    for (const auto& v : mesh.vertices) {
      if (!v.allFinite()) __builtin_trap(); // the extrusion wrote coordinates it should have refused
    }
    if (mesh.roleObjects[static_cast<std::size_t>(ObjectRole::Obstacle)] != mesh.objects.size()) {
      __builtin_trap(); // extruded buildings are obstacles
    }
  } catch (const Error&) {
    // Rejected with a message naming the file and the line or the footprint.
  }
  return 0;
}
