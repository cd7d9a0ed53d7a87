// Text point clouds: "x y z" or "x,y,z[,class]" lines, an optional header line naming the
// columns, '#' comments and blank lines skipped. Read line by line (streaming).
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "lidar/readers.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>

namespace gnssray::lidar {

namespace {

enum Column { kX, kY, kZ, kClass, kIntensity, kReturn, kReturns, kColumnCount };

std::vector<std::string_view> fields(std::string_view line, char sep) {
  if (sep != ' ') {
    auto parts = split(line, sep);
    for (auto& p : parts) {
      p = trim(p);
    }
    return parts;
  }
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) {
      ++i;
    }
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') {
      ++i;
    }
    if (i > start) {
      out.push_back(line.substr(start, i - start));
    }
  }
  return out;
}

std::optional<Column> columnOf(std::string_view rawName) {
  // Quotes and a leading "//" (CloudCompare writes "//X,Y,Z") are not part of the name.
  std::string name;
  for (char c : rawName) {
    if (c != '"' && c != '\'' && c != ' ' && !(c == '/' && name.empty())) {
      name += c;
    }
  }
  name = toLower(name);
  if (name == "x") return kX;
  if (name == "y") return kY;
  if (name == "z") return kZ;
  if (name == "class" || name == "classification" || name == "label") return kClass;
  if (name == "intensity") return kIntensity;
  if (name == "return_number" || name == "returnnumber") return kReturn;
  if (name == "number_of_returns" || name == "numberofreturns") return kReturns;
  return std::nullopt;
}

class XyzReader final : public PointReader {
public:
  explicit XyzReader(const std::filesystem::path& path) : m_name(path.string()), m_in(path, std::ios::binary) {
    if (!m_in) {
      throw InputError(m_name, 0, std::string("cannot open: ") + std::strerror(errno));
    }
    m_info.path = path;
    m_info.format = "XYZ";
    m_columns.fill(-1);
  }

  const CloudInfo& info() const override { return m_info; }

  std::size_t read(std::span<LidarPoint> out) override {
    std::size_t n = 0;
    while (n < out.size() && std::getline(m_in, m_line)) {
      ++m_lineNo;
      std::string_view line = m_line;
      if (const auto hash = line.find('#'); hash != std::string_view::npos) {
        line = line.substr(0, hash);
      }
      line = trim(line);
      if (line.empty()) {
        continue;
      }
      if (m_sep == 0) {
        m_sep = line.find(',') != std::string_view::npos ? ',' : (line.find(';') != std::string_view::npos ? ';' : ' ');
      }
      const auto f = fields(line, m_sep);
      if (!m_started) {
        m_started = true;
        if (!f.empty() && !parseDouble(f[0])) {
          parseHeader(f);
          continue;
        }
        setDefaultColumns(f.size());
      }
      out[n++] = parsePoint(f);
      ++m_points;
    }
    if (m_in.bad()) {
      throw InputError(m_name, m_lineNo, "read error");
    }
    if (n == 0 && m_points == 0) {
      throw InputError(m_name, 0, "no points: expected lines of 'x y z' or 'x,y,z[,class]'");
    }
    return n;
  }

private:
  void parseHeader(const std::vector<std::string_view>& f) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (const auto c = columnOf(f[i]); c && m_columns[*c] < 0) {
        m_columns[*c] = static_cast<int>(i);
      }
    }
    if (m_columns[kX] < 0 || m_columns[kY] < 0 || m_columns[kZ] < 0) {
      throw InputError(m_name, m_lineNo,
                       "header line does not name the columns x, y and z (found '" + printable(m_line) +
                           "'); expected e.g. 'x,y,z,class'");
    }
    m_needed = 1 + *std::max_element(m_columns.begin(), m_columns.end());
  }

  void setDefaultColumns(std::size_t count) {
    if (count != 3 && count != 4) {
      throw InputError(m_name, m_lineNo,
                       "has " + std::to_string(count) +
                           " columns; without a header line the columns must be 'x y z' or 'x y z class' (add a header "
                           "line naming the columns, e.g. 'x,y,z,intensity,class')");
    }
    m_columns[kX] = 0;
    m_columns[kY] = 1;
    m_columns[kZ] = 2;
    if (count == 4) {
      m_columns[kClass] = 3;
    }
    m_needed = static_cast<int>(count);
  }

  double coordinate(const std::vector<std::string_view>& f, Column c, const char* what) const {
    const auto v = parseDouble(f[static_cast<std::size_t>(m_columns[c])]);
    if (!v) {
      throw InputError(m_name, m_lineNo,
                       std::string(what) + " '" + printable(f[static_cast<std::size_t>(m_columns[c])]) +
                           "' is not a number");
    }
    if (!std::isfinite(*v)) {
      throw InputError(m_name, m_lineNo, std::string(what) + " is not finite (NaN or infinite coordinates)");
    }
    return *v;
  }

  long long integer(const std::vector<std::string_view>& f, Column c, const char* what, long long max) const {
    const std::string_view text = f[static_cast<std::size_t>(m_columns[c])];
    const auto v = parseInt(text);
    if (!v || *v < 0 || *v > max) {
      throw InputError(m_name, m_lineNo,
                       std::string(what) + " '" + printable(text) + "' is not an integer from 0 to " +
                           std::to_string(max));
    }
    return *v;
  }

  LidarPoint parsePoint(const std::vector<std::string_view>& f) const {
    if (static_cast<int>(f.size()) < m_needed) {
      throw InputError(m_name, m_lineNo,
                       "has " + std::to_string(f.size()) + " columns, expected " + std::to_string(m_needed));
    }
    LidarPoint p;
    p.x = coordinate(f, kX, "x");
    p.y = coordinate(f, kY, "y");
    p.z = coordinate(f, kZ, "z");
    if (m_columns[kClass] >= 0) {
      p.classification = static_cast<std::uint8_t>(integer(f, kClass, "class", 255));
    }
    if (m_columns[kIntensity] >= 0) {
      p.intensity = static_cast<std::uint16_t>(integer(f, kIntensity, "intensity", 65535));
    }
    if (m_columns[kReturn] >= 0) {
      p.returnNumber = static_cast<std::uint8_t>(integer(f, kReturn, "return number", 15));
    }
    if (m_columns[kReturns] >= 0) {
      p.numberOfReturns = static_cast<std::uint8_t>(integer(f, kReturns, "number of returns", 15));
    }
    return p;
  }

  std::string m_name;
  std::ifstream m_in;
  CloudInfo m_info;
  std::string m_line;
  std::uint64_t m_lineNo = 0;
  std::uint64_t m_points = 0;
  char m_sep = 0;
  bool m_started = false;
  std::array<int, kColumnCount> m_columns{};
  int m_needed = 3;
};

} // namespace

std::unique_ptr<PointReader> makeXyzReader(const std::filesystem::path& path) {
  return std::make_unique<XyzReader>(path);
}

} // namespace gnssray::lidar
