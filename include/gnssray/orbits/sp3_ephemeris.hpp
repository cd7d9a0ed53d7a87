#pragma once
// An orbit store built from SP3 files: satellite positions and velocities at any instant inside
// the files' coverage, by Lagrange interpolation of the tabulated positions.
//
// Interpolation: `order` + 1 samples (11 by default) centred on t; near the ends of a file's
// coverage the window slides to stay inside the data. The samples are first expressed in one
// common Earth-fixed frame (that of t: rotateEarthFrame(r_i, kEarthRotationRate * (t - t_i))), so
// the polynomial follows the smooth inertial motion instead of the Earth's rotation. Internally the
// samples are stored once in the frame of the store's first epoch, which gives exactly the same
// interpolant with a single rotation per call.
//
// By default the polynomial interpolates the departure of the samples from a two-body reference
// orbit (one per gap-free run of samples of a satellite, osculating at the run's middle sample)
// and adds the reference back. The eccentricity of an orbit puts harmonics of the orbital
// frequency into plain coordinates that a degree-10 polynomial cannot follow over a 5-hour window
// of 30-minute samples (9 cm for a GPS satellite with e = 0.025, 17 m for Galileo E14/E18 with
// e = 0.16); the departure from the reference has no such terms (measured numbers in
// docs/orbits.md). The reference costs one Kepler equation solution per call.
//
// A satellite whose window would contain a missing sample or a gap wider than the nominal
// interval is unavailable (nullopt), never extrapolated.

#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/orbits/kepler.hpp"
#include "gnssray/orbits/sp3.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gnssray {

struct Sp3InterpolationOptions {
  /// Interpolation order, 1 to Sp3Ephemeris::kMaxOrder; order + 1 samples per window.
  int order = 10;
  /// Interpolate the departure from a two-body reference orbit (true) or the positions
  /// themselves (false, plain Lagrange).
  bool keplerReference = true;
};

class Sp3Ephemeris final : public Ephemeris {
public:
  /// Highest interpolation order accepted (order 16 = 17 samples).
  static constexpr int kMaxOrder = 16;
  /// How far beyond its first and last epochs (s) the store still answers: a signal received at the
  /// first epoch left the satellite about 0.07-0.09 s before it, and the window that slides to the
  /// file's end is a polynomial that holds there. Measured on esa18836.sp3 (15 min samples): the
  /// degree-10 window evaluated 1 s outside the samples it was fitted to is within 1 mm of the
  /// interpolation through samples on both sides (tests/orbits, Sp3Edge); 1 s is far more than any
  /// light time and far less than the 900 s spacing. Only the light-time solution uses it: the
  /// coverage() a command asks stays the files' span.
  static constexpr double kEdgeMarginS = 1.0;

  /// Merges `files` in order into one store. For each satellite, a later file replaces the
  /// earlier files' samples inside its own span [first epoch, last epoch] when it lists or
  /// records that satellite (so overlapping epochs come from the later file and consecutive
  /// days join without a seam). Samples without a position are dropped and leave a gap.
  /// Throws ConfigurationError for an order out of range, InputError when no file has an epoch.
  explicit Sp3Ephemeris(const std::vector<Sp3File>& files, const Sp3InterpolationOptions& options = {});

  std::vector<SatId> satellites() const override;
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  TimeSpan coverage() const override { return m_coverage; }
  /// The coverage widened by kEdgeMarginS at both ends.
  bool covers(GpsTime t) const override;
  OrbitProvenance provenance(GpsTime, GpsTime) const override { return {{{OrbitClass::Precise}}}; }
  std::string description() const override { return m_description; }

  int order() const { return m_order; }
  bool keplerReference() const { return m_kepler; }
  /// Positions kept for `sat` after merging (0 when unknown).
  std::size_t sampleCount(const SatId& sat) const;
  /// Notes about the merge (gaps between files, differing reference frames), one line each.
  const std::vector<std::string>& mergeNotes() const { return m_notes; }

private:
  struct Series {
    SatId sat;
    std::uint32_t begin = 0; ///< first sample in the flat arrays
    std::uint32_t end = 0;   ///< one past the last
    /// The first (last) sample is its file's first (last) epoch, so a window may slide there;
    /// otherwise samples are missing at that end and the window may not slide.
    bool slideAtStart = false;
    bool slideAtEnd = false;
    /// Spacing of every sample of the series when they are all equally spaced (the usual case:
    /// the window is then found by a division instead of a binary search), else 0.
    std::int64_t uniformStepNs = 0;
  };
  /// A gap-free run of samples of one satellite, with its reference orbit.
  struct Segment {
    bool hasReference = false;
    KeplerOrbit reference;        ///< in the storage frame
    std::int64_t referenceNs = 0; ///< instant of the reference's mean anomaly
  };

  int seriesIndex(const SatId& sat) const;
  /// Lagrange value and time derivative (per second) at `tn` of `values` at `times` (n samples).
  void interpolate(const std::int64_t* times, const Eigen::Vector3d* values, std::int64_t tn, Eigen::Vector3d& value,
                   Eigen::Vector3d& rate) const;
  void buildReference(std::uint32_t begin, std::uint32_t end);

  int m_order = 10;
  bool m_kepler = true;
  TimeSpan m_coverage;
  GpsTime m_frameEpoch;                   ///< the Earth-fixed frame the samples are stored in
  std::vector<std::int64_t> m_timesNs;    ///< GPST ns, per series increasing
  std::vector<Eigen::Vector3d> m_values;  ///< metres, storage frame: position minus reference
  std::vector<std::uint32_t> m_segmentOf; ///< per sample: index into m_segments
  std::vector<Segment> m_segments;
  std::vector<Series> m_series;
  std::vector<std::int32_t> m_lookup; ///< system index * 1000 + prn -> series, or -1
  std::array<double, kMaxOrder + 1> m_uniformInvDenominator{};
  std::string m_description;
  std::vector<std::string> m_notes;
};

} // namespace gnssray
