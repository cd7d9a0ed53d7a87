#include "gnssray/voxel/terrain.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include <tbb/parallel_for.h>

namespace gnssray {

namespace {

constexpr double kFixedPerM = 1e4; // heights summed in 0.1 mm units

std::uint64_t cellKey(std::int32_t ce, std::int32_t cn) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cn)) << 32) | static_cast<std::uint32_t>(ce);
}
std::int32_t keyEast(std::uint64_t key) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(key)); }
std::int32_t keyNorth(std::uint64_t key) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32)); }

// Estimates of one unknown cell from its line: two-sided linear interpolation (weight the
// inverse of the span) and one-sided inverse-distance values.
// Single precision: heights are stored as float anyway, and this halves the transient memory.
struct Estimate {
  float twoWv = 0.0F, twoW = 0.0F, oneWv = 0.0F, oneW = 0.0F;
};

void addLine(Estimate& e, double valuePrev, double valueNext, std::int64_t dPrev, std::int64_t dNext, bool hasPrev,
             bool hasNext) {
  if (hasPrev && hasNext) {
    const double span = static_cast<double>(dPrev + dNext);
    const double v = (valuePrev * static_cast<double>(dNext) + valueNext * static_cast<double>(dPrev)) / span;
    e.twoWv += static_cast<float>(v / span);
    e.twoW += static_cast<float>(1.0 / span);
  } else if (hasPrev) {
    e.oneWv += static_cast<float>(valuePrev / static_cast<double>(dPrev));
    e.oneW += static_cast<float>(1.0 / static_cast<double>(dPrev));
  } else if (hasNext) {
    e.oneWv += static_cast<float>(valueNext / static_cast<double>(dNext));
    e.oneW += static_cast<float>(1.0 / static_cast<double>(dNext));
  }
}

double finish(const Estimate& e) {
  if (e.twoW > 0.0F) {
    return static_cast<double>(e.twoWv) / e.twoW;
  }
  return e.oneW > 0.0F ? static_cast<double>(e.oneWv) / e.oneW : 0.0;
}

// Nearest entries of a sorted list strictly before and after x (x itself not in the list).
struct Around {
  bool hasPrev = false, hasNext = false;
  std::uint32_t prev = 0, next = 0;
};
Around around(std::span<const std::uint32_t> sorted, std::uint32_t x) {
  Around a;
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), x);
  if (it != sorted.begin()) {
    a.hasPrev = true;
    a.prev = *(it - 1);
  }
  const auto after = (it != sorted.end() && *it == x) ? it + 1 : it;
  if (after != sorted.end()) {
    a.hasNext = true;
    a.next = *after;
  }
  return a;
}

// Position of x in a sorted list, or nullopt.
std::optional<std::size_t> indexOf(std::span<const std::uint32_t> sorted, std::uint32_t x) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), x);
  if (it == sorted.end() || *it != x) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(it - sorted.begin());
}

} // namespace

TerrainModel::TerrainModel(const Geodetic& origin, double cellSizeM, std::int32_t firstCellEast,
                           std::int32_t firstCellNorth, std::uint32_t columns, std::uint32_t rows,
                           std::vector<TerrainCell> measured)
    : m_frame(origin), m_cellSizeM(cellSizeM), m_firstCellEast(firstCellEast), m_firstCellNorth(firstCellNorth),
      m_columns(columns), m_rows(rows) {
  if (!(cellSizeM > 0.0) || !std::isfinite(cellSizeM)) {
    throw Error("terrain: cell size " + std::to_string(cellSizeM) + " m is not a positive number");
  }
  const auto rowMajor = [](const TerrainCell& a, const TerrainCell& b) {
    return a.row != b.row ? a.row < b.row : a.column < b.column;
  };
  std::sort(measured.begin(), measured.end(), rowMajor);
  m_cellColumns.reserve(measured.size());
  m_values.reserve(measured.size());
  for (std::size_t n = 0; n < measured.size(); ++n) {
    const auto& c = measured[n];
    if (c.column >= columns || c.row >= rows) {
      throw Error("terrain: cell (" + std::to_string(c.column) + ", " + std::to_string(c.row) + ") lies outside the " +
                  std::to_string(columns) + " x " + std::to_string(rows) + " extent");
    }
    if (n > 0 && !rowMajor(measured[n - 1], c)) {
      throw Error("terrain: cell (" + std::to_string(c.column) + ", " + std::to_string(c.row) + ") is given twice");
    }
    if (!std::isfinite(c.heightM)) {
      throw Error("terrain: height of cell (" + std::to_string(c.column) + ", " + std::to_string(c.row) +
                  ") is not finite");
    }
    if (m_rowIds.empty() || m_rowIds.back() != c.row) {
      m_rowIds.push_back(c.row);
      m_rowStart.push_back(static_cast<std::uint32_t>(n));
    }
    m_cellColumns.push_back(c.column);
    m_values.push_back(c.heightM);
  }
  m_rowStart.push_back(static_cast<std::uint32_t>(measured.size()));
  std::sort(measured.begin(), measured.end(), [](const TerrainCell& a, const TerrainCell& b) {
    return a.column != b.column ? a.column < b.column : a.row < b.row;
  });
  m_cellRows.reserve(measured.size());
  for (std::size_t n = 0; n < measured.size(); ++n) {
    if (m_columnIds.empty() || m_columnIds.back() != measured[n].column) {
      m_columnIds.push_back(measured[n].column);
      m_columnStart.push_back(static_cast<std::uint32_t>(n));
    }
    m_cellRows.push_back(measured[n].row);
  }
  m_columnStart.push_back(static_cast<std::uint32_t>(measured.size()));
}

