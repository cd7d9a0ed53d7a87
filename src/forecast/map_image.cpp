#include "gnssray/forecast/map_image.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <png.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace gnssray {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kEarthRadiusM = 6371000.0; // mean radius, for the curvature term only

EnuFrame rasterFrame(const VoxelMap& map) {
  return map.terrain.empty() ? EnuFrame(map.anchorGeodetic()) : map.terrain.frame();
}

// East, north and top (m, up with the curvature added back) of a voxel of the map. The ENU
// position of a voxel centre is affine in its index: p = A (i, j, k) + b.
struct VoxelProjector {
  EnuFrame enu;
  double halfHeightM;   // half the vertical extent of an ECEF-aligned cube
  Eigen::Matrix3d step; // ENU offset (m) of one voxel along i, j and k (columns)
  Eigen::Vector3d base; // ENU (m) of the centre of voxel (0, 0, 0)

  explicit VoxelProjector(const VoxelMap& m)
      : enu(rasterFrame(m)), halfHeightM(enu.ecefToEnuRotation().row(2).cwiseAbs().sum() * m.frame.voxelSizeM / 2),
        step(enu.ecefToEnuRotation() * m.frame.voxelSizeM), base(enu.toEnu(m.frame.centerEcef({0, 0, 0}))) {}
  Eigen::Vector3d operator()(const VoxelIndex& v) const {
    Eigen::Vector3d p = base + step * Eigen::Vector3d(v.i, v.j, v.k);
    p.z() += halfHeightM + (p.x() * p.x() + p.y() * p.y()) / (2 * kEarthRadiusM);
    return p;
  }
};

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  throw ConfigurationError(std::string("colour ramp: '") + c + "' is not a hexadecimal digit");
}

// "#rrggbb" to its three bytes (parsed without allocating: the map picture calls it per pixel).
std::array<std::uint8_t, 3> hexColour(const std::string& hex) {
  if (hex.size() != 7 || hex[0] != '#') {
    throw ConfigurationError("colour ramp: expected a colour #rrggbb, got '" + hex + "'");
  }
  const auto byte = [&](std::size_t at) {
    return static_cast<std::uint8_t>(hexDigit(hex[at]) * 16 + hexDigit(hex[at + 1]));
  };
  return {byte(1), byte(3), byte(5)};
}

// Ramps end at a round height at or above the highest value (at least 5 m).
double rampTop(const std::vector<float>& heights) {
  float top = 0;
  for (float h : heights) {
    if (h > top) {
      top = h;
    }
  }
  return std::max(5.0, std::ceil(static_cast<double>(top) / 5.0) * 5.0);
}

// Calls fn(voxel) for the occupied voxels of bricks [first, last) of a layer.
template <class Fn>
void forEachVoxelOfBricks(const VoxelLayer& layer, std::size_t first, std::size_t last, Fn&& fn) {
  const auto bricks = layer.bricks();
  for (std::size_t b = first; b < last; ++b) {
    const VoxelBrick& brick = bricks[b];
    for (unsigned w = 0; w < 8; ++w) {
      std::uint64_t bits = brick.mask[w];
      while (bits) {
        const unsigned local = w * 64 + static_cast<unsigned>(std::countr_zero(bits));
        bits &= bits - 1;
        fn(VoxelIndex{brick.bx * kBrickSize + static_cast<std::int32_t>(local & 7),
                      brick.by * kBrickSize + static_cast<std::int32_t>((local >> 3) & 7),
                      brick.bz * kBrickSize + static_cast<std::int32_t>(local >> 6)});
      }
    }
  }
}

// West, south, east and north (m) of the projected voxel centres of a layer.
struct Extent {
  double west = std::numeric_limits<double>::infinity(), south = west, east = -west, north = -west;
  void extend(const Eigen::Vector3d& p) {
    west = std::min(west, p.x());
    east = std::max(east, p.x());
    south = std::min(south, p.y());
    north = std::max(north, p.y());
  }
  void extend(const Extent& o) {
    west = std::min(west, o.west);
    east = std::max(east, o.east);
    south = std::min(south, o.south);
    north = std::max(north, o.north);
  }
};

