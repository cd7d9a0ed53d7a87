// NMEA 0183 logs: GSV (satellites in view with elevation, azimuth and SNR, every talker, the
// NMEA 4.10/4.11 signal id), GGA (fix), RMC and ZDA (date), GSA (satellites used). Sentences
// are found anywhere on a line; everything else is counted and skipped.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"
#include "obs/civil_days.hpp"
#include "obs/epoch_order.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>

namespace gnssray {

std::optional<SatId> nmeaSatellite(std::string_view talker, int n) {
  const auto sat = [](char s, int prn) { return std::optional<SatId>(SatId{s, prn}); };
  if (talker == "GL") {
    if (n >= 65 && n <= 96) {
      return sat('R', n - 64);
    }
    if (n >= 1 && n <= 32) {
      return sat('R', n);
    }
    return std::nullopt;
  }
  if (talker == "GA") {
    if (n >= 1 && n <= 36) {
      return sat('E', n);
    }
    if (n >= 101 && n <= 136) {
      return sat('E', n - 100); // Samsung phones (GnssLogger logs): Galileo PRN + 100
    }
    if (n >= 301 && n <= 336) {
      return sat('E', n - 300);
    }
    return std::nullopt;
  }
  if (talker == "GB" || talker == "BD") {
    if (n >= 1 && n <= 63) {
      return sat('C', n);
    }
    if (n >= 201 && n <= 263) {
      return sat('C', n - 200);
    }
    if (n >= 401 && n <= 463) {
      return sat('C', n - 400);
    }
    return std::nullopt;
  }
  if (talker == "GQ" || talker == "QZ") {
    if (n >= 1 && n <= 10) {
      return sat('J', n);
    }
    if (n >= 193 && n <= 202) {
      return sat('J', n - 192);
    }
    return std::nullopt;
  }
  if (talker == "GI") {
    return n >= 1 && n <= 14 ? sat('I', n) : std::nullopt;
  }
  // GP, GN and others: the extended numbering (NMEA 4.0 and receiver conventions).
  if (n >= 1 && n <= 32) {
    return sat('G', n);
  }
  if (n >= 33 && n <= 64) {
    return sat('S', n + 87 - 100); // NMEA 33-64 are SBAS PRN 120-151
  }
  if (n >= 65 && n <= 96) {
    return sat('R', n - 64);
  }
  if (n >= 152 && n <= 158) {
    return sat('S', n - 100);
  }
  if (n >= 193 && n <= 202) {
    return sat('J', n - 192);
  }
  if (n >= 201 && n <= 263) {
    return sat('C', n - 200);
  }
  if (n >= 301 && n <= 336) {
    return sat('E', n - 300);
  }
  if (n >= 401 && n <= 463) {
    return sat('C', n - 400);
  }
  return std::nullopt;
}

std::string nmeaSignalCode(char system, int id) {
  static const std::map<char, std::array<const char*, 13>> table = {
      // id:   0 (none)  1     2     3     4     5     6     7     8     9     A     B     C
      {'G', {"1C", "1C", "1W", "1M", "2W", "2S", "2L", "5I", "5Q", "", "", "", ""}},
      {'R', {"1C", "1C", "1P", "2C", "2P", "", "", "", "", "", "", "", ""}},
      {'E', {"1X", "5X", "7X", "8X", "6A", "6X", "1A", "1X", "", "", "", "", ""}},
      {'C', {"2I", "2I", "2Q", "1X", "1A", "5X", "7D", "8X", "6I", "6Q", "6A", "7I", "7Q"}},
      {'J', {"1C", "1C", "1S", "1L", "", "2S", "2L", "5I", "5Q", "6S", "6E", "", ""}},
      {'I', {"5A", "5A", "9A", "5B", "9B", "", "", "", "", "", "", "", ""}},
      {'S', {"1C", "1C", "", "", "", "", "", "", "", "", "", "", ""}},
  };
  const auto it = table.find(system);
  if (it == table.end() || id < 0 || id > 12) {
    return "";
  }
  return it->second[static_cast<std::size_t>(id)];
}

namespace {

struct Date {
  int year = 0;
  int month = 0;
  int day = 0;
};

std::optional<double> timeOfDay(std::string_view f) {
  f = trim(f);
  if (f.size() < 6) {
    return std::nullopt;
  }
  const auto hh = parseInt(f.substr(0, 2));
  const auto mm = parseInt(f.substr(2, 2));
  const auto ss = parseDouble(f.substr(4));
  if (!hh || !mm || !ss || *hh > 23 || *mm > 59 || *ss < 0 || *ss >= 61) {
    return std::nullopt;
  }
  return static_cast<double>(*hh * 3600 + *mm * 60) + *ss;
}

std::optional<double> angle(std::string_view f, std::string_view hemi, int degDigits) {
  f = trim(f);
  if (f.size() < static_cast<std::size_t>(degDigits) + 2) {
    return std::nullopt;
  }
  const auto d = parseInt(f.substr(0, static_cast<std::size_t>(degDigits)));
  const auto m = parseDouble(f.substr(static_cast<std::size_t>(degDigits)));
  if (!d || !m || *m < 0 || *m >= 60) {
    return std::nullopt;
  }
  const double v = static_cast<double>(*d) + *m / 60.0;
  if (hemi == "S" || hemi == "W") {
    return -v;
  }
  if (hemi == "N" || hemi == "E") {
    return v;
  }
  return std::nullopt;
}

struct PendingEpoch {
  double tod = 0.0;
  std::optional<Date> date; // given by RMC/ZDA in this epoch
  std::map<SatId, SatelliteObservation> sats;
  std::set<SatId> used;
  std::optional<Geodetic> fix;
  EpochOrigin origin;
  /// Addresses of the sentences a receiver sends once an epoch (GPGGA, GNRMC...) seen in it.
  std::set<std::string, std::less<>> once;
};

class NmeaReader {
public:
  NmeaReader() { m_set.format = "NMEA"; }

