#pragma once
// File helpers shared by every reader and writer: whole-file reads that understand gzip, and
// atomic writes (a temporary file renamed into place, so no output is ever half-written).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <string_view>

namespace gnssray {

/// Largest text readTextFile() inflates from a gzip file (bytes): a week of 30 s SP3 orbits is
/// about 0.2 GiB; more is refused rather than letting a small file fill the memory.
inline constexpr std::size_t kMaxInflatedBytes = std::size_t{1} << 30;

/// Reads a whole file into memory, inflating it when it is gzip-compressed (detected by its
/// magic bytes, not its name). Throws InputError naming the file when it cannot be opened, is
/// a directory, is a corrupt gzip stream or inflates to more than kMaxInflatedBytes.
std::string readTextFile(const std::filesystem::path& path);

/// Inflates a Unix compress (.Z, LZW) stream. Throws InputError naming `source` when corrupt.
std::string uncompressLzw(std::string_view data, const std::string& source);

/// readTextFile(), then a Unix compress (.Z) stream uncompressed too (both told by their magic
/// bytes, not the name): the readers of RINEX files, which come as .gz and .Z, use it.
std::string readDecompressedFile(const std::filesystem::path& path);

/// Writes a file atomically: the content goes to a temporary file in the same folder, which is
/// renamed over `path` only when commit() is called after everything was written and flushed.
/// Destroyed without commit(), it removes the temporary file and leaves `path` untouched.
/// An existing `path` that is not a regular file or a folder (a device such as /dev/null or
/// /dev/stdout, a FIFO) is written directly: renaming over it would replace the device itself
/// with a regular file.
class AtomicFile {
public:
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ofstream& stream() { return m_stream; }
  /// Flushes, checks for write errors (disk full) and renames into place. Throws Error.
  void commit();

  const std::filesystem::path& path() const { return m_path; }

private:
  std::filesystem::path m_path;
  std::filesystem::path m_tmp; // empty when writing directly to a device or FIFO
  std::ofstream m_stream;
  bool m_committed = false;
};

/// A name for a temporary file beside `path` that no other writer of the same path uses at the
/// same time: `path` + ".tmp-" + a random tag (AtomicFile and the GeoTIFF writer use it, so
/// two runs writing into one folder never share a temporary file).
std::filesystem::path temporaryPathFor(const std::filesystem::path& path);

/// Whether `path` exists and is something other than a regular file or a folder (a device, a
/// FIFO, a socket), following symbolic links: outputs to such paths are written in place.
bool isSpecialFile(const std::filesystem::path& path);

/// Throws Error naming `path` and the reason unless an output file can be written there: its
/// folder exists and accepts a new file (tried with a temporary file, removed at once), and
/// `path` is not itself a folder. A device or FIFO passes (it is written in place). Commands call
/// it before a long computation, so that a wrong -o fails in a moment rather than at the end.
void requireWritableFile(const std::filesystem::path& path);

/// Creates the folder `dir` with its parents when missing, then checks as requireWritableFile
/// does that a new file can be written in it. Throws Error naming the folder.
void requireOutputFolder(const std::filesystem::path& dir);

/// Writes `content` to `path` atomically.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Progress of long work: called with the amount done and the total (same unit, e.g. points
/// or estimates). The library calls it from one thread at a time; it may be empty.
using ProgressFn = std::function<void(std::uint64_t done, std::uint64_t total)>;

} // namespace gnssray
