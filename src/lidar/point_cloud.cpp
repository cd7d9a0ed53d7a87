// The point-cloud formats, listed once, and openPointCloud: content first, then the extension.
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

bool startsWith(std::string_view head, std::string_view magic) { return head.substr(0, magic.size()) == magic; }

std::vector<PointCloudFormat> makeFormats() {
  return {
      {"LAS/LAZ",
       {".las", ".laz"},
       [](std::string_view h) { return startsWith(h, "LASF"); },
       [](const std::filesystem::path& p) {
         // A LAS extension without the signature: the LAS parser names what it found.
         return lidar::makeLasReader(std::make_unique<lidar::FileByteSource>(p), p);
       }},
      {"PLY",
       {".ply"},
       [](std::string_view h) { return startsWith(h, "ply"); },
       [](const std::filesystem::path& p) { return lidar::makePclReader(p, true); }},
      {"PCD",
       {".pcd"},
       [](std::string_view h) { return startsWith(h, "# .PCD") || startsWith(h, "VERSION"); },
       [](const std::filesystem::path& p) { return lidar::makePclReader(p, false); }},
      {"XYZ text",
       {".xyz", ".txt", ".csv", ".pts"},
       [](std::string_view) { return false; },
       [](const std::filesystem::path& p) { return lidar::makeXyzReader(p); }},
  };
}

} // namespace

const std::vector<PointCloudFormat>& pointCloudFormats() {
  static const std::vector<PointCloudFormat> formats = makeFormats();
  return formats;
}

std::unique_ptr<PointReader> openPointCloud(const std::filesystem::path& path) {
  std::array<char, 16> head{};
  std::size_t got = 0;
  {
    lidar::FileByteSource source(path); // names the file when it cannot be opened
    got = source.readAt(0, std::as_writable_bytes(std::span(head)));
  }
  const std::string_view first(head.data(), got);
  const auto& formats = pointCloudFormats();
  for (const auto& f : formats) {
    if (f.sniff(first)) {
      return f.open(path);
    }
  }
  const std::string ext = toLower(path.extension().string());
  for (const auto& f : formats) {
    if (std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end()) {
      return f.open(path);
    }
  }
  std::string known;
  for (const auto& f : formats) {
    known += (known.empty() ? "" : ", ") + f.name + " (" + join(f.extensions, " ") + ")";
  }
  throw InputError(path.string(), 0,
                   "unknown point-cloud format: expected one of " + known +
                       "; LAS/LAZ, PLY and PCD are also recognised by their signature whatever the name");
}

std::vector<LidarPoint> readAllPoints(PointReader& reader) {
  // Straight into the result, in reads of up to 2^20 points (large enough for a LAZ reader to
  // split between threads), and on in steps of 2^16 past the header's count (or without one).
  constexpr std::size_t kRead = 1U << 20, kMore = 1U << 16;
  const std::size_t declared = static_cast<std::size_t>(std::min<std::uint64_t>(reader.info().pointCount, 1U << 28));
  std::vector<LidarPoint> all;
  all.reserve(declared + kMore);
  std::size_t filled = 0;
  for (;;) {
    all.resize(filled < declared ? std::min(declared, filled + kRead) : filled + kMore);
    const std::size_t n = reader.read(std::span(all).subspan(filled));
    filled += n;
    if (n == 0) {
      break;
    }
  }
  all.resize(filled);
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
