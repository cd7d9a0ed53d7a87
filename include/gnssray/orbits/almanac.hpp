#pragma once
// Almanacs: the reduced Keplerian orbits that GPS and Galileo broadcast for every satellite and
// that planning tools publish as files: GPS YUMA and SEM (the US Coast Guard NAVCEN formats) and
// the Galileo almanac XML of the European GNSS Service Centre. Propagation follows IS-GPS-200
// Table 20-VI (GPS; QZSS YUMA files use it too) and the Galileo OS SIS ICD's almanac section
// (Galileo), with the system's constants as in broadcast.hpp: no harmonic corrections, no mean
// motion correction, no inclination rate.
//
// Weeks: YUMA and SEM write the almanac week modulo 1024 (NAVCEN's files since the 2019 rollover
// write 0-1023); a week of 1024 or more is taken as written. The 1024-week era is resolved from the
// time the orbits are asked for (AlmanacReadOptions::near): the era that puts the time of
// applicability nearest it. The Galileo XML's week (2 bits) is resolved from the file's issue date
// when its header has one, else the same way. Each file's report says how its week was read.
//
// For each satellite and instant the almanac entry with the nearest time of applicability (toa)
// applies (a tie takes the later toa; equal toa the last read). An almanac answers for
// kAlmanacMaxAgeDays either side of its toa; beyond kAlmanacGoodForDays its positions count as
// approximate (docs/orbits.md gives the measured direction errors behind both numbers).

#include "gnssray/orbits/ephemeris.hpp"
#include "gnssray/orbits/rinex_nav.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// Age (days from the toa) up to which almanac positions are not marked approximate.
inline constexpr double kAlmanacGoodForDays = 7.0;
/// Age (days from the toa) beyond which an almanac gives no positions (outside its coverage).
inline constexpr double kAlmanacMaxAgeDays = 90.0;

/// One satellite's almanac.
struct AlmanacEntry {
  SatId sat;
  GpsTime toa;             ///< time of applicability (GPST), the week resolved
  KeplerElements elements; ///< harmonic terms, deltaN and iDot are zero; angles in radians
  int health = 0;          ///< as written (YUMA/SEM health word, Galileo signal status)
  bool healthy = true;
  std::uint64_t line = 0; ///< first line of the entry in its file
  std::size_t file = 0;   ///< index of its file among those a store was built from
};

/// A parsed almanac file.
struct AlmanacFile {
  std::string path;
  std::string format; ///< "YUMA", "SEM", "Galileo almanac XML"
  std::vector<AlmanacEntry> entries;
  int weekInFile = 0;   ///< the week as written (modulo 1024 for YUMA/SEM, 4 for Galileo)
  int gpsWeek = 0;      ///< the GPS week it was resolved to
  std::string weekNote; ///< how: "week 566 read as GPS week 1590 (2010-06-27), ..."
  std::vector<std::string> warnings;
};

struct AlmanacReadOptions {
  /// The instant (GPST) the orbits are asked for first; resolves the week's era. Without it,
  /// the current date.
  std::optional<GpsTime> near;
};

/// True when `text` looks like each format (content only, not the name).
bool looksLikeYuma(std::string_view text);
bool looksLikeSem(std::string_view text);
bool looksLikeGalileoAlmanacXml(std::string_view text);

/// Parsers; `name` is used in messages ("file:line: expected ... (field), got '...'").
AlmanacFile parseYuma(std::string_view text, const std::string& name, const AlmanacReadOptions& options = {});
AlmanacFile parseSem(std::string_view text, const std::string& name, const AlmanacReadOptions& options = {});
AlmanacFile parseGalileoAlmanacXml(std::string_view text, const std::string& name,
                                   const AlmanacReadOptions& options = {});

/// Position and velocity (ECEF, m and m/s) at `t` (GPST) of an almanac entry.
SatState almanacState(const AlmanacEntry& entry, GpsTime t);

class AlmanacEphemeris final : public Ephemeris {
public:
  /// Every entry of every file (see the file comment for which applies). Throws InputError when
  /// no file holds an entry.
  explicit AlmanacEphemeris(const std::vector<AlmanacFile>& files);

  std::vector<SatId> satellites() const override;
  /// nullopt when `sat` has no entry within kAlmanacMaxAgeDays of t, or the entry is unhealthy.
  std::optional<SatState> state(const SatId& sat, GpsTime t) const override;
  TimeSpan coverage() const override { return m_coverage; }
  bool covers(GpsTime t) const override;
  /// Almanac, with the smallest and largest age of the entries that apply over [first, last].
  OrbitProvenance provenance(GpsTime first, GpsTime last) const override;
  std::string description() const override { return m_description; }

  /// The entry that applies to `sat` at `t` (healthy or not), or nullptr.
  const AlmanacEntry* entryFor(const SatId& sat, GpsTime t) const;
  /// Satellites whose entries say unhealthy, sorted.
  std::vector<SatId> unhealthy() const;

private:
  struct Series {
    SatId sat;
    std::vector<AlmanacEntry> records; ///< increasing toa, one per toa
  };

  std::vector<Series> m_series;
  std::vector<TimeSpan> m_spans;
  TimeSpan m_coverage;
  std::string m_description;
};

} // namespace gnssray
