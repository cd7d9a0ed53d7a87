#pragma once
// What the stores of broadcast records, almanac entries and two-line elements share: records of
// each satellite ordered by their reference time (toe, toa, TLE epoch), the one that applies at
// an instant (the nearest reference time among those valid there; a tie takes the later one),
// and the union of the records' validity intervals as the coverage, holes included.

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/ephemeris.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace gnssray {

/// `all` grouped into `Series` ({SatId sat; std::vector<Record> records;}) sorted by satellite,
/// each group ordered by `ref(record)` (a GpsTime); of records with the same satellite and
/// reference time the last in `all` is kept.
template <typename Series, typename Record, typename Ref>
std::vector<Series> groupBySatellite(std::vector<Record> all, Ref ref) {
  std::stable_sort(all.begin(), all.end(),
                   [&](const Record& a, const Record& b) { return a.sat != b.sat ? a.sat < b.sat : ref(a) < ref(b); });
  std::vector<Series> out;
  for (auto& r : all) {
    if (out.empty() || out.back().sat != r.sat) {
      out.push_back({r.sat, {}});
    }
    auto& recs = out.back().records;
    if (!recs.empty() && ref(recs.back()) == ref(r)) {
      recs.back() = std::move(r);
    } else {
      recs.push_back(std::move(r));
    }
  }
  return out;
}

/// The records of every file (`records(file)` gives a file's), each told the index of its file,
/// in order; `paths` receives the files' paths. Throws InputError saying `what` when there is none.
template <typename Record, typename File, typename Records>
std::vector<Record> poolRecords(const std::vector<File>& files, Records records, std::vector<std::string>& paths,
                                const std::string& what) {
  std::vector<Record> all;
  for (const auto& f : files) {
    for (const auto& r : records(f)) {
      all.push_back(r);
      all.back().file = paths.size();
    }
    paths.push_back(f.path);
  }
  if (all.empty()) {
    throw InputError(files.empty() ? "" : files.front().path, 0, what);
  }
  return all;
}

/// The satellites of `series`, in its order (sorted).
template <typename Series>
std::vector<SatId> seriesSatellites(const std::vector<Series>& series) {
  std::vector<SatId> out;
  for (const auto& s : series) {
    out.push_back(s.sat);
  }
  return out;
}

/// The series of `sat` in `series` (sorted by satellite), or nullptr.
template <typename Series>
const Series* findSeries(const std::vector<Series>& series, const SatId& sat) {
  const auto it =
      std::lower_bound(series.begin(), series.end(), sat, [](const Series& s, const SatId& id) { return s.sat < id; });
  return it != series.end() && it->sat == sat ? &*it : nullptr;
}

/// The record that applies at `t`: of the records just before and after t (by `ref`), those
/// within `halfWidth(record)` seconds of t, the nearer (a tie takes the later); nullptr if none.
template <typename Record, typename Ref, typename HalfWidth>
const Record* nearestValid(const std::vector<Record>& recs, GpsTime t, Ref ref, HalfWidth halfWidth) {
  const auto after =
      std::upper_bound(recs.begin(), recs.end(), t, [&](GpsTime x, const Record& r) { return x < ref(r); });
  const Record* later = after != recs.end() ? &*after : nullptr;
  const Record* earlier = after != recs.begin() ? &*std::prev(after) : nullptr;
  // A microsecond of slack: GpsTime differences in seconds carry the rounding of ns * 1e-9, so the
  // ends of the coverage (built as ref +/- halfWidth) stay inside.
  const auto valid = [&](const Record* r) { return r && std::abs(t - ref(*r)) <= halfWidth(*r) + 1e-6; };
  if (valid(earlier) && valid(later)) {
    return (ref(*later) - t) <= (t - ref(*earlier)) ? later : earlier;
  }
  return valid(later) ? later : valid(earlier) ? earlier : nullptr;
}

/// The record of `sat` that applies at `t` (nearestValid over its series in `series`), or nullptr.
template <typename Series, typename Ref, typename HalfWidth>
auto recordAt(const std::vector<Series>& series, const SatId& sat, GpsTime t, Ref ref, HalfWidth halfWidth)
    -> decltype(&series.front().records.front()) {
  const Series* s = findSeries(series, sat);
  return s ? nearestValid(s->records, t, ref, halfWidth) : nullptr;
}

/// Smallest and largest age |t - ref(record that applies at t)| (days) over [first, last] and
/// every satellite of `series`, with `pick(sat, t)` the record that applies (or nullptr). The
/// age is largest at the ends of the interval or midway between two reference times (where the
/// record changes), smallest at the ends or at a reference time inside the interval. Infinity
/// and 0 when no record applies anywhere.
template <typename Series, typename Ref, typename Pick>
std::pair<double, double> ageRangeDays(const std::vector<Series>& series, GpsTime first, GpsTime last, Ref ref,
                                       Pick pick) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& s : series) {
    std::vector<GpsTime> probes{first, last};
    for (std::size_t i = 0; i < s.records.size(); ++i) {
      const GpsTime r = ref(s.records[i]);
      if (first <= r && r <= last) {
        probes.push_back(r);
      }
      if (i + 1 < s.records.size()) {
        const GpsTime mid = r + 0.5 * (ref(s.records[i + 1]) - r);
        if (first <= mid && mid <= last) {
          probes.push_back(mid);
        }
      }
    }
    for (const GpsTime t : probes) {
      if (const auto* rec = pick(s.sat, t)) {
        const double age = std::abs(t - ref(*rec)) / 86400.0;
        lo = std::min(lo, age);
        hi = std::max(hi, age);
      }
    }
  }
  return {lo, hi};
}

