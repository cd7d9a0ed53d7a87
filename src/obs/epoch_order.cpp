// Epochs in time order, each time once: the rule of both observation readers.
#include "obs/epoch_order.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <cmath>

namespace gnssray {

std::string epochDifference(const ObservationEpoch& a, const ObservationEpoch& b) {
  const auto text = [](const std::optional<double>& v) { return v ? formatFixed(*v, 2) : std::string("none"); };
  if (a.flag != b.flag) {
    return "epoch flag " + std::to_string(a.flag) + " vs " + std::to_string(b.flag);
  }
  if (a.fix.has_value() != b.fix.has_value()) {
    return std::string("a GGA fix in ") + (a.fix ? "the first" : "the second") + " only";
  }
  if (a.fix && (a.fix->latDeg != b.fix->latDeg || a.fix->lonDeg != b.fix->lonDeg || a.fix->heightM != b.fix->heightM)) {
    return "GGA fix " + formatFixed(a.fix->latDeg, 7) + ", " + formatFixed(a.fix->lonDeg, 7) + ", " +
           formatFixed(a.fix->heightM, 2) + " m vs " + formatFixed(b.fix->latDeg, 7) + ", " +
           formatFixed(b.fix->lonDeg, 7) + ", " + formatFixed(b.fix->heightM, 2) + " m";
  }
  std::size_t i = 0, j = 0;
  while (i < a.satellites.size() || j < b.satellites.size()) {
    const SatelliteObservation* x = i < a.satellites.size() ? &a.satellites[i] : nullptr;
    const SatelliteObservation* y = j < b.satellites.size() ? &b.satellites[j] : nullptr;
    if (!y || (x && x->sat < y->sat)) {
      return "satellite " + x->sat.str() + " in the first only";
    }
    if (!x || y->sat < x->sat) {
      return "satellite " + y->sat.str() + " in the second only";
    }
    const std::string sat = "satellite " + x->sat.str() + ": ";
    if (x->elevationDeg != y->elevationDeg || x->azimuthDeg != y->azimuthDeg) {
      return sat + "elevation, azimuth " + text(x->elevationDeg) + ", " + text(x->azimuthDeg) + " vs " +
             text(y->elevationDeg) + ", " + text(y->azimuthDeg) + " deg";
    }
    const auto sameSignal = [](const SignalStrength& u, const SignalStrength& v) {
      return u.code == v.code && u.cn0DbHz == v.cn0DbHz;
    };
    if (!std::equal(x->signals.begin(), x->signals.end(), y->signals.begin(), y->signals.end(), sameSignal)) {
      const auto list = [](const SatelliteObservation& o) {
        std::string out;
        for (const auto& sig : o.signals) {
          out += (out.empty() ? "" : " ") + sig.code + " " + formatFixed(sig.cn0DbHz, 1);
        }
        return out.empty() ? std::string("none") : out;
      };
      return sat + "C/N0 (dB-Hz) " + list(*x) + " vs " + list(*y);
    }
    if (x->usedInFix != y->usedInFix) {
      return sat + "used in the fix (GSA) in " + (x->usedInFix ? "the first" : "the second") + " only";
    }
    ++i, ++j;
  }
  return "";
}

namespace {

std::string where(const EpochOrigin& o, const std::vector<std::string>& sources) {
  return sources[o.source] + (o.firstLine == o.lastLine
                                  ? " line " + std::to_string(o.firstLine)
                                  : " lines " + std::to_string(o.firstLine) + "-" + std::to_string(o.lastLine));
}

} // namespace

// Which copy of a conflicting epoch is right cannot be told, keeping the first would hide the
// other silently, and keeping both would count the epoch twice: hence the error.
void putEpochsInTimeOrder(ObservationSet& set, const std::vector<EpochOrigin>& origins,
                          const std::vector<std::string>& sources, std::string_view kind) {
  auto& epochs = set.epochs;
  std::vector<std::size_t> order(epochs.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    order[k] = k;
    if (k > 0 && epochs[k].time < epochs[k - 1].time) {
      ++set.counts.outOfOrderEpochs;
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return epochs[a].time < epochs[b].time; });
  std::vector<ObservationEpoch> sorted;
  sorted.reserve(epochs.size());
  std::size_t kept = 0; // index (into epochs) of the last epoch kept
  for (const std::size_t k : order) {
    if (!sorted.empty() && std::abs(epochs[k].time - sorted.back().time) < 1e-6) {
      const std::string why = epochDifference(sorted.back(), epochs[k]);
      if (!why.empty()) {
        const EpochOrigin& first = origins[kept];
        const EpochOrigin& second = origins[k];
        throw InputError(sources[second.source], second.firstLine,
                         std::string(kind) + " epoch " + formatIso8601Utc(epochs[k].time) +
                             " appears twice with different records (" + why + "): " + where(first, sources) + " and " +
                             where(second, sources) +
                             "; expected each epoch once, or repeated identically where two logs overlap");
      }
      ++set.counts.duplicateEpochs;
      continue;
    }
    sorted.push_back(std::move(epochs[k]));
    kept = k;
  }
  epochs = std::move(sorted);
}

void positionFromFirstFix(ObservationSet& set) {
  for (const auto& e : set.epochs) {
    if (e.fix) {
      set.positionEcef = geodeticToEcef(*e.fix);
      return;
    }
  }
}

} // namespace gnssray
