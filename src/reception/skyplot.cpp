// Sky plots through cairo: one routine draws the titles, the obstruction raster, the rings, the
// mask, the satellites and the legend on any cairo context; SVG, PDF and PNG differ only in the
// surface it draws on. Everything is laid out on a nominal 720 x 864 canvas and scaled to the
// requested width, so every size and format shows the same picture. Text uses cairo's toy font
// API with "DejaVu Sans" (fonts-dejavu-core), which cairo resolves through fontconfig.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/reception/sky_rays.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <string_view>

namespace gnssray {

namespace {

// The nominal canvas (layout units); see the layout in sky_rays.hpp.
constexpr double kWidth = 720.0;
constexpr double kHeight = 1.2 * kWidth;
constexpr double kZenithX = 0.5 * kWidth;
constexpr double kZenithY = 0.63 * kWidth;
constexpr double kHorizonR = 0.42 * kWidth;
constexpr double kMargin = 16.0; // nothing is drawn closer to the left and right edges
constexpr double kLegendTop = 790.0;
constexpr const char* kFont = "DejaVu Sans";

struct Rgb {
  std::uint8_t r, g, b;
};

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kSkyBackground{246, 248, 252};
constexpr Rgb kRing{178, 182, 190};
constexpr Rgb kSpoke{205, 208, 214};
constexpr Rgb kText{34, 34, 34};
constexpr Rgb kSoftText{96, 96, 96};
constexpr Rgb kScaleText{120, 120, 120};
constexpr Rgb kMask{214, 39, 40};

Rgb statusColour(SignalStatus s) {
  switch (s) {
  case SignalStatus::Clear: return {31, 119, 180};
  case SignalStatus::Attenuated: return {255, 159, 28};
  case SignalStatus::Blocked: return {214, 39, 40};
  }
  return kText;
}

// Buildings grey (shallow) to near black (30 m and more); foliage light green to dark green
// (20 m). Both are linear in the depth up to the cap, so the legend's gradients are exact.
constexpr double kBuildingCapM = 30.0;
constexpr double kFoliageCapM = 20.0;
Rgb buildingColour(double f) {
  const auto v = static_cast<std::uint8_t>(150 - 130 * f);
  return {v, v, v};
}
Rgb foliageColour(double f) {
  return {static_cast<std::uint8_t>(184 - 160 * f), static_cast<std::uint8_t>(224 - 130 * f),
          static_cast<std::uint8_t>(168 - 140 * f)};
}
std::optional<Rgb> cellColour(float buildingM, float foliageM) {
  if (buildingM > 0.0f) {
    return buildingColour(std::min(1.0, buildingM / kBuildingCapM));
  }
  if (foliageM > 0.0f) {
    return foliageColour(std::min(1.0, foliageM / kFoliageCapM));
  }
  return std::nullopt;
}

void setColour(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

double radiusOf(double elDeg) { return kHorizonR * (90.0 - elDeg) / 90.0; }
double xOf(double azDeg, double radius) { return kZenithX + radius * std::sin(azDeg * std::numbers::pi / 180); }
double yOf(double azDeg, double radius) { return kZenithY - radius * std::cos(azDeg * std::numbers::pi / 180); }

void setFont(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

// The horizontal room a string takes, ink and advance (layout units, current font).
double textWidth(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return std::max(e.x_advance, e.x_bearing + e.width);
}

// Draws `s` with its baseline starting at (x, y); with a halo, a white outline first keeps it
// readable over the raster and the rings.
void drawText(cairo_t* cr, double x, double y, const std::string& s, Rgb colour, bool halo = false) {
  cairo_move_to(cr, x, y);
  if (halo) {
    cairo_text_path(cr, s.c_str());
    setColour(cr, kWhite);
    cairo_set_line_width(cr, 3.0);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke_preserve(cr);
    setColour(cr, colour);
    cairo_fill(cr);
    return;
  }
  setColour(cr, colour);
  cairo_show_text(cr, s.c_str());
}

// Draws `s` centred on (x, y), by its ink.
void drawCentred(cairo_t* cr, double x, double y, const std::string& s, Rgb colour, bool halo = false) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  drawText(cr, x - e.x_bearing - e.width / 2, y - e.y_bearing - e.height / 2, s, colour, halo);
}

// Splits `s` into lines no wider than `width`: at spaces, and when `breakWords`, inside a word
// too long for a line (between UTF-8 characters). Empty when a word does not fit and may not
// be broken.
std::vector<std::string> wrapText(cairo_t* cr, std::string_view s, double width, bool breakWords) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t end = std::min(s.find(' ', pos), s.size());
    std::string word(s.substr(pos, end - pos));
    pos = end + 1;
    if (word.empty()) {
      continue;
    }
    if (const std::string joined = line.empty() ? word : line + " " + word; textWidth(cr, joined) <= width) {
      line = joined;
      continue;
    }
    if (!line.empty()) {
      lines.push_back(line);
      line.clear();
    }
    while (textWidth(cr, word) > width) {
      if (!breakWords) {
        return {};
      }
      // The longest prefix that fits, at least one character.
      std::size_t cut = 0;
      for (std::size_t i = 1; i <= word.size(); ++i) {
        if (i < word.size() && (static_cast<unsigned char>(word[i]) & 0xC0) == 0x80) {
          continue; // inside a UTF-8 sequence
        }
        if (cut > 0 && textWidth(cr, word.substr(0, i)) > width) {
          break;
        }
        cut = i;
      }
      lines.push_back(word.substr(0, cut));
      word.erase(0, cut);
    }
    line = word;
  }
  if (!line.empty()) {
    lines.push_back(line);
  }
  return lines;
}

struct FittedText {
  double size = 0.0;
  std::vector<std::string> lines;
};

// The largest font size, from `preferred` down, at which `s` fits a box `width` wide and
// `height` tall (lines 1.2 x the size apart): first wrapping at spaces only, down to 70 % of the
// preferred size; then also breaking words, shrinking as far as needed, so any text fits and
// nothing is ever cut at the edge.
constexpr double kLinePitch = 1.2;
FittedText fitText(cairo_t* cr, const std::string& s, double width, double height, double preferred, bool bold) {
  for (const bool breakWords : {false, true}) {
    const double floor = breakWords ? 0.5 : 0.7 * preferred;
    for (double size = preferred; size >= floor; size *= 0.95) {
      setFont(cr, size, bold);
      auto lines = wrapText(cr, s, width, breakWords);
      const bool wrapped = !lines.empty() || s.find_first_not_of(' ') == std::string::npos;
      if (wrapped && static_cast<double>(lines.size()) * kLinePitch * size <= height) {
        return {size, std::move(lines)};
      }
    }
  }
  setFont(cr, 0.5, bold);
  return {0.5, wrapText(cr, s, width, true)};
}

// Draws the fitted lines from `top` down; returns the bottom.
double drawLines(cairo_t* cr, const FittedText& t, double top, bool bold, Rgb colour) {
  setFont(cr, t.size, bold);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  double baseline = top + fe.ascent;
  for (const auto& line : t.lines) {
    drawText(cr, kMargin, baseline, line, colour);
    baseline += kLinePitch * t.size;
  }
  return top + kLinePitch * t.size * static_cast<double>(t.lines.size());
}

// The title (bold, up to two lines at its full size) and below it the subtitle, in what room is
// left of the header band (the top 0.13 of the width).
void drawTitles(cairo_t* cr, const SkyPlotInput& in) {
  constexpr double kTop = 12.0, kHeaderBottom = 0.13 * kWidth - 2.0, kTitleSize = 18.0, kGap = 4.0;
  const double width = kWidth - 2 * kMargin;
  const double y =
      drawLines(cr, fitText(cr, in.title, width, 2 * kLinePitch * kTitleSize, kTitleSize, true), kTop, true, kText) +
      kGap;
  drawLines(cr, fitText(cr, in.subtitle, width, kHeaderBottom - y, 13.0, false), y, false, kSoftText);
}

// The obstruction raster as an image of `pxPerUnit` pixels per layout unit covering the horizon
// disc, painted clipped to it: each pixel takes the colour of the 1 deg cell its centre falls in.
void drawRaster(cairo_t* cr, const SkyRaster& raster, double pxPerUnit) {
  const double x0 = std::floor((kZenithX - kHorizonR) * pxPerUnit) / pxPerUnit;
  const double y0 = std::floor((kZenithY - kHorizonR) * pxPerUnit) / pxPerUnit;
  const int n = static_cast<int>(std::ceil(2 * kHorizonR * pxPerUnit)) + 2;
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> img(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, n, n), &cairo_surface_destroy);
  if (cairo_surface_status(img.get()) != CAIRO_STATUS_SUCCESS) {
    throw ProcessingError("sky plot: cannot allocate the " + std::to_string(n) + " px raster image");
  }
  cairo_surface_flush(img.get());
  unsigned char* data = cairo_image_surface_get_data(img.get());
  const int stride = cairo_image_surface_get_stride(img.get());
  for (int j = 0; j < n; ++j) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(j) * stride);
    for (int i = 0; i < n; ++i) {
      const double dx = x0 + (i + 0.5) / pxPerUnit - kZenithX;
      const double dy = kZenithY - (y0 + (j + 0.5) / pxPerUnit);
      const double rr = std::hypot(dx, dy);
      std::optional<Rgb> c;
      if (rr <= kHorizonR) {
        double az = std::atan2(dx, dy) * 180 / std::numbers::pi;
        if (az < 0) {
          az += 360;
        }
        const int ai = std::min(359, static_cast<int>(az));
        const int ei = std::clamp(static_cast<int>(90.0 - rr / kHorizonR * 90.0), 0, 89);
        c = cellColour(raster.building(ai, ei), raster.foliage(ai, ei));
      }
      // Cairo's ARGB32: premultiplied, native-endian 0xAARRGGBB; transparent where the sky is open.
      row[i] = c ? 0xFF000000u | (std::uint32_t{c->r} << 16) | (std::uint32_t{c->g} << 8) | c->b : 0u;
    }
  }
  cairo_surface_mark_dirty(img.get());
  cairo_save(cr);
  cairo_arc(cr, kZenithX, kZenithY, kHorizonR, 0, 2 * std::numbers::pi);
  cairo_clip(cr);
  cairo_translate(cr, x0, y0);
  cairo_scale(cr, 1 / pxPerUnit, 1 / pxPerUnit);
  cairo_set_source_surface(cr, img.get(), 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
}

