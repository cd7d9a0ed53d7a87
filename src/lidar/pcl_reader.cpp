// PCD and PLY through PCL's generic PCLPointCloud2 readers. This is the only file that includes
// PCL headers (they are slow to compile). PCL reads the whole cloud into one blob; points are
// converted from the blob chunk by chunk, so the cloud is never held twice.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "lidar/readers.hpp"

#include "core/le_bytes.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

namespace gnssray::lidar {

namespace {

struct Field {
  std::size_t offset = 0;
  std::uint8_t type = 0;
};

std::optional<Field> findField(const pcl::PCLPointCloud2& cloud, std::initializer_list<const char*> names) {
  for (const char* want : names) {
    for (const auto& f : cloud.fields) {
      if (toLower(f.name) == want) {
        return Field{f.offset, f.datatype};
      }
    }
  }
  return std::nullopt;
}

// PCD binary data is in the writer's byte order, little-endian on every platform PCL ships for.
double valueAt(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
  case pcl::PCLPointField::INT8: return static_cast<double>(*reinterpret_cast<const std::int8_t*>(p));
  case pcl::PCLPointField::UINT8: return static_cast<double>(*p);
  case pcl::PCLPointField::INT16: return loadLittle<std::int16_t>(p);
  case pcl::PCLPointField::UINT16: return loadLittle<std::uint16_t>(p);
  case pcl::PCLPointField::INT32: return loadLittle<std::int32_t>(p);
  case pcl::PCLPointField::UINT32: return loadLittle<std::uint32_t>(p);
  case pcl::PCLPointField::FLOAT32: return loadLittle<float>(p);
  case pcl::PCLPointField::FLOAT64: return loadLittle<double>(p);
  default: return std::nan("");
  }
}

// What the data after a header can hold at most, so that a header's point count is refused
// before PCL allocates for it: binary data holds its records, ASCII needs at least two bytes per
// value ("0 ", the last one alone), and LZF (binary_compressed) data is taken to expand at most
// kMaxLzfRatio times (LZF's own limit is about 100: a back reference of 264 bytes costs 2-3).
constexpr std::uint64_t kMaxLzfRatio = 256;
void checkPointRoom(const std::string& file, const std::string& field, std::uint64_t points,
                    std::uint64_t bytesPerPoint, std::uint64_t dataBytes, const std::string& encoding) {
  const std::uint64_t perPoint = std::max<std::uint64_t>(1, bytesPerPoint);
  // ASCII: the last value needs no separator after it.
  const std::uint64_t room = encoding == "binary_compressed" ? dataBytes * kMaxLzfRatio / perPoint
                             : encoding == "ascii"           ? (dataBytes + 1) / perPoint
                                                             : dataBytes / perPoint;
  if (points > room) {
    throw InputError(file, 0,
                     "the header's " + field + " (" + std::to_string(points) + ") is more than the " +
                         std::to_string(dataBytes) + " bytes of " + encoding +
                         " data after the header can hold (at most " + std::to_string(room) + " points of " +
                         std::to_string(perPoint) + " bytes)");
  }
}

// PCL 1.13's PCD reader crashes on some malformed headers (no FIELDS line, for one), so the header
// is checked here first: every line known, FIELDS/SIZE/TYPE/COUNT of one length, WIDTH x HEIGHT
// = POINTS, a DATA line, and POINTS within what the data can hold.
void checkPcdHeader(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(file, 0, "cannot open");
  }
  std::string line;
  std::uint64_t lineNo = 0;
  std::size_t fields = 0;
  std::optional<std::size_t> sizes, types, counts;
  std::vector<std::uint64_t> sizeValues, countValues;
  std::uint64_t width = 0, height = 1, points = 0;
  bool haveWidth = false, havePoints = false;
  auto fail = [&](const std::string& what) { throw InputError(file, lineNo, what); };
  while (std::getline(in, line)) {
    ++lineNo;
    if (lineNo > 64) {
      fail("no DATA line in the first 64 lines: not a PCD header");
    }
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) {
      // PCL 1.13 crashes on a blank header line (found by fuzz_cloud_pcd).
      fail("blank line in the PCD header");
    }
    if (key[0] == '#') {
      continue;
    }
    std::vector<std::string> values;
    for (std::string v; ls >> v;) {
      values.push_back(v);
    }
    auto number = [&](const std::string& v) {
      const auto n = parseInt(v);
      if (!n || *n < 0) {
        fail(key + " value '" + v + "' is not a non-negative integer");
      }
      return static_cast<std::uint64_t>(*n);
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    }
    if (key == "FIELDS") {
      fields = values.size();
    } else if (key == "SIZE") {
      sizeValues.clear();
      for (const auto& v : values) {
        const auto n = number(v);
        if (n != 1 && n != 2 && n != 4 && n != 8) fail("SIZE " + v + " is not 1, 2, 4 or 8");
        sizeValues.push_back(n);
      }
      sizes = values.size();
    } else if (key == "TYPE") {
      for (const auto& v : values) {
        if (v != "I" && v != "U" && v != "F") fail("TYPE '" + v + "' is not I, U or F");
      }
      types = values.size();
    } else if (key == "COUNT") {
      countValues.clear();
      for (const auto& v : values) {
        const auto n = number(v);
        if (n == 0 || n > 65536) fail("COUNT " + v + " is not 1 to 65536");
        countValues.push_back(n);
      }
      counts = values.size();
    } else if (key == "WIDTH" && values.size() == 1) {
      width = number(values[0]);
      haveWidth = true;
    } else if (key == "HEIGHT" && values.size() == 1) {
      height = number(values[0]);
    } else if (key == "POINTS" && values.size() == 1) {
      points = number(values[0]);
      havePoints = true;
    } else if (key == "DATA" && values.size() == 1) {
      if (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed") {
        fail("DATA '" + values[0] + "' is not ascii, binary or binary_compressed");
      }
      if (fields == 0 || sizes != fields || types != fields || (counts && *counts != fields)) {
        fail("PCD header needs FIELDS, SIZE, TYPE (and COUNT) lines with one entry per field");
      }
      if (!haveWidth || !havePoints || (height != 0 && width > points / height) || width * height != points) {
        fail("PCD header needs WIDTH x HEIGHT = POINTS");
      }
      std::uint64_t pointBytes = 0;
      for (std::size_t f = 0; f < fields; ++f) {
        const std::uint64_t count = counts ? countValues[f] : 1;
        pointBytes += values[0] == "ascii" ? 2 * count : sizeValues[f] * count;
      }
      const std::uint64_t fileSize = std::filesystem::file_size(path);
      // A DATA line without a line feed ends the file: tellg() fails at the end of the stream.
      const std::uint64_t dataStart = in.eof() ? fileSize : static_cast<std::uint64_t>(in.tellg());
      checkPointRoom(file, "POINTS", points, pointBytes, fileSize - std::min(fileSize, dataStart), values[0]);
      // PCL 1.13 goes on reading header keywords after the DATA line (it compares line prefixes),
      // and an empty FIELDS line there followed by HEIGHT makes it allocate without bound, in
      // ASCII and binary data alike (found by fuzz_cloud_pcd). ASCII data lines hold numbers, so
      // a line starting with a keyword is refused; binary data starting with one is refused too
      // (PCL would take it for a header line).
      // COLUMNS is PCD 0.6's name of FIELDS, which PCL still reads as such.
      constexpr std::array<std::string_view, 11> kKeywords = {
          "VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
      const auto keywordAt = [&](std::string_view text) -> std::string_view {
        for (const auto k : kKeywords) {
          if (text.substr(0, k.size()) == k) {
            return k;
          }
        }
        return {};
      };
      if (values[0] == "ascii") {
        while (std::getline(in, line)) {
          ++lineNo;
          const auto start = line.find_first_not_of(" \t");
          if (const auto k =
                  keywordAt(start == std::string::npos ? std::string_view{} : std::string_view(line).substr(start));
              !k.empty()) {
            fail("header keyword " + std::string(k) + " after the DATA line; ASCII PCD data lines hold numbers");
          }
        }
      } else if (std::getline(in, line); in || !line.empty()) {
        ++lineNo;
        if (const auto k = keywordAt(line); !k.empty()) {
          fail("binary data after the DATA line begins with the header keyword " + std::string(k) +
               " (PCL would read it as a header line)");
        }
      }
      return;
    } else {
      fail("unexpected PCD header line '" + printable(line) + "'");
    }
  }
  fail("PCD header ends without a DATA line");
}

