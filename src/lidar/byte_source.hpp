#pragma once
// Positional byte access to a point-cloud file, so the LAS/LAZ readers (and the fuzz target,
// which parses memory) share one parser. Private to the lidar module.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace gnssray::lidar {

class ByteSource {
public:
  virtual ~ByteSource() = default;
  /// Total size in bytes.
  virtual std::uint64_t size() const = 0;
  /// Copies up to out.size() bytes starting at `offset`; returns how many were copied (fewer only
  /// at the end of the data). Throws InputError on an I/O error.
  virtual std::size_t readAt(std::uint64_t offset, std::span<std::byte> out) = 0;
  /// Name used in error messages (the file path).
  virtual const std::string& name() const = 0;
  /// A second, independent source over the same bytes (its own position), for another thread.
  virtual std::unique_ptr<ByteSource> reopen() const = 0;

  /// Reads exactly out.size() bytes at `offset`; InputError naming `what` when the data ends first.
  void readExact(std::uint64_t offset, std::span<std::byte> out, const std::string& what);
};

/// A file on disk, read with seek + read (no mapping, no whole-file buffer).
class FileByteSource final : public ByteSource {
public:
  explicit FileByteSource(const std::filesystem::path& path);
  std::uint64_t size() const override { return m_size; }
  std::size_t readAt(std::uint64_t offset, std::span<std::byte> out) override;
  const std::string& name() const override { return m_name; }
  std::unique_ptr<ByteSource> reopen() const override { return std::make_unique<FileByteSource>(m_path); }

private:
  std::filesystem::path m_path;
  std::string m_name;
  std::ifstream m_in;
  std::uint64_t m_size = 0;
};

/// Bytes in memory (fuzzing and tests); does not own them.
class MemoryByteSource final : public ByteSource {
public:
  MemoryByteSource(std::span<const std::byte> data, std::string name) : m_data(data), m_name(std::move(name)) {}
  std::uint64_t size() const override { return m_data.size(); }
  std::size_t readAt(std::uint64_t offset, std::span<std::byte> out) override;
  const std::string& name() const override { return m_name; }
  std::unique_ptr<ByteSource> reopen() const override { return std::make_unique<MemoryByteSource>(m_data, m_name); }

private:
  std::span<const std::byte> m_data;
  std::string m_name;
};

} // namespace gnssray::lidar