std::string degrees(double v) { return formatFixed(v, v == std::round(v) ? 0 : 1) + "\u00b0"; }

void drawGrid(cairo_t* cr, double maskDeg) {
  // Spokes every 30 deg of azimuth, rings every 15 deg of elevation (the horizon heavier).
  setColour(cr, kSpoke);
  cairo_set_line_width(cr, 0.7);
  for (int az = 0; az < 360; az += 30) {
    cairo_move_to(cr, kZenithX, kZenithY);
    cairo_line_to(cr, xOf(az, kHorizonR), yOf(az, kHorizonR));
  }
  cairo_stroke(cr);
  setColour(cr, kRing);
  for (int el = 0; el < 90; el += 15) {
    cairo_set_line_width(cr, el == 0 ? 1.6 : 0.8);
    cairo_new_sub_path(cr);
    cairo_arc(cr, kZenithX, kZenithY, radiusOf(el), 0, 2 * std::numbers::pi);
    cairo_stroke(cr);
  }
  // The mask, dashed.
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  setColour(cr, kMask);
  cairo_set_line_width(cr, 1.4);
  cairo_new_sub_path(cr);
  cairo_arc(cr, kZenithX, kZenithY, radiusOf(maskDeg), 0, 2 * std::numbers::pi);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  // Elevation labels beside the north spoke, azimuth labels outside the horizon.
  setFont(cr, 10.0, false);
  for (int el = 15; el < 90; el += 15) {
    drawText(cr, kZenithX + 4, kZenithY - radiusOf(el) - 3, degrees(el), kScaleText, true);
  }
  for (int az = 0; az < 360; az += 30) {
    if (az % 90 == 0) {
      static constexpr const char* kCompass[] = {"N", "E", "S", "W"};
      setFont(cr, 17.0, true);
      drawCentred(cr, xOf(az, kHorizonR + 19), yOf(az, kHorizonR + 19), kCompass[az / 90], kText);
    } else {
      setFont(cr, 10.5, false);
      drawCentred(cr, xOf(az, kHorizonR + 16), yOf(az, kHorizonR + 16), degrees(az), kScaleText);
    }
  }
}