namespace {
std::vector<TerrainCell> cellsOfGrid(std::uint32_t columns, std::uint32_t rows, const std::vector<float>& heightsM,
                                     const std::vector<std::uint8_t>& measured) {
  const auto cells = static_cast<std::uint64_t>(columns) * rows;
  if (heightsM.size() != cells || measured.size() != cells) {
    throw Error("terrain: " + std::to_string(columns) + " x " + std::to_string(rows) + " grid with " +
                std::to_string(heightsM.size()) + " heights and " + std::to_string(measured.size()) + " flags");
  }
  std::vector<TerrainCell> out;
  for (std::size_t n = 0; n < measured.size(); ++n) {
    if (measured[n] > 1) {
      throw Error("terrain: flag of cell " + std::to_string(n) + " is " + std::to_string(measured[n]) +
                  ", expected 0 or 1");
    }
    if (measured[n]) {
      out.push_back({static_cast<std::uint32_t>(n % columns), static_cast<std::uint32_t>(n / columns), heightsM[n]});
    }
  }
  return out;
}
} // namespace

TerrainModel::TerrainModel(const Geodetic& origin, double cellSizeM, std::int32_t firstCellEast,
                           std::int32_t firstCellNorth, std::uint32_t columns, std::uint32_t rows,
                           const std::vector<float>& heightsM, const std::vector<std::uint8_t>& measured)
    : TerrainModel(origin, cellSizeM, firstCellEast, firstCellNorth, columns, rows,
                   cellsOfGrid(columns, rows, heightsM, measured)) {}

std::optional<std::size_t> TerrainModel::find(std::uint32_t column, std::uint32_t row) const {
  const auto r = indexOf(m_rowIds, row);
  if (!r) {
    return std::nullopt;
  }
  const std::span<const std::uint32_t> cols(m_cellColumns.data() + m_rowStart[*r], m_rowStart[*r + 1] - m_rowStart[*r]);
  const auto c = indexOf(cols, column);
  return c ? std::optional<std::size_t>(m_rowStart[*r] + *c) : std::nullopt;
}

// The first pass of the fill at an unmeasured cell: the nearest measured cells of its row
// (when the row holds any) and of its column (likewise), row first.
double TerrainModel::firstPass(std::uint32_t column, std::uint32_t row, bool rowMeasured, bool columnMeasured) const {
  Estimate e;
  if (rowMeasured) {
    const std::size_t r = *indexOf(m_rowIds, row);
    const std::span<const std::uint32_t> cols(m_cellColumns.data() + m_rowStart[r], m_rowStart[r + 1] - m_rowStart[r]);
    const Around a = around(cols, column);
    addLine(e, a.hasPrev ? m_values[*find(a.prev, row)] : 0.0, a.hasNext ? m_values[*find(a.next, row)] : 0.0,
            std::int64_t{column} - a.prev, std::int64_t{a.next} - column, a.hasPrev, a.hasNext);
  }
  if (columnMeasured) {
    const std::size_t c = *indexOf(m_columnIds, column);
    const std::span<const std::uint32_t> rows(m_cellRows.data() + m_columnStart[c],
                                              m_columnStart[c + 1] - m_columnStart[c]);
    const Around a = around(rows, row);
    addLine(e, a.hasPrev ? m_values[*find(column, a.prev)] : 0.0, a.hasNext ? m_values[*find(column, a.next)] : 0.0,
            std::int64_t{row} - a.prev, std::int64_t{a.next} - row, a.hasPrev, a.hasNext);
  }
  return finish(e);
}