  /// The lines that follow come from the file `name` (its line 1 next); a reader given several
  /// reads them as one log in that order.
  void beginSource(const std::string& name) {
    m_sources.push_back(name);
    m_set.source += (m_set.source.empty() ? "" : ", ") + name;
    m_line = 0;
  }

  void line(std::string_view text) {
    ++m_set.counts.lines;
    ++m_line;
    if (!text.empty() && text.back() == '\r') {
      text.remove_suffix(1);
    }
    if (trim(text).empty() || trim(text).front() == '#') {
      return;
    }
    if (std::any_of(text.begin(), text.end(), [](char c) {
          const auto u = static_cast<unsigned char>(c);
          return (u < 0x20 && u != '\t') || u >= 0x7f;
        })) {
      ++m_set.counts.binaryLines;
      return;
    }
    const auto start = text.find_first_of("$!");
    const auto star = start == std::string_view::npos ? start : text.find('*', start);
    if (star == std::string_view::npos || star + 3 > text.size()) {
      ++m_set.counts.garbageLines;
      return;
    }
    const auto body = text.substr(start + 1, star - start - 1);
    unsigned sum = 0;
    for (char c : body) {
      sum ^= static_cast<unsigned char>(c);
    }
    const auto given = parseHex(text.substr(star + 1, 2));
    if (!given) {
      ++m_set.counts.garbageLines;
      return;
    }
    if (*given != sum) {
      ++m_set.counts.checksumFailures;
      return;
    }
    sentence(split(body, ','));
  }

  ObservationSet finish() {
    closeEpoch();
    resolveDates();
    putInTimeOrder();
    positionFromFirstFix(m_set);
    return std::move(m_set);
  }

private:
  static std::optional<unsigned> parseHex(std::string_view s) {
    unsigned v = 0;
    for (char c : s) {
      v <<= 4;
      if (c >= '0' && c <= '9') {
        v |= static_cast<unsigned>(c - '0');
      } else if (c >= 'A' && c <= 'F') {
        v |= static_cast<unsigned>(c - 'A' + 10);
      } else if (c >= 'a' && c <= 'f') {
        v |= static_cast<unsigned>(c - 'a' + 10);
      } else {
        return std::nullopt;
      }
    }
    return v;
  }

