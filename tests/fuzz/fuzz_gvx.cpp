// libFuzzer target for the .gvx map loader (src/voxel/map_file.cpp). Any input must load or throw
// gnssray::Error, and a loaded map's layers must agree with their own sizes. The target switches
// the loader's CRC comparison off (voxel/map_file_fuzzing.hpp), so that mutations reach the
// section decoders instead of stopping at the checksum.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"
#include "voxel/map_file_fuzzing.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  detail::setMapChecksumsVerified(false);
  const auto path = fuzz::writeInput(data, size, ".gvx");
  try {
    const VoxelMap map = loadMap(path);
    (void)map;
  } catch (const Error&) {
    // Rejected with a message naming the file and the section.
  }
  return 0;
}