// A cell's value in double precision. Cells whose row or column holds a measured cell are
// filled by the first pass; the others by a second pass along their row (whose nearest cells
// with a measured column were filled by the first pass) and their column (likewise).
double TerrainModel::value(std::uint32_t column, std::uint32_t row) const {
  if (const auto n = find(column, row)) {
    return m_values[*n];
  }
  const bool rowMeasured = indexOf(m_rowIds, row).has_value();
  const bool columnMeasured = indexOf(m_columnIds, column).has_value();
  if (rowMeasured || columnMeasured) {
    return firstPass(column, row, rowMeasured, columnMeasured);
  }
  Estimate e;
  const Around c = around(m_columnIds, column);
  addLine(e, c.hasPrev ? firstPass(c.prev, row, false, true) : 0.0,
          c.hasNext ? firstPass(c.next, row, false, true) : 0.0, std::int64_t{column} - c.prev,
          std::int64_t{c.next} - column, c.hasPrev, c.hasNext);
  const Around r = around(m_rowIds, row);
  addLine(e, r.hasPrev ? firstPass(column, r.prev, true, false) : 0.0,
          r.hasNext ? firstPass(column, r.next, true, false) : 0.0, std::int64_t{row} - r.prev,
          std::int64_t{r.next} - row, r.hasPrev, r.hasNext);
  return finish(e);
}

float TerrainModel::cellHeight(std::uint32_t column, std::uint32_t row) const {
  return static_cast<float>(value(column, row));
}

bool TerrainModel::cellMeasured(std::uint32_t column, std::uint32_t row) const { return find(column, row).has_value(); }

std::vector<TerrainCell> TerrainModel::measuredCells() const {
  std::vector<TerrainCell> out;
  out.reserve(m_values.size());
  for (std::size_t r = 0; r < m_rowIds.size(); ++r) {
    for (std::uint32_t n = m_rowStart[r]; n < m_rowStart[r + 1]; ++n) {
      out.push_back({m_cellColumns[n], m_rowIds[r], m_values[n]});
    }
  }
  return out;
}

std::array<float, 2> TerrainModel::heightRange() const {
  if (empty()) {
    return {0.0F, 0.0F};
  }
  const auto [mn, mx] = std::minmax_element(m_values.begin(), m_values.end());
  return {static_cast<float>(*mn), static_cast<float>(*mx)};
}

std::size_t TerrainModel::memoryBytes() const {
  const std::size_t u32 = m_rowIds.size() + m_rowStart.size() + m_cellColumns.size() + m_columnIds.size() +
                          m_columnStart.size() + m_cellRows.size();
  return u32 * sizeof(std::uint32_t) + m_values.size() * sizeof(double);
}

Eigen::Vector2d TerrainModel::footEnu(double latDeg, double lonDeg) const {
  const Eigen::Vector3d enu = m_frame.toEnu(geodeticToEcef({latDeg, lonDeg, m_frame.originGeodetic().heightM}));
  return enu.head<2>();
}

std::optional<TerrainSample> TerrainModel::heightAt(double latDeg, double lonDeg) const {
  if (empty() || !std::isfinite(latDeg) || !std::isfinite(lonDeg)) {
    return std::nullopt;
  }
  const Eigen::Vector2d en = footEnu(latDeg, lonDeg);
  return heightAtEnu(en.x(), en.y());
}

