#pragma once
// The one scratch directory of the tests: a fresh, empty directory with a name no other test,
// process or run shares, removed with everything in it when the object goes out of scope.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace gnssray::test {

class TempDir {
public:
  TempDir() {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    const std::string name = "gnssray-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
                             std::to_string(rd()) + std::to_string(rd());
    m_path = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(m_path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return m_path; }
  /// Writes `content` (bytes as given, NUL included) to a file in the directory.
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    const auto p = m_path / name;
    std::ofstream out(p, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    return p;
  }

private:
  std::filesystem::path m_path;
};

} // namespace gnssray::test