  void sentence(const std::vector<std::string_view>& f) {
    if (f.empty() || f[0].size() != 5 || f[0][0] == 'P') {
      ++m_set.counts.unknownSentences; // proprietary ($PUBX, $PSTI...) or odd addresses
      return;
    }
    const auto talker = f[0].substr(0, 2);
    const auto type = f[0].substr(2);
    bool ok = true;
    if (type == "GSV") {
      ok = gsv(talker, f);
    } else if (type == "GGA") {
      ok = gga(f);
    } else if (type == "RMC") {
      untimedWhenEmpty(f, 1);
      ok = timed(f, 1, true) && rmcDate(f);
    } else if (type == "ZDA") {
      ok = timed(f, 1) && zdaDate(f);
    } else if (type == "GSA") {
      ok = gsa(talker, f);
    } else if (type == "GNS" || type == "GST") {
      ok = timed(f, 1);
    } else if (type == "GLL") {
      ok = timed(f, 5);
    } else {
      ++m_set.counts.unknownSentences;
      return;
    }
    if (ok) {
      ++m_set.counts.sentences;
      if (m_current) {
        m_current->origin.lastLine = m_line;
      }
    } else {
      ++m_set.counts.malformedSentences;
    }
  }

  /// GGA and RMC, which a receiver sends every epoch, without a time (no fix yet, after a
  /// restart): the receiver does not know the time, so the sentences that follow until the next
  /// time (GSV, GSA) belong to no epoch, not to the last one with a time.
  void untimedWhenEmpty(const std::vector<std::string_view>& f, std::size_t k) {
    if (f.size() > k && trim(f[k]).empty() && m_current && m_current->tod >= 0.0) {
      closeEpoch();
      openEpoch(-1.0);
    }
  }

  void openEpoch(double tod) {
    m_current = PendingEpoch{};
    m_current->tod = tod;
    m_current->origin = {m_sources.size() - 1, m_line, m_line};
  }

  /// Opens a new epoch when field `k` holds a time of day other than the current one, or, for a
  /// sentence sent `once` an epoch (GGA, RMC), the same time again in a sentence of the same
  /// address (talker and type) as one the current epoch already had: the epoch repeated (two
  /// logs, the second starting where the first ended), which finish() then keeps once or
  /// reports. A sentence without a time (no fix yet) changes nothing.
  bool timed(const std::vector<std::string_view>& f, std::size_t k, bool once = false) {
    if (f.size() <= k || trim(f[k]).empty()) {
      return true;
    }
    const auto tod = timeOfDay(f[k]);
    if (!tod) {
      return false;
    }
    if (!m_current || std::abs(m_current->tod - *tod) > 1e-6 || (once && m_current->once.count(f[0]) != 0)) {
      closeEpoch();
      openEpoch(*tod);
    }
    if (once) {
      m_current->once.emplace(f[0]);
    }
    return true;
  }

  bool rmcDate(const std::vector<std::string_view>& f) {
    if (f.size() < 10 || trim(f[9]).empty() || !m_current) {
      return f.size() >= 10;
    }
    const auto d = trim(f[9]);
    if (d.size() != 6) { // ddmmyy; found by fuzz_obs_nmea (a shorter field made substr throw)
      return false;
    }
    const auto dd = parseInt(d.substr(0, 2));
    const auto mm = parseInt(d.substr(2, 2));
    const auto yy = parseInt(d.substr(4));
    if (!dd || !mm || !yy) {
      return false;
    }
    m_current->date =
        Date{static_cast<int>(*yy) + (*yy >= 80 ? 1900 : 2000), static_cast<int>(*mm), static_cast<int>(*dd)};
    return true;
  }

  bool zdaDate(const std::vector<std::string_view>& f) {
    if (f.size() < 5 || trim(f[2]).empty() || !m_current) {
      return f.size() >= 5;
    }
    const auto dd = parseInt(f[2]);
    const auto mm = parseInt(f[3]);
    const auto yyyy = parseInt(f[4]);
    if (!dd || !mm || !yyyy || *yyyy < 1980) {
      return false;
    }
    m_current->date = Date{static_cast<int>(*yyyy), static_cast<int>(*mm), static_cast<int>(*dd)};
    return true;
  }

