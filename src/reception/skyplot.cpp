// Sky plots: the obstruction raster, the mask, the satellites. SVG embeds the raster as a PNG so
// the file stays small and self-contained; the PNG is drawn pixel by pixel with a 5x7 font.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/reception/sky_rays.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string_view>

namespace gnssray {

namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kSkyBackground{246, 248, 252};
constexpr Rgb kRing{190, 190, 190};
constexpr Rgb kText{40, 40, 40};
constexpr Rgb kMask{214, 39, 40};

Rgb statusColour(SignalStatus s) {
  switch (s) {
  case SignalStatus::Clear: return {31, 119, 180};
  case SignalStatus::Attenuated: return {255, 159, 28};
  case SignalStatus::Blocked: return {214, 39, 40};
  }
  return kText;
}

// Buildings grey (shallow) to black (30 m and more); foliage light green to dark green (20 m).
std::optional<Rgb> cellColour(float buildingM, float foliageM) {
  if (buildingM > 0.0f) {
    const double f = std::min(1.0, buildingM / 30.0);
    const auto v = static_cast<std::uint8_t>(150 - 130 * f);
    return Rgb{v, v, v};
  }
  if (foliageM > 0.0f) {
    const double f = std::min(1.0, foliageM / 20.0);
    return Rgb{static_cast<std::uint8_t>(184 - 160 * f), static_cast<std::uint8_t>(224 - 130 * f),
               static_cast<std::uint8_t>(168 - 140 * f)};
  }
  return std::nullopt;
}

std::string hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

class Image {
public:
  Image(int w, int h, Rgb fill) : m_w(w), m_h(h), m_px(static_cast<std::size_t>(w * h), fill) {}
  void set(int x, int y, Rgb c) {
    if (x >= 0 && y >= 0 && x < m_w && y < m_h) {
      m_px[static_cast<std::size_t>(y * m_w + x)] = c;
    }
  }
  void disc(double cx, double cy, double r, Rgb c) {
    for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y) {
      for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) <= r) {
          set(x, y, c);
        }
      }
    }
  }
  void ring(double cx, double cy, double r, double width, Rgb c, double dashDeg = 0) {
    const int steps = static_cast<int>(2 * std::numbers::pi * r * 3);
    for (int s = 0; s < steps; ++s) {
      const double a = 2 * std::numbers::pi * s / steps;
      if (dashDeg > 0 && static_cast<int>(a * 180 / std::numbers::pi / dashDeg) % 2 == 1) {
        continue;
      }
      disc(cx + r * std::sin(a), cy - r * std::cos(a), width / 2, c);
    }
  }
  void line(double x0, double y0, double x1, double y1, Rgb c) {
    const int n = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= n; ++s) {
      set(static_cast<int>(x0 + (x1 - x0) * s / n), static_cast<int>(y0 + (y1 - y0) * s / n), c);
    }
  }
  void text(int x, int y, std::string_view s, int scale, Rgb c);
  std::string png() const;
  int width() const { return m_w; }

private:
  int m_w, m_h;
  std::vector<Rgb> m_px;
};

