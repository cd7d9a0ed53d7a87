// libFuzzer target for the LAS header/VLR/EVLR parser, the GeoTIFF key reader and the point
// record decoder (src/lidar/las_format.cpp). Any input must end in a parsed header or an
// InputError; never a crash, a hang, or an allocation the input's size does not justify.
#include "gnssray/core/error.hpp"
#include "lidar/las_format.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  lidar::MemoryByteSource source({reinterpret_cast<const std::byte*>(data), size}, "fuzz.las");
  try {
    const lidar::LasHeader header = lidar::parseLasHeader(source);
    CloudInfo info;
    lidar::crsFromHeader(header, info);
    if (!header.compressed && header.pointCount > 0) {
      // The parser guarantees the declared records are in the input; decode some of them.
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(header.pointCount, 256));
      std::vector<std::byte> raw(n * header.recordLength);
      source.readExact(header.offsetToPointData, raw, "point records");
      lidar::LasRecordLayout layout{header.pointFormat, header.recordLength, header.scale, header.offset};
      std::vector<LidarPoint> points(n);
      lidar::decodeLasRecords(raw.data(), n, layout, points.data());
    }
  } catch (const InputError&) {
    // Rejected with a message: the expected outcome for most inputs.
  }
  return 0;
}
