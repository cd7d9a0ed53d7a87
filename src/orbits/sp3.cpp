#include "gnssray/orbits/sp3.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

namespace gnssray {

namespace {

// SP3 writes missing clocks as 999999.999999 (microseconds); anything this large is not a clock.
constexpr double kBadClockUs = 999999.0;
// Radius bounds (km) of a plausible GNSS satellite position: above the Earth's surface, below
// twice the geostationary radius. Positions outside are treated as missing, never used.
constexpr double kMinRadiusKm = 6378.0;
constexpr double kMaxRadiusKm = 100000.0;
// Epoch years the reader accepts: GpsTime spans +/-292 years around 1980.
constexpr long long kMinYear = 1980 - 200;
constexpr long long kMaxYear = 1980 + 250;

// Columns [col1, col1 + len) of a line, 1-based as in the SP3 documents; clipped at the end.
std::string_view field(std::string_view line, std::size_t col1, std::size_t len) {
  if (col1 - 1 >= line.size()) {
    return {};
  }
  return line.substr(col1 - 1, len);
}

std::string columns(std::size_t col1, std::size_t len) {
  return "columns " + std::to_string(col1) + "-" + std::to_string(col1 + len - 1);
}

// A satellite id field of 3 characters: "G01", "G 1", "  1" (SP3-a: GPS), "L51". Any upper-case
// letter is accepted as a system so that unknown kinds can be counted and skipped.
// Returns prn 0 for padding ("  0", " 00", blank).
std::optional<SatId> parseSatField(std::string_view f) {
  if (trim(f).empty()) {
    return SatId{'G', 0};
  }
  SatId id;
  std::size_t pos = 0;
  const auto c0 = static_cast<unsigned char>(f[0]);
  if (std::isupper(c0)) {
    id.system = static_cast<char>(c0);
    pos = 1;
  } else if (c0 != ' ' && !std::isdigit(c0)) {
    return std::nullopt;
  }
  while (pos < f.size() && f[pos] == ' ') {
    ++pos;
  }
  if (pos >= f.size()) {
    return std::nullopt;
  }
  int prn = 0;
  for (; pos < f.size(); ++pos) {
    if (!std::isdigit(static_cast<unsigned char>(f[pos]))) {
      return std::nullopt;
    }
    prn = prn * 10 + (f[pos] - '0');
  }
  id.prn = prn;
  return id;
}

bool keptSystem(char system) { return kKnownSystems.find(system) != std::string_view::npos; }

// Key of a kept satellite for per-epoch lookups.
int satKey(const SatId& s) { return static_cast<int>(kKnownSystems.find(s.system)) * 1000 + s.prn; }

// A repeated, recovered defect: reported once with its first line and a count.
struct Repeated {
  std::uint64_t firstLine = 0;
  std::uint64_t count = 0;
  std::string what;
};

class Parser {
public:
  Parser(std::string_view text, const std::string& name) : m_text(text), m_name(name) {
    m_out.path = name;
    m_recordIndex.assign(kKnownSystems.size() * 1000, -1);
    m_seen.assign(kKnownSystems.size() * 1000, 0);
  }

  Sp3File run() {
    splitLines();
    if (m_lines.empty()) {
      fail(1, "empty file: expected an SP3 header line starting with '#a', '#b', '#c' or '#d'");
    }
    const std::size_t bodyStart = parseHeader();
    parseBody(bodyStart);
    finish();
    return std::move(m_out);
  }

private:
  struct Line {
    std::string_view text;
    std::uint64_t number;
  };

  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const { throw InputError(m_name, line, what); }

  void warnOnce(const std::string& key, std::uint64_t line, const std::string& what) {
    auto& r = m_repeated[key];
    if (r.count++ == 0) {
      r.firstLine = line;
      r.what = what;
      m_repeatedOrder.push_back(key);
    }
  }