// The extent of the centres of every voxel a brick can hold (its eight corner voxels: the
// projection is affine), widened by a millimetre, far more than the rounding of the projection.
Extent brickExtent(const VoxelProjector& project, const VoxelBrick& brick) {
  Extent e;
  for (int corner = 0; corner < 8; ++corner) {
    e.extend(project(VoxelIndex{brick.bx * kBrickSize + (corner & 1 ? kBrickSize - 1 : 0),
                                brick.by * kBrickSize + (corner & 2 ? kBrickSize - 1 : 0),
                                brick.bz * kBrickSize + (corner & 4 ? kBrickSize - 1 : 0)}));
  }
  constexpr double kPadM = 1e-3;
  e.west -= kPadM;
  e.south -= kPadM;
  e.east += kPadM;
  e.north += kPadM;
  return e;
}

// Whether `inner` lies strictly inside `outer`.
bool insideExtent(const Extent& outer, const Extent& inner) {
  return outer.west < inner.west && inner.east < outer.east && outer.south < inner.south && inner.north < outer.north;
}

void appendPng(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  try {
    out->append(reinterpret_cast<const char*>(data), length);
  } catch (const std::exception&) {
    png_error(png, "out of memory");
  }
}

// Encodes 8-bit RGBA rows (width * 4 bytes each) as PNG into out. zlib level 1 with the Sub
// filter: the map picture is up to 2048 x 2048 px and is made for every forecast, where cairo's
// fixed default level cost 0.45 s for 812 x 812 px. Returns libpng's message on failure.
// No object with a destructor is created after setjmp, so libpng's longjmp skips none.
std::string encodeRgbaPng(const std::vector<png_bytep>& rows, std::uint32_t width, std::uint32_t height,
                          std::string& out) {
  static thread_local char message[256];
  message[0] = '\0';
  png_structp png = png_create_write_struct(
      PNG_LIBPNG_VER_STRING, nullptr,
      [](png_structp p, png_const_charp text) {
        std::snprintf(message, sizeof message, "%s", text);
        png_longjmp(p, 1);
      },
      nullptr);
  if (!png) {
    return "cannot create a PNG writer";
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return message[0] ? message : "cannot create a PNG writer";
  }
  png_set_write_fn(png, &out, appendPng, nullptr);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return {};
}

} // namespace

namespace {

// Raises top over the pixels whose centres a voxel centred at p (east, north, top, m) covers: a
// cube of edge s holds the ball of radius s / 2 about its centre, so its shadow holds that disc
// whatever its tilt; the pixel of the centre itself always counts (pixels larger than voxels).
void markVoxel(const MapRaster& r, float lowest, const Eigen::Vector3d& p, double voxelSizeM, std::vector<float>& top) {
  const double px = r.pixelSizeM;
  const auto mark = [&](long c, long row) {
    const std::size_t i = r.index(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(row));
    const float ground = std::isnan(r.terrainM[i]) ? lowest : r.terrainM[i];
    const float h = std::max(0.0f, static_cast<float>(p.z()) - ground);
    if (!(top[i] >= h)) {
      top[i] = h;
    }
  };
  const auto c0r0 = r.pixelOf(p.x(), p.y());
  const long c0 = c0r0.first, r0 = c0r0.second;
  if (c0 >= 0) {
    mark(c0, r0);
  }
  // A disc of radius half a pixel or less reaches no other pixel's centre.
  const double radius = voxelSizeM / 2;
  if (radius <= px / 2) {
    return;
  }
  const long cLo = std::lround(std::floor((p.x() - radius - r.westM) / px));
  const long cHi = std::lround(std::floor((p.x() + radius - r.westM) / px));
  const long rLo = std::lround(std::floor((r.northM - p.y() - radius) / px));
  const long rHi = std::lround(std::floor((r.northM - p.y() + radius) / px));
  for (long row = std::max(0L, rLo); row <= std::min<long>(rHi, r.height - 1L); ++row) {
    for (long c = std::max(0L, cLo); c <= std::min<long>(cHi, r.width - 1L); ++c) {
      const double de = r.westM + (c + 0.5) * px - p.x(), dn = r.northM - (row + 0.5) * px - p.y();
      if (de * de + dn * dn <= radius * radius && !(c == c0 && row == r0)) {
        mark(c, row);
      }
    }
  }
}

// Raises `top` to the voxels of `layer`. Each task raises the tops of its own copy of the
// raster; the copies are merged by maximum, which, like the sequential pass, does not depend on
// the order of the voxels.
void markLayer(const MapRaster& r, float lowest, const VoxelProjector& project, double voxelSizeM,
               const VoxelLayer& layer, std::vector<float>& top) {
  const std::size_t n = top.size();
  tbb::combinable<std::vector<float>> tops([&] { return std::vector<float>(n, kNaN); });
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, layer.bricks().size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
        std::vector<float>& local = tops.local();
        forEachVoxelOfBricks(layer, range.begin(), range.end(),
                             [&](const VoxelIndex& v) { markVoxel(r, lowest, project(v), voxelSizeM, local); });
      });
  tops.combine_each([&](const std::vector<float>& local) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isnan(local[i]) && !(top[i] >= local[i])) {
        top[i] = local[i];
      }
    }
  });
}

} // namespace

