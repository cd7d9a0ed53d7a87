#pragma once
// The terrain model: a 2.5-D grid of ellipsoidal ground height, built from the ground points.
//
// Frame: the local ENU frame at the map anchor (EnuFrame of the anchor's geodetic position).
// A position's horizontal grid coordinates are the east and north (m) of its foot point: the
// point at the same latitude and longitude on the ellipsoidal height of the frame origin. So
// the cell of a point depends on its latitude and longitude only, and a query by latitude and
// longitude is exact. Cell (ce, cn) spans east [ce, ce+1) * cellSize and north
// [cn, cn+1) * cellSize.
//
// Cell values: the mean ellipsoidal height of the ground points in the cell ("measured").
// Cells without points inside the extent (the bounding box of the measured cells) are filled by
// interpolation along their row and column between the nearest measured cells, which
// reproduces a plane exactly inside holes; cells with measured cells on one side only take
// those neighbours' values, weighted by inverse distance. Queries interpolate bilinearly
// between cell centres.
//
// Storage is sparse: only the measured cells are held (row-major, with a column-major index),
// and a filled cell's value is computed when asked for, from the nearest measured cells of its
// row and column, in the same arithmetic as a dense two-pass fill would use. Memory therefore
// follows the surveyed area (about 16 bytes per measured cell plus 8 per occupied row and
// column), not the extent: one stray ground point 30 km away adds one cell, not a 30 km grid.

#include "gnssray/geodesy/geodesy.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace gnssray {

/// A terrain query result.
struct TerrainSample {
  double heightM = 0.0;  ///< ground height above the WGS84 ellipsoid (m)
  bool measured = false; ///< the cell holding the position had ground points (else it was filled)
};

/// One measured terrain cell: its column and row inside the extent and its mean height.
struct TerrainCell {
  std::uint32_t column = 0; ///< 0-based, from the extent's first (westmost) column
  std::uint32_t row = 0;    ///< 0-based, from the extent's first (southmost) row
  double heightM = 0.0;     ///< mean ellipsoidal height minus the frame origin's height (m)
};

/// An immutable ground-height grid, stored sparsely (see above).
class TerrainModel {
public:
  TerrainModel() = default; ///< empty: every query returns nullopt

  /// @param origin         geodetic origin of the ENU frame (the map anchor)
  /// @param cellSizeM      cell edge (m), > 0
  /// @param firstCellEast  east cell index of the first column (cells of cellSizeM from the origin)
  /// @param firstCellNorth north cell index of the first row
  /// @param columns, rows  extent (cells); row 0 southmost
  /// @param measured       the measured cells, any order, each inside the extent, at most once
  /// Throws Error when a cell lies outside the extent or twice, or a height is not finite.
  TerrainModel(const Geodetic& origin, double cellSizeM, std::int32_t firstCellEast, std::int32_t firstCellNorth,
               std::uint32_t columns, std::uint32_t rows, std::vector<TerrainCell> measured);

  /// From a dense grid (row-major heightsM, ellipsoidal height minus origin.heightM in m, and
  /// measured flags 1/0), as stored by map format 1: the filled cells' stored values are
  /// dropped and recomputed. Throws Error when the sizes disagree, a measured height is not
  /// finite or a flag is not 0 or 1.
  TerrainModel(const Geodetic& origin, double cellSizeM, std::int32_t firstCellEast, std::int32_t firstCellNorth,
               std::uint32_t columns, std::uint32_t rows, const std::vector<float>& heightsM,
               const std::vector<std::uint8_t>& measured);

  bool empty() const { return m_values.empty(); }

  /// Ground height at a latitude and longitude (degrees, WGS84); nullopt outside the extent.
  std::optional<TerrainSample> heightAt(double latDeg, double lonDeg) const;
  /// Ground height at foot-point ENU coordinates (m, see the frame above); nullopt outside.
  std::optional<TerrainSample> heightAtEnu(double eastM, double northM) const;
  /// heightAtEnu's heightM (m, ellipsoidal) at the points (westM + (c + 0.5) stepM, northM -
  /// (r + 0.5) stepM) of a grid of width x height (row-major, row 0 northmost), NaN outside:
  /// equal to calling heightAtEnu at each, with every cell's height looked up once, on the TBB
  /// workers.
  std::vector<double> heightsAtEnuGrid(double westM, double northM, double stepM, std::uint32_t width,
                                       std::uint32_t height) const;

