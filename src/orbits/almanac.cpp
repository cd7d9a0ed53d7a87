#include "gnssray/orbits/almanac.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/orbits/broadcast.hpp"

#include "orbits/describe.hpp"
#include "orbits/reference_series.hpp"
#include "orbits/text_lines.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

namespace gnssray {

namespace {

constexpr double kWeekS = 604800.0;
constexpr double kDayS = 86400.0;
// IS-GPS-200 20.3.3.5.2.1: the value of pi for semicircle conversions.
constexpr double kGpsPi = 3.1415926535898;
// SEM inclination offset reference (0.30 semicircles, 54 degrees); Galileo almanac references
// (OS SIS ICD: A nominal 29 600 km, i nominal 56 degrees).
constexpr double kSemInclinationRef = 0.30;
constexpr double kGalileoSqrtANominal = 5440.588203494177;
constexpr double kGalileoInclinationRef = 56.0 / 180.0;

// `v` as an int when it is a whole number from `lo` to `hi`; nothing otherwise (a file's number
// outside int's range must be an error, never a conversion).
std::optional<int> wholeIn(double v, int lo, int hi) {
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    return std::nullopt;
  }
  return static_cast<int>(v);
}

// The GPS week with `mod` as its remainder modulo `modulus` (or `mod` itself when it is at
// least `modulus`, written in full) that puts `sow` of it nearest `near`.
int resolveWeek(int mod, int modulus, double sow, GpsTime near) {
  if (mod >= modulus) {
    return mod;
  }
  const double nearWeeks = near.seconds() / kWeekS;
  const double k = std::round((nearWeeks - (mod + sow / kWeekS)) / modulus);
  return static_cast<int>(mod + std::max(0.0, k) * modulus);
}

GpsTime nowGpst() {
  const auto unixS = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  // 1980-01-06 is 3657 days after 1970-01-01; GPST runs ahead of UTC by the leap seconds.
  const GpsTime utcAsGpst = GpsTime::fromSeconds(unixS - 3657.0 * kDayS);
  return utcAsGpst + static_cast<double>(gpstMinusUtc(utcAsGpst));
}

std::string dateText(GpsTime t) { return formatGpst(t).substr(0, 10); }

// Sets the week and the entries' toa, and says how the week was read.
void resolveWeeks(AlmanacFile& f, int modulus, const std::vector<double>& toaSow, GpsTime near,
                  const std::string& nearWhat) {
  f.gpsWeek = resolveWeek(f.weekInFile, modulus, toaSow.empty() ? 0.0 : toaSow.front(), near);
  for (std::size_t i = 0; i < f.entries.size(); ++i) {
    f.entries[i].toa = GpsTime::fromWeekSeconds(f.gpsWeek, toaSow[i]);
  }
  const GpsTime weekStart = GpsTime::fromWeekSeconds(f.gpsWeek, 0.0);
  if (f.weekInFile >= modulus) {
    f.weekNote =
        "week " + std::to_string(f.weekInFile) + " written in full (GPS week starting " + dateText(weekStart) + ")";
    return;
  }
  f.weekNote = "week " + std::to_string(f.weekInFile) + " (modulo " + std::to_string(modulus) + ") read as GPS week " +
               std::to_string(f.gpsWeek) + " starting " + dateText(weekStart) + ", the one nearest " + nearWhat + " " +
               dateText(near);
}

void finishEntry(AlmanacEntry& e, const std::string& name, std::uint64_t line) {
  if (!(e.elements.eccentricity >= 0.0 && e.elements.eccentricity < 1.0)) {
    throw InputError(name, line,
                     "eccentricity must be from 0 to below 1, got " + formatFixed(e.elements.eccentricity, 9));
  }
  if (!(e.elements.sqrtA >= 1000.0 && e.elements.sqrtA <= 10000.0)) {
    throw InputError(name, line, "sqrt(A) must be from 1000 to 10000 m^1/2, got " + formatFixed(e.elements.sqrtA, 3));
  }
}

double toaField(double v, const std::string& name, std::uint64_t line) {
  if (!(v >= 0.0 && v <= kWeekS)) {
    throw InputError(name, line,
                     "time of applicability must be seconds of the week, 0 to 604800, got " + formatFixed(v, 3));
  }
  return v;
}

// A satellite of a YUMA "ID" (GPS PRN 1-63; QZSS YUMA files number 193-202).
SatId yumaSatellite(double value, const std::string& name, std::uint64_t line) {
  const int id = wholeIn(value, 1, 202).value_or(0);
  if (id >= 1 && id <= 63) {
    return {'G', id};
  }
  if (id >= 193 && id <= 202) {
    return {'J', id - 192};
  }
  throw InputError(name, line, "ID must be a GPS PRN 1-63 or a QZSS number 193-202, got " + formatFixed(value, 3));
}

// ---------------------------------------------------------------------------------------------
// YUMA: blocks of "Key: value" lines, each opened by "******** Week N almanac for PRN-XX ****".

struct YumaKey {
  const char* key; // lower case, blanks removed, up to the first '('
  const char* what;
};
constexpr std::array<YumaKey, 13> kYumaKeys{{
    {"id", "ID"},
    {"health", "Health"},
    {"eccentricity", "Eccentricity"},
    {"timeofapplicability", "Time of Applicability, s"},
    {"orbitalinclination", "Orbital Inclination, rad"},
    {"rateofrightascen", "Rate of Right Ascen, rad/s"},
    {"sqrt", "SQRT(A), m^1/2"},
    {"rightascenatweek", "Right Ascen at Week, rad"},
    {"argumentofperigee", "Argument of Perigee, rad"},
    {"meananom", "Mean Anom, rad"},
    {"af0", "Af0, s"},
    {"af1", "Af1, s/s"},
    {"week", "week"},
}};

std::string yumaKey(std::string_view label) {
  std::string k;
  for (char c : label) {
    if (c == '(') {
      break;
    }
    if (c != ' ' && c != '\t') {
      k += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return k;
}

class YumaParser {
public:
  YumaParser(std::string_view text, const std::string& name) : m_lines(splitTextLines(text)), m_name(name) {}

  AlmanacFile run(const AlmanacReadOptions& options) {
    AlmanacFile f;
    f.path = m_name;
    f.format = "YUMA";
    std::vector<double> toa;
    for (std::size_t i = 0; i < m_lines.size();) {
      const auto t = trim(m_lines[i].text);
      if (t.empty()) {
        ++i;
        continue;
      }
      if (t.substr(0, 2) != "**") {
        fail(m_lines[i].number,
             "expected a block header '******** Week N almanac for PRN-XX ********', got '" + printable(t, 60) + "'");
      }
      i = block(i + 1, m_lines[i].number, f, toa);
    }
    if (f.entries.empty()) {
      fail(m_lines.empty() ? 1 : m_lines.back().number, "no almanac block: expected '******** Week N almanac for "
                                                        "PRN-XX ********' followed by its 13 lines");
    }
    resolveWeeks(f, 1024, toa, options.near.value_or(nowGpst()), options.near ? "the time asked" : "today");
    return f;
  }

private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const { throw InputError(m_name, line, what); }

  std::size_t block(std::size_t i, std::uint64_t headerLine, AlmanacFile& f, std::vector<double>& toa) {
    std::array<std::optional<double>, kYumaKeys.size()> v{};
    for (; i < m_lines.size(); ++i) {
      const auto t = trim(m_lines[i].text);
      if (t.empty()) {
        continue;
      }
      if (t.substr(0, 2) == "**") {
        break;
      }
      const auto colon = t.find(':');
      if (colon == std::string_view::npos) {
        fail(m_lines[i].number, "expected 'Key: value' (YUMA), got '" + printable(t, 60) + "'");
      }
      const std::string key = yumaKey(t.substr(0, colon));
      std::size_t k = 0;
      while (k < kYumaKeys.size() && key.rfind(kYumaKeys[k].key, 0) != 0) {
        ++k;
      }
      if (k == kYumaKeys.size()) {
        fail(m_lines[i].number, "unknown YUMA field '" + printable(t.substr(0, colon), 40) + "'");
      }
      const auto value = parseDouble(t.substr(colon + 1));
      if (!value || !std::isfinite(*value)) {
        fail(m_lines[i].number, std::string("expected a number (") + kYumaKeys[k].what + ") after '" +
                                    printable(t.substr(0, colon + 1), 40) + "', got '" +
                                    printable(trim(t.substr(colon + 1)), 40) + "'");
      }
      v[k] = *value;
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (!v[k]) {
        fail(headerLine, std::string("almanac block without its '") + kYumaKeys[k].what + "' line");
      }
    }
    AlmanacEntry e;
    e.line = headerLine;
    e.sat = yumaSatellite(*v[0], m_name, headerLine);
    const auto health = wholeIn(*v[1], 0, 0xffff);
    if (!health) {
      fail(headerLine, "Health must be a whole number from 0 to 65535, got " + formatFixed(*v[1], 3));
    }
    e.health = *health;
    e.healthy = e.health == 0;
    auto& k = e.elements;
    k.eccentricity = *v[2];
    k.i0 = *v[4];
    k.omegaDot = *v[5];
    k.sqrtA = *v[6];
    k.omega0 = *v[7];
    k.omega = *v[8];
    k.m0 = *v[9];
    finishEntry(e, m_name, headerLine);
    const auto weekOrNone = wholeIn(*v[12], 0, 9999);
    if (!weekOrNone) {
      fail(headerLine, "week must be a whole number from 0 to 9999, got " + formatFixed(*v[12], 3));
    }
    const int week = *weekOrNone;
    if (!f.entries.empty() && week != f.weekInFile) {
      f.warnings.push_back(m_name + ":" + std::to_string(headerLine) + ": week " + std::to_string(week) +
                           " differs from the first block's " + std::to_string(f.weekInFile) +
                           "; the first block's week is used");
    }
    if (f.entries.empty()) {
      f.weekInFile = week;
    }
    toa.push_back(toaField(*v[3], m_name, headerLine));
    f.entries.push_back(e);
    return i;
  }

  std::vector<TextLine> m_lines;
  std::string m_name;
};

// ---------------------------------------------------------------------------------------------
// SEM: "N NAME", "WEEK TOA", then per satellite PRN, SVN, URA, three lines of numbers, health
// and configuration (blank lines between records).

class SemParser {
public:
  SemParser(std::string_view text, const std::string& name) : m_lines(splitTextLines(text)), m_name(name) {
    for (const auto& l : m_lines) {
      if (!trim(l.text).empty()) {
        m_nonBlank.push_back(&l);
      }
    }
  }

  AlmanacFile run(const AlmanacReadOptions& options) {
    AlmanacFile f;
    f.path = m_name;
    f.format = "SEM";
    if (m_nonBlank.size() < 2) {
      fail(m_lines.empty() ? 1 : m_lines.back().number, "expected the SEM header lines 'N NAME' and 'WEEK TOA'");
    }
    const long long count = integers(*m_nonBlank[0], 1, "number of records")[0];
    const auto wt = numbers(*m_nonBlank[1], 2, {"week", "time of applicability, s"});
    if (wt[0] < 0 || wt[0] > 9999 || wt[0] != std::floor(wt[0])) {
      fail(m_nonBlank[1]->number, "week must be a whole number from 0 to 9999, got " + formatFixed(wt[0], 3));
    }
    f.weekInFile = static_cast<int>(wt[0]);
    const double toa = toaField(wt[1], m_name, m_nonBlank[1]->number);
    std::size_t i = 2;
    while (i < m_nonBlank.size()) {
      f.entries.push_back(record(i));
    }
    if (f.entries.empty()) {
      fail(m_nonBlank[1]->number, "no satellite record after the header");
    }
    if (count != static_cast<long long>(f.entries.size())) {
      f.warnings.push_back(m_name + ":" + std::to_string(m_nonBlank[0]->number) + ": header declares " +
                           std::to_string(count) + " records, the file has " + std::to_string(f.entries.size()));
    }
    resolveWeeks(f, 1024, std::vector<double>(f.entries.size(), toa), options.near.value_or(nowGpst()),
                 options.near ? "the time asked" : "today");
    return f;
  }

private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const { throw InputError(m_name, line, what); }

  std::vector<double> numbers(const TextLine& l, std::size_t n, std::initializer_list<const char*> names) const {
    std::vector<std::string_view> tok;
    for (auto t : split(l.text, ' ')) {
      if (!trim(t).empty()) {
        tok.push_back(trim(t));
      }
    }
    std::vector<double> out;
    std::size_t k = 0;
    for (const char* what : names) {
      const auto v = k < tok.size() ? parseDouble(tok[k]) : std::nullopt;
      if (!v || !std::isfinite(*v)) {
        fail(l.number, std::string("expected a number (") + what + ") as value " + std::to_string(k + 1) +
                           " of the line, got '" + (k < tok.size() ? printable(tok[k], 30) : std::string()) + "'");
      }
      out.push_back(*v);
      ++k;
    }
    if (tok.size() > n && n > 1) {
      fail(l.number, "expected " + std::to_string(n) + " values on the line, got " + std::to_string(tok.size()));
    }
    return out;
  }

  std::vector<long long> integers(const TextLine& l, std::size_t n, const char* what) const {
    std::vector<long long> out;
    std::size_t k = 0;
    for (auto t : split(l.text, ' ')) {
      if (trim(t).empty() || out.size() == n) {
        continue;
      }
      const auto v = parseInt(trim(t));
      if (!v) {
        fail(l.number, std::string("expected an integer (") + what + ") as value " + std::to_string(k + 1) +
                           " of the line, got '" + printable(trim(t), 30) + "'");
      }
      out.push_back(*v);
      ++k;
    }
    if (out.size() < n) {
      fail(l.number, std::string("expected an integer (") + what + ")");
    }
    return out;
  }

  AlmanacEntry record(std::size_t& i) {
    if (i + 8 > m_nonBlank.size()) {
      fail(m_nonBlank.back()->number, "record ends after " + std::to_string(m_nonBlank.size() - i) +
                                          " lines; expected 9 (PRN, SVN, URA, three lines of orbit and clock "
                                          "values, health, configuration)");
    }
    AlmanacEntry e;
    e.line = m_nonBlank[i]->number;
    const long long prn = integers(*m_nonBlank[i], 1, "PRN")[0];
    if (prn < 1 || prn > 63) {
      fail(e.line, "PRN must be from 1 to 63, got " + std::to_string(prn));
    }
    e.sat = {'G', static_cast<int>(prn)};
    integers(*m_nonBlank[i + 1], 1, "SVN");
    integers(*m_nonBlank[i + 2], 1, "URA");
    const auto a = numbers(*m_nonBlank[i + 3], 4,
                           {"eccentricity", "inclination offset, semicircles", "rate of right ascension, semicircles/s",
                            "sqrt(A), m^1/2"});
    const auto b = numbers(
        *m_nonBlank[i + 4], 3,
        {"right ascension at week, semicircles", "argument of perigee, semicircles", "mean anomaly, semicircles"});
    numbers(*m_nonBlank[i + 5], 2, {"af0, s", "af1, s/s"});
    e.health = static_cast<int>(integers(*m_nonBlank[i + 6], 1, "health")[0]);
    e.healthy = e.health == 0;
    integers(*m_nonBlank[i + 7], 1, "configuration");
    auto& k = e.elements;
    k.eccentricity = a[0];
    k.i0 = (kSemInclinationRef + a[1]) * kGpsPi;
    k.omegaDot = a[2] * kGpsPi;
    k.sqrtA = a[3];
    k.omega0 = b[0] * kGpsPi;
    k.omega = b[1] * kGpsPi;
    k.m0 = b[2] * kGpsPi;
    finishEntry(e, m_name, m_nonBlank[i + 3]->number);
    i += 8;
    return e;
  }

  std::vector<TextLine> m_lines;
  std::vector<const TextLine*> m_nonBlank;
  std::string m_name;
};

// ---------------------------------------------------------------------------------------------
// Galileo almanac XML (GSC): <svAlmanac> elements with <SVID> and an <almanac> of <aSqRoot>,
// <ecc>, <deltai>, <omega0>, <omegaDot>, <w>, <m0>, <af0>, <af1>, <iod>, <t0a>, <wna>; signal
// status elements <statusE1B>, <statusE5b>, <statusE5a>. Read by tag, not as general XML.

class GalileoXmlParser {
public:
  GalileoXmlParser(std::string_view text, const std::string& name) : m_text(text), m_name(name) {}

  AlmanacFile run(const AlmanacReadOptions& options) {
    AlmanacFile f;
    f.path = m_name;
    f.format = "Galileo almanac XML";
    std::vector<double> toa;
    std::size_t pos = 0;
    std::optional<int> wna;
    while ((pos = m_text.find("<svAlmanac>", pos)) != std::string_view::npos) {
      const auto end = m_text.find("</svAlmanac>", pos);
      if (end == std::string_view::npos) {
        fail(pos, "<svAlmanac> without its closing </svAlmanac>");
      }
      const auto body = m_text.substr(pos, end - pos);
      AlmanacEntry e;
      e.line = lineAt(pos);
      const double svid = value(body, pos, "SVID", "satellite number");
      if (svid < 1 || svid > 36 || svid != std::floor(svid)) {
        fail(pos, "SVID must be a Galileo satellite number from 1 to 36, got " + formatFixed(svid, 3));
      }
      e.sat = {'E', static_cast<int>(svid)};
      auto& k = e.elements;
      k.sqrtA = kGalileoSqrtANominal + value(body, pos, "aSqRoot", "delta sqrt(A), m^1/2");
      k.eccentricity = value(body, pos, "ecc", "eccentricity");
      k.i0 = (kGalileoInclinationRef + value(body, pos, "deltai", "delta i, semicircles")) * kGpsPi;
      k.omega0 = value(body, pos, "omega0", "Omega0, semicircles") * kGpsPi;
      k.omegaDot = value(body, pos, "omegaDot", "Omega dot, semicircles/s") * kGpsPi;
      k.omega = value(body, pos, "w", "argument of perigee, semicircles") * kGpsPi;
      k.m0 = value(body, pos, "m0", "mean anomaly, semicircles") * kGpsPi;
      toa.push_back(toaField(value(body, pos, "t0a", "t0a, s"), m_name, e.line));
      const double wValue = value(body, pos, "wna", "week number modulo 4");
      const auto wOrNone = wholeIn(wValue, 0, 3);
      if (!wOrNone) {
        fail(pos, "wna must be a whole number from 0 to 3 (the week modulo 4), got " + formatFixed(wValue, 3));
      }
      const int w = *wOrNone;
      if (wna && *wna != w) {
        f.warnings.push_back(m_name + ":" + std::to_string(e.line) + ": wna " + std::to_string(w) +
                             " differs from the first satellite's; the first is used");
      }
      wna = wna.value_or(w);
      for (const char* status : {"statusE1B", "statusE5b", "statusE5a"}) {
        if (body.find(std::string("<") + status + ">") != std::string_view::npos) {
          const double h = value(body, pos, status, "signal health status");
          const auto bits = wholeIn(h, 0, 3);
          if (!bits) {
            fail(pos,
                 std::string("<") + status + "> must be a signal health status from 0 to 3, got " + formatFixed(h, 3));
          }
          e.health |= *bits;
        }
      }
      e.healthy = e.health == 0;
      finishEntry(e, m_name, e.line);
      f.entries.push_back(e);
      pos = end;
    }
    if (f.entries.empty()) {
      fail(0, "no <svAlmanac> element: expected a Galileo almanac (GSC XML)");
    }
    f.weekInFile = *wna;
    const auto issued = issueDate();
    const GpsTime near = issued ? *issued : options.near.value_or(nowGpst());
    resolveWeeks(f, 4, toa, near, issued ? "the issue date" : options.near ? "the time asked" : "today");
    return f;
  }

private:
  [[noreturn]] void fail(std::size_t offset, const std::string& what) const {
    throw InputError(m_name, lineAt(offset), what);
  }
  std::uint64_t lineAt(std::size_t offset) const {
    return 1 +
           static_cast<std::uint64_t>(std::count(
               m_text.begin(), m_text.begin() + static_cast<std::ptrdiff_t>(std::min(offset, m_text.size())), '\n'));
  }

  // The number in <tag>...</tag> of `body` (which starts at `offset` of the text).
  double value(std::string_view body, std::size_t offset, const std::string& tag, const char* what) const {
    const std::string open = "<" + tag + ">", close = "</" + tag + ">";
    const auto a = body.find(open);
    if (a == std::string_view::npos) {
      fail(offset, "<svAlmanac> without its <" + tag + "> (" + what + ")");
    }
    const auto b = body.find(close, a);
    if (b == std::string_view::npos) {
      fail(offset + a, "<" + tag + "> without its closing " + close);
    }
    const auto text = body.substr(a + open.size(), b - a - open.size());
    const auto v = parseDouble(text);
    if (!v || !std::isfinite(*v)) {
      fail(offset + a,
           std::string("expected a number (") + what + ") in <" + tag + ">, got '" + printable(trim(text), 40) + "'");
    }
    return *v;
  }

  std::optional<GpsTime> issueDate() const {
    const auto a = m_text.find("<issueDate>");
    const auto b = a == std::string_view::npos ? a : m_text.find("</issueDate>", a);
    if (b == std::string_view::npos) {
      return std::nullopt;
    }
    const auto text = trim(m_text.substr(a + 11, b - a - 11));
    try {
      return parseIso8601(text.substr(0, std::min<std::size_t>(text.size(), 19)));
    } catch (const ConfigurationError&) {
      fail(a, "expected an ISO 8601 date in <issueDate>, got '" + printable(text, 40) + "'");
    }
  }

  std::string_view m_text;
  std::string m_name;
};

} // namespace

bool looksLikeYuma(std::string_view text) {
  const auto head = text.substr(0, 4096);
  const auto star = head.find("******** Week");
  return star != std::string_view::npos && head.find("almanac for PRN", star) != std::string_view::npos;
}

bool looksLikeSem(std::string_view text) {
  const auto lines = splitTextLines(text.substr(0, 4096));
  std::vector<std::vector<std::string_view>> tok;
  for (const auto& l : lines) {
    std::vector<std::string_view> t;
    for (auto w : split(l.text, ' ')) {
      if (!trim(w).empty()) {
        t.push_back(trim(w));
      }
    }
    if (!t.empty()) {
      tok.push_back(t);
    }
    if (tok.size() == 3) {
      break;
    }
  }
  // "31 CURRENT.ALM", "172 319488", "1" (the first PRN).
  return tok.size() == 3 && parseInt(tok[0][0]) && tok[0].size() >= 2 && tok[1].size() == 2 && parseInt(tok[1][0]) &&
         parseDouble(tok[1][1]) && tok[2].size() == 1 && parseInt(tok[2][0]);
}

bool looksLikeGalileoAlmanacXml(std::string_view text) {
  const auto head = text.substr(0, 8192);
  return head.find('<') != std::string_view::npos && head.find("<svAlmanac>") != std::string_view::npos;
}

AlmanacFile parseYuma(std::string_view text, const std::string& name, const AlmanacReadOptions& options) {
  return YumaParser(text, name).run(options);
}

AlmanacFile parseSem(std::string_view text, const std::string& name, const AlmanacReadOptions& options) {
  return SemParser(text, name).run(options);
}

AlmanacFile parseGalileoAlmanacXml(std::string_view text, const std::string& name, const AlmanacReadOptions& options) {
  return GalileoXmlParser(text, name).run(options);
}

SatState almanacState(const AlmanacEntry& entry, GpsTime t) {
  // IS-GPS-200 Table 20-VI: the ephemeris algorithm with the almanac's elements, the harmonic
  // terms, deltaN and iDot being zero; the node reference is toa (the almanac's "toe").
  return keplerBroadcastState(entry.sat, entry.elements, entry.toa, t);
}

AlmanacEphemeris::AlmanacEphemeris(const std::vector<AlmanacFile>& files) {
  std::vector<std::string> paths;
  std::vector<AlmanacEntry> all = poolRecords<AlmanacEntry>(
      files, [](const auto& f) -> const auto& { return f.entries; }, paths, "no almanac entry to build orbits from");
  std::map<std::string, int> formats;
  for (const auto& f : files) {
    ++formats[f.format];
  }
  m_series = groupBySatellite<Series>(std::move(all), [](const AlmanacEntry& e) { return e.toa; });
  std::vector<TimeSpan> spans;
  for (const auto& s : m_series) {
    for (const auto& e : s.records) {
      spans.push_back({e.toa - kAlmanacMaxAgeDays * kDayS, e.toa + kAlmanacMaxAgeDays * kDayS});
    }
  }
  m_spans = unionOfSpans(std::move(spans));
  m_coverage = {m_spans.front().first, m_spans.back().last};
  const std::string kind = formats.size() == 1 ? formats.begin()->first + " almanac" : std::string("almanac");
  m_description = describeSources(paths, kind, kind + "s");
}

std::vector<SatId> AlmanacEphemeris::satellites() const { return seriesSatellites(m_series); }

bool AlmanacEphemeris::covers(GpsTime t) const { return spansContain(m_spans, t); }

const AlmanacEntry* AlmanacEphemeris::entryFor(const SatId& sat, GpsTime t) const {
  return recordAt(
      m_series, sat, t, [](const AlmanacEntry& e) { return e.toa; },
      [](const AlmanacEntry&) { return kAlmanacMaxAgeDays * kDayS; });
}

std::optional<SatState> AlmanacEphemeris::state(const SatId& sat, GpsTime t) const {
  requireInside(*this, m_spans, t);
  const AlmanacEntry* e = entryFor(sat, t);
  if (!e || !e->healthy) {
    return std::nullopt;
  }
  return almanacState(*e, t);
}

OrbitProvenance AlmanacEphemeris::provenance(GpsTime first, GpsTime last) const {
  const auto ages = ageRangeDays(
      m_series, first, last, [](const AlmanacEntry& e) { return e.toa; },
      [this](const SatId& sat, GpsTime t) { return entryFor(sat, t); });
  return agedProvenance(OrbitClass::Almanac, kAlmanacGoodForDays, ages);
}

std::vector<SatId> AlmanacEphemeris::unhealthy() const {
  std::vector<SatId> out;
  for (const auto& s : m_series) {
    if (std::any_of(s.records.begin(), s.records.end(), [](const AlmanacEntry& e) { return !e.healthy; })) {
      out.push_back(s.sat);
    }
  }
  return out;
}

} // namespace gnssray
