#pragma once
// Helpers shared by the fuzz targets (tests/fuzz/fuzz_*.cpp).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

namespace gnssray::fuzz {

/// The input as text.
inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Writes the input to a file with extension `ext` (".las", ".csv", ...) for the readers that take
/// a path, and returns its path: one file per process in /dev/shm when there is one (no disk
/// traffic at thousands of inputs a second), overwritten by each input.
inline std::filesystem::path writeInput(const std::uint8_t* data, std::size_t size, std::string_view ext) {
  static const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                               ? std::filesystem::path("/dev/shm")
                                               : std::filesystem::temp_directory_path();
  const std::filesystem::path path = dir / ("gnssray-fuzz-" + std::to_string(::getpid()) + std::string(ext));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

} // namespace gnssray::fuzz
