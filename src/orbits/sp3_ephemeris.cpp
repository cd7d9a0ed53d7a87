#include "gnssray/orbits/sp3_ephemeris.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <utility>

namespace gnssray {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
// Epoch jitter tolerated when deciding whether two samples are one nominal interval apart.
constexpr std::int64_t kStepToleranceNs = 1000;
constexpr int kPrnSlots = 1000;

int systemIndex(char system) {
  const auto p = kKnownSystems.find(system);
  return p == std::string_view::npos ? -1 : static_cast<int>(p);
}

struct Sample {
  std::int64_t tNs;
  Eigen::Vector3d positionM;
  std::int64_t stepNs; ///< nominal interval of the file the sample came from
  std::size_t file;
};

std::string baseName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::int64_t intervalNs(const Sp3File& f) { return static_cast<std::int64_t>(std::llround(f.intervalS * 1e9)); }

// The files' samples merged per satellite: a later file owns its own span [first epoch, last
// epoch] for each satellite it knows (listed in its header or with records), replacing what
// earlier files gave there. Also each file's first and last epoch (GPST ns).
struct Merged {
  std::map<SatId, std::vector<Sample>> series;
  std::vector<std::int64_t> fileFirst, fileLast;
};

Merged mergeFiles(const std::vector<const Sp3File*>& used) {
  Merged m;
  for (std::size_t fi = 0; fi < used.size(); ++fi) {
    const Sp3File& f = *used[fi];
    const std::int64_t first = f.epochs.front().time.nanoseconds();
    const std::int64_t last = f.epochs.back().time.nanoseconds();
    m.fileFirst.push_back(first);
    m.fileLast.push_back(last);
    const std::int64_t stepNs = intervalNs(f);
    std::map<SatId, std::vector<Sample>> fresh;
    std::set<SatId> known;
    for (const auto& s : f.header.satellites) {
      if (systemIndex(s.system) >= 0 && s.prn < kPrnSlots) {
        known.insert(s);
      }
    }
    for (const auto& e : f.epochs) {
      for (const auto& r : e.records) {
        if (systemIndex(r.sat.system) < 0 || r.sat.prn >= kPrnSlots) {
          continue;
        }
        known.insert(r.sat);
        if (r.hasPosition) {
          fresh[r.sat].push_back({e.time.nanoseconds(), r.positionM, stepNs, fi});
        }
      }
    }
    for (const auto& sat : known) {
      auto& v = m.series[sat];
      std::erase_if(v, [&](const Sample& s) { return s.tNs >= first && s.tNs <= last; });
      const auto it = fresh.find(sat);
      if (it != fresh.end()) {
        const auto mid = v.size();
        v.insert(v.end(), it->second.begin(), it->second.end());
        std::inplace_merge(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end(),
                           [](const Sample& a, const Sample& b) { return a.tNs < b.tNs; });
      }
    }
  }
  return m;
}

// A run continues while samples are one nominal interval apart (either file's, where two files
// meet). Wider steps are gaps; narrower ones (irregular epochs) would make the interpolation
// ill-conditioned, so they end the run too.
bool breaksRun(const Sample& before, const Sample& after) {
  const std::int64_t step = after.tNs - before.tNs;
  const std::int64_t widest = std::max(after.stepNs, before.stepNs) + kStepToleranceNs;
  const std::int64_t narrowest = std::min(after.stepNs, before.stepNs) - kStepToleranceNs;
  return step > widest || step < narrowest;
}

// The common step (ns) when every sample is the same step after the previous, else 0.
std::int64_t uniformStep(const std::vector<Sample>& v) {
  if (v.size() < 2) {
    return 0;
  }
  std::int64_t step = v[1].tNs - v[0].tNs;
  for (std::size_t i = 2; i < v.size() && step != 0; ++i) {
    if (v[i].tNs - v[i - 1].tNs != step) {
      step = 0;
    }
  }
  return step;
}

// "SP3 file a.sp3", or "4 SP3 files, a.sp3, b.sp3, c.sp3 (+1 more)".
std::string describeFiles(const std::vector<const Sp3File*>& used) {
  if (used.size() == 1) {
    return "SP3 file " + baseName(used.front()->path);
  }
  const auto shown = std::span(used).first(std::min<std::size_t>(used.size(), 3));
  std::string out = std::to_string(used.size()) + " SP3 files, " +
                    join(shown, ", ", [](const Sp3File* f) { return baseName(f->path); });
  if (used.size() > 3) {
    out += " (+" + std::to_string(used.size() - 3) + " more)";
  }
  return out;
}

// Notes on the merge: frames that differ, and gaps between the files' spans wider than a step.
std::vector<std::string> notesOnMerge(const std::vector<const Sp3File*>& used, const Merged& m) {
  std::vector<std::string> notes;
  std::set<std::string> frames;
  for (const auto* f : used) {
    frames.insert(f->header.coordinateFrame);
  }
  if (frames.size() > 1) {
    notes.push_back("the files use different reference frames (" + join(frames) +
                    "); their positions are merged as given (differences are centimetres)");
  }
  std::vector<std::size_t> byStart(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    byStart[i] = i;
  }
  std::sort(byStart.begin(), byStart.end(),
            [&](std::size_t a, std::size_t b) { return m.fileFirst[a] < m.fileFirst[b]; });
  std::int64_t reach = m.fileLast[byStart.front()];
  for (std::size_t k = 1; k < byStart.size(); ++k) {
    const std::size_t f = byStart[k];
    if (m.fileFirst[f] - reach > intervalNs(*used[f]) + kStepToleranceNs) {
      notes.push_back("no orbit data from " + formatIso8601Utc(GpsTime::fromNanoseconds(reach)) + " to " +
                      formatIso8601Utc(GpsTime::fromNanoseconds(m.fileFirst[f])) + " (before " +
                      baseName(used[f]->path) + "): every satellite is unavailable there");
    }
    reach = std::max(reach, m.fileLast[f]);
  }
  return notes;
}

} // namespace

