// openPointCloud: picks the reader by content (LAS signature, PCD/PLY magic) and extension.
#include "gnssray/lidar/point_cloud.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "lidar/byte_source.hpp"
#include "lidar/las_format.hpp"
#include "lidar/readers.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace gnssray {

namespace {

bool startsWith(const std::array<char, 16>& head, std::size_t got, const char* magic) {
  const std::size_t n = std::strlen(magic);
  return got >= n && std::memcmp(head.data(), magic, n) == 0;
}

} // namespace

std::unique_ptr<PointReader> openPointCloud(const std::filesystem::path& path) {
  auto source = std::make_unique<lidar::FileByteSource>(path);
  std::array<char, 16> head{};
  const std::size_t got = source->readAt(0, std::as_writable_bytes(std::span(head)));
  const std::string ext = toLower(path.extension().string());
  if (startsWith(head, got, "LASF")) {
    return lidar::makeLasReader(std::move(source), path);
  }
  if (ext == ".las" || ext == ".laz") {
    // A LAS extension without the signature: let the LAS parser name what it found.
    return lidar::makeLasReader(std::move(source), path);
  }
  if (startsWith(head, got, "ply") || ext == ".ply") {
    source.reset();
    return lidar::makePclReader(path, true);
  }
  if (startsWith(head, got, "# .PCD") || startsWith(head, got, "VERSION") || ext == ".pcd") {
    source.reset();
    return lidar::makePclReader(path, false);
  }
  if (ext == ".xyz" || ext == ".txt" || ext == ".csv" || ext == ".pts") {
    source.reset();
    return lidar::makeXyzReader(path);
  }
  throw InputError(path.string(), 0,
                   "unknown point-cloud format: expected a LAS/LAZ file (signature 'LASF'), a PCD or PLY file, or text "
                   "with the extension .xyz, .txt, .csv or .pts");
}

std::vector<LidarPoint> readAllPoints(PointReader& reader) {
  std::vector<LidarPoint> all;
  if (reader.info().pointCount > 0) {
    all.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(reader.info().pointCount, 1u << 28)));
  }
  std::vector<LidarPoint> chunk(1u << 16);
  while (const std::size_t n = reader.read(chunk)) {
    all.insert(all.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return all;
}

bool lazSupported() {
#ifdef GNSSRAY_WITH_LAZ
  return true;
#else
  return false;
#endif
}

} // namespace gnssray
