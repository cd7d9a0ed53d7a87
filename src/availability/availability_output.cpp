// Availability outputs: GeoTIFF through the raster module's GDAL writer (EPSG:4326, a Float32 band
// per result band, pixel centres on the grid points) and a PNG with a colour scale through cairo.
#include "gnssray/availability/availability.hpp"

#include "gnssray/core/error.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

namespace gnssray {

void writeAvailabilityGeoTiff(const std::filesystem::path& path, const AvailabilityResult& result) {
  const auto& g = result.grid;
  constexpr double kSinglePointDeg = 1e-5; // pixel size when the grid has one row or column
  GeoRaster raster;
  raster.rows = g.rows;
  raster.cols = g.cols;
  raster.pixelX = g.cols > 1 ? (g.eastDeg - g.westDeg) / (g.cols - 1) : kSinglePointDeg;
  raster.pixelY = g.rows > 1 ? (g.northDeg - g.southDeg) / (g.rows - 1) : kSinglePointDeg;
  raster.originX = g.westDeg - 0.5 * raster.pixelX;
  raster.originY = g.northDeg + 0.5 * raster.pixelY;
  raster.epsg = 4326;
  raster.bands = result.bands;
  writeGeoTiff(path, raster);
}

namespace {

/// Red (0) - yellow (0.5) - green (1).
void colourOf(double f, double& r, double& g, double& b) {
  f = std::clamp(f, 0.0, 1.0);
  r = f < 0.5 ? 0.84 : 0.84 * (1.0 - f) * 2.0 + 0.17 * (f - 0.5) * 2.0;
  g = f < 0.5 ? 0.15 + (0.75 - 0.15) * f * 2.0 : 0.75 - (0.75 - 0.63) * (f - 0.5) * 2.0;
  b = f < 0.5 ? 0.16 : 0.16 + (0.17 - 0.16) * (f - 0.5) * 2.0;
}

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

} // namespace

std::string rasterPng(const std::vector<float>& values, int rows, int cols, const PngScale& scale,
                      const std::string& title, int cellPx) {
  if (cellPx < 1 || cellPx > 64) throw ConfigurationError("raster PNG: cell size must be 1 to 64 px");
  if (rows < 1 || cols < 1 || values.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) ||
      !(scale.max > scale.min)) {
    throw ConfigurationError("raster PNG: expected rows x cols values and a scale with max > min");
  }
  constexpr int kBarW = 90;
  constexpr int kTitleH = 24;
  const int w = std::max(cols * cellPx + kBarW, 380); // room for the title
  const int h = std::max(rows * cellPx, 140) + kTitleH;
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), &cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()), &cairo_destroy);
  cairo_t* c = cr.get();
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  double r = 0, gg = 0, b = 0;
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const float v =
          values[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col)];
      if (std::isnan(v)) {
        cairo_set_source_rgb(c, 0.6, 0.6, 0.6);
      } else {
        colourOf(scale.min == 0.0 && scale.max == 1.0 ? v : (v - scale.min) / (scale.max - scale.min), r, gg, b);
        cairo_set_source_rgb(c, r, gg, b);
      }
      cairo_rectangle(c, col * cellPx, kTitleH + row * cellPx, cellPx, cellPx);
      cairo_fill(c);
    }
  }
  // Colour scale: a vertical bar, top = maximum.
  const double x0 = cols * cellPx + 12;
  const double barH = 110;
  for (int k = 0; k < 100; ++k) {
    colourOf(1.0 - k / 99.0, r, gg, b);
    cairo_set_source_rgb(c, r, gg, b);
    cairo_rectangle(c, x0, kTitleH + k * barH / 100.0, 16, barH / 100.0 + 0.5);
    cairo_fill(c);
  }
  cairo_set_source_rgb(c, 0, 0, 0);
  cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 11);
  const std::string* labels[3] = {&scale.top, &scale.middle, &scale.bottom};
  for (int k = 0; k < 3; ++k) {
    cairo_move_to(c, x0 + 22, kTitleH + 4 + k * barH / 2.0);
    cairo_show_text(c, labels[k]->c_str());
  }
  cairo_set_font_size(c, 13);
  cairo_move_to(c, 4, 16);
  cairo_show_text(c, title.c_str());
  cairo_surface_flush(surface.get());
  std::string out;
  if (cairo_surface_write_to_png_stream(surface.get(), appendBytes, &out) != CAIRO_STATUS_SUCCESS) {
    throw ProcessingError("raster PNG: encoding failed");
  }
  return out;
}

std::string availabilityPng(const AvailabilityResult& result, std::size_t bandIndex, int cellPx) {
  if (bandIndex >= result.bands.size()) throw ConfigurationError("availability PNG: no such band");
  if (cellPx < 1 || cellPx > 64) throw ConfigurationError("availability PNG: cell size must be 1 to 64 px");
  const AvailabilityBand& band = result.bands[bandIndex];
  const bool difference = band.name.find("_minus_") != std::string::npos; // -1..1 instead of 0..1
  PngScale scale;
  if (difference) {
    scale = {-1.0, 1.0, "+100 %", "0", "-100 %"};
  }
  return rasterPng(band.values, result.grid.rows, result.grid.cols, scale,
                   "availability " + band.name + " (" + std::to_string(result.epochs) + " epochs)", cellPx);
}

} // namespace gnssray
