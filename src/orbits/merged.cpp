#include "gnssray/orbits/merged.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace gnssray {

OrbitClass orbitClassOf(const Ephemeris& eph) {
  const auto c = eph.coverage();
  const auto p = eph.provenance(c.first, c.last);
  return p.parts.empty() ? OrbitClass::Nominal : p.parts.front().orbitClass;
}

MergedEphemeris::MergedEphemeris(std::vector<std::unique_ptr<Ephemeris>> members) {
  if (members.empty()) {
    throw ConfigurationError("no orbit store to merge");
  }
  // Best class first; of one class, the later given first (it wins).
  std::vector<std::size_t> order(members.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<OrbitClass> classes;
  for (const auto& m : members) {
    classes.push_back(orbitClassOf(*m));
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return classes[a] != classes[b] ? classes[a] < classes[b] : a > b;
  });
  std::string description;
  for (const std::size_t i : order) {
    m_satellites.push_back(members[i]->satellites());
    m_classes.push_back(classes[i]);
    description += (description.empty() ? "" : " + ") + members[i]->description();
    const auto c = members[i]->coverage();
    if (m_members.empty()) {
      m_coverage = c;
    } else {
      m_coverage = {std::min(m_coverage.first, c.first), std::max(m_coverage.last, c.last)};
    }
    m_members.push_back(std::move(members[i]));
  }
  m_description = description;
}

std::vector<SatId> MergedEphemeris::satellites() const {
  std::vector<SatId> out;
  for (const auto& s : m_satellites) {
    out.insert(out.end(), s.begin(), s.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool MergedEphemeris::covers(GpsTime t) const {
  return std::any_of(m_members.begin(), m_members.end(), [&](const auto& m) { return m->covers(t); });
}

const Ephemeris* MergedEphemeris::memberFor(const SatId& sat, GpsTime t) const {
  for (std::size_t i = 0; i < m_members.size(); ++i) {
    if (m_members[i]->covers(t) && std::binary_search(m_satellites[i].begin(), m_satellites[i].end(), sat) &&
        m_members[i]->state(sat, t)) {
      return m_members[i].get();
    }
  }
  return nullptr;
}

std::optional<SatState> MergedEphemeris::state(const SatId& sat, GpsTime t) const {
  bool covered = false;
  for (std::size_t i = 0; i < m_members.size(); ++i) {
    if (!m_members[i]->covers(t)) {
      continue;
    }
    covered = true;
    if (!std::binary_search(m_satellites[i].begin(), m_satellites[i].end(), sat)) {
      continue;
    }
    if (auto s = m_members[i]->state(sat, t)) {
      return s;
    }
  }
  if (!covered) {
    requireCoverage(*this, t, t);
    // Inside the span but covered by no member: between two of them.
    GpsTime before = m_coverage.first, after = m_coverage.last;
    for (const auto& m : m_members) {
      const auto c = m->coverage();
      if (c.last < t) {
        before = std::max(before, c.last);
      }
      if (c.first > t) {
        after = std::min(after, c.first);
      }
    }
    throwCoverageHole(*this, t, before, after);
  }
  return std::nullopt;
}

OrbitProvenance MergedEphemeris::provenance(GpsTime first, GpsTime last) const {
  OrbitProvenance out;
  for (std::size_t i = 0; i < m_members.size(); ++i) {
    const auto c = m_members[i]->coverage();
    if (c.last < first || c.first > last) {
      continue;
    }
    // Shadowed: every satellite of this member belongs to a better member covering the interval.
    bool shadowed = true;
    for (const auto& sat : m_satellites[i]) {
      bool taken = false;
      for (std::size_t j = 0; j < i && !taken; ++j) {
        taken = m_classes[j] < m_classes[i] && m_members[j]->covers(first) && m_members[j]->covers(last) &&
                std::binary_search(m_satellites[j].begin(), m_satellites[j].end(), sat);
      }
      if (!taken) {
        shadowed = false;
        break;
      }
    }
    if (shadowed) {
      continue;
    }
    const GpsTime a = std::max(first, c.first), b = std::min(last, c.last);
    for (const auto& part : m_members[i]->provenance(a, b).parts) {
      const auto same = std::find_if(out.parts.begin(), out.parts.end(),
                                     [&](const auto& p) { return p.orbitClass == part.orbitClass; });
      if (same == out.parts.end()) {
        out.parts.push_back(part);
      } else if (std::isfinite(part.minAgeDays)) {
        same->minAgeDays =
            std::isfinite(same->minAgeDays) ? std::min(same->minAgeDays, part.minAgeDays) : part.minAgeDays;
        same->maxAgeDays =
            std::isfinite(same->maxAgeDays) ? std::max(same->maxAgeDays, part.maxAgeDays) : part.maxAgeDays;
      }
    }
  }
  std::stable_sort(out.parts.begin(), out.parts.end(),
                   [](const auto& x, const auto& y) { return x.orbitClass < y.orbitClass; });
  return out;
}

} // namespace gnssray