/// An OrbitProvenance of one aged class from ageRangeDays() (no ages when nothing applies).
inline OrbitProvenance agedProvenance(OrbitClass c, double goodForDays, std::pair<double, double> ages) {
  OrbitProvenance::Part part;
  part.orbitClass = c;
  part.goodForDays = goodForDays;
  if (std::isfinite(ages.first)) {
    part.minAgeDays = ages.first;
    part.maxAgeDays = ages.second;
  }
  return {{part}};
}

/// The union of `spans`: increasing, disjoint.
inline std::vector<TimeSpan> unionOfSpans(std::vector<TimeSpan> spans) {
  std::sort(spans.begin(), spans.end(), [](const TimeSpan& a, const TimeSpan& b) { return a.first < b.first; });
  std::vector<TimeSpan> out;
  for (const auto& s : spans) {
    if (!out.empty() && s.first <= out.back().last) {
      out.back().last = std::max(out.back().last, s.last);
    } else {
      out.push_back(s);
    }
  }
  return out;
}

/// Whether `t` lies in one of `spans` (increasing, disjoint).
inline bool spansContain(const std::vector<TimeSpan>& spans, GpsTime t) {
  const auto it =
      std::upper_bound(spans.begin(), spans.end(), t, [](GpsTime x, const TimeSpan& s) { return x < s.first; });
  return it != spans.begin() && std::prev(it)->contains(t);
}

/// Throws ProcessingError for a `t` that `spans` (the coverage of `eph`) do not contain.
[[noreturn]] inline void throwOutside(const Ephemeris& eph, const std::vector<TimeSpan>& spans, GpsTime t) {
  if (spans.empty() || t < spans.front().first || t > spans.back().last) {
    requireCoverage(eph, t, t);
    throw ProcessingError("time " + formatIso8601Utc(t) + " is outside the orbit coverage of " + eph.description());
  }
  const auto it =
      std::upper_bound(spans.begin(), spans.end(), t, [](GpsTime x, const TimeSpan& s) { return x < s.first; });
  throwCoverageHole(eph, t, std::prev(it)->last, it->first);
}

/// Throws ProcessingError (throwOutside) unless `spans`, the coverage of `eph`, contain `t`.
inline void requireInside(const Ephemeris& eph, const std::vector<TimeSpan>& spans, GpsTime t) {
  if (!spansContain(spans, t)) {
    throwOutside(eph, spans, t);
  }
}

} // namespace gnssray
