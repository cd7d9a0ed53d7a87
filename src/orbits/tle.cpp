#include "gnssray/orbits/tle.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/orbits/nominal.hpp"

#include "orbits/describe.hpp"
#include "orbits/reference_series.hpp"
#include "orbits/text_lines.hpp"

#include <SGP4.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace gnssray {

namespace {

constexpr double kDayS = 86400.0;
constexpr double kPi = 3.14159265358979323846;
constexpr double kMinutesPerDay = 1440.0;

std::string columns(std::size_t a, std::size_t b) { return "columns " + std::to_string(a) + "-" + std::to_string(b); }

std::string upper(std::string_view s) {
  std::string out(s);
  for (auto& c : out) {
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

// The TLE checksum: the sum of the digits of columns 1-68, minus signs counting 1, modulo 10.
int checksum(std::string_view line) {
  int sum = 0;
  for (std::size_t i = 0; i < 68 && i < line.size(); ++i) {
    const char c = line[i];
    sum += std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : c == '-' ? 1 : 0;
  }
  return sum % 10;
}

class TleParser {
public:
  TleParser(std::string_view text, const std::string& name) : m_lines(splitTextLines(text)), m_name(name) {
    m_out.path = name;
  }

  TleFile run() {
    std::string pendingName;
    std::uint64_t firstSkipped = 0;
    for (std::size_t i = 0; i < m_lines.size(); ++i) {
      const auto text = m_lines[i].text;
      if (trim(text).empty()) {
        continue;
      }
      if (!isLine(text, '1')) {
        if (isLine(text, '2')) {
          fail(m_lines[i].number, "line 2 of an element set without its line 1 before it");
        }
        pendingName = std::string(trim(text.substr(text[0] == '0' && text.size() > 1 && text[1] == ' ' ? 2 : 0)));
        continue;
      }
      if (i + 1 >= m_lines.size() || !isLine(m_lines[i + 1].text, '2')) {
        fail(m_lines[i].number, "line 1 of an element set without its line 2 after it");
      }
      TleRecord r = record(m_lines[i], m_lines[i + 1]);
      r.name = pendingName;
      pendingName.clear();
      const auto sat = satelliteFromTleName(r.name);
      ++i;
      if (!sat) {
        if (m_out.skipped++ == 0) {
          firstSkipped = r.line;
        }
        continue;
      }
      r.sat = *sat;
      m_out.records.push_back(r);
    }
    if (m_out.records.empty() && m_out.skipped == 0) {
      fail(m_lines.empty() ? 1 : m_lines.back().number, "no element set: expected lines starting '1 ' and '2 '");
    }
    if (m_out.skipped > 0) {
      m_out.warnings.push_back(m_name + ":" + std::to_string(firstSkipped) + ": " + std::to_string(m_out.skipped) +
                               " element sets skipped: their name line names no GNSS satellite (expected e.g. 'G13', "
                               "'(PRN 13)' or 'GSAT0101 (PRN E11)')");
    }
    return std::move(m_out);
  }

private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const { throw InputError(m_name, line, what); }

  static bool isLine(std::string_view t, char n) { return t.size() >= 2 && t[0] == n && t[1] == ' '; }

  double number(const TextLine& l, std::size_t a, std::size_t b, const char* what, bool impliedPoint = false) const {
    const auto f = trim(l.text.substr(a - 1, b - a + 1));
    std::string text(f);
    if (impliedPoint) {
      // "-11606-4": mantissa with an implied leading decimal point and a power of ten.
      const std::size_t sign = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
      const auto e = text.find_first_of("+-", sign);
      const std::string mantissa =
          text.substr(0, sign) + "0." + text.substr(sign, e == std::string::npos ? e : e - sign);
      text = e == std::string::npos ? mantissa : mantissa + "e" + text.substr(e);
    }
    const auto v = parseDouble(text);
    if (f.empty() || !v || !std::isfinite(*v)) {
      fail(l.number,
           std::string("expected a number (") + what + ") in " + columns(a, b) + ", got '" + printable(f) + "'");
    }
    return *v;
  }

  TleRecord record(const TextLine& l1, const TextLine& l2) const {
    for (const TextLine* l : {&l1, &l2}) {
      if (l->text.size() < 69) {
        fail(l->number, "element set line of " + std::to_string(l->text.size()) + " columns; expected 69");
      }
      const char c = l->text[68];
      if (!std::isdigit(static_cast<unsigned char>(c)) || c - '0' != checksum(l->text)) {
        fail(l->number, "checksum in column 69 is '" + printable(l->text.substr(68, 1)) + "', the line sums to " +
                            std::to_string(checksum(l->text)));
      }
    }
    TleRecord r;
    r.line = l1.number;
    r.catalog = std::string(trim(l1.text.substr(2, 5)));
    if (trim(l2.text.substr(2, 5)) != r.catalog) {
      fail(l2.number, "catalogue number in columns 3-7 is '" + printable(trim(l2.text.substr(2, 5))) +
                          "', line 1 has '" + printable(r.catalog) + "'");
    }
    const double yy = number(l1, 19, 20, "epoch year");
    const double day = number(l1, 21, 32, "epoch day of the year");
    if (yy != std::floor(yy) || yy < 0 || day < 1.0 || day >= 367.0) {
      fail(l1.number, "epoch in columns 19-32 must be a two-digit year and a day of the year from 1, got '" +
                          printable(l1.text.substr(18, 14)) + "'");
    }
    const int year = static_cast<int>(yy) + (yy < 57 ? 2000 : 1900);
    r.epochDays = static_cast<double>(daysFromCivil(year, 1, 1) - daysFromCivil(1949, 12, 31)) + (day - 1.0);
    r.epoch = fromCalendar({year, 1, 1, 0, 0, 0.0}, TimeScale::UTC) + (day - 1.0) * kDayS;
    r.ndotRevPerDay2 = number(l1, 34, 43, "first derivative of the mean motion / 2, rev/day^2");
    r.nddotRevPerDay3 = number(l1, 45, 52, "second derivative of the mean motion / 6, rev/day^3", true);
    r.bstar = number(l1, 54, 61, "BSTAR drag term, 1/earth radii", true);
    r.inclinationDeg = number(l2, 9, 16, "inclination, deg");
    r.raanDeg = number(l2, 18, 25, "right ascension of the ascending node, deg");
    r.eccentricity = number(l2, 27, 33, "eccentricity, decimal point assumed") * 1e-7;
    r.argPerigeeDeg = number(l2, 35, 42, "argument of perigee, deg");
    r.meanAnomalyDeg = number(l2, 44, 51, "mean anomaly, deg");
    r.meanMotionRevPerDay = number(l2, 53, 63, "mean motion, rev/day");
    if (!(r.meanMotionRevPerDay > 0.5 && r.meanMotionRevPerDay < 17.0)) {
      fail(l2.number,
           "mean motion in columns 53-63 must be from 0.5 to 17 rev/day, got " + formatFixed(r.meanMotionRevPerDay, 8));
    }
    if (r.inclinationDeg < 0.0 || r.inclinationDeg > 180.0) {
      fail(l2.number, "inclination in columns 9-16 must be from 0 to 180 deg, got " + formatFixed(r.inclinationDeg, 4));
    }
    return r;
  }

  std::vector<TextLine> m_lines;
  std::string m_name;
  TleFile m_out;
};

// SGP4's state of an element set (sgp4init), or why there is none.
elsetrec initialise(const TleRecord& r) {
  elsetrec s{};
  const double toRad = kPi / 180.0;
  const double perMinute = kMinutesPerDay / (2.0 * kPi); // rev/day -> rad/min divisor
  char satnum[9] = {};
  for (std::size_t i = 0; i < r.catalog.size() && i < 5; ++i) {
    satnum[i] = r.catalog[i];
  }
  SGP4Funcs::sgp4init(wgs72, 'i', satnum, r.epochDays, r.bstar, r.ndotRevPerDay2 / (perMinute * kMinutesPerDay),
                      r.nddotRevPerDay3 / (perMinute * kMinutesPerDay * kMinutesPerDay), r.eccentricity,
                      r.argPerigeeDeg * toRad, r.inclinationDeg * toRad, r.meanAnomalyDeg * toRad,
                      r.meanMotionRevPerDay / perMinute, r.raanDeg * toRad, s);
  return s;
}

// SGP4 at `minutes` after the epoch: TEME position and velocity (m, m/s).
SatState teme(const elsetrec& init, const TleRecord& r, double minutes) {
  elsetrec s = init; // sgp4() writes into its record: a copy keeps state() thread-safe
  double pos[3], vel[3];
  if (!SGP4Funcs::sgp4(s, minutes, pos, vel) || s.error != 0) {
    throw ProcessingError("SGP4 cannot propagate the element set of " + r.sat.str() + " (catalogue " + r.catalog +
                          ") to " + formatFixed(minutes, 1) + " min from its epoch: error " + std::to_string(s.error));
  }
  SatState out{Eigen::Vector3d(pos[0], pos[1], pos[2]) * 1e3, Eigen::Vector3d(vel[0], vel[1], vel[2]) * 1e3};
  if (!out.positionM.allFinite() || !out.velocityMps.allFinite()) {
    throw ProcessingError("SGP4 gives no finite state for the element set of " + r.sat.str() + " (catalogue " +
                          r.catalog + ") at " + formatFixed(minutes, 1) + " min from its epoch");
  }
  return out;
}

SatState propagate(const elsetrec& init, const TleRecord& r, GpsTime t) {
  // SGP4 runs in UTC minutes from the epoch; t is GPST.
  const double utcS = (t - r.epoch) - static_cast<double>(gpstMinusUtc(t) - gpstMinusUtc(r.epoch));
  const SatState inertial = teme(init, r, utcS / 60.0);
  // TEME -> Earth-fixed: a rotation by the Greenwich mean sidereal time (polar motion ignored).
  const double theta = greenwichMeanSiderealTimeRad(t);
  SatState out;
  out.positionM = rotateEarthFrame(inertial.positionM, theta);
  const Eigen::Vector3d v = rotateEarthFrame(inertial.velocityMps, theta);
  out.velocityMps = velocityInRotatingFrame(out.positionM, v, kGmstRateRadPerS);
  return out;
}

} // namespace

bool looksLikeTle(std::string_view text) {
  const auto lines = splitTextLines(text.substr(0, 8192));
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const auto a = lines[i].text, b = lines[i + 1].text;
    if (a.size() >= 69 && a.substr(0, 2) == "1 " && b.size() >= 69 && b.substr(0, 2) == "2 ") {
      return true;
    }
  }
  return false;
}

std::optional<SatId> satelliteFromTleName(std::string_view name) {
  // Tokens of the name, each with whether it stood in parentheses: "GPS BIIR-2  (PRN 13)" is
  // GPS, BIIR-2, PRN (in), 13 (in).
  struct Token {
    std::string text;
    bool parens;
  };
  std::vector<Token> tok;
  bool inParens = false;
  std::string cur;
  const std::string n = upper(name) + " ";
  for (char c : n) {
    if (c == ' ' || c == '(' || c == ')') {
      if (!cur.empty()) {
        tok.push_back({cur, inParens});
        cur.clear();
      }
      inParens = c == '(' ? true : c == ')' ? false : inParens;
    } else {
      cur += c;
    }
  }
  const auto digits = [](std::string_view t) {
    return !t.empty() && t.size() <= 3 &&
           std::all_of(t.begin(), t.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  };
  const auto isId = [&](const std::string& t) {
    return t.size() >= 2 && kKnownSystems.find(t[0]) != std::string_view::npos && digits(t.substr(1));
  };
  for (std::size_t i = 0; i < tok.size(); ++i) {
    const bool afterPrn = i > 0 && tok[i - 1].text == "PRN";
    if (isId(tok[i].text) && (tok.size() == 1 || tok[i].parens || afterPrn)) {
      return SatId{tok[i].text[0], std::stoi(tok[i].text.substr(1))};
    }
  }
  static const std::array<std::pair<const char*, char>, 11> kNames{{{"NAVSTAR", 'G'},
                                                                    {"GPS", 'G'},
                                                                    {"GALILEO", 'E'},
                                                                    {"GSAT", 'E'},
                                                                    {"BEIDOU", 'C'},
                                                                    {"QZS", 'J'},
                                                                    {"MICHIBIKI", 'J'},
                                                                    {"IRNSS", 'I'},
                                                                    {"NAVIC", 'I'},
                                                                    {"GLONASS", 'R'},
                                                                    {"COSMOS", 'R'}}};
  for (std::size_t i = 1; i < tok.size(); ++i) {
    if (tok[i - 1].text != "PRN" || !digits(tok[i].text)) {
      continue;
    }
    for (const auto& [word, system] : kNames) {
      if (n.find(word) != std::string::npos) {
        return SatId{system, std::stoi(tok[i].text)};
      }
    }
  }
  return std::nullopt;
}

TleFile parseTle(std::string_view text, const std::string& name) { return TleParser(text, name).run(); }

SatState tleState(const TleRecord& r, GpsTime t) { return propagate(initialise(r), r, t); }

SatState tleTemeState(const TleRecord& r, double minutesFromEpoch) { return teme(initialise(r), r, minutesFromEpoch); }

struct TleEphemeris::Impl {
  std::vector<std::vector<elsetrec>> satrecs; ///< parallel to m_series[i].records
};

TleEphemeris::TleEphemeris(const std::vector<TleFile>& files) : m_impl(std::make_unique<Impl>()) {
  std::vector<std::string> paths;
  std::vector<TleRecord> all = poolRecords<TleRecord>(
      files, [](const auto& f) -> const auto& { return f.records; }, paths,
      "no element set of a GNSS satellite to build orbits from");
  m_series = groupBySatellite<Series>(std::move(all), [](const TleRecord& r) { return r.epoch; });
  std::vector<TimeSpan> spans;
  for (const auto& s : m_series) {
    auto& inits = m_impl->satrecs.emplace_back();
    for (const auto& r : s.records) {
      inits.push_back(initialise(r));
      if (inits.back().error != 0) {
        throw InputError(paths[r.file], r.line,
                         "SGP4 rejects the element set of " + r.sat.str() + " (error " +
                             std::to_string(inits.back().error) + ")");
      }
      spans.push_back({r.epoch - kTleMaxAgeDays * kDayS, r.epoch + kTleMaxAgeDays * kDayS});
    }
  }
  m_spans = unionOfSpans(std::move(spans));
  m_coverage = {m_spans.front().first, m_spans.back().last};
  m_description = describeSources(paths, "TLE file", "TLE files");
}

TleEphemeris::~TleEphemeris() = default;

std::vector<SatId> TleEphemeris::satellites() const { return seriesSatellites(m_series); }

bool TleEphemeris::covers(GpsTime t) const { return spansContain(m_spans, t); }

const TleRecord* TleEphemeris::recordFor(const SatId& sat, GpsTime t) const {
  return recordAt(
      m_series, sat, t, [](const TleRecord& r) { return r.epoch; },
      [](const TleRecord&) { return kTleMaxAgeDays * kDayS; });
}

std::optional<SatState> TleEphemeris::state(const SatId& sat, GpsTime t) const {
  requireInside(*this, m_spans, t);
  const TleRecord* r = recordFor(sat, t);
  if (!r) {
    return std::nullopt;
  }
  const Series* s = findSeries(m_series, sat);
  const auto si = static_cast<std::size_t>(s - m_series.data());
  const auto ri = static_cast<std::size_t>(r - s->records.data());
  return propagate(m_impl->satrecs[si][ri], *r, t);
}

OrbitProvenance TleEphemeris::provenance(GpsTime first, GpsTime last) const {
  const auto ages = ageRangeDays(
      m_series, first, last, [](const TleRecord& r) { return r.epoch; },
      [this](const SatId& sat, GpsTime t) { return recordFor(sat, t); });
  return agedProvenance(OrbitClass::Tle, kTleGoodForDays, ages);
}

} // namespace gnssray