  void splitLines() {
    std::uint64_t number = 0;
    std::size_t pos = 0;
    bool nonBlank = false;
    while (pos < m_text.size()) {
      const auto nl = m_text.find('\n', pos);
      const std::size_t end = nl == std::string_view::npos ? m_text.size() : nl;
      std::string_view line = m_text.substr(pos, end - pos);
      if (!line.empty() && line.back() == '\r') {
        line.remove_suffix(1);
      }
      ++number;
      m_lines.push_back({line, number});
      nonBlank = nonBlank || !trim(line).empty();
      if (nl == std::string_view::npos) {
        m_lastUnterminated = true;
        break;
      }
      pos = nl + 1;
    }
    if (!nonBlank) {
      m_lines.clear();
    }
  }

  bool isTruncatedLast(const Line& l) const { return m_lastUnterminated && l.number == m_lines.back().number; }

  double number(const Line& l, std::size_t col1, std::size_t len, const char* what) const {
    const auto f = field(l.text, col1, len);
    const auto v = parseDouble(f);
    if (!v || !std::isfinite(*v)) {
      fail(l.number,
           std::string("expected a number (") + what + ") in " + columns(col1, len) + ", got '" + printable(f) + "'");
    }
    return *v;
  }

  long long integer(const Line& l, std::size_t col1, std::size_t len, const char* what) const {
    const auto f = field(l.text, col1, len);
    const auto v = parseInt(f);
    if (!v) {
      fail(l.number,
           std::string("expected an integer (") + what + ") in " + columns(col1, len) + ", got '" + printable(f) + "'");
    }
    return *v;
  }

  GpsTime toGpst(const CalendarTime& cal, std::uint64_t line, std::string_view text) const {
    try {
      return fromCalendar(cal, m_out.header.timeScale);
    } catch (const ConfigurationError&) {
      fail(line, "impossible date or time '" + printable(text) + "' in time system " + m_out.header.timeSystemText);
    }
  }

  static bool yearOk(long long y) { return y >= kMinYear && y <= kMaxYear; }

