#pragma once
// Several orbit stores of different accuracy classes as one: for each satellite and instant the
// best class that covers the instant and knows the satellite answers (precise > broadcast >
// almanac > TLE > nominal; between stores of one class the later given wins). A store that covers
// the instant but has no state for the satellite there (a gap in an SP3 file, an unhealthy
// broadcast record) gives way to the next. An instant that no store covers is outside the
// coverage (ProcessingError), as for any source.

#include "gnssray/orbits/ephemeris.hpp"

#include <memory>
#include <string>
#include <vector>

namespace gnssray {

class MergedEphemeris final : public Ephemeris {
public:
  /// `members` in the order given (the command line's); ConfigurationError when empty.
  explicit MergedEphemeris(std::vector<std::unique_ptr<Ephemeris>> members);

  std::vector<SatId> satellites() const override;
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  /// From the earliest first instant of a member to the latest last.
  TimeSpan coverage() const override { return m_coverage; }
  bool covers(GpsTime t) const override;
  /// The classes of the members that answer for some satellite over [first, last], best first:
  /// a member whose satellites all belong to better members covering the whole interval is left out.
  OrbitProvenance provenance(GpsTime first, GpsTime last) const override;
  /// The members' descriptions joined by " + ", best class first.
  std::string description() const override { return m_description; }

  /// The members, best class first.
  const std::vector<std::unique_ptr<Ephemeris>>& members() const { return m_members; }
  /// The member that answers for `sat` at `t`, or nullptr.
  const Ephemeris* memberFor(const SatId& sat, GpsTime t) const;

private:
  std::vector<std::unique_ptr<Ephemeris>> m_members;
  std::vector<std::vector<SatId>> m_satellites; ///< per member, sorted
  std::vector<OrbitClass> m_classes;            ///< per member
  TimeSpan m_coverage;
  std::string m_description;
};

/// The accuracy class of a store: that of its positions over its whole coverage (the best one
/// for a merge).
OrbitClass orbitClassOf(const Ephemeris& eph);

} // namespace gnssray
