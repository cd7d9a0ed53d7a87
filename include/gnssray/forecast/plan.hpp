#pragma once
// What a forecast is asked about: the places (a path of waypoints or a grid), the altitudes and
// how they are measured.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

struct Waypoint {
  std::string name;
  double latDeg = 0.0; ///< WGS84 latitude (degrees)
  double lonDeg = 0.0; ///< WGS84 longitude (degrees)
  /// Altitude given with the waypoint (m, in the forecast's altitude mode); informative only:
  /// the forecast's --altitudes decide the heights evaluated.
  std::optional<double> altM;
};

struct Plan {
  std::vector<Waypoint> waypoints;
  /// True when the waypoints are in path order (file order: CSV rows, features, LineString
  /// vertices), so that "first waypoint where the fix is lost" is meaningful. False for grids.
  bool ordered = true;
  int gridColumns = 0; ///< > 0 for a grid: waypoints row by row from the south-west corner
  int gridRows = 0;
  std::string source; ///< file name or grid description
};

/// Loads waypoints from CSV (`lat,lon[,alt][,name]`, header optional), GeoJSON (Point,
/// MultiPoint and LineString features, [lon, lat(, alt)]) or KML (Placemark Point and
/// LineString, "lon,lat[,alt]"), chosen by extension (.csv .txt / .geojson .json / .kml).
/// Throws InputError naming the file, the line or feature, and what was expected.
Plan loadPlan(const std::filesystem::path& path);

/// A grid over a latitude/longitude box with a spacing in metres (along the local east and
/// north axes at the box centre). Throws ConfigurationError for an empty box or more than `maxPoints`.
Plan gridPlan(double minLatDeg, double minLonDeg, double maxLatDeg, double maxLonDeg, double spacingM,
              std::size_t maxPoints = 10'000'000);

/// Parses "--grid MINLAT,MINLON,MAXLAT,MAXLON,SPACING_M".
Plan parseGridPlan(std::string_view text);

/// Inserts points every `spacingM` metres (geodesic) between consecutive waypoints of an ordered
/// plan; names are "<from>+<metres>m". Unordered plans are returned unchanged.
Plan densify(const Plan& plan, double spacingM);

enum class AltitudeMode {
  Agl,         ///< above the map's terrain model (m)
  Ellipsoidal, ///< above the WGS84 ellipsoid (m)
  Msl,         ///< above the EGM96 geoid (m)
};
std::string_view altitudeModeName(AltitudeMode mode); ///< "agl", "ellipsoidal", "msl"

/// Parses "0,10,20" (a list) or "0:40:10" (start:stop:step, stop included when on the step).
/// Throws ConfigurationError.
std::vector<double> parseAltitudes(std::string_view text);

} // namespace gnssray