  std::size_t parseHeader() {
    auto& h = m_out.header;
    const Line& l1 = m_lines[0];
    const auto t1 = l1.text;
    if (t1.size() < 3 || t1[0] != '#' || std::string_view("abcd").find(t1[1]) == std::string_view::npos) {
      fail(1, "expected an SP3 header line starting with '#a', '#b', '#c' or '#d', got '" + printable(t1, 20) + "'");
    }
    h.version = t1[1];
    if (t1[2] != 'P' && t1[2] != 'V') {
      fail(1, "expected 'P' (positions) or 'V' (positions and velocities) in column 3, got '" +
                  printable(t1.substr(2, 1)) + "'");
    }
    h.dataType = t1[2];
    CalendarTime start;
    {
      const auto y = parseInt(field(t1, 4, 4));
      const auto mo = parseInt(field(t1, 9, 2));
      const auto d = parseInt(field(t1, 12, 2));
      const auto hh = parseInt(field(t1, 15, 2));
      const auto mi = parseInt(field(t1, 18, 2));
      const auto s = parseDouble(field(t1, 21, 11));
      if (!y || !mo || !d || !hh || !mi || !s || !yearOk(*y)) {
        fail(1, "expected the first epoch 'YYYY MM DD hh mm ss.ssssssss' in columns 4-31, got '" +
                    printable(field(t1, 4, 28)) + "'");
      }
      start = {static_cast<int>(*y),  static_cast<int>(*mo), static_cast<int>(*d),
               static_cast<int>(*hh), static_cast<int>(*mi), *s};
    }
    if (const auto n = parseInt(field(t1, 33, 7))) {
      h.declaredEpochs = *n;
    } else {
      warnOnce("epochs", 1, "number of epochs in columns 33-39 unreadable; counted from the body instead");
    }
    h.dataUsed = std::string(trim(field(t1, 41, 5)));
    h.coordinateFrame = std::string(trim(field(t1, 47, 5)));
    h.orbitType = std::string(trim(field(t1, 53, 3)));
    h.agency = printable(trim(field(t1, 57, 4)));

    if (m_lines.size() < 2 || m_lines[1].text.substr(0, 2) != "##") {
      fail(2, "expected line 2 starting with '##' (GPS week, seconds of week, epoch interval)");
    }
    h.intervalS = number(m_lines[1], 25, 14, "epoch interval, s");

    long long declaredSats = -1;
    std::uint64_t firstPlusLine = 0;
    std::vector<SatId> ids;
    int percentC = 0;
    std::size_t i = 2;
    for (; i < m_lines.size(); ++i) {
      const Line& l = m_lines[i];
      const auto t = l.text;
      if (!t.empty() && t[0] == '*') {
        break;
      }
      if (t.substr(0, 3) == "EOF") {
        break;
      }
      if (trim(t).empty()) {
        continue;
      }
      if (t.substr(0, 2) == "++") {
        continue; // accuracy exponents: not used
      }
      if (t[0] == '+') {
        if (declaredSats < 0) {
          firstPlusLine = l.number;
          declaredSats = integer(l, 2, 5, "number of satellites");
          if (declaredSats < 0 || declaredSats > 9999) {
            fail(l.number, "number of satellites in columns 2-6 out of range: " + std::to_string(declaredSats));
          }
        }
        for (std::size_t col = 10; col + 2 <= 60 && col <= t.size(); col += 3) {
          const auto f = field(t, col, 3);
          const auto id = parseSatField(f);
          if (!id) {
            fail(l.number, "expected a satellite id like G01 in " + columns(col, 3) + ", got '" + printable(f) + "'");
          }
          if (id->prn != 0) {
            ids.push_back(*id);
          }
        }
        continue;
      }
      if (t.substr(0, 2) == "%c") {
        if (percentC++ == 0) {
          h.fileType = t.size() > 3 ? t[3] : ' ';
          const auto ts = trim(field(t, 10, 3));
          if (!ts.empty() && ts != "ccc") {
            try {
              h.timeScale = parseTimeScale(ts);
              h.timeSystemText = std::string(ts);
            } catch (const ConfigurationError&) {
              fail(l.number, "unknown time system '" + printable(ts) +
                                 "' in columns 10-12; expected GPS, GLO, GAL, BDT, QZS, IRN, TAI or UTC");
            }
          }
        }
        continue;
      }
      if (t.substr(0, 2) == "%f" || t.substr(0, 2) == "%i") {
        continue;
      }
      if (t.substr(0, 2) == "/*" || t.substr(0, 3) == "%/*") {
        const auto body = t.substr(t[0] == '%' ? 3 : 2);
        h.comments.push_back(printable(trim(body), 200));
        continue;
      }
      if (t[0] == '%') {
        warnOnce("header-line", l.number, "unrecognised header line ignored: '" + printable(t, 20) + "'");
        continue;
      }
      if (t[0] == 'P' || t[0] == 'V' || t.substr(0, 2) == "EP" || t.substr(0, 2) == "EV") {
        fail(l.number, "record before the first epoch line '*'");
      }
      fail(l.number, "unexpected header line; expected '+', '++', '%c', '%f', '%i', '/*' or an epoch line '*', got '" +
                         printable(t, 20) + "'");
    }
    const std::uint64_t headerEnd = i < m_lines.size() ? m_lines[i].number : m_lines.back().number;
    if (declaredSats < 0) {
      fail(headerEnd, "satellite list ('+' lines) missing before the first epoch");
    }
    if (static_cast<long long>(ids.size()) < declaredSats) {
      fail(firstPlusLine, "header declares " + std::to_string(declaredSats) + " satellites but the '+' lines list " +
                              std::to_string(ids.size()));
    }
    if (static_cast<long long>(ids.size()) > declaredSats) {
      warnOnce("sat-count", firstPlusLine,
               "header declares " + std::to_string(declaredSats) + " satellites but the '+' lines list " +
                   std::to_string(ids.size()) + "; all listed ids kept");
    }
    h.satellites = std::move(ids);
    for (const auto& s : h.satellites) {
      if (keptSystem(s.system)) {
        m_listed.insert(satKey(s));
      }
    }
    h.firstEpoch = toGpst(start, 1, field(t1, 4, 28));
    return i;
  }

