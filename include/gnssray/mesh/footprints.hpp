#pragma once
// Cities from building footprints: polygons (KML, or any vector format GDAL/OGR reads) extruded
// into LoD1 blocks, one CityJSON 2.0 Building with a Solid per footprint (holes kept; a
// multipolygon gives a MultiSolid), in the footprints' CRS with its vertical datum named.
//
// Each block's top and base come from the first source, in the order given, that has a value for
// it. Tops: an attribute (the height above the base, or a number of levels times the level
// height), the geometry's own altitudes (KML altitudeMode absolute: the top; relativeToGround:
// the height above the base; clampToGround: none), lidar (a percentile of the building-class
// points inside the footprint, 3dfier's method) or a default height. Bases: an attribute (a
// height in the output datum), a DEM (a percentile of its samples along the outline), the lidar
// ground (a percentile of the ground-class points outside the footprint within a buffer of its
// outline) or one height for all. Footprints no source covers, empty or self-intersecting ones
// are skipped and reported with the reason.
//
// Heights are in the vertical datum of the output CRS: the footprints' own when they have one
// (KML: EGM96, as the KML standard defines its altitudes); for 2-D footprints, the lidar's
// vertical CRS when it has one, else the DEM's, else EGM96 (EPSG:5773). Lidar and DEM heights go
// through PROJ to ECEF and back into that datum (CrsTransformer, geoid included).

#include "gnssray/core/io.hpp"
#include "gnssray/lidar/point_cloud.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gnssray {

/// Where a block's top comes from.
enum class HeightSource : std::uint8_t { Attribute, Levels, Geometry, Lidar, Default };
inline constexpr std::size_t kHeightSourceCount = 5;
const char* heightSourceName(HeightSource source); ///< "attribute", "levels", "geometry", "lidar", "default"

/// Where a block's base comes from.
enum class BaseSource : std::uint8_t { Attribute, Dem, Lidar, Fixed };
inline constexpr std::size_t kBaseSourceCount = 4;
const char* baseSourceName(BaseSource source); ///< "attribute", "dem", "lidar", "fixed"

/// Parses a comma-separated list of source names ("lidar,attribute"). Throws ConfigurationError
/// naming the word and the names for anything else, or a name given twice.
std::vector<HeightSource> parseHeightSources(const std::string& text);
std::vector<BaseSource> parseBaseSources(const std::string& text);

struct FootprintOptions {
  /// The order of the top sources; empty: attribute, levels, lidar and default, each only when
  /// configured below. Geometry listed here reads the z of files without KML altitude modes as
  /// the absolute top.
  std::vector<HeightSource> heightOrder;
  /// KML altitudes (absolute, relativeToGround) are tried before heightOrder, for the files that
  /// have them, when heightOrder does not name geometry itself.
  bool kmlAltitudesFirst = true;
  /// The order of the base sources; empty: attribute, dem, lidar, fixed, each only when configured.
  std::vector<BaseSource> baseOrder;

  std::string heightField;              ///< attribute holding the height above the base (m); "" for none
  std::string levelsField;              ///< attribute holding the number of levels ("building:levels"); "" for none
  double levelHeightM = 3.0;            ///< height of one level (m)
  std::optional<double> defaultHeightM; ///< height above the base of every footprint without another (m)
  std::string baseField;                ///< attribute holding the base height in the output datum (m); "" for none
  std::optional<double> groundHeightM;  ///< the base of every footprint without another (m, output datum)
  /// Attribute giving each footprint's CityObject id; "": gml_id, then id, then the layer's FID.
  std::string idField;
  std::string layer; ///< only this layer of a multi-layer vector file; "" for every layer

  /// A DEM for the bases (any raster GDAL reads) and its CRS handling; "" for none.
  std::filesystem::path dem;
  CrsOptions demCrs;

  /// Lidar files (LAS/LAZ/...) for tops and bases, their CRS override and height handling.
  std::vector<std::filesystem::path> lidar;
  CrsOptions lidarCrs;
  double roofPercentile = 90.0;                  ///< of the roof-class points inside the footprint (0 to 100)
  double floorPercentile = 10.0;                 ///< of the ground samples (lidar ground, DEM along the outline)
  double groundBufferM = 3.0;                    ///< ground points within this of the outline, outside it (m)
  std::vector<std::uint8_t> roofClasses{6};      ///< ASPRS building
  std::vector<std::uint8_t> groundClasses{2, 9}; ///< ASPRS ground and water (AHN, 3dfier)
  std::size_t minRoofPoints = 1;                 ///< fewer roof points: no lidar top (the next source is tried)

  ProgressFn progress;  ///< lidar points read / total (from the headers)
  unsigned threads = 0; ///< 0: every core
};

/// A footprint left out, and why.
struct SkippedFootprint {
  std::string id;     ///< its id (as the CityObject would have had)
  std::string where;  ///< file and record: "FILE: layer 'L' FID 12", "FILE:40 (Placemark 3)"
  std::string reason; ///< "no height (...)", "self-intersecting ring 0", "empty geometry", ...
};

/// What an extrusion did.
struct FootprintReport {
  std::uint64_t footprints = 0;                            ///< features read
  std::uint64_t written = 0;                               ///< Buildings written
  std::array<std::uint64_t, kHeightSourceCount> heights{}; ///< written footprints per top source
  std::array<std::uint64_t, kBaseSourceCount> bases{};     ///< written footprints per base source
  /// Footprints whose lidar had too few roof points, whose DEM or lidar ground had no value:
  /// counted per source, whatever the source that then gave the value.
  std::uint64_t lidarWithoutRoof = 0, lidarWithoutGround = 0, demWithout = 0;
  std::uint64_t lidarPoints = 0; ///< lidar points read
  std::vector<SkippedFootprint> skipped;
  std::string outputCrs;             ///< the CRS of the model ("EPSG:28992+5709", ...)
  std::string crsDescription;        ///< how its heights are read (CrsTransformer::description)
  std::vector<std::string> warnings; ///< CRS warnings (EGM96 fallbacks), files without points ...
  /// The counts and the first skipped footprints in a few lines, for commands to print.
  std::string summary(std::size_t maxSkippedListed = 10) const;
};

/// The extruded city: CityJSON 2.0 text and the report.
struct ExtrudedCity {
  std::string cityJson;
  FootprintReport report;
};

/// Reads every footprint file (KML, or any vector format GDAL reads; footprints in different CRSs
/// are taken into the first one's), finds each block's top and base and writes the model. The
/// footprints' CRS is `crs` when given (as for lidar --crs), else the first file's. Throws
/// InputError naming the file and the record for unreadable input (also when no footprint could
/// be extruded, with the reasons), ConfigurationError for options out of range or a source that
/// is ordered but not configured.
ExtrudedCity extrudeFootprints(const std::vector<std::filesystem::path>& files, const FootprintOptions& options,
                               const CrsOptions& crs = {});

} // namespace gnssray
