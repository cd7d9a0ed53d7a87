// Android GnssLogger text logs (Google's GnssLogger app and others that write its format): CSV
// records named by their first field, each kind's columns named by a "# Kind,Column,..." header
// line (versions add and move columns, so columns are found by name):
// - Raw: one GnssMeasurement (Android API field names): Svid, ConstellationType, Cn0DbHz,
//   CarrierFrequencyHz, CodeType, the receiver clock TimeNanos, FullBiasNanos, BiasNanos and, in
//   newer versions, utcTimeMillis;
// - Status: one GnssStatus signal: ConstellationType, Svid, CarrierFrequencyHz, Cn0DbHz,
//   AzimuthDegrees, ElevationDegrees, UsedInFix, at UnixTimeMillis (empty in some versions);
// - Fix: a Location: Provider, LatitudeDegrees, LongitudeDegrees, AltitudeMeters (above the WGS84
//   ellipsoid, as Android defines it), UnixTimeMillis.
// Other records (NMEA, Nav, Agc, sensors) are counted and not read.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"
#include "obs/civil_days.hpp"
#include "obs/epoch_order.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace gnssray {

namespace {

// The columns of each record kind when a log has no header line for it (GnssLogger 3.x).
const std::map<std::string, std::string, std::less<>> kDefaultColumns = {
    {"Raw", "utcTimeMillis,TimeNanos,LeapSecond,TimeUncertaintyNanos,FullBiasNanos,BiasNanos,BiasUncertaintyNanos,"
            "DriftNanosPerSecond,DriftUncertaintyNanosPerSecond,HardwareClockDiscontinuityCount,Svid,TimeOffsetNanos,"
            "State,ReceivedSvTimeNanos,ReceivedSvTimeUncertaintyNanos,Cn0DbHz,PseudorangeRateMetersPerSecond,"
            "PseudorangeRateUncertaintyMetersPerSecond,AccumulatedDeltaRangeState,AccumulatedDeltaRangeMeters,"
            "AccumulatedDeltaRangeUncertaintyMeters,CarrierFrequencyHz,CarrierCycles,CarrierPhase,"
            "CarrierPhaseUncertainty,MultipathIndicator,SnrInDb,ConstellationType,AgcDb,BasebandCn0DbHz,"
            "FullInterSignalBiasNanos,FullInterSignalBiasUncertaintyNanos,SatelliteInterSignalBiasNanos,"
            "SatelliteInterSignalBiasUncertaintyNanos,CodeType,ChipsetElapsedRealtimeNanos"},
    {"Status", "UnixTimeMillis,SignalCount,SignalIndex,ConstellationType,Svid,CarrierFrequencyHz,Cn0DbHz,"
               "AzimuthDegrees,ElevationDegrees,UsedInFix,HasAlmanacData,HasEphemerisData,BasebandCn0DbHz"},
    {"Fix", "Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,AccuracyMeters,BearingDegrees,"
            "UnixTimeMillis,SpeedAccuracyMps,BearingAccuracyDegrees,elapsedRealtimeNanos,VerticalAccuracyMeters"},
};

/// Column positions of one record kind (0 = the kind's name itself).
class Columns {
public:
  Columns() = default;
  explicit Columns(std::string_view names) {
    std::size_t k = 1;
    for (const auto n : split(names, ',')) {
      m_index.emplace(std::string(trim(n)), k++);
    }
  }
  /// The field named `name` of `f`, empty when the log has no such column or the record is short.
  std::string_view get(const std::vector<std::string_view>& f, std::string_view name) const {
    const auto it = m_index.find(name);
    return it == m_index.end() || it->second >= f.size() ? std::string_view{} : trim(f[it->second]);
  }

private:
  std::map<std::string, std::size_t, std::less<>> m_index;
};

/// The RINEX band digit of a carrier frequency (Hz) of `system`, 0 when unknown.
char bandOf(char system, double hz) {
  const double mhz = hz * 1e-6;
  const auto near = [&](double f) { return std::abs(mhz - f) < 1.0; };
  if (system == 'R') {
    if (mhz > 1592.0 && mhz < 1610.0) {
      return '1'; // G1 FDMA: 1602 + k * 0.5625 MHz
    }
    return mhz > 1237.0 && mhz < 1255.0 ? '2' : 0;
  }
  if (system == 'C' && near(1561.098)) {
    return '2'; // B1I is band 2 in RINEX 3
  }
  if (near(1575.42)) {
    return '1';
  }
  if (near(1176.45)) {
    return '5';
  }
  if (near(1227.60)) {
    return '2';
  }
  if (near(1207.14)) {
    return '7';
  }
  if (near(1278.75) || near(1268.52)) {
    return '6';
  }
  return near(1191.795) ? '8' : 0;
}

/// The tracking attribute GnssLogger's own RINEX files give each band when a record has no
/// CodeType: GPS and QZSS L1 C/A and L5 Q, Galileo E1 C and E5a Q, BeiDou B1I and B2a pilot.
char defaultAttribute(char system, char band) {
  if (system == 'C') {
    return band == '2' ? 'I' : band == '5' ? 'P' : 'X';
  }
  if (system == 'I') {
    return 'A';
  }
  return band == '1' ? 'C' : band == '5' ? 'Q' : 'X';
}

/// The satellite of an Android ConstellationType and Svid, or nullopt (with why) for numbers
/// that name none (GLONASS satellites known only by their frequency channel, 93-106).
std::optional<SatId> androidSatellite(long long constellation, long long svid, std::string& why) {
  static const char kSystems[] = {0, 'G', 'S', 'R', 'J', 'C', 'E', 'I'};
  if (constellation < 1 || constellation > 7) {
    why = "GnssLogger record of an unknown ConstellationType";
    return std::nullopt;
  }
  const char system = kSystems[constellation];
  long long prn = svid;
  if (system == 'S') {
    prn = svid - 100; // SBAS PRN 120-158
  } else if (system == 'J' && svid >= 193) {
    prn = svid - 192;
  }
  if (system == 'R' && svid >= 93) {
    why = "GnssLogger GLONASS record known only by its frequency channel (Svid 93-106)";
    return std::nullopt;
  }
  if (prn < 1 || prn > 99) {
    why = "GnssLogger record with a Svid outside its constellation's numbers";
    return std::nullopt;
  }
  return SatId{system, static_cast<int>(prn)};
}

/// One satellite signal of a Raw or Status record.
struct Signal {
  GpsTime time;
  SatId sat;
  std::string code;
  std::optional<double> cn0, elevationDeg, azimuthDeg;
  bool used = false;
  std::uint64_t line = 0;
};

struct TimedFix {
  GpsTime time;
  Geodetic fix;
};

class GnssLoggerReader {
public:
  explicit GnssLoggerReader(std::string source) : m_source(std::move(source)) {
    for (const auto& [kind, names] : kDefaultColumns) {
      m_columns[kind] = Columns(names);
    }
    m_set.source = m_source;
    m_set.format = "GnssLogger";
  }