  bool gga(const std::vector<std::string_view>& f) {
    untimedWhenEmpty(f, 1);
    if (f.size() < 12 || !timed(f, 1, true)) {
      return false;
    }
    const auto quality = parseInt(f[6]);
    if (!quality || *quality == 0 || !m_current) {
      return quality.has_value() || trim(f[6]).empty();
    }
    const auto lat = angle(f[2], trim(f[3]), 2);
    const auto lon = angle(f[4], trim(f[5]), 3);
    const auto alt = parseDouble(f[9]);
    const auto sep = trim(f[11]).empty() ? std::optional<double>(0.0) : parseDouble(f[11]);
    if (!lat || !lon || !alt || !sep) {
      return false;
    }
    m_current->fix = Geodetic{*lat, *lon, *alt + *sep};
    return true;
  }

  bool gsv(std::string_view talker, const std::vector<std::string_view>& f) {
    if (f.size() < 4) {
      return false;
    }
    const std::size_t groups = (f.size() - 4) / 4;
    const bool hasSignal = (f.size() - 4) % 4 == 1;
    if ((f.size() - 4) % 4 > 1) {
      return false;
    }
    int signalId = 0;
    bool signalKnown = true;
    if (hasSignal) {
      const auto s = trim(f.back());
      const auto v = s.size() == 1 ? parseHex(s) : std::nullopt;
      signalKnown = v.has_value();
      signalId = v ? static_cast<int>(*v) : 0;
    }
    if (!m_current) {
      openEpoch(-1.0); // GSV before any timed sentence: dropped when one comes
    }
    for (std::size_t g = 0; g < groups; ++g) {
      const auto id = trim(f[4 + 4 * g]);
      if (id.empty()) {
        continue;
      }
      const auto n = parseInt(id);
      if (!n) {
        return false;
      }
      ++m_set.counts.satelliteReports;
      const auto sat = nmeaSatellite(talker, static_cast<int>(*n));
      if (!sat) {
        // a number outside every known range: not ours to guess, but counted
        skip("GSV satellite number outside the numberings of talker " + std::string(talker));
        continue;
      }
      auto& obs = m_current->sats[*sat];
      obs.sat = *sat;
      const auto el = parseDouble(f[5 + 4 * g]);
      const auto az = parseDouble(f[6 + 4 * g]);
      if (el) {
        obs.elevationDeg = *el;
      }
      if (az) {
        obs.azimuthDeg = *az;
      }
      const auto snr = parseDouble(f[7 + 4 * g]);
      if (snr && !signalKnown) {
        skip("GSV C/N0 with an empty or unreadable signal id (elevation and azimuth kept)");
      }
      if (snr && signalKnown) {
        const std::string code = nmeaSignalCode(sat->system, signalId);
        if (code.empty()) {
          skip(std::string("GSV signal id ") + "0123456789ABCDEF"[signalId & 15] + " unknown for system " +
               sat->system + " (elevation and azimuth kept)");
          continue;
        }
        const auto same = std::find_if(obs.signals.begin(), obs.signals.end(),
                                       [&](const SignalStrength& s) { return s.code == code; });
        if (same != obs.signals.end()) {
          same->cn0DbHz = *snr;
        } else {
          obs.signals.push_back({code, *snr});
        }
      }
    }
    return true;
  }

  bool gsa(std::string_view talker, const std::vector<std::string_view>& f) {
    if (f.size() < 18) {
      return false;
    }
    std::string_view effective = talker;
    if (f.size() >= 19) { // NMEA 4.10 system id
      static const std::map<std::string_view, std::string_view> bySystem = {{"1", "GP"}, {"2", "GL"}, {"3", "GA"},
                                                                            {"4", "GB"}, {"5", "GQ"}, {"6", "GI"}};
      const auto it = bySystem.find(trim(f[18]));
      if (it != bySystem.end()) {
        effective = it->second;
      }
    }
    if (!m_current) {
      return true;
    }
    for (std::size_t k = 3; k < 15; ++k) {
      const auto n = parseInt(f[k]);
      if (n) {
        if (const auto sat = nmeaSatellite(effective, static_cast<int>(*n))) {
          m_current->used.insert(*sat);
        }
      }
    }
    return true;
  }

  void closeEpoch() {
    if (!m_current) {
      return;
    }
    if (m_current->tod >= 0.0 && (!m_current->sats.empty() || m_current->fix)) {
      m_pending.push_back(std::move(*m_current));
    } else if (!m_current->sats.empty()) {
      skip("GSV satellite reported where the receiver gave no time (no epoch)", m_current->sats.size());
    }
    m_current.reset();
  }