constexpr double kSatRadius = 8.0;

// A satellite marker: the status colour, ringed black when usable and white when not.
void drawMarker(cairo_t* cr, double x, double y, Rgb fill, bool usable) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, kSatRadius, 0, 2 * std::numbers::pi);
  setColour(cr, fill);
  cairo_fill_preserve(cr);
  setColour(cr, usable ? Rgb{0, 0, 0} : kWhite);
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
}

void drawSatellites(cairo_t* cr, const std::vector<SatelliteRay>& sats) {
  for (const auto& sat : sats) {
    const double d = radiusOf(sat.view.look.elevationDeg);
    drawMarker(cr, xOf(sat.view.look.azimuthDeg, d), yOf(sat.view.look.azimuthDeg, d), statusColour(sat.signal.status),
               sat.signal.usable);
  }
  // Labels after every marker, so no marker hides a label; to the left near the right edge.
  setFont(cr, 11.0, false);
  for (const auto& sat : sats) {
    const double d = radiusOf(sat.view.look.elevationDeg);
    const double x = xOf(sat.view.look.azimuthDeg, d), y = yOf(sat.view.look.azimuthDeg, d);
    const std::string label = sat.view.sat.str();
    const double w = textWidth(cr, label);
    const double lx = x + kSatRadius + 3 + w <= kWidth - kMargin ? x + kSatRadius + 3 : x - kSatRadius - 3 - w;
    drawText(cr, lx, y + 4, label, kText, true);
  }
}

