#include "gnssray/geodesy/geoid.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include "core/le_bytes.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>

namespace gnssray {

GeoidGrid::GeoidGrid(const std::filesystem::path& gtxPath) : m_path(gtxPath) {
  std::ifstream in(gtxPath, std::ios::binary);
  if (!in) {
    throw InputError(gtxPath.string(), 0, "cannot open geoid grid");
  }
  unsigned char head[40];
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) {
    throw InputError(gtxPath.string(), 0, "truncated GTX header, expected 40 bytes");
  }
  m_lat0 = loadBig<double>(head);
  m_lon0 = loadBig<double>(head + 8);
  m_dlat = loadBig<double>(head + 16);
  m_dlon = loadBig<double>(head + 24);
  m_rows = loadBig<std::int32_t>(head + 32);
  m_cols = loadBig<std::int32_t>(head + 36);
  if (!(m_dlat > 0) || !(m_dlon > 0) || m_rows < 2 || m_cols < 2 || m_rows > 100000 || m_cols > 100000 ||
      !std::isfinite(m_lat0) || !std::isfinite(m_lon0)) {
    throw InputError(gtxPath.string(), 0, "implausible GTX header (spacing, rows or columns)");
  }
  const auto n = static_cast<std::size_t>(m_rows) * static_cast<std::size_t>(m_cols);
  std::vector<unsigned char> raw(n * 4);
  if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) {
    throw InputError(gtxPath.string(), 0, "truncated GTX grid, expected " + std::to_string(n) + " values");
  }
  m_values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m_values[i] = loadBig<float>(raw.data() + 4 * i);
  }
  m_global = std::abs(m_cols * m_dlon - 360.0) < 1e-9;
}

const GeoidGrid& GeoidGrid::egm96() {
  static std::once_flag once;
  static std::unique_ptr<GeoidGrid> grid;
  static std::string searched;
  std::call_once(once, [] {
    std::vector<std::filesystem::path> dirs;
    for (const char* var : {"PROJ_DATA", "PROJ_LIB"}) {
      if (const char* v = std::getenv(var)) {
        dirs.emplace_back(v);
      }
    }
    dirs.emplace_back("/usr/share/proj");
    dirs.emplace_back("/usr/local/share/proj");
    searched = join(dirs, ", ", [](const std::filesystem::path& d) { return d.string(); });
    for (const auto& d : dirs) {
      std::error_code ec;
      if (std::filesystem::exists(d / "egm96_15.gtx", ec)) {
        grid = std::make_unique<GeoidGrid>(d / "egm96_15.gtx");
        return;
      }
    }
  });
  if (!grid) {
    throw InputError("egm96_15.gtx", 0,
                     "EGM96 geoid grid not found in " + searched + "; install Debian's proj-data package");
  }
  return *grid;
}

double GeoidGrid::undulationM(double latDeg, double lonDeg) const {
  double y = (latDeg - m_lat0) / m_dlat;
  y = std::clamp(y, 0.0, static_cast<double>(m_rows - 1));
  double x = (lonDeg - m_lon0) / m_dlon;
  if (m_global) {
    x = std::fmod(x, static_cast<double>(m_cols));
    if (x < 0) {
      x += m_cols;
    }
  } else {
    x = std::clamp(x, 0.0, static_cast<double>(m_cols - 1));
  }
  const int r0 = std::min(static_cast<int>(y), m_rows - 2);
  const int c0 = static_cast<int>(x);
  const int c1 = m_global ? (c0 + 1) % m_cols : std::min(c0 + 1, m_cols - 1);
  const double fy = y - r0, fx = x - c0;
  const auto at = [&](int r, int c) {
    return static_cast<double>(
        m_values[static_cast<std::size_t>(r) * static_cast<std::size_t>(m_cols) + static_cast<std::size_t>(c)]);
  };
  const double south = at(r0, c0) * (1 - fx) + at(r0, c1) * fx;
  const double north = at(r0 + 1, c0) * (1 - fx) + at(r0 + 1, c1) * fx;
  return south * (1 - fy) + north * fy;
}

} // namespace gnssray