  void skip(const std::string& reason, std::uint64_t n = 1) { m_set.counts.skippedReports[reason] += n; }

  /// Dates: an epoch with RMC/ZDA has its own; the others take the previous dated epoch's
  /// date, a day later when the time of day went backwards by more than 12 h (midnight); epochs
  /// before the first date take it, a day earlier when their time of day is later.
  void resolveDates() {
    std::vector<std::optional<std::int64_t>> days(m_pending.size());
    for (std::size_t k = 0; k < m_pending.size(); ++k) {
      const auto& p = m_pending[k];
      if (p.date) {
        days[k] = daysFromCivil(p.date->year, p.date->month, p.date->day);
      } else if (k > 0 && days[k - 1]) {
        days[k] = *days[k - 1] + (p.tod < m_pending[k - 1].tod - 43200.0 ? 1 : 0);
      }
    }
    for (std::size_t k = m_pending.size(); k-- > 0;) {
      if (!days[k] && k + 1 < m_pending.size() && days[k + 1]) {
        days[k] = *days[k + 1] - (m_pending[k].tod > m_pending[k + 1].tod + 43200.0 ? 1 : 0);
      }
    }
    for (std::size_t k = 0; k < m_pending.size(); ++k) {
      auto& p = m_pending[k];
      if (!days[k]) {
        ++m_set.counts.epochsWithoutDate;
        if (!p.sats.empty()) {
          skip("GSV satellite in an epoch without a date (RMC or ZDA)", p.sats.size());
        }
        continue;
      }
      ObservationEpoch e;
      const GpsTime midnight = fromCalendar(civilFromDays(*days[k]), TimeScale::UTC);
      e.time = midnight + p.tod;
      e.fix = p.fix;
      for (auto& [sat, obs] : p.sats) {
        obs.usedInFix = p.used.count(sat) != 0;
        e.satellites.push_back(std::move(obs));
      }
      m_set.epochs.push_back(std::move(e));
      m_origins.push_back(p.origin);
    }
  }

  /// Epochs in time order, each time once (epoch_order.hpp: the rule RINEX shares).
  void putInTimeOrder() { putEpochsInTimeOrder(m_set, m_origins, m_sources, "NMEA"); }

  ObservationSet m_set;
  std::vector<std::string> m_sources; ///< the files read, in order
  std::uint64_t m_line = 0;           ///< line number in the current file
  std::optional<PendingEpoch> m_current;
  std::vector<PendingEpoch> m_pending;
  std::vector<EpochOrigin> m_origins; ///< per epoch of m_set.epochs before putInTimeOrder
};

void readLines(NmeaReader& reader, std::string_view text) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto end = text.find('\n', pos);
    reader.line(text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos));
    pos = end == std::string_view::npos ? text.size() : end + 1;
  }
}

ObservationSet finishNmea(NmeaReader& reader) {
  ObservationSet set = reader.finish();
  if (set.epochs.empty()) {
    throw InputError(set.source, 0,
                     "no NMEA epoch with a date: expected GSV or GGA sentences and a date from RMC or ZDA (" +
                         std::to_string(set.counts.sentences) + " sentences read, " +
                         std::to_string(set.counts.checksumFailures) + " checksum failures, " +
                         std::to_string(set.counts.garbageLines + set.counts.binaryLines) + " lines skipped)");
  }
  return set;
}

} // namespace

ObservationSet parseNmea(std::string_view text, const std::string& source) {
  NmeaReader reader;
  reader.beginSource(source);
  readLines(reader, text);
  return finishNmea(reader);
}

ObservationSet readNmea(const std::filesystem::path& path) { return parseNmea(readTextFile(path), path.string()); }

ObservationSet readNmea(const std::vector<std::filesystem::path>& paths) {
  if (paths.empty()) {
    throw InputError("no NMEA log given");
  }
  NmeaReader reader;
  for (const auto& path : paths) {
    const std::string text = readTextFile(path);
    reader.beginSource(path.string());
    readLines(reader, text);
  }
  return finishNmea(reader);
}

} // namespace gnssray