// The bilinear height (m, relative as cellHeight) at foot-point ENU coordinates, with the cell
// holding them; nullopt outside. `at(column, row)` gives a cell's height: cellHeight, or a table
// of it (heightsAtEnuGrid), so that both give the same numbers.
template <typename At>
std::optional<TerrainModel::Interpolated> TerrainModel::interpolate(double eastM, double northM, At at) const {
  if (empty() || !std::isfinite(eastM) || !std::isfinite(northM)) {
    return std::nullopt;
  }
  // Continuous cell coordinates relative to the first cell's lower-left corner.
  const double gx = eastM / m_cellSizeM - m_firstCellEast;
  const double gy = northM / m_cellSizeM - m_firstCellNorth;
  if (!(gx >= 0.0 && gx < m_columns && gy >= 0.0 && gy < m_rows)) {
    return std::nullopt;
  }
  Interpolated out;
  out.column = std::min<std::uint32_t>(static_cast<std::uint32_t>(gx), m_columns - 1);
  out.row = std::min<std::uint32_t>(static_cast<std::uint32_t>(gy), m_rows - 1);
  // Bilinear between cell centres, clamped to the outermost centres (constant in the last half cell).
  const auto axis = [](double g, std::uint32_t size, std::uint32_t& i0, double& f) {
    const double u = std::clamp(g - 0.5, 0.0, static_cast<double>(size - 1));
    i0 = size >= 2 ? std::min(static_cast<std::uint32_t>(u), size - 2) : 0;
    f = size >= 2 ? u - i0 : 0.0;
  };
  std::uint32_t x0 = 0, y0 = 0;
  double fx = 0.0, fy = 0.0;
  axis(gx, m_columns, x0, fx);
  axis(gy, m_rows, y0, fy);
  const std::uint32_t x1 = std::min(x0 + 1, m_columns - 1);
  const std::uint32_t y1 = std::min(y0 + 1, m_rows - 1);
  const auto h = [&](std::uint32_t x, std::uint32_t y) { return static_cast<double>(at(x, y)); };
  out.heightM = (1 - fy) * ((1 - fx) * h(x0, y0) + fx * h(x1, y0)) + fy * ((1 - fx) * h(x0, y1) + fx * h(x1, y1));
  return out;
}

std::optional<TerrainSample> TerrainModel::heightAtEnu(double eastM, double northM) const {
  const auto in = interpolate(eastM, northM, [this](std::uint32_t x, std::uint32_t y) { return cellHeight(x, y); });
  if (!in) {
    return std::nullopt;
  }
  TerrainSample s;
  s.heightM = m_frame.originGeodetic().heightM + in->heightM;
  s.measured = cellMeasured(in->column, in->row);
  return s;
}

std::vector<double> TerrainModel::heightsAtEnuGrid(double westM, double northM, double stepM, std::uint32_t width,
                                                   std::uint32_t height) const {
  const auto kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out(std::size_t{width} * height, kNaN);
  if (empty() || out.empty()) {
    return out;
  }
  const double originM = m_frame.originGeodetic().heightM;
  const auto pointByPoint = [&](std::uint32_t row) {
    for (std::uint32_t col = 0; col < width; ++col) {
      if (const auto s = heightAtEnu(westM + (col + 0.5) * stepM, northM - (row + 0.5) * stepM)) {
        out[std::size_t{row} * width + col] = s->heightM;
      }
    }
  };
  // The table's box below assumes points that advance east and south with their column and row.
  if (!(stepM > 0) || !std::isfinite(stepM) || !std::isfinite(westM) || !std::isfinite(northM)) {
    tbb::parallel_for(std::uint32_t{0}, height, pointByPoint);
    return out;
  }
  // The cells the grid's points can interpolate between: those of the points' bounding box, one
  // more on each side, clamped to the extent. The box is taken from the same expressions as the
  // points, so every point finds its cells in the table.
  const auto cellOf = [&](double m, std::int32_t first, std::uint32_t size) {
    const double g = std::floor(m / m_cellSizeM - first);
    return static_cast<std::uint32_t>(std::clamp(g, 0.0, static_cast<double>(size - 1)));
  };
  const auto below = [](std::uint32_t i) { return i > 0 ? i - 1 : 0; };
  const std::uint32_t c0 = below(cellOf(westM + 0.5 * stepM, m_firstCellEast, m_columns));
  const std::uint32_t c1 =
      std::min(cellOf(westM + (width - 1 + 0.5) * stepM, m_firstCellEast, m_columns) + 1, m_columns - 1);
  const std::uint32_t r0 = below(cellOf(northM - (height - 1 + 0.5) * stepM, m_firstCellNorth, m_rows));
  const std::uint32_t r1 = std::min(cellOf(northM - 0.5 * stepM, m_firstCellNorth, m_rows) + 1, m_rows - 1);
  const std::size_t tableColumns = std::size_t{c1} - c0 + 1, tableRows = std::size_t{r1} - r0 + 1;
  // A terrain much finer than the grid would make the table larger than the work it saves.
  if (tableColumns * tableRows > 4 * out.size()) {
    tbb::parallel_for(std::uint32_t{0}, height, pointByPoint);
    return out;
  }
  std::vector<float> table(tableColumns * tableRows);
  tbb::parallel_for(std::size_t{0}, tableRows, [&](std::size_t tr) {
    for (std::size_t tc = 0; tc < tableColumns; ++tc) {
      table[tr * tableColumns + tc] =
          cellHeight(c0 + static_cast<std::uint32_t>(tc), r0 + static_cast<std::uint32_t>(tr));
    }
  });
  const auto fromTable = [&](std::uint32_t x, std::uint32_t y) {
    return table[std::size_t{y - r0} * tableColumns + (x - c0)];
  };
  tbb::parallel_for(std::uint32_t{0}, height, [&](std::uint32_t row) {
    const double n = northM - (row + 0.5) * stepM;
    for (std::uint32_t col = 0; col < width; ++col) {
      if (const auto in = interpolate(westM + (col + 0.5) * stepM, n, fromTable)) {
        out[std::size_t{row} * width + col] = originM + in->heightM;
      }
    }
  });
  return out;
}

