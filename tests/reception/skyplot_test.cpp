// Sky rays, the obstruction raster and the sky-plot files on the wall scene: a 10 m wall whose
// near face is 20 m north of the receiver (top edge at atan(10/20) = 26.57 deg, the far face at
// atan(10/22) = 24.4 deg), 40 m wide (+/-45 deg of azimuth at the near face).
#include "gnssray/core/error.hpp"
#include "gnssray/reception/sky_rays.hpp"
#include "gnssray/scene/scene.hpp"

#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <ostream>

using namespace gnssray;

namespace {

struct WallFixture {
  SceneLayers scene;
  VoxelRaycaster caster;
  EnuFrame receiver;
  WallFixture()
      : scene(voxelizeScene(SceneRequest{"wall", {}, 0.25, 0.5, false, 1}, defaultSceneOrigin(), 0.5)),
        caster(scene.frame, scene.layer(Layer::Building), scene.layer(Layer::Foliage)),
        receiver(ecefToGeodetic(scene.enu.toEcef({0.0, 0.0, 1.0}))) {}
};

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

// Decodes a PNG held in memory with cairo's own reader.
SurfacePtr decodePng(const std::string& png) {
  struct Reader {
    const std::string* data;
    std::size_t pos = 0;
  } reader{&png};
  const auto read = [](void* closure, unsigned char* out, unsigned int length) {
    auto* r = static_cast<Reader*>(closure);
    if (r->pos + length > r->data->size()) {
      return CAIRO_STATUS_READ_ERROR;
    }
    std::memcpy(out, r->data->data() + r->pos, length);
    r->pos += length;
    return CAIRO_STATUS_SUCCESS;
  };
  SurfacePtr s(cairo_image_surface_create_from_png_stream(read, &reader), &cairo_surface_destroy);
  cairo_surface_flush(s.get());
  return s;
}

struct Pixel {
  int r, g, b;
  bool operator==(const Pixel&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Pixel& p) {
  return os << "(" << p.r << "," << p.g << "," << p.b << ")";
}

// The pixel (x, y) of a decoded RGB24 image (cairo keeps 0x00RRGGBB in native-endian words).
Pixel pixelAt(cairo_surface_t* s, int x, int y) {
  const unsigned char* row =
      cairo_image_surface_get_data(s) + static_cast<std::ptrdiff_t>(y) * cairo_image_surface_get_stride(s);
  std::uint32_t v = 0;
  std::memcpy(&v, row + 4 * x, 4);
  return {static_cast<int>((v >> 16) & 0xFF), static_cast<int>((v >> 8) & 0xFF), static_cast<int>(v & 0xFF)};
}

// The documented projection (sky_rays.hpp), written out independently of the renderer: width S,
// zenith at (0.5 S, 0.63 S), horizon radius 0.42 S, distance from the zenith linear in 90 - el.
struct Projected {
  double x, y;
};
Projected project(int sizePx, double azDeg, double elDeg) {
  const double d = 0.42 * sizePx * (90.0 - elDeg) / 90.0;
  const double a = azDeg * std::numbers::pi / 180.0;
  return {0.5 * sizePx + d * std::sin(a), 0.63 * sizePx - d * std::cos(a)};
}

SatelliteView viewAt(const EnuFrame& rx, SatId sat, double azDeg, double elDeg) {
  SatelliteView v;
  v.sat = sat;
  v.apparentEcef = rx.toEcef(20000e3 * enuUnitVector(azDeg, elDeg));
  v.look = lookAngles(rx, v.apparentEcef);
  return v;
}

// The wall scene's sky with three satellites: G01 behind the wall (blocked), R02 south (clear),
// and E03 east, given the attenuated status by hand (the wall scene has no foliage) so that all
// three status colours are on the picture.
SkyPlotInput wallPlot(const WallFixture& f) {
  SkyPlotInput in;
  in.raster = skyRaster(f.caster, f.receiver, 1);
  in.title = "wall test";
  in.subtitle = "synthetic";
  const VoxelSumModel model;
  in.satellites =
      castSatelliteRays(f.caster, model, f.receiver.originEcef(),
                        {viewAt(f.receiver, {'G', 1}, 0.0, 10.0), viewAt(f.receiver, {'R', 2}, 180.0, 30.0)});
  SatelliteRay e03;
  e03.view = viewAt(f.receiver, {'E', 3}, 100.0, 60.0);
  e03.signal.status = SignalStatus::Attenuated;
  in.satellites.push_back(e03);
  return in;
}

// The status colours as the header documents them.
constexpr Pixel kClear{0x1f, 0x77, 0xb4}, kAttenuated{0xff, 0x9f, 0x1c}, kBlocked{0xd6, 0x27, 0x28};
constexpr Pixel kWhitePx{255, 255, 255};

bool isWhiteRow(cairo_surface_t* s, int y) {
  for (int x = 0; x < cairo_image_surface_get_width(s); ++x) {
    if (!(pixelAt(s, x, y) == kWhitePx)) {
      return false;
    }
  }
  return true;
}

} // namespace

TEST(SkyRaster, WallShadowMatchesItsGeometry) {
  const WallFixture f;
  const SkyRaster r = skyRaster(f.caster, f.receiver, 2);
  constexpr double kDeg = 180.0 / std::numbers::pi;
  // The receiver stands 1 m above the wall's foot: the top edge is 9 m up at 20-22 m. Voxels
  // quantise the wall by up to one voxel diagonal (0.87 m) outward; allow 2.5 deg either side.
  const double top = std::atan(9.0 / 22.0) * kDeg; // lowest edge angle of the top (far face)
  const double topNear = std::atan(9.9 / 20.0) * kDeg;
  int checked = 0;
  for (int az : {350, 355, 0, 5, 10}) {
    for (int el = 0; el < 90; ++el) {
      const double c = el + 0.5;
      if (c < top - 2.5) {
        EXPECT_GT(r.building(az, el), 0.0f) << "az " << az << " el " << el;
        ++checked;
      } else if (c > topNear + 2.5) {
        EXPECT_EQ(r.building(az, el), 0.0f) << "az " << az << " el " << el;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 400);
  // Behind the receiver (south) the sky is open at every elevation.
  for (int el = 0; el < 90; ++el) {
    EXPECT_EQ(r.building(180, el), 0.0f);
    EXPECT_EQ(r.foliage(180, el), 0.0f);
  }
  // A low ray through the whole 2 m thickness crosses about 2 m of wall (within 1.5 voxels).
  EXPECT_NEAR(r.building(0, 2), 2.0 / std::cos(2.5 / kDeg), 0.75);
}

TEST(SkyPlot, RaysOfTheWallScene) {
  const WallFixture f;
  const SkyPlotInput in = wallPlot(f);
  ASSERT_EQ(in.satellites.size(), 3U);
  EXPECT_EQ(in.satellites[0].signal.status, SignalStatus::Blocked);
  EXPECT_GT(in.satellites[0].ray[Layer::Building].voxels, 0U);
  EXPECT_EQ(in.satellites[1].signal.status, SignalStatus::Clear);
  const VoxelSumModel model;
  const std::vector<SatelliteRay> cast(in.satellites.begin(), in.satellites.begin() + 2);
  const std::string csv = formatRaysCsv(cast, model);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "sat,az_deg,el_deg,building_voxels,foliage_voxels,building_depth_m,"
                                           "foliage_depth_m,alpha,atten_db,status,usable");
  EXPECT_NE(csv.find("\nR02,180.0000,30.0000,0,0,0.000,0.000,0.000,,clear,1\n"), std::string::npos) << csv;
}

// The PNG decodes to the documented size, each satellite's marker has its status colour at the
// position the documented projection gives, the wall's shadow is grey and the open sky is not.
TEST(SkyPlot, PngShowsSatellitesAndRasterWhereTheProjectionSays) {
  const WallFixture f;
  const SkyPlotInput in = wallPlot(f);
  for (const int size : {400, 720}) {
    const std::string png = renderSkyPlot(in, SkyPlotFormat::Png, size);
    ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    const SurfacePtr img = decodePng(png);
    ASSERT_EQ(cairo_surface_status(img.get()), CAIRO_STATUS_SUCCESS);
    ASSERT_EQ(cairo_image_surface_get_format(img.get()), CAIRO_FORMAT_RGB24); // RGB, no alpha
    EXPECT_EQ(cairo_image_surface_get_width(img.get()), size);
    EXPECT_EQ(cairo_image_surface_get_height(img.get()), static_cast<int>(std::lround(1.2 * size)));
    // A marker is a disc of radius 8/720 S (4.4 px at 400): the pixel holding its centre is
    // inside the solid fill, so its colour is exact (no anti-aliasing tolerance needed).
    const std::pair<SatId, Pixel> expected[] = {{{'G', 1}, kBlocked}, {{'R', 2}, kClear}, {{'E', 3}, kAttenuated}};
    for (const auto& [wanted, colour] : expected) {
      const SatId sat = wanted; // a copy: clang 14 cannot capture a structured binding
      const auto it = std::find_if(in.satellites.begin(), in.satellites.end(),
                                   [&](const SatelliteRay& r) { return r.view.sat == sat; });
      ASSERT_NE(it, in.satellites.end());
      const Projected p = project(size, it->view.look.azimuthDeg, it->view.look.elevationDeg);
      EXPECT_EQ(pixelAt(img.get(), static_cast<int>(p.x), static_cast<int>(p.y)), colour)
          << sat.str() << " at " << p.x << "," << p.y << ", size " << size;
    }
    // The wall's shadow (az 20, el 8: inside the +/-45 deg, below its 23 deg edge) is a grey of the
    // building ramp (150 shallow to 20 deep); the open sky south-west (az 195, el 38, clear of
    // rings, spokes and labels) is the sky background.
    ASSERT_GT(in.raster.building(20, 8), 0.0f);
    const Projected shadow = project(size, 20.5, 8.5);
    const Pixel grey = pixelAt(img.get(), static_cast<int>(shadow.x), static_cast<int>(shadow.y));
    EXPECT_TRUE(grey.r == grey.g && grey.g == grey.b && grey.r >= 20 && grey.r <= 150) << grey;
    const Projected open = project(size, 195.0, 38.0);
    EXPECT_EQ(pixelAt(img.get(), static_cast<int>(open.x), static_cast<int>(open.y)), (Pixel{246, 248, 252}));
  }
}

// A title and subtitle far wider than the picture are wrapped or shrunk, never cut: nothing is
// drawn in the left and right margins (16/720 of the width, checked 1 px inside), the text stays
// in the header band (the top 0.13 S: the rows below it, down to the north label, stay white),
// and the wrapped title takes more than one line.
TEST(SkyPlot, LongTitlesFitTheWidth) {
  const WallFixture f;
  SkyPlotInput in = wallPlot(f);
  std::string words;
  for (int i = 0; i < 4; ++i) {
    words += "Receiver WP" + std::to_string(i) + " above the pipeline clearing, ";
  }
  constexpr int kSize = 400;
  std::string path = "/a/very/long/path/without/any/space/";
  while (path.size() < 260) {
    path += "orbits_igs_final_2026_week2400/";
  }
  for (const auto& [title, subtitle] :
       {std::pair{words, std::string("short")}, std::pair{path, path}, std::pair{words, words + path}}) {
    in.title = title;
    in.subtitle = subtitle;
    // The check is not vacuous: at the header's nominal 18/720 S bold, cairo measures the title
    // (DejaVu Sans) over twice as wide as the picture: it cannot stay on two lines at that size.
    const SurfacePtr probe(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1), &cairo_surface_destroy);
    const std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(probe.get()), &cairo_destroy);
    cairo_select_font_face(cr.get(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr.get(), 18.0 * kSize / 720.0);
    cairo_text_extents_t e;
    cairo_text_extents(cr.get(), title.c_str(), &e);
    ASSERT_GT(e.width, 2.0 * kSize);

    const SurfacePtr img = decodePng(renderSkyPlot(in, SkyPlotFormat::Png, kSize));
    ASSERT_EQ(cairo_surface_status(img.get()), CAIRO_STATUS_SUCCESS);
    const int h = cairo_image_surface_get_height(img.get());
    const int margin = static_cast<int>(16.0 * kSize / 720.0) - 1;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < margin; ++x) {
        ASSERT_EQ(pixelAt(img.get(), x, y), kWhitePx) << "left margin x " << x << " y " << y;
        ASSERT_EQ(pixelAt(img.get(), kSize - 1 - x, y), kWhitePx) << "right margin x " << kSize - 1 - x << " y " << y;
      }
    }
    // The north label's top is about 0.21 S - 26/720 S = 0.174 S down.
    for (int y = static_cast<int>(std::ceil(0.13 * kSize)); y < static_cast<int>(0.165 * kSize); ++y) {
      EXPECT_TRUE(isWhiteRow(img.get(), y)) << "row " << y << " below the header";
    }
    // Title lines: runs of inked rows in the header separated by white rows.
    int runs = 0;
    bool inRun = false;
    for (int y = 0; y < static_cast<int>(0.13 * kSize); ++y) {
      const bool white = isWhiteRow(img.get(), y);
      runs += !white && !inRun ? 1 : 0;
      inRun = !white;
    }
    EXPECT_GE(runs, 3) << "title on two lines and the subtitle below";
  }
}