// A 5x7 pixel font: each glyph is 7 rows of 5 bits (MSB left).
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},      {'2', {14, 17, 1, 2, 4, 8, 31}},
    {'3', {31, 2, 4, 2, 1, 17, 14}},     {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},       {'8', {14, 17, 17, 14, 17, 17, 14}},
    {'9', {14, 17, 17, 15, 1, 2, 12}},   {'A', {14, 17, 17, 31, 17, 17, 17}}, {'B', {30, 17, 17, 30, 17, 17, 30}},
    {'C', {14, 17, 16, 16, 16, 17, 14}}, {'D', {28, 18, 17, 17, 17, 18, 28}}, {'E', {31, 16, 16, 30, 16, 16, 31}},
    {'F', {31, 16, 16, 30, 16, 16, 16}}, {'G', {14, 17, 16, 23, 17, 17, 15}}, {'H', {17, 17, 17, 31, 17, 17, 17}},
    {'I', {14, 4, 4, 4, 4, 4, 14}},      {'J', {7, 2, 2, 2, 2, 18, 12}},      {'K', {17, 18, 20, 24, 20, 18, 17}},
    {'L', {16, 16, 16, 16, 16, 16, 31}}, {'M', {17, 27, 21, 21, 17, 17, 17}}, {'N', {17, 17, 25, 21, 19, 17, 17}},
    {'O', {14, 17, 17, 17, 17, 17, 14}}, {'P', {30, 17, 17, 30, 16, 16, 16}}, {'Q', {14, 17, 17, 17, 21, 18, 13}},
    {'R', {30, 17, 17, 30, 20, 18, 17}}, {'S', {15, 16, 16, 14, 1, 1, 30}},   {'T', {31, 4, 4, 4, 4, 4, 4}},
    {'U', {17, 17, 17, 17, 17, 17, 14}}, {'V', {17, 17, 17, 17, 17, 10, 4}},  {'W', {17, 17, 17, 21, 21, 21, 10}},
    {'X', {17, 17, 10, 4, 10, 17, 17}},  {'Y', {17, 17, 10, 4, 4, 4, 4}},     {'Z', {31, 1, 2, 4, 8, 16, 31}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {',', {0, 0, 0, 0, 12, 4, 8}},       {':', {0, 12, 12, 0, 12, 12, 0}},
    {'-', {0, 0, 0, 31, 0, 0, 0}},       {'+', {0, 4, 4, 31, 4, 4, 0}},       {'/', {1, 1, 2, 4, 8, 16, 16}},
    {'(', {2, 4, 8, 8, 8, 4, 2}},        {')', {8, 4, 2, 2, 2, 4, 8}},        {'=', {0, 0, 31, 0, 31, 0, 0}},
    {'_', {0, 0, 0, 0, 0, 0, 31}},       {'[', {14, 8, 8, 8, 8, 8, 14}},      {']', {14, 2, 2, 2, 2, 2, 14}},
};

void Image::text(int x, int y, std::string_view s, int scale, Rgb c) {
  for (char ch : s) {
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    for (const auto& g : kFont) {
      if (g.c != u) {
        continue;
      }
      for (int row = 0; row < 7; ++row) {
        for (int col = 0; col < 5; ++col) {
          if (g.rows[static_cast<std::size_t>(row)] & (16 >> col)) {
            for (int dy = 0; dy < scale; ++dy) {
              for (int dx = 0; dx < scale; ++dx) {
                set(x + col * scale + dx, y + row * scale + dy, c);
              }
            }
          }
        }
      }
    }
    x += 6 * scale;
  }
}

void putU32(std::string& s, std::uint32_t v) {
  for (int sh = 24; sh >= 0; sh -= 8) {
    s += static_cast<char>((v >> sh) & 0xFF);
  }
}