std::pair<long, long> MapRaster::pixelOf(double eastM, double northM) const {
  const double c = std::floor((eastM - westM) / pixelSizeM);
  const double r = std::floor((this->northM - northM) / pixelSizeM);
  if (!(c >= 0 && r >= 0 && c < width && r < height)) {
    return {-1, -1};
  }
  return {static_cast<long>(c), static_cast<long>(r)};
}

MapRaster rasterizeMap(const VoxelMap& map, const MapRasterOptions& options) {
  if (!(options.pixelSizeM > 0) || !std::isfinite(options.pixelSizeM)) {
    throw ConfigurationError("map raster: pixel size must be a positive number of metres, got " +
                             std::to_string(options.pixelSizeM));
  }
  if (options.maxSidePixels < 16) {
    throw ConfigurationError("map raster: at least 16 pixels on the long side are needed, got " +
                             std::to_string(options.maxSidePixels));
  }
  const VoxelProjector project(map);
  MapRaster r;
  r.origin = project.enu.originGeodetic();
  // Extent: the voxels' centres and the terrain's cells. Minimum and maximum do not depend on the
  // order, so the parallel reduction gives the sequential result exactly.
  Extent extent;
  for (const auto& mapLayer : map.layers) {
    const VoxelLayer& layer = mapLayer.voxels;
    extent.extend(tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, layer.bricks().size(), 64), Extent{},
        [&](const tbb::blocked_range<std::size_t>& range, Extent e) {
          const auto bricks = layer.bricks();
          for (std::size_t b = range.begin(); b < range.end(); ++b) {
            // A brick whose whole box projects inside the extent so far holds no voxel that
            // could widen it: skipping it leaves the minimum and maximum as they are. (A brick of
            // few voxels is cheaper to visit than its eight corners.)
            if (bricks[b].population() <= 8 || !insideExtent(e, brickExtent(project, bricks[b]))) {
              forEachVoxelOfBricks(layer, b, b + 1, [&](const VoxelIndex& v) { e.extend(project(v)); });
            }
          }
          return e;
        },
        [](Extent a, const Extent& b) {
          a.extend(b);
          return a;
        }));
  }
  double west = extent.west, south = extent.south, east = extent.east, north = extent.north;
  const TerrainModel& terrain = map.terrain;
  if (!terrain.empty()) {
    const double cell = terrain.cellSizeM();
    west = std::min(west, terrain.firstCellEast() * cell);
    south = std::min(south, terrain.firstCellNorth() * cell);
    east = std::max(east, (terrain.firstCellEast() + static_cast<double>(terrain.columns())) * cell);
    north = std::max(north, (terrain.firstCellNorth() + static_cast<double>(terrain.rows())) * cell);
  }
  if (!(west <= east)) {
    return r;
  }
  const double longSide = std::max(east - west, north - south);
  r.pixelSizeM = std::max(options.pixelSizeM, longSide / options.maxSidePixels);
  // Whole pixels from the origin, so that the grid does not depend on the extent's rounding.
  const double px = r.pixelSizeM;
  r.westM = std::floor(west / px) * px;
  r.northM = std::ceil(north / px) * px;
  r.width = static_cast<std::uint32_t>(std::max(1.0, std::ceil((east - r.westM) / px)));
  r.height = static_cast<std::uint32_t>(std::max(1.0, std::ceil((r.northM - south) / px)));
  if (std::max(r.width, r.height) > options.maxSidePixels) { // the floor/ceil above added a pixel
    r.pixelSizeM = longSide / (options.maxSidePixels - 2);
    return rasterizeMap(map, {r.pixelSizeM, options.maxSidePixels});
  }
  const std::size_t n = std::size_t{r.width} * r.height;
  r.terrainM.assign(n, kNaN);
  float lowest = 0;
  if (!terrain.empty()) {
    lowest = terrain.heightRange()[0];
    const std::vector<double> ground = terrain.heightsAtEnuGrid(r.westM, r.northM, px, r.width, r.height);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isnan(ground[i])) {
        r.terrainM[i] = static_cast<float>(ground[i] - r.origin.heightM);
      }
    }
  }
  r.buildingM.assign(n, kNaN);
  r.canopyM.assign(n, kNaN);
  for (const auto& mapLayer : map.layers) {
    markLayer(r, lowest, project, map.frame.voxelSizeM, mapLayer.voxels,
              mapLayer.role == Layer::Building ? r.buildingM : r.canopyM);
  }
  return r;
}

