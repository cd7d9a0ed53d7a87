#pragma once
// Geoid undulation N (ellipsoidal height h = orthometric height H + N) from a vertical grid in
// the GTX format, as PROJ ships them; EGM96 from proj-data's egm96_15.gtx (15' grid).

#include <filesystem>
#include <memory>
#include <vector>

namespace gnssray {

class GeoidGrid {
public:
  /// Loads a GTX grid (big-endian header: south latitude, west longitude, latitude and
  /// longitude spacing in degrees, rows, columns; then float32 values, south row first).
  /// Throws InputError naming the file on a malformed grid.
  explicit GeoidGrid(const std::filesystem::path& gtxPath);

  /// EGM96 from egm96_15.gtx, searched in $PROJ_DATA, $PROJ_LIB and /usr/share/proj; loaded
  /// once. Throws InputError naming the places searched when it is missing.
  static const GeoidGrid& egm96();

  /// Undulation N (m) above the WGS84 ellipsoid at a latitude and longitude (degrees), by
  /// bilinear interpolation (longitudes wrap; latitudes are clamped to the grid).
  double undulationM(double latDeg, double lonDeg) const;

  const std::filesystem::path& path() const { return m_path; }

private:
  std::filesystem::path m_path;
  double m_lat0 = 0, m_lon0 = 0, m_dlat = 0, m_dlon = 0;
  int m_rows = 0, m_cols = 0;
  bool m_global = false; // columns span 360 deg: wrap in longitude
  std::vector<float> m_values;
};

} // namespace gnssray