  void parseEpochLine(const Line& l) {
    // "*  YYYY MM DD hh mm ss.ssssssss": read as six blank-separated fields so that files with
    // slightly shifted columns still parse; anything else is an error.
    std::array<std::string_view, 6> tok{};
    std::size_t n = 0;
    const auto rest = l.text.substr(1);
    std::size_t pos = 0;
    while (pos < rest.size()) {
      while (pos < rest.size() && (rest[pos] == ' ' || rest[pos] == '\t')) {
        ++pos;
      }
      if (pos >= rest.size()) {
        break;
      }
      std::size_t end = pos;
      while (end < rest.size() && rest[end] != ' ' && rest[end] != '\t') {
        ++end;
      }
      if (n == tok.size()) {
        n = tok.size() + 1;
        break;
      }
      tok[n++] = rest.substr(pos, end - pos);
      pos = end;
    }
    const auto bad = [&]() {
      fail(l.number, "expected an epoch line '*  YYYY MM DD hh mm ss.ssssssss', got '" + printable(l.text) + "'");
    };
    if (n != tok.size()) {
      bad();
    }
    std::array<long long, 5> v{};
    for (std::size_t k = 0; k < 5; ++k) {
      const auto x = parseInt(tok[k]);
      if (!x) {
        bad();
      }
      v[k] = *x;
    }
    const auto sec = parseDouble(tok[5]);
    if (!sec || !yearOk(v[0]) || std::abs(v[1]) > 99 || std::abs(v[2]) > 99 || std::abs(v[3]) > 99 ||
        std::abs(v[4]) > 99) {
      bad();
    }
    const CalendarTime cal{static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
                           static_cast<int>(v[3]), static_cast<int>(v[4]), *sec};
    const GpsTime t = toGpst(cal, l.number, l.text);
    auto& epochs = m_out.epochs;
    if (!epochs.empty()) {
      const GpsTime prev = epochs.back().time;
      if (t < prev) {
        fail(l.number, "epoch " + formatGpst(t, 3) + " is earlier than the previous epoch " + formatGpst(prev, 3) +
                           " (line " + std::to_string(m_lastEpochLine) + "); SP3 epochs must increase");
      }
      if (t == prev) {
        warnOnce("dup-epoch", l.number,
                 "epoch " + formatGpst(t, 3) +
                     " repeated; its records were merged, later records replacing earlier "
                     "ones of the same satellite");
        for (const auto& r : m_currentRecords) {
          m_seen[static_cast<std::size_t>(r)] = 0;
        }
        m_lastEpochLine = l.number;
        return;
      }
    }
    for (const auto& r : m_currentRecords) {
      m_recordIndex[static_cast<std::size_t>(r)] = -1;
      m_seen[static_cast<std::size_t>(r)] = 0;
    }
    m_currentRecords.clear();
    epochs.push_back({t, {}});
    m_lastEpochLine = l.number;
  }

