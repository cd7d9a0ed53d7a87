#pragma once
// Satellite identities and the interface every orbit source implements (SP3 files, broadcast
// ephemerides, almanacs, two-line elements, nominal constellations, and their merge): the ECEF
// position and velocity of a satellite at an instant, and the accuracy class it comes from.

#include "gnssray/time/time.hpp"

#include <Eigen/Core>

#include <compare>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// A satellite: system letter as in RINEX/SP3 (G GPS, R GLONASS, E Galileo, C BeiDou,
/// J QZSS, I NavIC/IRNSS, S SBAS) and its PRN or slot number within the system.
struct SatId {
  char system = 'G';
  int prn = 0;

  /// "G05", "E11", "C20" (two digits at least).
  std::string str() const;
  /// Parses "G05", "G5", "E11"; a blank or missing system letter (SP3-a) means GPS.
  /// Returns nullopt for anything else.
  static std::optional<SatId> parse(std::string_view text);

  auto operator<=>(const SatId&) const = default;
};

/// The system letters gnssray knows, in the order used for clock columns and output.
inline constexpr std::string_view kKnownSystems = "GRECJIS";

/// Long name of a system letter ("GPS", "GLONASS", ...); "unknown" for others.
std::string_view systemName(char system);

/// State of a satellite in the ECEF frame (WGS84/ITRF, metres) at one instant.
struct SatState {
  Eigen::Vector3d positionM = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocityMps = Eigen::Vector3d::Zero(); ///< ECEF velocity (m/s), Earth-fixed frame
};

/// A closed interval of GPST instants.
struct TimeSpan {
  GpsTime first;
  GpsTime last;
  bool contains(GpsTime t) const { return first <= t && t <= last; }
};

/// Accuracy classes of orbit sources, best first: where several sources know a satellite at an
/// instant, the best class answers (docs/orbits.md "Accuracy classes and the merge").
enum class OrbitClass {
  Precise,   ///< SP3 precise orbits (centimetres)
  Broadcast, ///< broadcast ephemerides of navigation files (metres)
  Almanac,   ///< almanacs (kilometres, growing with the almanac's age)
  Tle,       ///< two-line elements through SGP4 (kilometres, growing with the age)
  Nominal,   ///< built-in nominal constellations (not the real satellites)
};
/// Number of OrbitClass values.
inline constexpr int kOrbitClassCount = 5;

/// "precise", "broadcast", "almanac", "TLE", "nominal".
std::string_view orbitClassName(OrbitClass c);

/// Where the positions over an interval come from: each class that answers there, with the age
/// of its elements (almanac time of applicability, TLE epoch) and how long they are good for.
struct OrbitProvenance {
  struct Part {
    OrbitClass orbitClass = OrbitClass::Precise;
    /// Smallest and largest |t - reference epoch| (days) over the interval and the satellites;
    /// NaN for classes without an age (precise, broadcast, nominal).
    double minAgeDays = std::numeric_limits<double>::quiet_NaN();
    double maxAgeDays = std::numeric_limits<double>::quiet_NaN();
    /// Age (days) beyond which the class's positions count as approximate; infinite when none.
    double goodForDays = std::numeric_limits<double>::infinity();
  };
  std::vector<Part> parts; ///< best class first, one per class

  /// True when nominal orbits answer, or an almanac or TLE older than it is good for.
  bool approximate() const;
  /// What outputs print: "precise", "broadcast", "almanac 3.2 days old", "TLE 1.5 to 2.5 days
  /// old", "precise + broadcast", "nominal".
  std::string label() const;
  /// Why the result is approximate ("nominal constellation", "almanac 9.0 days old, beyond the
  /// 7 days it is good for"); empty when it is not.
  std::string approximateReason() const;
};

/// Any source of satellite positions.
class Ephemeris {
public:
  virtual ~Ephemeris() = default;

  /// Every satellite the source knows, sorted.
  virtual std::vector<SatId> satellites() const = 0;

  /// ECEF state of `sat` at instant `t` (GPST). nullopt when the satellite is unavailable at t
  /// (not in the source, or with missing samples or a gap around t). Throws ProcessingError
  /// when `t` lies outside coverage(): nothing is ever extrapolated.
  virtual std::optional<SatState> state(const SatId& sat, GpsTime t) const = 0;

  /// Instants for which state() may be asked: from the first to the last covered instant.
  virtual TimeSpan coverage() const = 0;

  /// True when state() may be asked at `t` (GPST). Sources whose coverage has holes (broadcast
  /// ephemerides with missing hours, a merge of sources with a gap between them) say false there,
  /// and state() throws ProcessingError there as outside the coverage.
  virtual bool covers(GpsTime t) const { return coverage().contains(t); }

  /// The classes of the positions state() gives over [first, last] (GPST) and their ages.
  virtual OrbitProvenance provenance(GpsTime first, GpsTime last) const = 0;

  /// provenance(first, last).approximate(): outputs for that interval say "approximate".
  bool approximate(GpsTime first, GpsTime last) const { return provenance(first, last).approximate(); }
  /// approximate() over the whole coverage: true for nominal constellations, and for an
  /// almanac or TLE whose coverage reaches beyond the age it is good for. Outputs for given
  /// instants ask approximate(first, last) instead.
  bool approximate() const { return approximate(coverage().first, coverage().last); }

  /// One line saying what the source is ("2 SP3 files, WUM0MGXFIN_...", "nominal GPS+Galileo").
  virtual std::string description() const = 0;
};

/// The description and class label for outputs about [first, last] (GPST):
/// "SP3 file igs15904.sp3 (precise)", "YUMA almanac a.alm (almanac 3.2 days old)", and when an
/// almanac or TLE is older than it is good for "YUMA almanac a.alm (almanac 9.0 days old, beyond
/// the 7 days it is good for)". Nominal constellations keep their description ("nominal
/// GPS+GLONASS constellations (approximate)").
std::string describeOrbits(const Ephemeris& eph, GpsTime first, GpsTime last);

/// Why outputs built with orbits described by `orbitDescription` (from describeOrbits()) are
/// approximate, for their banners: the reason describeOrbits() wrote, else "nominal
/// constellation" (the only other approximate orbits).
std::string orbitApproximateReason(std::string_view orbitDescription);

/// Throws ProcessingError unless every instant of [first, last] is inside the coverage of
/// `eph`; the message states the coverage in UTC and GPST.
void requireCoverage(const Ephemeris& eph, GpsTime first, GpsTime last);

/// Throws ProcessingError for an instant `t` inside the span of `eph`'s coverage but in a hole of
/// it (no source valid from `holeFirst` to `holeLast`), in the wording of requireCoverage.
[[noreturn]] void throwCoverageHole(const Ephemeris& eph, GpsTime t, GpsTime holeFirst, GpsTime holeLast);

} // namespace gnssray