// PCL's PLY reader sizes the cloud from the header's element counts before reading any data, so
// each count is checked here against the bytes after end_header: a binary element needs its
// fixed properties (a list at least its count), an ASCII one two bytes per property.
void checkPlyHeader(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(file, 0, "cannot open");
  }
  const auto typeBytes = [](const std::string& t) -> std::uint64_t {
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 1; // char, uchar, int8, uint8 (and names PCL will refuse)
  };
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::uint64_t binaryBytes = 0;
    std::uint64_t properties = 0;
  };
  std::vector<Element> elements;
  std::string format = "ascii", line;
  std::uint64_t lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (lineNo > 1000) {
      throw InputError(file, lineNo, "no end_header in the first 1000 lines: not a PLY header");
    }
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      const auto n = parseInt(count);
      if (!n || *n < 0) {
        throw InputError(file, lineNo,
                         "element '" + printable(e.name) + "': count '" + printable(count) +
                             "' is not a non-negative integer");
      }
      e.count = static_cast<std::uint64_t>(*n);
      elements.push_back(e);
    } else if (key == "property" && !elements.empty()) {
      std::string type;
      ls >> type;
      if (type == "list") {
        // PCL 1.13 asserts (aborts the process) on a list among a vertex's properties (found by
        // fuzz_cloud_ply); a point holds scalars, so such a file is refused here.
        if (elements.back().name == "vertex") {
          throw InputError(file, lineNo,
                           "a list property in element 'vertex'; expected scalar properties per point (x, y, z, ...)");
        }
        ls >> type; // the count's type: the list's least size is its count
      }
      elements.back().binaryBytes += typeBytes(type);
      ++elements.back().properties;
    } else if (key == "property") {
      throw InputError(file, lineNo, "property before any element line");
    } else if (key != "ply" && key != "format" && key != "comment" && key != "obj_info" && key != "end_header" &&
               !key.empty()) {
      throw InputError(file, lineNo,
                       "unexpected PLY header line '" + printable(line) +
                           "' (expected ply, format, comment, obj_info, element, property or end_header)");
    }
    if (key == "end_header") {
      const std::uint64_t fileSize = std::filesystem::file_size(path);
      const std::uint64_t dataStart = in.eof() ? fileSize : static_cast<std::uint64_t>(in.tellg());
      const std::uint64_t dataBytes = fileSize - std::min(fileSize, dataStart);
      for (const auto& e : elements) {
        const std::uint64_t perItem = format == "ascii" ? 2 * e.properties : e.binaryBytes;
        checkPointRoom(file, "element '" + printable(e.name) + "' count", e.count, perItem, dataBytes, format);
      }
      return;
    }
  }
  // No end_header: PCL refuses the file with its own error.
}

