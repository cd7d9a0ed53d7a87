#include "gnssray/voxel/terrain.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace gnssray {

namespace {

constexpr double kFixedPerM = 1e4; // heights summed in 0.1 mm units

std::uint64_t cellKey(std::int32_t ce, std::int32_t cn) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cn)) << 32) | static_cast<std::uint32_t>(ce);
}
std::int32_t keyEast(std::uint64_t key) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(key)); }
std::int32_t keyNorth(std::uint64_t key) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32)); }

// Nearest known cells along one line (a row or a column) of the grid, for every cell of it.
// prev[n] / next[n]: position of the nearest known cell at or before / at or after n, -1 if none.
void scanLine(const std::vector<std::uint8_t>& known, std::size_t start, std::size_t stride, std::size_t count,
              std::vector<std::int64_t>& prev, std::vector<std::int64_t>& next) {
  prev.assign(count, -1);
  next.assign(count, -1);
  std::int64_t last = -1;
  for (std::size_t n = 0; n < count; ++n) {
    if (known[start + n * stride]) {
      last = static_cast<std::int64_t>(n);
    }
    prev[n] = last;
  }
  last = -1;
  for (std::size_t n = count; n-- > 0;) {
    if (known[start + n * stride]) {
      last = static_cast<std::int64_t>(n);
    }
    next[n] = last;
  }
}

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

// One filling pass: every unknown cell with a known cell in its row or column gets a value.
// Values computed in this pass are not used within it, so the result is symmetric.
void fillPass(std::vector<double>& value, std::vector<std::uint8_t>& known, std::size_t cols, std::size_t rows) {
  std::vector<Estimate> est(cols * rows);
  std::vector<std::int64_t> prev, next;
  for (std::size_t r = 0; r < rows; ++r) {
    scanLine(known, r * cols, 1, cols, prev, next);
    for (std::size_t c = 0; c < cols; ++c) {
      const std::size_t n = r * cols + c;
      if (known[n]) {
        continue;
      }
      const auto ci = static_cast<std::int64_t>(c);
      addLine(est[n], prev[c] >= 0 ? value[r * cols + static_cast<std::size_t>(prev[c])] : 0.0,
              next[c] >= 0 ? value[r * cols + static_cast<std::size_t>(next[c])] : 0.0, ci - prev[c], next[c] - ci,
              prev[c] >= 0, next[c] >= 0);
    }
  }
  for (std::size_t c = 0; c < cols; ++c) {
    scanLine(known, c, cols, rows, prev, next);
    for (std::size_t r = 0; r < rows; ++r) {
      const std::size_t n = r * cols + c;
      if (known[n]) {
        continue;
      }
      const auto ri = static_cast<std::int64_t>(r);
      addLine(est[n], prev[r] >= 0 ? value[static_cast<std::size_t>(prev[r]) * cols + c] : 0.0,
              next[r] >= 0 ? value[static_cast<std::size_t>(next[r]) * cols + c] : 0.0, ri - prev[r], next[r] - ri,
              prev[r] >= 0, next[r] >= 0);
    }
  }
  std::vector<std::uint8_t> newly(cols * rows, 0);
  for (std::size_t n = 0; n < est.size(); ++n) {
    if (known[n]) {
      continue;
    }
    if (est[n].twoW > 0.0F) {
      value[n] = static_cast<double>(est[n].twoWv) / est[n].twoW;
      newly[n] = 1;
    } else if (est[n].oneW > 0.0F) {
      value[n] = static_cast<double>(est[n].oneWv) / est[n].oneW;
      newly[n] = 1;
    }
  }
  for (std::size_t n = 0; n < newly.size(); ++n) {
    known[n] |= newly[n];
  }
}

} // namespace