  // Parses a P or V record (records of systems gnssray does not keep are only counted).
  void parseRecord(const Line& l, bool velocity) {
    const auto t = l.text;
    const auto idField = field(t, 2, 3);
    const auto id = parseSatField(idField);
    if (!id || id->prn == 0) {
      fail(l.number, "expected a satellite id like G01 in columns 2-4, got '" + printable(idField) + "'");
    }
    if (!keptSystem(id->system)) {
      ++m_out.skippedRecords[id->system];
      return;
    }
    if (id->prn > 999) {
      fail(l.number, "satellite number out of range in columns 2-4: '" + printable(idField) + "'");
    }
    const char* kind = velocity ? "V" : "P";
    if (t.size() < 60) {
      fail(l.number, std::string(kind) + " record too short: expected " +
                         (velocity ? "velocity X, Y, Z (dm/s) and clock rate" : "X, Y, Z (km) and clock (us)") +
                         " in columns 5-60, the line has " + std::to_string(t.size()) + " columns");
    }
    const double x = number(l, 5, 14, velocity ? "velocity X, dm/s" : "X coordinate, km");
    const double y = number(l, 19, 14, velocity ? "velocity Y, dm/s" : "Y coordinate, km");
    const double z = number(l, 33, 14, velocity ? "velocity Z, dm/s" : "Z coordinate, km");
    double clock = std::numeric_limits<double>::quiet_NaN();
    if (!trim(field(t, 47, 14)).empty()) {
      const double c = number(l, 47, 14, velocity ? "clock rate, 1e-4 us/s" : "clock, us");
      if (std::abs(c) < kBadClockUs) {
        clock = c;
      }
    }
    // Everything validated: commit.
    const int key = satKey(*id);
    if (!m_listed.count(key)) {
      warnOnce("unlisted", l.number, "records for satellites not listed in the header (first " + id->str() + ") kept");
    }
    auto& ep = m_out.epochs.back();
    int& idx = m_recordIndex[static_cast<std::size_t>(key)];
    auto& seen = m_seen[static_cast<std::size_t>(key)];
    const std::uint8_t bit = velocity ? 2 : 1;
    Sp3Record* rec = nullptr;
    if (idx >= 0) {
      rec = &ep.records[static_cast<std::size_t>(idx)];
      if (seen & bit) {
        warnOnce(velocity ? "dup-v" : "dup-p", l.number,
                 std::string("repeated ") + kind + " record of a satellite within one epoch (first " + id->str() +
                     "); the later record replaces the earlier");
      }
    } else {
      idx = static_cast<int>(ep.records.size());
      ep.records.push_back({});
      ep.records.back().sat = *id;
      ep.records.back().clockS = std::numeric_limits<double>::quiet_NaN();
      m_currentRecords.push_back(key);
      rec = &ep.records.back();
    }
    seen |= bit;
    if (velocity) {
      rec->hasVelocity = !(x == 0.0 && y == 0.0 && z == 0.0);
      rec->velocityMps = rec->hasVelocity ? Eigen::Vector3d(Eigen::Vector3d(x, y, z) * 0.1) : Eigen::Vector3d::Zero();
      ++m_out.velocityRecords;
      return;
    }
    ++m_out.positionRecords;
    rec->clockS = std::isnan(clock) ? clock : clock * 1e-6;
    rec->predicted = t.size() >= 80 && t[79] == 'P';
    const double radiusKm = std::sqrt(x * x + y * y + z * z);
    if (x == 0.0 && y == 0.0 && z == 0.0) {
      rec->hasPosition = false;
      rec->positionM.setZero();
      ++m_out.missingPositions;
    } else if (radiusKm < kMinRadiusKm || radiusKm > kMaxRadiusKm) {
      rec->hasPosition = false;
      rec->positionM.setZero();
      ++m_out.missingPositions;
      warnOnce("radius", l.number,
               "positions at an implausible distance from the geocentre treated as missing (first " + id->str() + ", " +
                   formatFixed(radiusKm, 3) + " km)");
    } else {
      rec->hasPosition = true;
      rec->positionM = Eigen::Vector3d(x, y, z) * 1000.0;
    }
  }

  void parseBodyLine(const Line& l) {
    const auto t = l.text;
    if (t[0] == '*') {
      parseEpochLine(l);
      return;
    }
    if (t[0] == 'P') {
      parseRecord(l, false);
      return;
    }
    if (t[0] == 'V') {
      parseRecord(l, true);
      return;
    }
    if (t.substr(0, 2) == "EP" || t.substr(0, 2) == "EV") {
      return; // correlation records: not used
    }
    if (t.substr(0, 2) == "/*") {
      return;
    }
    fail(l.number, "unexpected line; expected an epoch '*', a record 'P', 'EP', 'V' or 'EV', or 'EOF', got '" +
                       printable(t, 20) + "'");
  }