// PCL prints its parse errors to the console; the library never prints, so it is silenced for
// the duration of the call (PCL's verbosity is process-wide).
class QuietPcl {
public:
  QuietPcl() : m_saved(pcl::console::getVerbosityLevel()) { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
  ~QuietPcl() { pcl::console::setVerbosityLevel(m_saved); }

private:
  pcl::console::VERBOSITY_LEVEL m_saved;
};

class PclReader final : public PointReader {
public:
  PclReader(const std::filesystem::path& path, bool ply) : m_name(path.string()) {
    m_info.path = path;
    m_info.format = ply ? "PLY" : "PCD";
    int rc = 0;
    {
      QuietPcl quiet;
      if (ply) {
        checkPlyHeader(path);
      } else {
        checkPcdHeader(path);
      }
      // PCL's readers throw standard exceptions on some malformed files (std::out_of_range from
      // a COUNT line in PCL 1.13's PCD header parser, found by fuzz_cloud_pcd): they are the
      // file's fault, so they become InputError like every other reader's.
      try {
        if (ply) {
          pcl::PLYReader reader;
          rc = reader.read(m_name, m_cloud);
        } else {
          pcl::PCDReader reader;
          rc = reader.read(m_name, m_cloud);
        }
      } catch (const std::exception& e) {
        throw InputError(m_name, 0,
                         "cannot read as " + m_info.format + " (PCL's reader failed: " + printable(e.what()) + ")");
      }
    }
    if (rc < 0) {
      throw InputError(m_name, 0,
                       std::string("cannot read as ") + m_info.format +
                           " (PCL's reader failed: corrupt, truncated or not a " + m_info.format + " file)");
    }
    m_x = findField(m_cloud, {"x"});
    m_y = findField(m_cloud, {"y"});
    m_z = findField(m_cloud, {"z"});
    if (!m_x || !m_y || !m_z) {
      throw InputError(m_name, 0, m_info.format + " file has no x, y and z fields");
    }
    m_class = findField(m_cloud, {"classification", "class", "scalar_classification", "label"});
    m_intensity = findField(m_cloud, {"intensity", "scalar_intensity"});
    m_return = findField(m_cloud, {"return_number", "returnnumber", "scalar_return_number"});
    m_returns = findField(m_cloud, {"number_of_returns", "numberofreturns", "scalar_number_of_returns"});
    m_count = static_cast<std::uint64_t>(m_cloud.width) * m_cloud.height;
    if (m_cloud.point_step == 0 || m_cloud.data.size() < m_count * m_cloud.point_step) {
      throw InputError(m_name, 0, m_info.format + " data is shorter than its header declares (truncated file?)");
    }
    if (m_count == 0) {
      throw InputError(m_name, 0, m_info.format + " file holds no points: the cloud is empty");
    }
    m_info.pointCount = m_count;
  }