  /// Foot-point ENU east and north (m) of a latitude and longitude (degrees).
  Eigen::Vector2d footEnu(double latDeg, double lonDeg) const;

  const EnuFrame& frame() const { return m_frame; }
  double cellSizeM() const { return m_cellSizeM; }
  std::int32_t firstCellEast() const { return m_firstCellEast; }
  std::int32_t firstCellNorth() const { return m_firstCellNorth; }
  std::uint32_t columns() const { return m_columns; }
  std::uint32_t rows() const { return m_rows; }
  /// Cells in the extent, measured or filled (columns x rows).
  std::uint64_t cellCount() const { return std::uint64_t{m_columns} * m_rows; }
  /// Height of a cell of the extent, ellipsoidal height minus frame().originGeodetic().heightM
  /// (m, single precision as queries use it): the measured mean or the fill.
  float cellHeight(std::uint32_t column, std::uint32_t row) const;
  bool cellMeasured(std::uint32_t column, std::uint32_t row) const;
  /// The measured cells, row-major (row, then column, ascending).
  std::vector<TerrainCell> measuredCells() const;
  std::size_t measuredCount() const { return m_values.size(); }
  /// Lowest and highest cell height (m, relative as cellHeight); fills lie between the measured
  /// values they interpolate, so this is over the measured cells. {0, 0} when empty.
  std::array<float, 2> heightRange() const;
  /// Latitude/longitude of the extent's corners: {minLat, minLon, maxLat, maxLon} (degrees).
  std::array<double, 4> boundsLatLon() const;
  std::size_t memoryBytes() const;

private:
  struct Interpolated {
    double heightM = 0.0; ///< relative, as cellHeight
    std::uint32_t column = 0, row = 0;
  };
  template <typename At>
  std::optional<Interpolated> interpolate(double eastM, double northM, At at) const;
  std::optional<std::size_t> find(std::uint32_t column, std::uint32_t row) const;
  double value(std::uint32_t column, std::uint32_t row) const;
  double firstPass(std::uint32_t column, std::uint32_t row, bool rowMeasured, bool columnMeasured) const;

  EnuFrame m_frame;
  double m_cellSizeM = 1.0;
  std::int32_t m_firstCellEast = 0;
  std::int32_t m_firstCellNorth = 0;
  std::uint32_t m_columns = 0;
  std::uint32_t m_rows = 0;
  // Row-major measured cells: rows holding any (ascending), where each starts in m_cellColumns
  // (one more entry than rows), the cells' columns and their heights (m, double precision).
  std::vector<std::uint32_t> m_rowIds, m_rowStart, m_cellColumns;
  std::vector<double> m_values;
  // The same cells column-major: columns holding any, where each starts, the cells' rows.
  std::vector<std::uint32_t> m_columnIds, m_columnStart, m_cellRows;
};

/// Accumulates ground points into cell means, streaming: about 20 bytes per distinct cell plus
/// a fixed staging buffer, whatever the number of points. One per thread, merged at the end;
/// heights are summed in fixed point (0.1 mm), so the result does not depend on the order of
/// points or on the number of threads.
class TerrainBuilder {
public:
  /// @param frame      ENU frame at the map anchor
  /// @param cellSizeM  cell edge (m), > 0
  TerrainBuilder(const EnuFrame& frame, double cellSizeM, std::size_t stagingPoints = 1 << 18);

  /// Adds a ground point given by its geodetic position (its ECEF converted by the caller).
  void add(const Geodetic& point);
  void merge(TerrainBuilder&& other);
  std::size_t distinctCells();
  /// Returns the model of the cells' means; the builder is left empty. Throws ProcessingError
  /// when the extent exceeds 2^32 - 1 cells along an axis.
  TerrainModel build();

  /// Bytes per distinct cell while building (sorted key, sum and count, doubled during a merge).
  static constexpr std::size_t kBytesPerCell = 40;

private:
  struct Staged {
    std::uint64_t key;
    std::int64_t fixedHeight;
  };
  void flush();

  EnuFrame m_frame;
  double m_cellSizeM;
  std::size_t m_stagingLimit;
  std::vector<Staged> m_staging;
  std::vector<std::uint64_t> m_keys; // sorted, unique cell keys
  std::vector<std::int64_t> m_sums;  // height sums, 0.1 mm units relative to the origin height
  std::vector<std::uint32_t> m_counts;
};

} // namespace gnssray