Sp3Ephemeris::Sp3Ephemeris(const std::vector<Sp3File>& files, const Sp3InterpolationOptions& options)
    : m_order(options.order), m_kepler(options.keplerReference) {
  if (m_order < 1 || m_order > kMaxOrder) {
    throw ConfigurationError("interpolation order " + std::to_string(m_order) + " out of range; expected 1 to " +
                             std::to_string(kMaxOrder));
  }
  // Lagrange denominators prod_{m != j} (j - m) for equally spaced nodes 0..order.
  for (int j = 0; j <= m_order; ++j) {
    double den = 1.0;
    for (int m = 0; m <= m_order; ++m) {
      if (m != j) {
        den *= static_cast<double>(j - m);
      }
    }
    m_uniformInvDenominator[static_cast<std::size_t>(j)] = 1.0 / den;
  }
  std::vector<const Sp3File*> used;
  for (const auto& f : files) {
    if (!f.epochs.empty()) {
      used.push_back(&f);
    }
  }
  if (used.empty()) {
    throw InputError(files.empty() ? "" : files.front().path, 0, "no SP3 epochs to build an orbit store from");
  }
  const Merged merged = mergeFiles(used);
  m_coverage.first = GpsTime::fromNanoseconds(*std::min_element(merged.fileFirst.begin(), merged.fileFirst.end()));
  m_coverage.last = GpsTime::fromNanoseconds(*std::max_element(merged.fileLast.begin(), merged.fileLast.end()));
  m_frameEpoch = m_coverage.first;

  m_lookup.assign(kKnownSystems.size() * kPrnSlots, -1);
  for (const auto& [sat, v] : merged.series) {
    if (v.empty()) {
      continue;
    }
    Series s;
    s.sat = sat;
    s.begin = static_cast<std::uint32_t>(m_timesNs.size());
    s.slideAtStart = v.front().tNs == merged.fileFirst[v.front().file];
    s.slideAtEnd = v.back().tNs == merged.fileLast[v.back().file];
    std::uint32_t segmentBegin = s.begin;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto idx = static_cast<std::uint32_t>(m_timesNs.size());
      if (i > 0 && breaksRun(v[i - 1], v[i])) {
        buildReference(segmentBegin, idx);
        segmentBegin = idx;
      }
      m_timesNs.push_back(v[i].tNs);
      // Into the frame of m_frameEpoch; see the header for why this equals rotating every sample
      // into the frame of the requested instant.
      const double dt = static_cast<double>(m_frameEpoch.nanoseconds() - v[i].tNs) * 1e-9;
      m_values.push_back(rotateEarthFrame(v[i].positionM, kEarthRotationRate * dt));
      m_segmentOf.push_back(static_cast<std::uint32_t>(m_segments.size()));
    }
    s.end = static_cast<std::uint32_t>(m_timesNs.size());
    buildReference(segmentBegin, s.end);
    s.uniformStepNs = uniformStep(v);
    m_lookup[static_cast<std::size_t>(systemIndex(sat.system) * kPrnSlots + sat.prn)] =
        static_cast<std::int32_t>(m_series.size());
    m_series.push_back(s);
  }
  m_description = describeFiles(used);
  m_notes = notesOnMerge(used, merged);
}