std::array<double, 4> TerrainModel::boundsLatLon() const {
  if (empty()) {
    return {0.0, 0.0, 0.0, 0.0};
  }
  const double h0 = m_frame.originGeodetic().heightM;
  // The latitude/longitude whose foot point has these ENU coordinates: start from the tangent
  // plane and correct the small offset between the plane and the ellipsoidal surface.
  const auto footLatLon = [&](double e, double n) {
    Eigen::Vector2d target(e, n), guess(e, n);
    Geodetic g;
    for (int it = 0; it < 4; ++it) {
      g = ecefToGeodetic(m_frame.toEcef(Eigen::Vector3d(guess.x(), guess.y(), 0.0)));
      const Eigen::Vector2d got = m_frame.toEnu(geodeticToEcef({g.latDeg, g.lonDeg, h0})).head<2>();
      guess += target - got;
    }
    return g;
  };
  std::array<double, 4> box{90.0, 180.0, -90.0, -180.0};
  const double e0 = m_firstCellEast * m_cellSizeM,
               e1 = (m_firstCellEast + static_cast<double>(m_columns)) * m_cellSizeM;
  const double n0 = m_firstCellNorth * m_cellSizeM, n1 = (m_firstCellNorth + static_cast<double>(m_rows)) * m_cellSizeM;
  for (const double e : {e0, e1}) {
    for (const double n : {n0, n1}) {
      const Geodetic g = footLatLon(e, n);
      box[0] = std::min(box[0], g.latDeg);
      box[1] = std::min(box[1], g.lonDeg);
      box[2] = std::max(box[2], g.latDeg);
      box[3] = std::max(box[3], g.lonDeg);
    }
  }
  return box;
}

TerrainBuilder::TerrainBuilder(const EnuFrame& frame, double cellSizeM, std::size_t stagingPoints)
    : m_frame(frame), m_cellSizeM(cellSizeM), m_stagingLimit(std::max<std::size_t>(stagingPoints, 1)) {
  if (!(cellSizeM > 0.0) || !std::isfinite(cellSizeM)) {
    throw ConfigurationError("terrain cell size must be a positive number of metres, got " + std::to_string(cellSizeM));
  }
}

void TerrainBuilder::add(const Geodetic& point) {
  const double h0 = m_frame.originGeodetic().heightM;
  const Eigen::Vector3d foot = m_frame.toEnu(geodeticToEcef({point.latDeg, point.lonDeg, h0}));
  const double ce = std::floor(foot.x() / m_cellSizeM);
  const double cn = std::floor(foot.y() / m_cellSizeM);
  constexpr double kLimit = 1 << 30;
  const double dh = point.heightM - h0;
  if (!(std::abs(ce) < kLimit && std::abs(cn) < kLimit && std::abs(dh) < 1e6)) {
    throw ProcessingError("terrain: ground point at latitude " + std::to_string(point.latDeg) + ", longitude " +
                          std::to_string(point.lonDeg) + ", height " + std::to_string(point.heightM) +
                          " m is too far from the map anchor");
  }
  if (m_staging.size() >= m_stagingLimit) {
    flush();
  }
  m_staging.push_back({cellKey(static_cast<std::int32_t>(ce), static_cast<std::int32_t>(cn)),
                       static_cast<std::int64_t>(std::llround(dh * kFixedPerM))});
}

