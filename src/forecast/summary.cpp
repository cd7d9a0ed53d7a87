#include "gnssray/forecast/forecast.hpp"

#include <cmath>

namespace gnssray {

std::string_view forecastClassName(ForecastClass c) {
  switch (c) {
  case ForecastClass::Red: return "red";
  case ForecastClass::Yellow: return "yellow";
  case ForecastClass::Green: return "green";
  case ForecastClass::Grey: return "grey";
  }
  return "?";
}

bool hasFix(const Estimate& e, const AvailabilityCriteria& criteria) {
  return e.usable >= criteria.minUsable && std::isfinite(e.hdop) && e.hdop < criteria.hdopMax;
}

std::vector<PointSummary> summarize(const ForecastResult& r) {
  const std::size_t nT = r.times.size();
  std::vector<PointSummary> out(r.plan.waypoints.size() * r.altitudesM.size());
  for (std::size_t p = 0; p < out.size(); ++p) {
    PointSummary s;
    if (nT == 0) {
      out[p] = s;
      continue;
    }
    s.minUsable = 1 << 30;
    double sum = 0;
    std::size_t atLeast = 0, hdopOk = 0;
    for (std::size_t t = 0; t < nT; ++t) {
      const Estimate& e = r.estimates[p * nT + t];
      sum += e.usable;
      if (e.usable < s.minUsable) {
        s.minUsable = e.usable;
        s.worstTimeIndex = t;
      }
      atLeast += e.usable >= r.availability.minUsable ? 1 : 0;
      hdopOk += std::isfinite(e.hdop) && e.hdop < r.availability.hdopMax ? 1 : 0;
    }
    s.meanUsable = sum / static_cast<double>(nT);
    s.fractionAtLeastN = static_cast<double>(atLeast) / static_cast<double>(nT);
    s.fractionHdopBelow = static_cast<double>(hdopOk) / static_cast<double>(nT);
    out[p] = s;
  }
  return out;
}

std::vector<std::optional<FixLoss>> firstFixLoss(const ForecastResult& r) {
  std::vector<std::optional<FixLoss>> out(r.altitudesM.size());
  for (std::size_t a = 0; a < r.altitudesM.size(); ++a) {
    for (std::size_t w = 0; w < r.plan.waypoints.size() && !out[a]; ++w) {
      for (std::size_t t = 0; t < r.times.size(); ++t) {
        if (!hasFix(r.at(w, a, t), r.availability)) {
          out[a] = FixLoss{w, t};
          break;
        }
      }
    }
  }
  return out;
}

} // namespace gnssray