// The SVG and PDF are complete documents of the documented size (the SVG's XML is parsed by the
// CLI test skyplot_files_parse); the PDF embeds DejaVu Sans, the font the text asks for, and the
// raster as an image, and carries no creation date, so the same plot gives the same bytes.
TEST(SkyPlot, SvgAndPdfAreCompleteDocuments) {
  const WallFixture f;
  const SkyPlotInput in = wallPlot(f);
  const std::string svg = renderSkyPlot(in, SkyPlotFormat::Svg, 400);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0U);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("width=\"400\" height=\"480\" viewBox=\"0 0 400 480\""), std::string::npos);
  EXPECT_NE(svg.find("<image "), std::string::npos);                // the obstruction raster
  EXPECT_NE(svg.find("data:image/png;base64,"), std::string::npos); // embedded, self-contained
  EXPECT_EQ(svg.substr(svg.find_last_not_of("\n") - 5, 6), "</svg>");

  const std::string pdf = renderSkyPlot(in, SkyPlotFormat::Pdf, 400);
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0U);
  EXPECT_GT(pdf.size(), 10000U); // text, fonts, raster: a real page, not an empty shell
  EXPECT_EQ(pdf.substr(pdf.find_last_not_of("\n") - 4, 5), "%%EOF");
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 400 480 ]"), std::string::npos);
  EXPECT_NE(pdf.find("DejaVuSans"), std::string::npos);
  EXPECT_NE(pdf.find("/Subtype /Image"), std::string::npos);
  // No creation date, so the bytes depend on the plot only.
  EXPECT_EQ(pdf.find("/CreationDate"), std::string::npos);
}

TEST(SkyPlot, BadSizeOrRasterIsAnError) {
  const WallFixture f;
  const SkyPlotInput in = wallPlot(f);
  EXPECT_THROW(renderSkyPlot(in, SkyPlotFormat::Png, 199), ConfigurationError);
  EXPECT_THROW(renderSkyPlot(in, SkyPlotFormat::Svg, 8001), ConfigurationError);
  SkyPlotInput noRaster = in;
  noRaster.raster = {};
  EXPECT_THROW(renderSkyPlot(noRaster, SkyPlotFormat::Pdf), ProcessingError);
}
