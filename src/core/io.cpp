#include "gnssray/core/io.hpp"

#include "gnssray/core/error.hpp"

#include <zlib.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <random>
#include <system_error>

namespace gnssray {

namespace fs = std::filesystem;

std::string readTextFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError(path.string(), 0, "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string(), 0, std::string("cannot open: ") + std::strerror(errno));
  }
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw InputError(path.string(), 0, "read error");
  }
  const bool gz =
      raw.size() >= 2 && static_cast<unsigned char>(raw[0]) == 0x1f && static_cast<unsigned char>(raw[1]) == 0x8b;
  if (!gz) {
    return raw;
  }
  z_stream zs{};
  // 16 + MAX_WBITS: gzip wrapper; concatenated members are handled by the reset loop below.
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) {
    throw InputError(path.string(), 0, "cannot initialise gzip decoder");
  }
  std::string out;
  std::array<char, 1 << 16> buf{};
  zs.next_in = reinterpret_cast<Bytef*>(raw.data());
  zs.avail_in = static_cast<uInt>(raw.size());
  int rc = Z_OK;
  while (true) {
    zs.next_out = reinterpret_cast<Bytef*>(buf.data());
    zs.avail_out = static_cast<uInt>(buf.size());
    rc = inflate(&zs, Z_NO_FLUSH);
    if (out.size() + (buf.size() - zs.avail_out) > kMaxInflatedBytes) {
      inflateEnd(&zs);
      throw InputError(path.string(), 0,
                       "gzip data inflates to more than " + std::to_string(kMaxInflatedBytes >> 20) +
                           " MiB (the limit for a compressed text file; a corrupt or hostile file?)");
    }
    out.append(buf.data(), buf.size() - zs.avail_out);
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) {
        break;
      }
      inflateReset(&zs);
      continue;
    }
    if (rc != Z_OK) {
      break;
    }
    if (zs.avail_in == 0 && zs.avail_out != 0) {
      rc = Z_DATA_ERROR; // input ended inside a member
      break;
    }
  }
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) {
    throw InputError(path.string(), 0, "corrupt or truncated gzip data");
  }
  return out;
}

fs::path temporaryPathFor(const fs::path& path) {
  std::random_device rd;
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(rd()) + std::to_string(rd());
  return tmp;
}

bool isSpecialFile(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  return !ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}

namespace {

// Creates and removes a temporary file in `folder`; the error text when that fails, else "".
std::string tryCreateIn(const fs::path& folder, const fs::path& probeFor) {
  const fs::path probe = temporaryPathFor(folder / probeFor.filename());
  std::ofstream f(probe, std::ios::out | std::ios::trunc);
  if (!f) {
    return std::strerror(errno);
  }
  f.close();
  std::error_code ec;
  fs::remove(probe, ec);
  return "";
}

} // namespace

void requireWritableFile(const fs::path& path) {
  if (path.empty()) {
    throw Error("an output file name is empty");
  }
  if (isSpecialFile(path)) {
    return;
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw Error(path.string() + ": is a folder, expected the name of a file to write");
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) {
    throw Error(path.string() + ": cannot write the output: the folder " + folder.string() + " does not exist");
  }
  if (const std::string why = tryCreateIn(folder, path); !why.empty()) {
    throw Error(path.string() + ": cannot write the output in " + folder.string() + ": " + why);
  }
}

void requireOutputFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error(dir.string() + ": cannot create the output folder: " +
                (ec ? ec.message() : std::string("a file of that name exists")));
  }
  if (const std::string why = tryCreateIn(dir, "probe"); !why.empty()) {
    throw Error(dir.string() + ": cannot write in the output folder: " + why);
  }
}

AtomicFile::AtomicFile(fs::path path, bool binary) : m_path(std::move(path)) {
  if (!isSpecialFile(m_path)) {
    m_tmp = temporaryPathFor(m_path);
  }
  auto mode = std::ios::out | std::ios::trunc;
  if (binary) {
    mode |= std::ios::binary;
  }
  m_stream.open(m_tmp.empty() ? m_path : m_tmp, mode);
  if (!m_stream) {
    throw Error(m_path.string() + ": cannot create output file: " + std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (!m_committed) {
    m_stream.close();
    std::error_code ec;
    if (!m_tmp.empty()) {
      fs::remove(m_tmp, ec);
    }
  }
}

void AtomicFile::commit() {
  m_stream.flush();
  if (!m_stream) {
    throw Error(m_path.string() + ": write failed (disk full?)");
  }
  m_stream.close();
  if (m_stream.fail()) {
    throw Error(m_path.string() + ": write failed while closing");
  }
  if (m_tmp.empty()) { // a device or FIFO, written in place
    m_committed = true;
    return;
  }
  std::error_code ec;
  fs::rename(m_tmp, m_path, ec);
  if (ec) {
    fs::remove(m_tmp, ec);
    throw Error(m_path.string() + ": cannot rename temporary file into place: " + ec.message());
  }
  m_committed = true;
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path, true);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

} // namespace gnssray