TerrainModel::TerrainModel(const Geodetic& origin, double cellSizeM, std::int32_t firstCellEast,
                           std::int32_t firstCellNorth, std::uint32_t columns, std::uint32_t rows,
                           std::vector<float> heightsM, std::vector<std::uint8_t> measured)
    : m_frame(origin), m_cellSizeM(cellSizeM), m_firstCellEast(firstCellEast), m_firstCellNorth(firstCellNorth),
      m_columns(columns), m_rows(rows), m_heights(std::move(heightsM)), m_measured(std::move(measured)) {
  const auto cells = static_cast<std::uint64_t>(columns) * rows;
  if (!(cellSizeM > 0.0) || !std::isfinite(cellSizeM)) {
    throw Error("terrain: cell size " + std::to_string(cellSizeM) + " m is not a positive number");
  }
  if (m_heights.size() != cells || m_measured.size() != cells) {
    throw Error("terrain: " + std::to_string(columns) + " x " + std::to_string(rows) + " grid with " +
                std::to_string(m_heights.size()) + " heights and " + std::to_string(m_measured.size()) + " flags");
  }
  for (std::size_t n = 0; n < m_heights.size(); ++n) {
    if (!std::isfinite(m_heights[n])) {
      throw Error("terrain: height of cell " + std::to_string(n) + " is not finite");
    }
    if (m_measured[n] > 1) {
      throw Error("terrain: flag of cell " + std::to_string(n) + " is " + std::to_string(m_measured[n]) +
                  ", expected 0 or 1");
    }
    m_measuredCount += m_measured[n];
  }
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

std::optional<TerrainSample> TerrainModel::heightAtEnu(double eastM, double northM) const {
  if (empty() || !std::isfinite(eastM) || !std::isfinite(northM)) {
    return std::nullopt;
  }
  // Continuous cell coordinates relative to the first cell's lower-left corner.
  const double gx = eastM / m_cellSizeM - m_firstCellEast;
  const double gy = northM / m_cellSizeM - m_firstCellNorth;
  if (!(gx >= 0.0 && gx < m_columns && gy >= 0.0 && gy < m_rows)) {
    return std::nullopt;
  }
  const auto cx = std::min<std::uint32_t>(static_cast<std::uint32_t>(gx), m_columns - 1);
  const auto cy = std::min<std::uint32_t>(static_cast<std::uint32_t>(gy), m_rows - 1);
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
  const auto at = [&](std::uint32_t x, std::uint32_t y) {
    return static_cast<double>(m_heights[static_cast<std::size_t>(y) * m_columns + x]);
  };
  const std::uint32_t x1 = std::min(x0 + 1, m_columns - 1);
  const std::uint32_t y1 = std::min(y0 + 1, m_rows - 1);
  const double h =
      (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
  TerrainSample s;
  s.heightM = m_frame.originGeodetic().heightM + h;
  s.measured = m_measured[static_cast<std::size_t>(cy) * m_columns + cx] != 0;
  return s;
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

TerrainModel TerrainBuilder::build(std::uint64_t maxCells) {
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
  if (cols * rows > maxCells || cols > 0xffffffffU || rows > 0xffffffffU) {
    throw ProcessingError("terrain: the ground points span " + std::to_string(cols) + " x " + std::to_string(rows) +
                          " cells of " + std::to_string(m_cellSizeM) + " m, more than " + std::to_string(maxCells) +
                          "; use a coarser terrain resolution");
  }
  const std::size_t cells = static_cast<std::size_t>(cols * rows);
  std::vector<double> value(cells, 0.0);
  std::vector<std::uint8_t> known(cells, 0);
  for (std::size_t n = 0; n < m_keys.size(); ++n) {
    const auto c = static_cast<std::size_t>(keyEast(m_keys[n]) - minE);
    const auto r = static_cast<std::size_t>(keyNorth(m_keys[n]) - minN);
    value[r * cols + c] = static_cast<double>(m_sums[n]) / kFixedPerM / m_counts[n];
    known[r * cols + c] = 1;
  }
  std::vector<std::uint8_t> measured = known;
  m_keys = {};
  m_sums = {};
  m_counts = {};
  // After the first pass every row holding a measured cell is complete, so every column meets a
  // known cell and the second pass completes the grid.
  for (int pass = 0; pass < 2; ++pass) {
    if (std::find(known.begin(), known.end(), 0) == known.end()) {
      break;
    }
    fillPass(value, known, static_cast<std::size_t>(cols), static_cast<std::size_t>(rows));
  }
  std::vector<float> heights(cells);
  for (std::size_t n = 0; n < cells; ++n) {
    heights[n] = static_cast<float>(value[n]);
  }
  return TerrainModel(m_frame.originGeodetic(), m_cellSizeM, minE, minN, static_cast<std::uint32_t>(cols),
                      static_cast<std::uint32_t>(rows), std::move(heights), std::move(measured));
}

} // namespace gnssray