// One legend entry: a symbol `symbolWidth` wide drawn by `symbol(x, yMid)`, then its text.
struct LegendItem {
  double symbolWidth;
  std::function<void(double, double)> symbol;
  std::string text;
};

// A row of entries centred at `yMid`, scaled down as a whole should it be wider than the page.
void drawLegendRow(cairo_t* cr, const std::vector<LegendItem>& items, double yMid) {
  constexpr double kGap = 6.0, kSpacing = 22.0;
  setFont(cr, 12.0, false);
  double width = 0;
  for (const auto& item : items) {
    width += item.symbolWidth + kGap + textWidth(cr, item.text);
  }
  width += kSpacing * static_cast<double>(items.size() - 1);
  const double scale = std::min(1.0, (kWidth - 2 * kMargin) / width);
  cairo_save(cr);
  cairo_translate(cr, kWidth / 2, yMid);
  cairo_scale(cr, scale, scale);
  double x = -width / 2;
  for (const auto& item : items) {
    item.symbol(x, 0.0);
    x += item.symbolWidth + kGap;
    drawText(cr, x, 4.3, item.text, kText);
    x += textWidth(cr, item.text) + kSpacing;
  }
  cairo_restore(cr);
}

void drawLegend(cairo_t* cr, double maskDeg) {
  const auto marker = [cr](Rgb fill, bool usable) {
    return [cr, fill, usable](double x, double y) { drawMarker(cr, x + kSatRadius + 1, y, fill, usable); };
  };
  const double markerWidth = 2 * kSatRadius + 2;
  drawLegendRow(cr,
                {{markerWidth, marker(statusColour(SignalStatus::Clear), false), "clear"},
                 {markerWidth, marker(statusColour(SignalStatus::Attenuated), false), "attenuated"},
                 {markerWidth, marker(statusColour(SignalStatus::Blocked), false), "blocked"},
                 {markerWidth, marker({200, 200, 200}, true), "usable (ringed black)"}},
                kLegendTop + 18);
  const auto gradient = [cr](Rgb (*colour)(double)) {
    return [cr, colour](double x, double y) {
      std::unique_ptr<cairo_pattern_t, decltype(&cairo_pattern_destroy)> g(cairo_pattern_create_linear(x, 0, x + 44, 0),
                                                                           &cairo_pattern_destroy);
      for (const double f : {0.0, 1.0}) {
        const Rgb c = colour(f);
        cairo_pattern_add_color_stop_rgb(g.get(), f, c.r / 255.0, c.g / 255.0, c.b / 255.0);
      }
      cairo_rectangle(cr, x, y - 6, 44, 12);
      cairo_set_source(cr, g.get());
      cairo_fill(cr);
    };
  };
  const auto maskLine = [cr](double x, double y) {
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0.0);
    setColour(cr, kMask);
    cairo_set_line_width(cr, 1.4);
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, x + 26, y);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
  };
  drawLegendRow(cr,
                {{44, gradient(buildingColour), "buildings, depth 0\u201330 m"},
                 {44, gradient(foliageColour), "foliage, depth 0\u201320 m"},
                 {26, maskLine, "elevation mask " + degrees(maskDeg)}},
                kLegendTop + 46);
}

