// libFuzzer target for the --class-map text (ClassMap::parse). Any text must parse or throw
// gnssray::Error; a parsed table must read back from its canonical text to the same table.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/class_map.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  ClassMap map;
  try {
    map = ClassMap::parse(fuzz::text(data, size));
  } catch (const Error&) {
    return 0; // rejected with a message naming the group
  }
  // Outside the try: toString() is documented to read back to the same table, so an exception
  // here is a finding too.
  if (!(ClassMap::parse(map.toString()) == map)) {
    __builtin_trap();
  }
  return 0;
}
