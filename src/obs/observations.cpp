// The observation model's small helpers and the CSV of `gnssray observed`.
#include "gnssray/obs/observations.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <sstream>

namespace gnssray {

std::optional<double> SatelliteObservation::strongestCn0() const {
  std::optional<double> best;
  for (const auto& s : signals) {
    if (!best || s.cn0DbHz > *best) {
      best = s.cn0DbHz;
    }
  }
  return best;
}

std::optional<double> SatelliteObservation::cn0(std::string_view code) const {
  for (const auto& s : signals) {
    if (s.code == code || (code.size() == 1 && !s.code.empty() && s.code[0] == code[0])) {
      return s.cn0DbHz;
    }
  }
  return std::nullopt;
}

const SatelliteObservation* ObservationEpoch::find(const SatId& sat) const {
  const auto it = std::lower_bound(satellites.begin(), satellites.end(), sat,
                                   [](const SatelliteObservation& o, const SatId& s) { return o.sat < s; });
  return it != satellites.end() && it->sat == sat ? &*it : nullptr;
}

std::string formatObservationsCsv(const ObservationSet& set) {
  std::ostringstream out;
  out << "time_utc,sat,signal,cn0_dbhz,el_deg,az_deg\n";
  const auto opt = [](const std::optional<double>& v, int decimals) {
    return v ? formatFixed(*v, decimals) : std::string();
  };
  for (const auto& e : set.epochs) {
    const std::string t = formatIso8601Utc(e.time, 3);
    for (const auto& s : e.satellites) {
      const std::string tail = "," + opt(s.elevationDeg, 1) + "," + opt(s.azimuthDeg, 1) + "\n";
      if (s.signals.empty()) {
        out << t << "," << s.sat.str() << ",," << tail; // in view, not tracked
      }
      for (const auto& sig : s.signals) {
        out << t << "," << s.sat.str() << ",S" << sig.code << "," << formatFixed(sig.cn0DbHz, 3) << tail;
      }
    }
  }
  return out.str();
}

} // namespace gnssray
