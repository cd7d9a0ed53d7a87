#pragma once
// The sky-map reduction of Dandurand et al. ("Predicting GNSS satellite visibility from dense
// point clouds"), in the receiver's own frame:
// a hemisphere grid of cells (elevation bands of cellElevationDeg from the horizon up, azimuth
// sectors of cellAzimuthDeg from north, clockwise). Each satellite spreads a Gaussian of
// sigmaDeg (in the angle between its direction and a cell's centre) over the cells whose centre
// is above maskDeg, normalised so that its weights sum to 1: S sums to the satellite count v.
// Each map point falls in the cell of its direction from the receiver; per cell, m points with
// median delta delta_med give
//   p = sigmoid(alpha (delta_med - beta)) exp(-gamma m)   (p = 1 for an empty cell),
//   b = 1 when m < m_occ, else 0,
// and v_hat = sum over cells of S max(p, b) <= v. The binary baseline (Maier and Kleiner) keeps
// only the cells with m = 0. As a signal model over a voxel map: SkyMapModel
// (gnssray/reception/skymap_model.hpp, docs/signal-models.md).

#include <Eigen/Core>

#include <span>
#include <vector>

namespace gnssray {

struct SkyMapParams {
  double cellElevationDeg = 7.5; ///< height of an elevation band (deg)
  double cellAzimuthDeg = 9.0;   ///< width of an azimuth sector (deg)
  double sigmaDeg = 12.5;        ///< spread of a satellite on the grid (deg)
  double alpha = 4.0;            ///< sigmoid slope (per unit of delta)
  double beta = 0.25;            ///< sigmoid centre (delta, dimensionless)
  double gamma = 1e-10;          ///< decay per point in a cell (per point)
  int mOcc = 5;                  ///< fewer points than this leave the cell unmasked (b = 1)
  double maskDeg = 0.0;          ///< cells whose centre is below this elevation get no weight (deg)
  bool binary = false;           ///< the binary baseline: any point in a cell masks it
};

/// A direction in the receiver's frame: azimuth from north, clockwise, and elevation (deg).
struct SkyDirection {
  double azimuthDeg = 0.0;
  double elevationDeg = 0.0;
};

struct SkyMapResult {
  double vHat = 0.0;             ///< predicted count of received satellites
  double v = 0.0;                ///< satellites given (the sum of S)
  int bands = 0;                 ///< elevation bands
  int sectors = 0;               ///< azimuth sectors; cell index = band * sectors + sector
  std::vector<double> weight;    ///< S per cell
  std::vector<double> reduction; ///< max(p, b) per cell (1 - it for binary masks)
  std::vector<int> points;       ///< m per cell
};

/// The grid of one parameter set: cell centres, the satellites' Gaussian weights and the
/// reduction of a cell. Immutable and cheap to share between threads.
class SkyGrid {
public:
  /// Throws ConfigurationError for a bad parameter.
  explicit SkyGrid(const SkyMapParams& params = {});
  const SkyMapParams& params() const { return m_p; }
  int bands() const { return m_bands; }
  int sectors() const { return m_sectors; }
  std::size_t cells() const { return m_centre.size(); }
  /// The cell of a direction (elevation clamped to [0, 90), azimuth wrapped to [0, 360)).
  int cellOf(const SkyDirection& d) const;
  /// The cell of a vector in the receiver's frame (x east, y north, z up; z >= 0; any length).
  int cellOf(const Eigen::Vector3d& v) const;
  /// The same cell as cellOf(v), faster: a polynomial arctangent (error below 1e-8 rad), and
  /// cellOf itself wherever a direction lies within 0.002 deg of a cell edge.
  int cellOfFast(const Eigen::Vector3d& v) const;
  /// Adds one satellite's normalised weights to `weights` (cells() values); false (nothing added)
  /// when no cell is above the mask.
  bool addSatellite(const SkyDirection& satellite, std::span<double> weights) const;
  /// The fraction of one satellite received, sum of its normalised weights times `reduction`
  /// (cells() values of max(p, b)); 1 when no cell is above the mask.
  double received(const SkyDirection& satellite, std::span<const double> reduction) const;
  /// max(p, b) of a cell with m points of median delta (1 when m = 0; the binary baseline: 0
  /// for m > 0).
  double reduction(int m, double medianDelta) const;

private:
  /// Unnormalised weights of a satellite into m_scratch-like storage; returns their sum.
  double gaussian(const SkyDirection& satellite, std::span<double> w) const;

  SkyMapParams m_p;
  int m_bands = 0;
  int m_sectors = 0;
  std::vector<Eigen::Vector3d> m_centre;
  std::vector<bool> m_open;
};

/// The cell of a direction (elevation clamped to [0, 90), azimuth wrapped to [0, 360)).
int skyCellOf(const SkyDirection& d, const SkyMapParams& params);

/// Throws ConfigurationError for a bad parameter. `deltas[n]` is the delta of `points[n]`.
SkyMapResult skyMapVisibility(std::span<const SkyDirection> satellites, std::span<const SkyDirection> points,
                              std::span<const float> deltas, const SkyMapParams& params = {});

/// Median of values (the mean of the two middle ones for an even count); reorders them. NaN
/// when empty.
double medianOf(std::span<float> values);

} // namespace gnssray