namespace {

// A ColourRamp with its colours parsed once (the picture evaluates it per pixel).
struct ParsedRamp {
  double maxM = 0;
  std::vector<double> at;
  std::vector<std::array<std::uint8_t, 3>> colour;

  explicit ParsedRamp(const ColourRamp& r) : maxM(r.maxM) {
    for (const auto& [fraction, hex] : r.stops) {
      at.push_back(fraction);
      colour.push_back(hexColour(hex));
    }
  }
  std::array<std::uint8_t, 3> operator()(double heightM) const {
    const double f = maxM > 0 ? std::clamp(heightM / maxM, 0.0, 1.0) : 0.0;
    std::size_t k = 1;
    while (k + 1 < at.size() && at[k] < f) {
      ++k;
    }
    const auto& a = colour[k - 1];
    const auto& b = colour[k];
    const double span = at[k] - at[k - 1];
    const double t = span > 0 ? std::clamp((f - at[k - 1]) / span, 0.0, 1.0) : 0.0;
    std::array<std::uint8_t, 3> out{};
    for (int c = 0; c < 3; ++c) {
      out[c] = static_cast<std::uint8_t>(std::lround(a[c] + (b[c] - a[c]) * t));
    }
    return out;
  }
};

} // namespace

std::array<std::uint8_t, 3> ColourRamp::at(double heightM) const { return ParsedRamp(*this)(heightM); }

