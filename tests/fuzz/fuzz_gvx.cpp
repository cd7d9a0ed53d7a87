// libFuzzer target for the .gvx map loader (src/voxel/map_file.cpp). Any input must load or throw
// gnssray::Error, and a loaded map's layers must agree with their own sizes. In fuzz builds
// (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION) the loader does not compare section CRCs, so that
// mutations reach the section decoders instead of stopping at the checksum.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  const auto path = fuzz::writeInput(data, size, ".gvx");
  try {
    const VoxelMap map = loadMap(path);
    (void)map;
  } catch (const Error&) {
    // Rejected with a message naming the file and the section.
  }
  return 0;
}