// The whole picture on `cr`, in layout units (the caller scales them to the surface).
void drawSkyPlot(cairo_t* cr, const SkyPlotInput& in, double rasterPxPerUnit) {
  setColour(cr, kWhite);
  cairo_paint(cr);
  drawTitles(cr, in);
  cairo_arc(cr, kZenithX, kZenithY, kHorizonR, 0, 2 * std::numbers::pi);
  setColour(cr, kSkyBackground);
  cairo_fill(cr);
  drawRaster(cr, in.raster, rasterPxPerUnit);
  drawGrid(cr, in.maskDeg);
  drawSatellites(cr, in.satellites);
  drawLegend(cr, in.maskDeg);
}

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void check(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw ProcessingError(std::string("sky plot: ") + what + ": " + cairo_status_to_string(status));
  }
}

} // namespace

std::string renderSkyPlot(const SkyPlotInput& in, SkyPlotFormat format, int sizePx) {
  if (sizePx < 200 || sizePx > 8000) {
    throw ConfigurationError("sky plot size must be between 200 and 8000 pixels, got " + std::to_string(sizePx));
  }
  constexpr auto kCells = static_cast<std::size_t>(SkyRaster::kAzCells * SkyRaster::kElCells);
  if (in.raster.buildingDepthM.size() != kCells || in.raster.foliageDepthM.size() != kCells) {
    throw ProcessingError("sky plot: the obstruction raster holds " + std::to_string(in.raster.buildingDepthM.size()) +
                          " building and " + std::to_string(in.raster.foliageDepthM.size()) +
                          " foliage cells, expected 360 x 90 = 32400 of each (see skyRaster())");
  }
  const double scale = sizePx / kWidth;
  const int height = static_cast<int>(std::lround(1.2 * sizePx));
  std::string out;
  using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
  SurfacePtr surface(nullptr, &cairo_surface_destroy);
  switch (format) {
  case SkyPlotFormat::Png: surface.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, sizePx, height)); break;
  case SkyPlotFormat::Svg:
    surface.reset(cairo_svg_surface_create_for_stream(appendBytes, &out, sizePx, height));
    cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_USER);
    break;
  case SkyPlotFormat::Pdf:
    surface.reset(cairo_pdf_surface_create_for_stream(appendBytes, &out, sizePx, height));
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE, in.title.c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR, "gnssray skyplot");
    // No creation date (cairo leaves it out when it is empty): the same plot, the same bytes.
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATE_DATE, "");
    break;
  }
  check(cairo_surface_status(surface.get()), "cannot create the drawing surface");
  {
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()), &cairo_destroy);
    // Unhinted metrics: text is laid out identically at every size and in every format.
    std::unique_ptr<cairo_font_options_t, decltype(&cairo_font_options_destroy)> fo(cairo_font_options_create(),
                                                                                    &cairo_font_options_destroy);
    cairo_font_options_set_hint_metrics(fo.get(), CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(fo.get(), CAIRO_HINT_STYLE_SLIGHT);
    cairo_set_font_options(cr.get(), fo.get());
    cairo_scale(cr.get(), scale, scale);
    // The PNG's raster matches its pixels; vector formats embed it at 2 px per layout unit.
    drawSkyPlot(cr.get(), in, format == SkyPlotFormat::Png ? scale : 2.0);
    check(cairo_status(cr.get()), "drawing failed");
  }
  if (format == SkyPlotFormat::Png) {
    check(cairo_surface_write_to_png_stream(surface.get(), appendBytes, &out), "PNG encoding failed");
  } else {
    cairo_surface_finish(surface.get());
    check(cairo_surface_status(surface.get()), "writing failed");
  }
  return out;
}

} // namespace gnssray