  const CloudInfo& info() const override { return m_info; }

  std::size_t read(std::span<LidarPoint> out) override {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), m_count - m_next));
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* rec = m_cloud.data.data() + (m_next + i) * m_cloud.point_step;
      LidarPoint& p = out[i];
      p.x = valueAt(rec + m_x->offset, m_x->type);
      p.y = valueAt(rec + m_y->offset, m_y->type);
      p.z = valueAt(rec + m_z->offset, m_z->type);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw InputError(m_name, 0,
                         "point " + std::to_string(m_next + i + 1) +
                             " has a NaN or infinite coordinate (expected finite x, y, z; remove invalid points "
                             "of organised clouds first)");
      }
      p.classification = small<std::uint8_t>(rec, m_class);
      p.intensity = small<std::uint16_t>(rec, m_intensity);
      p.returnNumber = small<std::uint8_t>(rec, m_return);
      p.numberOfReturns = small<std::uint8_t>(rec, m_returns);
    }
    m_next += n;
    return n;
  }

private:
  template <typename T>
  static T small(const std::uint8_t* rec, const std::optional<Field>& f) {
    if (!f) {
      return 0;
    }
    const double v = valueAt(rec + f->offset, f->type);
    if (!(v >= 0.0)) {
      return 0;
    }
    return static_cast<T>(std::min<double>(std::round(v), static_cast<double>(std::numeric_limits<T>::max())));
  }

  std::string m_name;
  CloudInfo m_info;
  pcl::PCLPointCloud2 m_cloud;
  std::optional<Field> m_x, m_y, m_z, m_class, m_intensity, m_return, m_returns;
  std::uint64_t m_count = 0;
  std::uint64_t m_next = 0;
};

} // namespace

std::unique_ptr<PointReader> makePclReader(const std::filesystem::path& path, bool ply) {
  return std::make_unique<PclReader>(path, ply);
}

} // namespace gnssray::lidar
