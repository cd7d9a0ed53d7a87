// PCD and PLY through PCL's generic PCLPointCloud2 readers. This is the only file that includes
// PCL headers (they are slow to compile). PCL reads the whole cloud into one blob; points are
// converted from the blob chunk by chunk, so the cloud is never held twice.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "lidar/readers.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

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

double valueAt(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
  case pcl::PCLPointField::INT8: return static_cast<double>(*reinterpret_cast<const std::int8_t*>(p));
  case pcl::PCLPointField::UINT8: return static_cast<double>(*p);
  case pcl::PCLPointField::INT16: {
    std::int16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  case pcl::PCLPointField::UINT16: {
    std::uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  case pcl::PCLPointField::INT32: {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  case pcl::PCLPointField::UINT32: {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  case pcl::PCLPointField::FLOAT32: {
    float v;
    std::memcpy(&v, p, 4);
    return v;
  }
  case pcl::PCLPointField::FLOAT64: {
    double v;
    std::memcpy(&v, p, 8);
    return v;
  }
  default: return std::nan("");
  }
}

// PCL 1.13's PCD reader crashes on some malformed headers (no FIELDS line, for one), so the header
// is checked here first: every line known, FIELDS/SIZE/TYPE/COUNT of one length, WIDTH x HEIGHT
// = POINTS, and a DATA line.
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
    if (!(ls >> key) || key[0] == '#') {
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
      for (const auto& v : values) {
        const auto n = number(v);
        if (n != 1 && n != 2 && n != 4 && n != 8) fail("SIZE " + v + " is not 1, 2, 4 or 8");
      }
      sizes = values.size();
    } else if (key == "TYPE") {
      for (const auto& v : values) {
        if (v != "I" && v != "U" && v != "F") fail("TYPE '" + v + "' is not I, U or F");
      }
      types = values.size();
    } else if (key == "COUNT") {
      for (const auto& v : values) {
        if (number(v) == 0) fail("COUNT 0");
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
      if (!haveWidth || !havePoints || width * height != points) {
        fail("PCD header needs WIDTH x HEIGHT = POINTS");
      }
      return;
    } else {
      fail("unexpected PCD header line '" + line + "'");
    }
  }
  fail("PCD header ends without a DATA line");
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
        pcl::PLYReader reader;
        rc = reader.read(m_name, m_cloud);
      } else {
        checkPcdHeader(path);
        pcl::PCDReader reader;
        rc = reader.read(m_name, m_cloud);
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