void chunk(std::string& out, const char* type, const std::string& data) {
  putU32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  putU32(out, static_cast<std::uint32_t>(
                  crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

std::string Image::png() const {
  std::string raw;
  raw.reserve(static_cast<std::size_t>(m_h * (1 + 3 * m_w)));
  for (int y = 0; y < m_h; ++y) {
    raw += '\0'; // filter: none
    for (int x = 0; x < m_w; ++x) {
      const Rgb& p = m_px[static_cast<std::size_t>(y * m_w + x)];
      raw += static_cast<char>(p.r);
      raw += static_cast<char>(p.g);
      raw += static_cast<char>(p.b);
    }
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string z(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 6) != Z_OK) {
    throw Error("PNG: zlib compression failed");
  }
  z.resize(size);
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  putU32(ihdr, static_cast<std::uint32_t>(m_w));
  putU32(ihdr, static_cast<std::uint32_t>(m_h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5); // 8-bit RGB, deflate, no filter, no interlace
  chunk(out, "IHDR", ihdr);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", "");
  return out;
}

// Polar geometry shared by both renderers: centre (c, c), horizon radius r.
struct Polar {
  double c, r;
  double radius(double elDeg) const { return r * (90.0 - elDeg) / 90.0; }
  double x(double azDeg, double elDeg) const { return c + radius(elDeg) * std::sin(azDeg * std::numbers::pi / 180); }
  double y(double azDeg, double elDeg) const { return c - radius(elDeg) * std::cos(azDeg * std::numbers::pi / 180); }
};

// Paints the obstruction raster inside the horizon circle of radius r about (cx, cy).
void paintRaster(Image& img, const SkyRaster& raster, double cx, double cy, double r) {
  for (int y = static_cast<int>(cy - r) - 1; y <= static_cast<int>(cy + r) + 1; ++y) {
    for (int x = static_cast<int>(cx - r) - 1; x <= static_cast<int>(cx + r) + 1; ++x) {
      const double dx = x + 0.5 - cx, dy = cy - (y + 0.5);
      const double rr = std::hypot(dx, dy);
      if (rr > r) {
        continue;
      }
      const double el = 90.0 - rr / r * 90.0;
      double az = std::atan2(dx, dy) * 180 / std::numbers::pi;
      if (az < 0) {
        az += 360;
      }
      const int ai = std::min(359, static_cast<int>(az));
      const int ei = std::clamp(static_cast<int>(el), 0, 89);
      img.set(x, y, cellColour(raster.building(ai, ei), raster.foliage(ai, ei)).value_or(kSkyBackground));
    }
  }
}

std::string base64(const std::string& in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) {
      v |= static_cast<unsigned char>(in[i + 1]) << 8;
    }
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

} // namespace

std::string renderSkyPlotSvg(const SkyPlotInput& in) {
  const int size = 640;
  const Polar p{320.0, 270.0};
  const int top = 60; // room for the titles
  Image raster(size, size, kWhite);
  paintRaster(raster, in.raster, p.c, p.c, p.r);
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
                  "xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"" +
                  std::to_string(size) + "\" height=\"" + std::to_string(size + top + 40) + "\" viewBox=\"0 0 " +
                  std::to_string(size) + " " + std::to_string(size + top + 40) +
                  "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  s += "<text x=\"10\" y=\"22\" font-size=\"15\" fill=\"#222\">" + xml(in.title) + "</text>\n";
  s += "<text x=\"10\" y=\"42\" font-size=\"12\" fill=\"#555\">" + xml(in.subtitle) + "</text>\n";
  s += "<g transform=\"translate(0," + std::to_string(top) + ")\">\n";
  s += "<image id=\"obstruction\" x=\"0\" y=\"0\" width=\"" + std::to_string(size) + "\" height=\"" +
       std::to_string(size) + "\" xlink:href=\"data:image/png;base64," + base64(raster.png()) + "\"/>\n";
  for (int el = 0; el < 90; el += 15) {
    s += "<circle cx=\"320\" cy=\"320\" r=\"" + formatFixed(p.radius(el), 1) +
         "\" fill=\"none\" stroke=\"#bbbbbb\" stroke-width=\"" + (el == 0 ? "1.5" : "0.8") + "\"/>\n";
    if (el > 0) {
      s += "<text x=\"" + formatFixed(p.c + 3, 1) + "\" y=\"" + formatFixed(p.c - p.radius(el) - 3, 1) +
           "\" font-size=\"10\" fill=\"#777\">" + std::to_string(el) + "&#176;</text>\n";
    }
  }
  s += "<circle id=\"mask\" cx=\"320\" cy=\"320\" r=\"" + formatFixed(p.radius(in.maskDeg), 1) +
       "\" fill=\"none\" stroke=\"" + hex(kMask) + "\" stroke-dasharray=\"5 4\" stroke-width=\"1\"/>\n";
  for (const auto& [label, az] : {std::pair{"N", 0}, {"E", 90}, {"S", 180}, {"W", 270}}) {
    s += "<line x1=\"320\" y1=\"320\" x2=\"" + formatFixed(p.x(az, 0), 1) + "\" y2=\"" + formatFixed(p.y(az, 0), 1) +
         "\" stroke=\"#cccccc\" stroke-width=\"0.8\"/>\n";
    s += "<text x=\"" + formatFixed(p.c + (p.r + 16) * std::sin(az * std::numbers::pi / 180) - 5, 1) + "\" y=\"" +
         formatFixed(p.c - (p.r + 16) * std::cos(az * std::numbers::pi / 180) + 5, 1) +
         "\" font-size=\"14\" font-weight=\"bold\" fill=\"#222\">" + label + "</text>\n";
  }
  for (const auto& sat : in.satellites) {
    const double x = p.x(sat.view.look.azimuthDeg, sat.view.look.elevationDeg);
    const double y = p.y(sat.view.look.azimuthDeg, sat.view.look.elevationDeg);
    s += "<g class=\"sat\" data-sat=\"" + sat.view.sat.str() + "\" data-status=\"" +
         std::string(signalStatusName(sat.signal.status)) + "\"><circle cx=\"" + formatFixed(x, 1) + "\" cy=\"" +
         formatFixed(y, 1) + "\" r=\"8\" fill=\"" + hex(statusColour(sat.signal.status)) + "\" stroke=\"" +
         (sat.signal.usable ? "#000000" : "#ffffff") + "\" stroke-width=\"2\"/><text x=\"" + formatFixed(x + 10, 1) +
         "\" y=\"" + formatFixed(y + 4, 1) + "\" font-size=\"11\" fill=\"#111\">" + sat.view.sat.str() +
         "</text></g>\n";
  }
  s += "</g>\n";
  const int ly = size + top + 24;
  int lx = 10;
  for (const auto& [name, colour] : {std::pair{"clear", statusColour(SignalStatus::Clear)},
                                     {"attenuated", statusColour(SignalStatus::Attenuated)},
                                     {"blocked", statusColour(SignalStatus::Blocked)}}) {
    s += "<circle cx=\"" + std::to_string(lx + 6) + "\" cy=\"" + std::to_string(ly - 4) + "\" r=\"6\" fill=\"" +
         hex(colour) + "\"/><text x=\"" + std::to_string(lx + 16) + "\" y=\"" + std::to_string(ly) +
         "\" font-size=\"12\">" + name + "</text>\n";
    lx += 100;
  }
  s += "<text x=\"" + std::to_string(lx) + "\" y=\"" + std::to_string(ly) +
       "\" font-size=\"12\">black ring: usable; grey-black: buildings; green: foliage (darker = deeper); dashed: "
       "mask</text>\n</svg>\n";
  return s;
}

std::string renderSkyPlotPng(const SkyPlotInput& in, int sizePx) {
  if (sizePx < 200 || sizePx > 8000) {
    throw ConfigurationError("sky plot size must be between 200 and 8000 pixels");
  }
  const int top = sizePx / 10;
  Image img(sizePx, sizePx + top, kWhite);
  const double r = sizePx * 0.42;
  const Polar p{sizePx / 2.0, r};
  const double cy = sizePx / 2.0 + top;
  paintRaster(img, in.raster, p.c, cy, r);
  const int scale = std::max(1, sizePx / 360);
  img.text(8, 6, in.title, scale, kText);
  img.text(8, 6 + 10 * scale, in.subtitle, scale, {90, 90, 90});
  for (int el = 0; el < 90; el += 15) {
    img.ring(p.c, cy, p.radius(el), el == 0 ? 2.0 : 1.0, kRing);
  }
  img.ring(p.c, cy, p.radius(in.maskDeg), 1.5, kMask, 4.0);
  for (const auto& [label, az] : {std::pair{"N", 0}, {"E", 90}, {"S", 180}, {"W", 270}}) {
    const double a = az * std::numbers::pi / 180;
    img.line(p.c, cy, p.c + r * std::sin(a), cy - r * std::cos(a), kRing);
    img.text(static_cast<int>(p.c + (r + 10 * scale) * std::sin(a) - 3 * scale),
             static_cast<int>(cy - (r + 10 * scale) * std::cos(a) - 3 * scale), label, scale + 1, kText);
  }
  for (const auto& sat : in.satellites) {
    const double x = p.x(sat.view.look.azimuthDeg, sat.view.look.elevationDeg);
    const double y = p.y(sat.view.look.azimuthDeg, sat.view.look.elevationDeg) - p.c + cy;
    const double rad = 4.0 + 2.0 * scale;
    img.disc(x, y, rad + 1.5, sat.signal.usable ? Rgb{0, 0, 0} : kWhite);
    img.disc(x, y, rad, statusColour(sat.signal.status));
    img.text(static_cast<int>(x + rad + 3), static_cast<int>(y - 3 * scale), sat.view.sat.str(), scale, kText);
  }
  return img.png();
}

} // namespace gnssray
