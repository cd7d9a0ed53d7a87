#pragma once
// Distribution of DOP when some satellites are received only with a probability (Lohani and
// Kumar, "A Model for GPS-GDOP Prediction in Urban Environment Using LiDAR Data"): satellites behind a translucent
// object (a tree) are kept with probability P and lost otherwise, independently. Every subset of the translucent
// satellites is an event with probability prod(P kept) * prod(1 - P lost) and its own DOP. Up to 20 translucent
// satellites the 2^n events are enumerated exactly; beyond, a Monte Carlo estimate is returned
// with its standard errors.

#include "gnssray/nav/dop.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

/// A satellite received with a probability: its line of sight and P in [0, 1] (dimensionless).
struct TranslucentSatellite {
  LineOfSight los;
  double probability = 1.0;
};

/// Upper edges (exclusive) of the GDOP bins of the paper's table 5: < 3, 3-4, 4-5, 5-6, 6-7, 7-8,
/// and > 8 (which also holds the events without a solution, "NA" in the paper).
inline constexpr std::array<double, 6> kGdopBinEdges = {3.0, 4.0, 5.0, 6.0, 7.0, 8.0};
inline constexpr std::size_t kGdopBinCount = kGdopBinEdges.size() + 1;

struct DopDistributionOptions {
  DopOptions dop;
  int minUsable = 4;      ///< satellites needed for a fix (count)
  double hdopMax = 10.0;  ///< a fix needs HDOP strictly below this (dimensionless)
  int maxExact = 20;      ///< enumerate exactly up to this many translucent satellites (0..20)
  int samples = 20000;    ///< Monte Carlo draws beyond maxExact (>= 100)
  std::uint64_t seed = 1; ///< Monte Carlo generator seed (results are reproducible)
  /// Keep every event with its kept-satellite mask (exact enumeration only), for the paper's
  /// table 4. Costs 2^n entries.
  bool keepEvents = false;
};

/// One event of the exact enumeration: which translucent satellites are kept (bit i set: the
/// i-th translucent satellite given to computeDopDistribution that survived the filter of
/// 0 < P < 1, in that order), its probability and its DOP.
struct DopEvent {
  std::uint32_t keptMask = 0;
  double probability = 0.0;
  Dop dop;
};

struct DopDistribution {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  bool exact = true;
  int certain = 0;             ///< satellites always kept (no tree, or P = 1)
  int translucent = 0;         ///< satellites with 0 < P < 1 (the enumerated ones)
  std::uint64_t evaluated = 0; ///< events enumerated (2^n) or Monte Carlo draws
  double pFix = 0.0;           ///< P(usable >= minUsable and HDOP < hdopMax)
  double pFixSe = 0.0;         ///< its standard error (0 when exact)
  double pNoSolution = 0.0;    ///< P(no DOP: too few satellites or singular geometry)
  double expectedUsable = 0.0; ///< expected number of received satellites
  double expectedUsableSe = 0.0;
  /// Quantiles over the events, with a missing solution counted as infinitely bad (so they are
  /// +infinity when the quantile falls on such events). Dimensionless.
  double gdopP50 = kInf, gdopP90 = kInf, hdopP50 = kInf, hdopP90 = kInf;
  std::array<double, kGdopBinCount> gdopBins{};   ///< probability per bin (see kGdopBinEdges)
  std::array<double, kGdopBinCount> gdopBinsSe{}; ///< standard errors (0 when exact)
  std::string note;                               ///< why Monte Carlo was used, or empty
  std::vector<DopEvent> events;                   ///< with DopDistributionOptions::keepEvents and exact only
};

/// The distribution of DOP over the events. `certain` satellites are always used; each
/// translucent one with its probability (P = 1 moves it to the certain set, P = 0 drops it, so
/// that all-ones gives computeDop of everything and all-zeros computeDop of the certain ones,
/// bit for bit). Throws ConfigurationError for a probability outside [0, 1] or bad options.
DopDistribution computeDopDistribution(std::span<const LineOfSight> certain,
                                       std::span<const TranslucentSatellite> translucent,
                                       const DopDistributionOptions& opts = {});

} // namespace gnssray
