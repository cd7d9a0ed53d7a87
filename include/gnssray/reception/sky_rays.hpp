#pragma once
// Rays from one receiver to every satellite above the mask, with what each crosses and the
// signal model's verdict: the rows behind `gnssray rays`, and the sky raster and pictures behind
// `gnssray skyplot`.

#include "gnssray/nav/sky.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"

#include <string>
#include <vector>

namespace gnssray {

/// One satellite's ray.
struct SatelliteRay {
  SatelliteView view;  ///< direction (light time applied as in SkyOptions)
  RayStats ray;        ///< full statistics, whatever the model
  SignalResult signal; ///< the model's verdict
  double alpha = 0.0;  ///< voxel-sum alpha (the model's weights when it is voxel-sum, else 1.0 / 0.1)
};

/// Casts a ray to each view and evaluates the model.
std::vector<SatelliteRay> castSatelliteRays(const VoxelRaycaster& caster, const SignalModel& model,
                                            const Eigen::Vector3d& receiverEcef,
                                            const std::vector<SatelliteView>& views);

/// CSV with the header exactly
/// sat,az_deg,el_deg,building_voxels,foliage_voxels,building_depth_m,foliage_depth_m,alpha,atten_db,status,usable
/// atten_db is the model's loss in dB (itu-p833: the foliage loss, "inf" when a building blocks),
/// empty for models without a dB value; usable is 0 or 1. The probabilistic model appends a
/// column p, the probability that the satellite is received.
std::string formatRaysCsv(const std::vector<SatelliteRay>& rays, const SignalModel& model);
std::string formatRaysJson(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t,
                           const Geodetic& receiver, const std::string& orbitDescription, bool approximate);
std::string formatRaysTable(const std::vector<SatelliteRay>& rays, const SignalModel& model, GpsTime t,
                            const Geodetic& receiver, const std::string& orbitDescription, bool approximate);

/// Obstruction of the sky seen from a receiver: one ray per 1 deg x 1 deg cell, centred on
/// azimuth a + 0.5 and elevation e + 0.5 (a in 0..359, e in 0..89).
struct SkyRaster {
  static constexpr int kAzCells = 360;
  static constexpr int kElCells = 90;
  std::vector<float> buildingDepthM; ///< [e * 360 + a], path length through building voxels (m)
  std::vector<float> foliageDepthM;  ///< same for foliage
  float building(int az, int el) const { return buildingDepthM[static_cast<std::size_t>(el * kAzCells + az)]; }
  float foliage(int az, int el) const { return foliageDepthM[static_cast<std::size_t>(el * kAzCells + az)]; }
};

/// Casts the 32,400 sky rays (rays of one receiver, batched) on `threads` threads (0: all).
SkyRaster skyRaster(const VoxelRaycaster& caster, const EnuFrame& receiver, unsigned threads = 0);

struct SkyPlotInput {
  SkyRaster raster;
  std::vector<SatelliteRay> satellites;
  std::string title;    ///< first line, e.g. the time and place
  std::string subtitle; ///< second line, e.g. orbits and model ("APPROXIMATE" when nominal)
  double maskDeg = 5.0;
};

/// File formats of a sky plot.
enum class SkyPlotFormat { Svg, Png, Pdf };

/// A polar sky plot, north up, east right (the map convention of receiver sky plots; looking up
/// from below would mirror it): elevation rings every 15 deg, the obstruction raster (buildings
/// grey to black by depth, foliage light to dark green by depth), the mask ring, every satellite
/// coloured by status (clear #1f77b4, attenuated #ff9f1c, blocked #d62728) and ringed black when
/// usable, white when not, with its label; the title and subtitle above, wrapped and if need be
/// shrunk to fit the width, and a legend below. One drawing for every format.
///
/// Layout, for a width S (`sizePx`: pixels for PNG and SVG, points for PDF): the picture is S wide
/// and round(1.2 S) tall; the zenith is at (0.5 S, 0.63 S) from the top-left corner, x right and
/// y down; a direction at azimuth A and elevation E (deg) is drawn at distance 0.42 S (90 - E) / 90
/// from the zenith, at x = 0.5 S + d sin A, y = 0.63 S - d cos A (the horizon circle has radius
/// 0.42 S); the title and subtitle stay in the top 0.13 S. PNG is 8-bit RGB. Returns the file's bytes; throws
/// ConfigurationError when S is outside 200..8000.
std::string renderSkyPlot(const SkyPlotInput& in, SkyPlotFormat format, int sizePx = 720);

} // namespace gnssray