  void parseBody(std::size_t i) {
    for (; i < m_lines.size(); ++i) {
      const Line& l = m_lines[i];
      if (trim(l.text).empty()) {
        continue;
      }
      if (l.text.substr(0, 3) == "EOF") {
        m_sawEof = true;
        for (std::size_t k = i + 1; k < m_lines.size(); ++k) {
          if (!trim(m_lines[k].text).empty()) {
            warnOnce("after-eof", m_lines[k].number, "content after the EOF line ignored");
            break;
          }
        }
        return;
      }
      if (isTruncatedLast(l)) {
        // The file ends inside this line (no newline): keep it only if it is complete.
        try {
          parseBodyLine(l);
        } catch (const InputError& e) {
          warnOnce("truncated", l.number,
                   "file ends inside this line (truncated); the incomplete line is dropped (" + std::string(e.what()) +
                       ")");
        }
        return;
      }
      parseBodyLine(l);
    }
  }

  void finish() {
    auto& out = m_out;
    if (out.epochs.empty()) {
      fail(m_lines.back().number, "no epoch line '*' after the header: expected at least one epoch of records");
    }
    if (!m_sawEof) {
      warnOnce("no-eof", m_lines.back().number,
               "no EOF line: the file may be truncated; every complete record was read");
    }
    if (out.header.declaredEpochs != static_cast<long long>(out.epochs.size()) && !m_repeated.count("epochs")) {
      warnOnce("epoch-count", 1,
               "header declares " + std::to_string(out.header.declaredEpochs) + " epochs, the file has " +
                   std::to_string(out.epochs.size()));
    }
    // Nominal spacing: the most common difference between consecutive epochs.
    out.intervalS = out.header.intervalS > 0.0 ? out.header.intervalS : 0.0;
    if (out.epochs.size() >= 2) {
      std::unordered_map<std::int64_t, std::uint64_t> counts;
      for (std::size_t k = 1; k < out.epochs.size(); ++k) {
        ++counts[out.epochs[k].time.nanoseconds() - out.epochs[k - 1].time.nanoseconds()];
      }
      std::int64_t best = 0;
      std::uint64_t bestCount = 0;
      for (const auto& [d, c] : counts) {
        if (c > bestCount || (c == bestCount && d < best)) {
          best = d;
          bestCount = c;
        }
      }
      const double measured = static_cast<double>(best) * 1e-9;
      if (std::abs(measured - out.header.intervalS) > 1e-3) {
        warnOnce("interval", 2,
                 "header epoch interval " + formatFixed(out.header.intervalS, 3) +
                     " s disagrees with the epoch spacing " + formatFixed(measured, 3) + " s; the spacing is used");
      }
      out.intervalS = measured;
    }
    for (const auto& key : m_repeatedOrder) {
      const auto& r = m_repeated[key];
      std::string w = out.path + ":" + std::to_string(r.firstLine) + ": " + r.what;
      if (r.count > 1) {
        w += " (" + std::to_string(r.count) + " times)";
      }
      out.warnings.push_back(std::move(w));
    }
  }

  std::string_view m_text;
  std::string m_name;
  Sp3File m_out;
  std::vector<Line> m_lines;
  bool m_lastUnterminated = false;
  bool m_sawEof = false;
  std::uint64_t m_lastEpochLine = 0;
  std::vector<int> m_recordIndex;    // sat key -> index in the current epoch's records, or -1
  std::vector<int> m_currentRecords; // keys set in m_recordIndex, to reset it per epoch
  std::vector<std::uint8_t> m_seen;  // sat key -> P (1) and V (2) records seen in the current epoch block
  std::set<int> m_listed;
  std::map<std::string, Repeated> m_repeated;
  std::vector<std::string> m_repeatedOrder;
};

} // namespace

std::map<SatId, std::uint64_t> Sp3File::satelliteCounts() const {
  std::map<SatId, std::uint64_t> out;
  for (const auto& e : epochs) {
    for (const auto& r : e.records) {
      if (r.hasPosition) {
        ++out[r.sat];
      }
    }
  }
  return out;
}

std::uint64_t Sp3File::skippedTotal() const {
  std::uint64_t n = 0;
  for (const auto& [s, c] : skippedRecords) {
    n += c;
  }
  return n;
}

Sp3File parseSp3(std::string_view text, const std::string& name) { return Parser(text, name).run(); }

Sp3File readSp3(const std::filesystem::path& path) {
  const std::string text = readTextFile(path);
  return parseSp3(text, path.string());
}

} // namespace gnssray