int Sp3Ephemeris::seriesIndex(const SatId& sat) const {
  const int sys = systemIndex(sat.system);
  if (sys < 0 || sat.prn < 0 || sat.prn >= kPrnSlots) {
    return -1;
  }
  return m_lookup[static_cast<std::size_t>(sys * kPrnSlots + sat.prn)];
}

std::vector<SatId> Sp3Ephemeris::satellites() const {
  std::vector<SatId> out;
  out.reserve(m_series.size());
  for (const auto& s : m_series) {
    out.push_back(s.sat);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t Sp3Ephemeris::sampleCount(const SatId& sat) const {
  const int i = seriesIndex(sat);
  return i < 0 ? 0 : m_series[static_cast<std::size_t>(i)].end - m_series[static_cast<std::size_t>(i)].begin;
}

void Sp3Ephemeris::buildReference(std::uint32_t begin, std::uint32_t end) {
  // Called when the run [begin, end) of one satellite is complete; its samples hold positions.
  Segment seg;
  const auto n = static_cast<std::uint32_t>(m_order + 1);
  if (m_kepler && end - begin >= n) {
    const std::uint32_t mid = begin + (end - begin) / 2;
    const std::uint32_t lo = std::min(std::max(mid, begin + n / 2) - n / 2, end - n);
    // The reference osculates the samples at `mid`: its velocity is the derivative of the
    // interpolant there. That derivative is itself better once a reference is subtracted, so
    // a few passes refine it (they converge to the exact orbit when the motion is two-body).
    Eigen::Vector3d position, velocity;
    interpolate(&m_timesNs[lo], &m_values[lo], m_timesNs[mid], position, velocity);
    std::optional<KeplerOrbit> k;
    std::array<Eigen::Vector3d, kMaxOrder + 1> window;
    for (int pass = 0; pass < 4; ++pass) {
      k = KeplerOrbit::fromState(m_values[mid], velocity);
      if (!k) {
        break;
      }
      for (std::uint32_t m = 0; m < n; ++m) {
        Eigen::Vector3d p, v;
        k->propagate(static_cast<double>(m_timesNs[lo + m] - m_timesNs[mid]) * 1e-9, p, v);
        window[m] = m_values[lo + m] - p;
      }
      Eigen::Vector3d dp, dv;
      interpolate(&m_timesNs[lo], window.data(), m_timesNs[mid], dp, dv);
      Eigen::Vector3d p0, v0;
      k->propagate(0.0, p0, v0);
      velocity = v0 + dv;
    }
    if (k) {
      seg.reference = *k;
      seg.referenceNs = m_timesNs[mid];
      seg.hasReference = true;
      // Departures; a reference that does not follow the samples (corrupt data, a manoeuvre
      // mid-run) is dropped rather than trusted: plain interpolation is then used for the run.
      std::vector<Eigen::Vector3d> departure(end - begin);
      for (std::uint32_t i = begin; i < end; ++i) {
        Eigen::Vector3d p, v;
        seg.reference.propagate(static_cast<double>(m_timesNs[i] - seg.referenceNs) * 1e-9, p, v);
        departure[i - begin] = m_values[i] - p;
        if (departure[i - begin].norm() > 0.1 * m_values[i].norm()) {
          seg.hasReference = false;
          break;
        }
      }
      if (seg.hasReference) {
        std::copy(departure.begin(), departure.end(), m_values.begin() + begin);
      }
    }
  }
  m_segments.push_back(seg);
}

namespace {

// Lagrange basis at x for N nodes, given d[m] = x - x_m and inv[j] = 1 / prod_{m != j} (x_j - x_m):
// value weights l[j] and derivative weights dl[j] (per unit of x). Prefix and suffix products of
// the d (with their derivatives) give every prod_{m != j} d_m in O(N); N fixed at compile time
// lets the compiler unroll and vectorise the loops.
template <int N>
void lagrangeBasis(const double* d, const double* inv, double* l, double* dl) {
  double preP[N + 1], preD[N + 1], sufP[N + 1], sufD[N + 1];
  preP[0] = 1.0;
  preD[0] = 0.0;
  sufP[N] = 1.0;
  sufD[N] = 0.0;
  for (int m = 0; m < N; ++m) {
    preP[m + 1] = preP[m] * d[m];
    preD[m + 1] = preD[m] * d[m] + preP[m];
  }
  for (int m = N - 1; m >= 0; --m) {
    sufP[m] = sufP[m + 1] * d[m];
    sufD[m] = sufD[m + 1] * d[m] + sufP[m + 1];
  }
  for (int j = 0; j < N; ++j) {
    l[j] = preP[j] * sufP[j + 1] * inv[j];
    dl[j] = (preD[j] * sufP[j + 1] + preP[j] * sufD[j + 1]) * inv[j];
  }
}

template <int... Ns>
void lagrangeBasisN(int n, const double* d, const double* inv, double* l, double* dl,
                    std::integer_sequence<int, Ns...>) {
  // Dispatches the runtime window size to its compile-time instantiation.
  static_cast<void>(((n == Ns + 2 ? (lagrangeBasis<Ns + 2>(d, inv, l, dl), true) : false) || ...));
}

} // namespace

void Sp3Ephemeris::interpolate(const std::int64_t* times, const Eigen::Vector3d* values, std::int64_t tn,
                               Eigen::Vector3d& value, Eigen::Vector3d& rate) const {
  // x = (t - t_0) / h with h the first step: nodes are 0, 1, ..., n - 1 when equally spaced.
  const int n = m_order + 1;
  const std::int64_t hNs = times[1] - times[0];
  const double h = static_cast<double>(hNs);
  bool uniform = true;
  for (int m = 2; m < n; ++m) {
    uniform = uniform && times[m] - times[m - 1] == hNs;
  }
  double d[kMaxOrder + 1], inv[kMaxOrder + 1], l[kMaxOrder + 1], dl[kMaxOrder + 1];
  const double x = static_cast<double>(tn - times[0]) / h;
  if (uniform) {
    for (int m = 0; m < n; ++m) {
      d[m] = x - static_cast<double>(m);
      inv[m] = m_uniformInvDenominator[static_cast<std::size_t>(m)];
    }
  } else {
    double node[kMaxOrder + 1];
    for (int m = 0; m < n; ++m) {
      node[m] = static_cast<double>(times[m] - times[0]) / h;
      d[m] = x - node[m];
    }
    for (int j = 0; j < n; ++j) {
      double den = 1.0;
      for (int m = 0; m < n; ++m) {
        den *= m == j ? 1.0 : node[j] - node[m];
      }
      inv[j] = 1.0 / den;
    }
  }
  lagrangeBasisN(n, d, inv, l, dl, std::make_integer_sequence<int, kMaxOrder>{});
  double v0 = 0.0, v1 = 0.0, v2 = 0.0, r0 = 0.0, r1 = 0.0, r2 = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* p = values[j].data();
    v0 += l[j] * p[0];
    v1 += l[j] * p[1];
    v2 += l[j] * p[2];
    r0 += dl[j] * p[0];
    r1 += dl[j] * p[1];
    r2 += dl[j] * p[2];
  }
  const double perSecond = static_cast<double>(kNsPerS) / h; // d/dx -> d/dt
  value = {v0, v1, v2};
  rate = {r0 * perSecond, r1 * perSecond, r2 * perSecond};
}

bool Sp3Ephemeris::covers(GpsTime t) const {
  const auto margin = static_cast<std::int64_t>(kEdgeMarginS * kNsPerS);
  return t.nanoseconds() >= m_coverage.first.nanoseconds() - margin &&
         t.nanoseconds() <= m_coverage.last.nanoseconds() + margin;
}

std::optional<SatState> Sp3Ephemeris::state(const SatId& sat, GpsTime t) const {
  const std::int64_t tn = t.nanoseconds();
  if (!covers(t)) {
    requireCoverage(*this, t, t); // throws, stating the coverage
  }
  const int si = seriesIndex(sat);
  if (si < 0) {
    return std::nullopt;
  }
  const Series& s = m_series[static_cast<std::size_t>(si)];
  const std::int64_t* times = m_timesNs.data();
  const auto n = static_cast<std::uint32_t>(m_order + 1);
  if (s.end - s.begin < n) {
    return std::nullopt;
  }
  const auto margin = static_cast<std::int64_t>(kEdgeMarginS * kNsPerS);
  // Within the margin beyond a file's first or last epoch the window at that end answers.
  const bool before = tn<times[s.begin], after = tn> times[s.end - 1];
  if ((before && !(s.slideAtStart && tn >= times[s.begin] - margin)) ||
      (after && !(s.slideAtEnd && tn <= times[s.end - 1] + margin))) {
    return std::nullopt;
  }
  // k: the last sample at or before t.
  std::uint32_t k = 0;
  if (before) {
    k = s.begin;
  } else if (after) {
    k = s.end - 1;
  } else if (s.uniformStepNs > 0) {
    k = s.begin + static_cast<std::uint32_t>((tn - times[s.begin]) / s.uniformStepNs);
  } else {
    k = static_cast<std::uint32_t>(std::upper_bound(times + s.begin, times + s.end, tn) - times) - 1;
  }
  std::int64_t lo = 0;
  if (n % 2 == 1) {
    std::uint32_t nearest = k;
    if (k + 1 < s.end && times[k + 1] - tn < tn - times[k]) {
      nearest = k + 1;
    }
    lo = static_cast<std::int64_t>(nearest) - static_cast<std::int64_t>(n / 2);
  } else {
    lo = static_cast<std::int64_t>(k) - static_cast<std::int64_t>(n / 2 - 1);
  }
  if (lo < static_cast<std::int64_t>(s.begin)) {
    if (!s.slideAtStart) {
      return std::nullopt;
    }
    lo = s.begin;
  }
  if (lo + n > s.end) {
    if (!s.slideAtEnd) {
      return std::nullopt;
    }
    lo = s.end - n;
  }
  const auto w = static_cast<std::uint32_t>(lo);
  const std::uint32_t segment = m_segmentOf[w];
  if (m_segmentOf[w + n - 1] != segment) {
    return std::nullopt; // a gap inside the window
  }
  Eigen::Vector3d pos, dpos;
  interpolate(times + w, m_values.data() + w, tn, pos, dpos);
  const Segment& seg = m_segments[segment];
  if (seg.hasReference) {
    Eigen::Vector3d p, v;
    seg.reference.propagate(static_cast<double>(tn - seg.referenceNs) * 1e-9, p, v);
    pos += p;
    dpos += v;
  }

  // Back from the storage frame to the frame of t; the frame's own rotation adds -omega x r.
  const double angle = kEarthRotationRate * static_cast<double>(tn - m_frameEpoch.nanoseconds()) * 1e-9;
  SatState out;
  out.positionM = rotateEarthFrame(pos, angle);
  const Eigen::Vector3d v = rotateEarthFrame(dpos, angle);
  out.velocityMps = velocityInRotatingFrame(out.positionM, v, kEarthRotationRate);
  return out;
}

} // namespace gnssray