  void line(std::string_view text) {
    ++m_line;
    ++m_set.counts.lines;
    if (!text.empty() && text.back() == '\r') {
      text.remove_suffix(1);
    }
    if (trim(text).empty()) {
      return;
    }
    if (text[0] == '#') {
      header(trim(text.substr(1)));
      return;
    }
    const auto f = split(text, ',');
    const auto kind = trim(f[0]);
    if (kind == "Raw") {
      raw(f);
    } else if (kind == "Status") {
      status(f);
    } else if (kind == "Fix") {
      fix(f);
    } else {
      ++m_set.counts.unknownSentences; // NMEA, Nav, Agc, sensors: not read
    }
  }

  ObservationSet finish() {
    std::vector<ObservationEpoch> epochs = m_raw.empty() ? epochsFrom(m_status, {}) : epochsFrom(m_raw, m_status);
    attachFixes(epochs);
    m_set.epochs = std::move(epochs);
    std::vector<EpochOrigin> origins;
    for (const auto line : m_epochLines) {
      origins.push_back({0, line, line});
    }
    putEpochsInTimeOrder(m_set, origins, {m_source}, "GnssLogger");
    if (m_set.epochs.empty()) {
      throw InputError(m_source, 0,
                       "no GnssLogger Raw or Status record with a time: expected lines such as 'Raw,...' or "
                       "'Status,...' with the columns of their '# Raw,...' / '# Status,...' header lines");
    }
    positionFromFirstFix(m_set);
    return std::move(m_set);
  }

private:
  void header(std::string_view text) {
    const auto comma = text.find(',');
    if (comma == std::string_view::npos) {
      return; // a comment (device, version)
    }
    const std::string kind(trim(text.substr(0, comma)));
    if (kDefaultColumns.count(kind) != 0) {
      m_columns[kind] = Columns(text.substr(comma + 1));
    }
  }

  [[noreturn]] void fail(const std::string& what) const { throw InputError(m_source, m_line, what); }

  std::optional<double> number(const std::vector<std::string_view>& f, const char* kind, const char* column,
                               bool required) const {
    const auto t = m_columns.at(kind).get(f, column);
    if (t.empty()) {
      if (required) {
        fail(std::string("GnssLogger ") + kind + " record without " + column);
      }
      return std::nullopt;
    }
    const auto v = parseDouble(t);
    if (!v || !std::isfinite(*v)) {
      fail(std::string("GnssLogger ") + kind + " record: expected a number in column " + column + ", got '" +
           printable(t) + "'");
    }
    return v;
  }