void TerrainBuilder::flush() {
  if (m_staging.empty()) {
    return;
  }
  std::sort(m_staging.begin(), m_staging.end(), [](const Staged& a, const Staged& b) { return a.key < b.key; });
  std::vector<std::uint64_t> keys;
  std::vector<std::int64_t> sums;
  std::vector<std::uint32_t> counts;
  const std::size_t cap = m_keys.size() + m_staging.size();
  keys.reserve(cap);
  sums.reserve(cap);
  counts.reserve(cap);
  const auto push = [&](std::uint64_t key, std::int64_t sum, std::uint32_t count) {
    if (!keys.empty() && keys.back() == key) {
      sums.back() += sum;
      counts.back() += count;
    } else {
      keys.push_back(key);
      sums.push_back(sum);
      counts.push_back(count);
    }
  };
  std::size_t a = 0, s = 0;
  while (a < m_keys.size() || s < m_staging.size()) {
    if (s >= m_staging.size() || (a < m_keys.size() && m_keys[a] <= m_staging[s].key)) {
      push(m_keys[a], m_sums[a], m_counts[a]);
      ++a;
    } else {
      push(m_staging[s].key, m_staging[s].fixedHeight, 1);
      ++s;
    }
  }
  keys.shrink_to_fit();
  sums.shrink_to_fit();
  counts.shrink_to_fit();
  m_keys = std::move(keys);
  m_sums = std::move(sums);
  m_counts = std::move(counts);
  m_staging.clear();
}

void TerrainBuilder::merge(TerrainBuilder&& other) {
  other.flush();
  // Staging the other's cells one by one would lose their counts; merge the sorted arrays.
  flush();
  std::vector<std::uint64_t> keys;
  std::vector<std::int64_t> sums;
  std::vector<std::uint32_t> counts;
  const std::size_t cap = m_keys.size() + other.m_keys.size();
  keys.reserve(cap);
  sums.reserve(cap);
  counts.reserve(cap);
  std::size_t a = 0, b = 0;
  while (a < m_keys.size() || b < other.m_keys.size()) {
    if (b >= other.m_keys.size() || (a < m_keys.size() && m_keys[a] < other.m_keys[b])) {
      keys.push_back(m_keys[a]);
      sums.push_back(m_sums[a]);
      counts.push_back(m_counts[a++]);
    } else if (a >= m_keys.size() || other.m_keys[b] < m_keys[a]) {
      keys.push_back(other.m_keys[b]);
      sums.push_back(other.m_sums[b]);
      counts.push_back(other.m_counts[b++]);
    } else {
      keys.push_back(m_keys[a]);
      sums.push_back(m_sums[a] + other.m_sums[b]);
      counts.push_back(m_counts[a++] + other.m_counts[b++]);
    }
  }
  m_keys = std::move(keys);
  m_sums = std::move(sums);
  m_counts = std::move(counts);
  other.m_keys = {};
  other.m_sums = {};
  other.m_counts = {};
}

std::size_t TerrainBuilder::distinctCells() {
  flush();
  return m_keys.size();
}

TerrainModel TerrainBuilder::build() {
  flush();
  if (m_keys.empty()) {
    return {};
  }
  std::int32_t minE = std::numeric_limits<std::int32_t>::max(), maxE = std::numeric_limits<std::int32_t>::min();
  std::int32_t minN = minE, maxN = maxE;
  for (const auto key : m_keys) {
    minE = std::min(minE, keyEast(key));
    maxE = std::max(maxE, keyEast(key));
    minN = std::min(minN, keyNorth(key));
    maxN = std::max(maxN, keyNorth(key));
  }
  const auto cols = static_cast<std::uint64_t>(std::int64_t{maxE} - minE + 1);
  const auto rows = static_cast<std::uint64_t>(std::int64_t{maxN} - minN + 1);
  if (cols > 0xffffffffU || rows > 0xffffffffU) {
    throw ProcessingError("terrain: the ground points span " + std::to_string(cols) + " x " + std::to_string(rows) +
                          " cells of " + std::to_string(m_cellSizeM) + " m, more than 2^32 - 1 along an axis");
  }
  std::vector<TerrainCell> cells(m_keys.size());
  for (std::size_t n = 0; n < m_keys.size(); ++n) {
    cells[n] = {static_cast<std::uint32_t>(keyEast(m_keys[n]) - minE),
                static_cast<std::uint32_t>(keyNorth(m_keys[n]) - minN),
                static_cast<double>(m_sums[n]) / kFixedPerM / m_counts[n]};
  }
  m_keys = {};
  m_sums = {};
  m_counts = {};
  return TerrainModel(m_frame.originGeodetic(), m_cellSizeM, minE, minN, static_cast<std::uint32_t>(cols),
                      static_cast<std::uint32_t>(rows), std::move(cells));
}

} // namespace gnssray
