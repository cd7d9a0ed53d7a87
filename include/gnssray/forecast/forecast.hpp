#pragma once
// The forecast sweep: every (waypoint, altitude, time) of a plan evaluated against the map and
// the orbits, with per-estimate counts, DOP and class, and summaries over the window.

#include "gnssray/forecast/plan.hpp"
#include "gnssray/nav/dop.hpp"
#include "gnssray/nav/sky.hpp"
#include "gnssray/time/time.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gnssray {

/// Colour class of an estimate by its usable-satellite count, as in the NASA forecast tool:
/// red 0..redMax, yellow ..yellowMax, green ..greenMax, grey above.
enum class ForecastClass : std::uint8_t { Red, Yellow, Green, Grey };
std::string_view forecastClassName(ForecastClass c); ///< "red", "yellow", "green", "grey"

struct ClassThresholds {
  int redMax = 5;     ///< 0-5 usable: red
  int yellowMax = 8;  ///< 6-8: yellow
  int greenMax = 11;  ///< 9-11: green; 12 and more: grey
  ForecastClass classify(int usable) const {
    return usable <= redMax ? ForecastClass::Red
           : usable <= yellowMax ? ForecastClass::Yellow
           : usable <= greenMax ? ForecastClass::Green
                                : ForecastClass::Grey;
  }
};

/// Per-satellite outcome of one estimate (kept for sky plots when requested).
struct SatOutcome {
  SatId sat;
  float azimuthDeg = 0;
  float elevationDeg = 0;
  std::uint8_t status = 0; ///< 0 clear, 1 attenuated, 2 blocked
  bool usable = false;
  float attenuation = 0; ///< model value: alpha (voxel-sum) or dB (itu-p833)
};

/// One (waypoint, altitude, time).
struct Estimate {
  std::uint16_t aboveMask = 0;
  std::array<std::uint16_t, 7> aboveMaskBySystem{}; ///< in kKnownSystems order
  std::uint16_t clear = 0;
  std::uint16_t attenuated = 0;
  std::uint16_t blocked = 0;
  std::uint16_t usable = 0;
  float gdop = std::numeric_limits<float>::quiet_NaN(); ///< of the usable set; NaN when unavailable
  float pdop = std::numeric_limits<float>::quiet_NaN();
  float hdop = std::numeric_limits<float>::quiet_NaN();
  float vdop = std::numeric_limits<float>::quiet_NaN();
  ForecastClass cls = ForecastClass::Red;
};

/// Summary over the time window of one (waypoint, altitude).
struct PointSummary {
  int minUsable = 0;
  double meanUsable = 0;
  double fractionAtLeastN = 0;     ///< epochs with usable >= availability.minUsable
  double fractionHdopBelow = 0;    ///< epochs with HDOP < availability.hdopMax (availability)
  std::size_t worstTimeIndex = 0;  ///< first epoch with the fewest usable satellites
};

struct AvailabilityCriteria {
  int minUsable = 4;      ///< satellites needed for a fix (N)
  double hdopMax = 10.0;  ///< HDOP threshold of availability (paper 003: HDOP < 10)
};

} // namespace gnssray