  long long integer(const std::vector<std::string_view>& f, const char* kind, const char* column) const {
    const auto t = m_columns.at(kind).get(f, column);
    const auto v = parseInt(t);
    if (!v) {
      fail(std::string("GnssLogger ") + kind + " record: expected an integer in column " + column + ", got '" +
           printable(t) + "'");
    }
    return *v;
  }

  GpsTime unixTime(double ms) const {
    if (!(ms > 0.0 && ms < 1e14)) {
      fail("GnssLogger record: expected a Unix time in milliseconds after 1970, got " + formatFixed(ms, 0));
    }
    return fromUnixMillis(static_cast<std::int64_t>(std::llround(ms)));
  }

  /// The satellite and signal code of a Raw or Status record; false (counted) when it names none.
  bool signalOf(const std::vector<std::string_view>& f, const char* kind, Signal& s) {
    ++m_set.counts.satelliteReports;
    std::string why;
    const auto sat = androidSatellite(integer(f, kind, "ConstellationType"), integer(f, kind, "Svid"), why);
    if (!sat) {
      ++m_set.counts.skippedReports[why];
      return false;
    }
    s.sat = *sat;
    s.line = m_line;
    const auto hz = number(f, kind, "CarrierFrequencyHz", false);
    // Without a frequency (older logs): the system's L1-band signal.
    const char band = hz ? bandOf(sat->system, *hz) : (sat->system == 'C' ? '2' : sat->system == 'I' ? '5' : '1');
    if (band == 0) {
      ++m_set.counts.skippedReports["GnssLogger record of a carrier frequency no band of its system has"];
      return false;
    }
    const auto codeType = m_columns.at(kind).get(f, "CodeType");
    s.code = std::string(1, band) + (codeType.size() == 1 && std::isalpha(static_cast<unsigned char>(codeType[0])) != 0
                                         ? codeType[0]
                                         : defaultAttribute(sat->system, band));
    return true;
  }

  void raw(const std::vector<std::string_view>& f) {
    Signal s;
    if (!signalOf(f, "Raw", s)) {
      return;
    }
    // The receiver's own GPS time when the clock is known (FullBiasNanos), else the UTC stamp.
    // TimeNanos and FullBiasNanos are integers near 1e18: read as such (a double keeps 256 ns).
    const auto fullBias = parseInt(m_columns.at("Raw").get(f, "FullBiasNanos"));
    if (fullBias && *fullBias != 0) {
      const auto timeNanos = parseInt(m_columns.at("Raw").get(f, "TimeNanos"));
      constexpr long long kLimit = 4'000'000'000'000'000'000; // beyond 2106: no receiver clock
      if (!timeNanos || std::llabs(*timeNanos) > kLimit || std::llabs(*fullBias) > kLimit) {
        fail("GnssLogger Raw record: expected integers TimeNanos and FullBiasNanos (ns) of a receiver clock");
      }
      const double bias = number(f, "Raw", "BiasNanos", false).value_or(0.0);
      // Whole microseconds: the records of one measurement event share the time exactly.
      const long long ns = *timeNanos - *fullBias;
      const long long micro = ns / 1000 + std::llround((static_cast<double>(ns % 1000) - bias) / 1000.0);
      s.time = GpsTime::fromNanoseconds(micro * 1000);
    } else {
      s.time = unixTime(*number(f, "Raw", "utcTimeMillis", true));
    }
    s.cn0 = number(f, "Raw", "Cn0DbHz", false);
    m_raw.push_back(s);
  }

  void status(const std::vector<std::string_view>& f) {
    Signal s;
    if (!signalOf(f, "Status", s)) {
      return;
    }
    const auto ms = number(f, "Status", "UnixTimeMillis", false);
    if (ms) {
      m_lastStatusTime = unixTime(*ms);
    } else if (!m_lastStatusTime) {
      ++m_set.counts.skippedReports["GnssLogger Status record without a time before any timed one"];
      return;
    }
    s.time = *m_lastStatusTime;
    s.cn0 = number(f, "Status", "Cn0DbHz", false);
    if (s.cn0 && *s.cn0 <= 0.0) {
      s.cn0.reset(); // in view, not tracked
    }
    s.azimuthDeg = number(f, "Status", "AzimuthDegrees", false);
    s.elevationDeg = number(f, "Status", "ElevationDegrees", false);
    s.used = m_columns.at("Status").get(f, "UsedInFix") == "1";
    m_status.push_back(s);
  }