MapImage renderMapImage(const MapRaster& raster) {
  MapImage img;
  img.width = raster.width;
  img.height = raster.height;
  img.pixelSizeM = raster.pixelSizeM;
  img.origin = raster.origin;
  img.westM = raster.westM;
  img.northM = raster.northM;
  // Buildings in blues, canopy in yellow-greens: apart from each other, from the hill shade's
  // greys and from the markers' red, yellow and green (which carry a dark outline).
  img.building = {rampTop(raster.buildingM), {{0.0, "#c6dbef"}, {0.5, "#4292c6"}, {1.0, "#08306b"}}};
  img.canopy = {rampTop(raster.canopyM), {{0.0, "#d9f0a3"}, {0.5, "#41ab5d"}, {1.0, "#004529"}}};
  const EnuFrame enu(raster.origin);
  const double east = raster.westM + raster.width * raster.pixelSizeM;
  const double south = raster.northM - raster.height * raster.pixelSizeM;
  const auto corner = [&](double e, double n) {
    const Geodetic g = ecefToGeodetic(enu.toEcef({e, n, 0.0}));
    return std::pair{g.latDeg, g.lonDeg};
  };
  img.cornersLatLon = {corner(raster.westM, raster.northM), corner(east, raster.northM), corner(east, south),
                       corner(raster.westM, south)};
  if (raster.width == 0 || raster.height == 0) {
    return img;
  }
  const std::size_t rowBytes = std::size_t{raster.width} * 4;
  std::vector<std::uint8_t> rgba(rowBytes * raster.height);
  // Hill shade: Lambert reflectance of the terrain's central-difference normal under a sun at
  // azimuth 315 degrees, 45 degrees up; neighbours outside the terrain reuse the pixel itself.
  const double sunAz = 315.0 * std::numbers::pi / 180, sunEl = 45.0 * std::numbers::pi / 180;
  const Eigen::Vector3d sun(std::sin(sunAz) * std::cos(sunEl), std::cos(sunAz) * std::cos(sunEl), std::sin(sunEl));
  const auto ground = [&](long c, long r, float fallback) {
    if (c < 0 || r < 0 || c >= static_cast<long>(raster.width) || r >= static_cast<long>(raster.height)) {
      return fallback;
    }
    const float g = raster.terrainM[raster.index(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r))];
    return std::isnan(g) ? fallback : g;
  };
  const ParsedRamp buildingRamp(img.building), canopyRamp(img.canopy);
  // Each pixel on its own: rows on the TBB workers give the same bytes.
  tbb::parallel_for(std::uint32_t{0}, raster.height, [&](std::uint32_t row) {
    std::uint8_t* out = rgba.data() + row * rowBytes;
    for (std::uint32_t col = 0; col < raster.width; ++col) {
      const std::size_t i = raster.index(col, row);
      std::array<std::uint8_t, 3> rgb{};
      bool opaque = true;
      if (!std::isnan(raster.buildingM[i])) {
        rgb = buildingRamp(raster.buildingM[i]);
      } else if (!std::isnan(raster.canopyM[i])) {
        rgb = canopyRamp(raster.canopyM[i]);
      } else if (!std::isnan(raster.terrainM[i])) {
        const float g = raster.terrainM[i];
        const long c = col, r = row;
        const double dzde = (ground(c + 1, r, g) - ground(c - 1, r, g)) / (2 * raster.pixelSizeM);
        const double dzdn = (ground(c, r - 1, g) - ground(c, r + 1, g)) / (2 * raster.pixelSizeM);
        const Eigen::Vector3d normal = Eigen::Vector3d(-dzde, -dzdn, 1.0).normalized();
        const double light = 0.35 + 0.65 * std::max(0.0, normal.dot(sun)) / sun.z(); // 1 on flat ground
        const std::array<double, 3> base{222, 214, 196};                             // bare ground, light tan
        for (int k = 0; k < 3; ++k) {
          rgb[k] = static_cast<std::uint8_t>(std::clamp(std::lround(base[k] * std::min(light, 1.15)), 0L, 255L));
        }
      } else {
        opaque = false;
      }
      // Opaque colours, or fully transparent black where the map has nothing.
      std::uint8_t* px = out + std::size_t{col} * 4;
      px[0] = opaque ? rgb[0] : 0;
      px[1] = opaque ? rgb[1] : 0;
      px[2] = opaque ? rgb[2] : 0;
      px[3] = opaque ? 255 : 0;
    }
  });
  std::vector<png_bytep> rows(raster.height);
  for (std::uint32_t row = 0; row < raster.height; ++row) {
    rows[row] = rgba.data() + row * rowBytes;
  }
  if (const std::string failure = encodeRgbaPng(rows, raster.width, raster.height, img.png); !failure.empty()) {
    throw ProcessingError("map image: PNG encoding failed: " + failure);
  }
  return img;
}

} // namespace gnssray