  void fix(const std::vector<std::string_view>& f) {
    const auto lat = number(f, "Fix", "LatitudeDegrees", false);
    const auto lon = number(f, "Fix", "LongitudeDegrees", false);
    const auto alt = number(f, "Fix", "AltitudeMeters", false);
    const auto ms = number(f, "Fix", "UnixTimeMillis", false);
    if (!lat || !lon || !alt || !ms || std::abs(*lat) > 90.0 || std::abs(*lon) > 360.0) {
      ++m_set.counts.malformedSentences;
      return;
    }
    const auto provider = m_columns.at("Fix").get(f, "Provider");
    // The GNSS chip's own fixes; fused (FLP) and network (NLP) ones mix in other sensors.
    if (!provider.empty() && provider != "GPS" && provider != "gps") {
      ++m_set.counts.skippedReports["GnssLogger Fix of another provider than GPS"];
      return;
    }
    m_fixes.push_back({unixTime(*ms), Geodetic{*lat, *lon, *alt}});
  }

  /// Epochs from the signals of `primary` (Raw, else Status), grouped by their time; each
  /// satellite takes its elevation and azimuth from the latest Status record of it at most 2 s
  /// before (GnssLogger writes Status about once a second, between the measurement events).
  std::vector<ObservationEpoch> epochsFrom(std::vector<Signal> primary, std::vector<Signal> directions) {
    const auto byTime = [](const Signal& a, const Signal& b) { return a.time < b.time; };
    std::stable_sort(primary.begin(), primary.end(), byTime);
    std::stable_sort(directions.begin(), directions.end(), byTime);
    std::map<SatId, const Signal*> lastDirection;
    std::size_t d = 0;
    std::vector<ObservationEpoch> epochs;
    for (std::size_t k = 0; k < primary.size();) {
      std::size_t end = k;
      while (end < primary.size() && primary[end].time == primary[k].time) {
        ++end;
      }
      const GpsTime t = primary[k].time;
      for (; d < directions.size() && directions[d].time <= t + 0.5; ++d) {
        lastDirection[directions[d].sat] = &directions[d];
      }
      ObservationEpoch e;
      e.time = t;
      std::map<SatId, SatelliteObservation> sats;
      for (std::size_t j = k; j < end; ++j) {
        const Signal& s = primary[j];
        auto& o = sats[s.sat];
        o.sat = s.sat;
        o.usedInFix = o.usedInFix || s.used;
        o.elevationDeg = s.elevationDeg ? s.elevationDeg : o.elevationDeg;
        o.azimuthDeg = s.azimuthDeg ? s.azimuthDeg : o.azimuthDeg;
        if (const auto it = lastDirection.find(s.sat);
            !o.elevationDeg && it != lastDirection.end() && std::abs(it->second->time - t) <= 2.0) {
          o.elevationDeg = it->second->elevationDeg;
          o.azimuthDeg = it->second->azimuthDeg;
          o.usedInFix = it->second->used;
        }
        if (s.cn0 && std::none_of(o.signals.begin(), o.signals.end(),
                                  [&](const SignalStrength& x) { return x.code == s.code; })) {
          o.signals.push_back({s.code, *s.cn0});
        }
      }
      for (auto& [sat, o] : sats) {
        e.satellites.push_back(std::move(o));
      }
      epochs.push_back(std::move(e));
      m_epochLines.push_back(primary[k].line);
      k = end;
    }
    return epochs;
  }

  /// Each epoch gets the fix nearest in time when it is within 0.5 s.
  void attachFixes(std::vector<ObservationEpoch>& epochs) const {
    if (m_fixes.empty()) {
      return;
    }
    std::vector<TimedFix> fixes = m_fixes;
    std::stable_sort(fixes.begin(), fixes.end(), [](const TimedFix& a, const TimedFix& b) { return a.time < b.time; });
    for (auto& e : epochs) {
      const auto it =
          std::lower_bound(fixes.begin(), fixes.end(), e.time, [](const TimedFix& f, GpsTime t) { return f.time < t; });
      const TimedFix* best = nullptr;
      for (auto c = it == fixes.begin() ? it : it - 1; c != fixes.end() && c <= it; ++c) {
        if (std::abs(c->time - e.time) <= 0.5 &&
            (!best || std::abs(c->time - e.time) < std::abs(best->time - e.time))) {
          best = &*c;
        }
      }
      if (best) {
        e.fix = best->fix;
      }
    }
  }

  std::string m_source;
  ObservationSet m_set;
  std::map<std::string, Columns, std::less<>> m_columns;
  std::uint64_t m_line = 0;
  std::optional<GpsTime> m_lastStatusTime;
  std::vector<Signal> m_raw, m_status;
  std::vector<TimedFix> m_fixes;
  std::vector<std::uint64_t> m_epochLines;
};

} // namespace

ObservationSet parseGnssLogger(std::string_view text, const std::string& source) {
  GnssLoggerReader reader(source);
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto end = text.find('\n', pos);
    reader.line(text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos));
    pos = end == std::string_view::npos ? text.size() : end + 1;
  }
  return reader.finish();
}

} // namespace gnssray
