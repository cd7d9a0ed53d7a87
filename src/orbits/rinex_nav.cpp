#include "gnssray/orbits/rinex_nav.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include "orbits/text_lines.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>

namespace gnssray {

namespace {

constexpr double kWeekS = 604800.0;
constexpr double kHourS = 3600.0;

// Validity half-widths around the reference time (docs/orbits.md, "RINEX navigation files").
constexpr double kGpsDefaultFitH = 4.0;  // IS-GPS-200 20.3.4.4: fit interval flag 0 = 4 hours
constexpr double kQzssDefaultFitH = 2.0; // IS-QZSS-PNT: fit interval flag 0 = 2 hours
constexpr double kGalileoValidityS = 2.0 * kHourS;
constexpr double kBeidouValidityS = 1.0 * kHourS;
constexpr double kGlonassValidityS = 15.0 * 60.0;

// Plausible orbits: sqrt(A) of 1000 km to 100000 km radii; GLONASS radius bounds as SP3's.
constexpr double kMinSqrtA = 1000.0;
constexpr double kMaxSqrtA = 10000.0;
constexpr double kMinRadiusM = 6378.0e3;
constexpr double kMaxRadiusM = 100000.0e3;

// The widths of the records: version 2 writes "3X,4D19.12" continuation lines and the epoch in
// columns 1-22; versions 3 and 4 "4X,4D19.12" and the epoch in columns 1-23.
struct Layout {
  std::size_t firstField;   // column of the first number on the epoch line
  std::size_t continuation; // column of the first number on the other lines
  std::size_t epochColumns; // columns holding the satellite and the epoch
};
constexpr Layout kLayout2{23, 4, 22};
constexpr Layout kLayout3{24, 5, 23};
constexpr std::size_t kFieldWidth = 19;

// Names of the fields of the Keplerian records, by line (1-7) and position (0-3), for messages.
constexpr std::array<std::array<const char*, 4>, 8> kKeplerFields{{
    {"SV clock bias, s", "SV clock drift, s/s", "SV clock drift rate, s/s^2", ""},
    {"IODE", "Crs, m", "Delta n, rad/s", "M0, rad"},
    {"Cuc, rad", "eccentricity", "Cus, rad", "sqrt(A), m^1/2"},
    {"toe, s of week", "Cic, rad", "OMEGA0, rad", "Cis, rad"},
    {"i0, rad", "Crc, m", "omega, rad", "OMEGA DOT, rad/s"},
    {"IDOT, rad/s", "codes / data sources", "week", "spare"},
    {"accuracy", "SV health", "group delay", "IODC / group delay"},
    {"transmission time, s of week", "fit interval", "spare", "spare"},
}};
constexpr std::array<std::array<const char*, 4>, 4> kGlonassFields{{
    {"SV clock bias (-TauN), s", "relative frequency bias (+GammaN)", "message frame time, s", ""},
    {"X, km", "X velocity, km/s", "X acceleration, km/s^2", "health (Bn)"},
    {"Y, km", "Y velocity, km/s", "Y acceleration, km/s^2", "frequency number"},
    {"Z, km", "Z velocity, km/s", "Z acceleration, km/s^2", "age of operation information, days"},
}};

bool isBeidouGeo(int prn) { return prn <= 5 || prn >= 59; }

class NavParser {
public:
  NavParser(std::string_view text, const std::string& name) : m_lines(splitTextLines(text)), m_name(name) {
    m_out.path = name;
  }

  NavFile run() {
    if (m_lines.empty()) {
      fail(1, "empty file: expected a RINEX navigation header line 'RINEX VERSION / TYPE'");
    }
    std::size_t i = parseHeader();
    m_layout = m_out.version < 3.0 ? kLayout2 : kLayout3;
    if (m_out.version >= 4.0) {
      parseBody4(i);
    } else {
      while (i < m_lines.size()) {
        i = m_out.version < 3.0 ? parseRecord2(i) : parseRecord3(i);
      }
    }
    return std::move(m_out);
  }

private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const { throw InputError(m_name, line, what); }

  static std::string columns(std::size_t col1, std::size_t len) {
    return "columns " + std::to_string(col1) + "-" + std::to_string(col1 + len - 1);
  }

  // The number in columns [col1, col1 + 19) of `l`; nullopt when blank and not `required`.
  std::optional<double> field(const TextLine& l, std::size_t col1, const char* what, bool required) const {
    const auto f = l.text.size() >= col1 ? l.text.substr(col1 - 1, kFieldWidth) : std::string_view{};
    if (trim(f).empty()) {
      if (required) {
        fail(l.number, std::string("expected a number (") + what + ") in " + columns(col1, kFieldWidth) + ", got " +
                           (f.empty() ? "the end of the line" : "blanks"));
      }
      return std::nullopt;
    }
    const auto v = parseDouble(f);
    if (!v || !std::isfinite(*v)) {
      fail(l.number, std::string("expected a number (") + what + ") in " + columns(col1, kFieldWidth) + ", got '" +
                         printable(f) + "'");
    }
    return v;
  }

  double required(const TextLine& l, std::size_t col1, const char* what) const { return *field(l, col1, what, true); }

  std::size_t parseHeader() {
    const TextLine& first = m_lines[0];
    if (!looksLikeRinexNav(first.text)) {
      fail(1, "expected a RINEX navigation header 'RINEX VERSION / TYPE' with file type N, G, E, L or H in column "
              "21, got '" +
                  printable(first.text, 80) + "'");
    }
    const auto v = parseDouble(first.text.substr(0, 9));
    if (!v || *v < 2.0 || *v >= 5.0) {
      fail(1,
           "expected a RINEX version from 2 to 4.xx in columns 1-9, got '" + printable(first.text.substr(0, 9)) + "'");
    }
    m_out.version = *v;
    m_out.fileType = first.text[20];
    const char sys = first.text.size() > 40 ? first.text[40] : ' ';
    if (m_out.version < 3.0) {
      switch (m_out.fileType) {
      case 'G': m_out.systemLetter = 'R'; break;
      case 'H': m_out.systemLetter = 'S'; break;
      case 'E':
      case 'L': m_out.systemLetter = 'E'; break;
      default: m_out.systemLetter = std::isalpha(static_cast<unsigned char>(sys)) ? sys : 'G'; break;
      }
    } else {
      if (m_out.fileType != 'N') {
        fail(1, std::string("expected file type 'N' (navigation) in column 21 of a RINEX ") +
                    formatFixed(m_out.version, 2) + " file, got '" + printable(first.text.substr(20, 1)) + "'");
      }
      if (kKnownSystems.find(sys) == std::string_view::npos && sys != 'M') {
        fail(1, "expected a satellite system G, R, E, C, J, I, S or M in column 41, got '" +
                    printable(first.text.substr(40, 1)) + "'");
      }
      m_out.systemLetter = sys;
    }
    for (std::size_t i = 1; i < m_lines.size(); ++i) {
      if (m_lines[i].text.size() >= 73 && trim(m_lines[i].text.substr(60)) == "END OF HEADER") {
        return i + 1;
      }
    }
    fail(m_lines.back().number, "no 'END OF HEADER' line: expected the header to end before the records");
  }

  // The epoch on a record's first line, in the satellite system's own time scale.
  GpsTime epoch(const TextLine& l, const SatId& sat) const {
    const auto text = l.text.substr(0, std::min(l.text.size(), m_layout.epochColumns));
    std::vector<std::string_view> tok;
    for (auto t : split(text, ' ')) {
      if (!t.empty()) {
        tok.push_back(t);
      }
    }
    const auto bad = [&]() -> GpsTime {
      fail(l.number, "expected the satellite and its epoch 'PRN YY MM DD hh mm ss' in " +
                         columns(1, m_layout.epochColumns) + ", got '" + printable(text) + "'");
    };
    if (tok.size() != 7) {
      return bad();
    }
    std::array<long long, 5> v{};
    for (std::size_t k = 0; k < 5; ++k) {
      const auto x = parseInt(tok[k + 1]);
      if (!x || *x < 0 || *x > 9999) {
        return bad();
      }
      v[k] = *x;
    }
    const auto sec = parseDouble(tok[6]);
    if (!sec || *sec < 0.0 || *sec >= 61.0) {
      return bad();
    }
    long long year = v[0];
    if (year < 100) {
      year += year < 80 ? 2000 : 1900;
    }
    if (year < 1980 || year > 2200) {
      return bad();
    }
    const TimeScale scale = sat.system == 'R' ? TimeScale::UTC : sat.system == 'C' ? TimeScale::BDT : TimeScale::GPST;
    try {
      return fromCalendar({static_cast<int>(year), static_cast<int>(v[1]), static_cast<int>(v[2]),
                           static_cast<int>(v[3]), static_cast<int>(v[4]), *sec},
                          scale);
    } catch (const ConfigurationError&) {
      fail(l.number, "impossible date or time '" + printable(text) + "'");
    }
  }

  // The instant whose seconds of week (in the system's scale) are `sow`, nearest `anchor`.
  static GpsTime nearestWeekInstant(GpsTime anchor, double sow, char system) {
    const double shift = system == 'C' ? -14.0 : 0.0; // BDT = GPST - 14 s
    const double u = anchor.seconds() + shift;
    double cand = std::floor(u / kWeekS) * kWeekS + sow;
    if (cand - u > kWeekS / 2) {
      cand -= kWeekS;
    } else if (u - cand > kWeekS / 2) {
      cand += kWeekS;
    }
    return GpsTime::fromSeconds(cand - shift);
  }

  // The numbers of line `k` (1-based after the epoch line) of a record; blanks allowed where the
  // field is not used.
  std::array<std::optional<double>, 4> values(const TextLine& l, const char* const* names,
                                              unsigned requiredMask) const {
    std::array<std::optional<double>, 4> out{};
    for (std::size_t f = 0; f < 4; ++f) {
      out[f] = field(l, m_layout.continuation + f * kFieldWidth, names[f], (requiredMask >> f) & 1u);
    }
    return out;
  }

  // A Keplerian record (G, E, C, J) from its first line and at least 7 more lines.
  NavRecord keplerRecord(const SatId& sat, const TextLine* lines, std::size_t n, const std::string& type) {
    if (n < 8) {
      fail(lines[n - 1].number, "record of " + sat.str() + " ends after " + std::to_string(n) +
                                    " lines; expected 8 lines (epoch and 7 broadcast orbit lines)");
    }
    NavRecord r;
    r.sat = sat;
    r.line = lines[0].number;
    r.toc = epoch(lines[0], sat);
    for (std::size_t f = 0; f < 3; ++f) {
      field(lines[0], m_layout.firstField + f * kFieldWidth, kKeplerFields[0][f], f == 0);
    }
    std::array<std::array<std::optional<double>, 4>, 8> v{};
    // Required: the orbit (lines 1-4), IDOT and the health; the rest may be blank.
    constexpr std::array<unsigned, 8> kRequired{0, 0xF, 0xF, 0xF, 0xF, 0x1, 0x2, 0x0};
    for (std::size_t k = 1; k < 8; ++k) {
      v[k] = values(lines[k], kKeplerFields[k].data(), kRequired[k]);
    }
    auto& e = r.kepler;
    e.crs = *v[1][1], e.deltaN = *v[1][2], e.m0 = *v[1][3];
    e.cuc = *v[2][0], e.eccentricity = *v[2][1], e.cus = *v[2][2], e.sqrtA = *v[2][3];
    const double toe = *v[3][0];
    e.cic = *v[3][1], e.omega0 = *v[3][2], e.cis = *v[3][3];
    e.i0 = *v[4][0], e.crc = *v[4][1], e.omega = *v[4][2], e.omegaDot = *v[4][3];
    e.iDot = *v[5][0];
    const auto at = [&](std::size_t f) { return m_layout.continuation + f * kFieldWidth; };
    if (!(e.eccentricity >= 0.0 && e.eccentricity < 1.0)) {
      fail(lines[2].number, "eccentricity in " + columns(at(1), kFieldWidth) + " must be from 0 to below 1, got " +
                                formatFixed(e.eccentricity, 9));
    }
    if (!(e.sqrtA >= kMinSqrtA && e.sqrtA <= kMaxSqrtA)) {
      fail(lines[2].number, "sqrt(A) in " + columns(at(3), kFieldWidth) + " must be from 1000 to 10000 m^1/2, got " +
                                formatFixed(e.sqrtA, 3));
    }
    if (!(toe >= 0.0 && toe < kWeekS + 1.0)) {
      fail(lines[3].number, "toe in " + columns(at(0), kFieldWidth) +
                                " must be seconds of the week, 0 to 604800, got " + formatFixed(toe, 3));
    }
    r.toe = nearestWeekInstant(r.toc, toe, sat.system);
    const double health = *v[6][1];
    r.health = static_cast<int>(std::llround(std::abs(health) < 1e9 ? health : 0.0));
    const double fit = v[7][1].value_or(0.0);
    switch (sat.system) {
    case 'G':
      r.messageType = "LNAV";
      r.healthy = r.health == 0;
      r.validityS = 0.5 * kHourS * (fit >= kGpsDefaultFitH ? fit : kGpsDefaultFitH);
      break;
    case 'J':
      r.messageType = "LNAV";
      r.healthy = r.health == 0;
      r.validityS = 0.5 * kHourS * (fit >= kQzssDefaultFitH ? fit : kQzssDefaultFitH);
      break;
    case 'E': {
      const auto sources = static_cast<long long>(v[5][1].value_or(0.0));
      const bool fnav = type == "FNAV" || (type.empty() && (sources & 2) && !(sources & 5));
      r.messageType = fnav ? "FNAV" : "INAV";
      // Health bits: E1-B DVS 0, HS 1-2; E5a DVS 3, HS 4-5; E5b DVS 6, HS 7-8 (RINEX 3 and 4).
      const int mask = fnav ? 0x38 : (0x07 | 0x1C0);
      r.healthy = (r.health & mask) == 0;
      r.validityS = kGalileoValidityS;
      break;
    }
    case 'C':
      r.messageType = type.empty() ? (isBeidouGeo(sat.prn) ? "D2" : "D1") : type;
      r.healthy = r.health == 0;
      r.validityS = kBeidouValidityS;
      break;
    default: fail(r.line, "internal: no Keplerian layout for system " + std::string(1, sat.system));
    }
    return r;
  }

  // A GLONASS record from its first line and at least 3 more lines.
  NavRecord glonassRecord(const SatId& sat, const TextLine* lines, std::size_t n) {
    if (n < 4) {
      fail(lines[n - 1].number, "record of " + sat.str() + " ends after " + std::to_string(n) +
                                    " lines; expected 4 lines (epoch and 3 broadcast orbit lines)");
    }
    NavRecord r;
    r.sat = sat;
    r.line = lines[0].number;
    r.glonass = true;
    r.messageType = "FDMA";
    r.toc = epoch(lines[0], sat);
    r.toe = r.toc;
    r.validityS = kGlonassValidityS;
    for (std::size_t f = 0; f < 3; ++f) {
      field(lines[0], m_layout.firstField + f * kFieldWidth, kGlonassFields[0][f], f == 0);
    }
    std::array<std::array<std::optional<double>, 4>, 4> v{};
    for (std::size_t k = 1; k < 4; ++k) {
      v[k] = values(lines[k], kGlonassFields[k].data(), k == 3 ? 0x7 : 0xF);
    }
    auto& g = r.glo;
    for (int axis = 0; axis < 3; ++axis) {
      g.positionM[axis] = *v[1 + axis][0] * 1e3;
      g.velocityMps[axis] = *v[1 + axis][1] * 1e3;
      g.accelerationMps2[axis] = *v[1 + axis][2] * 1e3;
    }
    r.health = static_cast<int>(std::llround(std::abs(*v[1][3]) < 1e9 ? *v[1][3] : 1.0));
    r.healthy = r.health == 0;
    double k = *v[2][3];
    if (k >= 128.0 && k < 256.0) {
      k -= 256.0; // some writers store the channel as an unsigned byte: 253 is -3
    }
    if (!(k >= -7.0 && k <= 13.0)) {
      fail(lines[2].number, "frequency number in " + columns(m_layout.continuation + 3 * kFieldWidth, kFieldWidth) +
                                " must be from -7 to 13, got " + formatFixed(k, 0));
    }
    g.frequencyChannel = static_cast<int>(k);
    return r;
  }

  // Keeps a record unless its orbit is implausible (zeros or a radius beyond GNSS orbits).
  void keep(NavRecord r) {
    const double radius = r.glonass ? r.glo.positionM.norm() : r.kepler.sqrtA * r.kepler.sqrtA;
    if (!(radius >= kMinRadiusM && radius <= kMaxRadiusM)) {
      if (m_implausible++ == 0) {
        m_out.warnings.push_back(m_name + ":" + std::to_string(r.line) + ": record of " + r.sat.str() +
                                 " with an orbit radius of " + formatFixed(radius * 1e-3, 0) +
                                 " km skipped (not a GNSS orbit)");
      }
      ++m_out.skipped["implausible orbit"];
      return;
    }
    m_out.records.push_back(std::move(r));
  }

  // Dispatches a record of `sat` spanning lines [begin, begin + n).
  void record(const SatId& sat, std::size_t begin, std::size_t n, const std::string& type) {
    const TextLine* lines = &m_lines[begin];
    switch (sat.system) {
    case 'G':
    case 'E':
    case 'C':
    case 'J': keep(keplerRecord(sat, lines, n, type)); return;
    case 'R': keep(glonassRecord(sat, lines, n)); return;
    case 'S': ++m_out.skipped["SBAS"]; return;
    case 'I': ++m_out.skipped["NavIC"]; return;
    default: fail(lines[0].number, "unknown satellite system '" + std::string(1, sat.system) + "'");
    }
  }

  std::size_t parseRecord2(std::size_t i) {
    const TextLine& l = m_lines[i];
    if (trim(l.text).empty()) {
      return i + 1;
    }
    const auto prn = parseInt(l.text.substr(0, 2));
    if (!prn || *prn < 1 || *prn > 99) {
      fail(l.number, "expected a satellite number in columns 1-2 starting a record, got '" +
                         printable(l.text.substr(0, 2)) + "'");
    }
    const SatId sat{m_out.systemLetter, static_cast<int>(*prn)};
    const std::size_t lines = sat.system == 'R' || sat.system == 'S' ? 4 : 8;
    const std::size_t n = std::min(lines, m_lines.size() - i);
    record(sat, i, n, "");
    return i + n;
  }

  SatId satAt(const TextLine& l, std::size_t col1) const {
    const auto f = l.text.size() >= col1 ? l.text.substr(col1 - 1, 3) : std::string_view{};
    const auto id = SatId::parse(f);
    if (f.size() != 3 || !id || id->prn < 1 || std::isdigit(static_cast<unsigned char>(f[0]))) {
      fail(l.number, "expected a satellite like G01 in " + columns(col1, 3) + ", got '" + printable(f) + "'");
    }
    return *id;
  }

  // Lines after `i` that continue its record: they start with four blanks (RINEX 3 and 4).
  std::size_t continuationEnd(std::size_t i) const {
    std::size_t j = i + 1;
    while (j < m_lines.size() && m_lines[j].text.substr(0, 4) == "    " && !trim(m_lines[j].text).empty()) {
      ++j;
    }
    return j;
  }

  std::size_t parseRecord3(std::size_t i) {
    const TextLine& l = m_lines[i];
    if (trim(l.text).empty()) {
      return i + 1;
    }
    const SatId sat = satAt(l, 1);
    const std::size_t end = continuationEnd(i);
    record(sat, i, end - i, "");
    return end;
  }

  // RINEX 4: "> EPH G01 LNAV", "> STO ...", "> EOP ...", "> ION ...": each record starts with such a line.
  void parseBody4(std::size_t i) {
    while (i < m_lines.size()) {
      const TextLine& l = m_lines[i];
      if (trim(l.text).empty()) {
        ++i;
        continue;
      }
      if (l.text[0] != '>') {
        fail(l.number,
             "expected a record line '> EPH', '> STO', '> EOP' or '> ION', got '" + printable(l.text, 40) + "'");
      }
      std::vector<std::string_view> tok;
      for (auto t : split(l.text.substr(1), ' ')) {
        if (!t.empty()) {
          tok.push_back(t);
        }
      }
      std::size_t next = i + 1;
      while (next < m_lines.size() && (m_lines[next].text.empty() || m_lines[next].text[0] != '>')) {
        ++next;
      }
      if (tok.empty()) {
        fail(l.number, "expected a record type (EPH, STO, EOP or ION) after '>'");
      }
      const std::string kind(tok[0]);
      if (kind == "STO" || kind == "EOP" || kind == "ION") {
        ++m_out.skipped[kind];
      } else if (kind != "EPH") {
        fail(l.number, "unknown record type '" + printable(kind) + "'; expected EPH, STO, EOP or ION");
      } else {
        ephemeris4(l, tok, i, next);
      }
      i = next;
    }
  }

  void ephemeris4(const TextLine& l, const std::vector<std::string_view>& tok, std::size_t i, std::size_t next) {
    if (tok.size() < 3) {
      fail(l.number, "expected '> EPH SAT TYPE' (e.g. '> EPH G01 LNAV'), got '" + printable(l.text) + "'");
    }
    const auto id = SatId::parse(tok[1]);
    if (!id || id->prn < 1 || tok[1].size() != 3) {
      fail(l.number, "expected a satellite like G01 after '> EPH', got '" + printable(tok[1]) + "'");
    }
    const std::string type(tok[2]);
    static const std::map<char, std::vector<std::string>> kKept{
        {'G', {"LNAV"}}, {'J', {"LNAV"}}, {'E', {"INAV", "FNAV"}}, {'C', {"D1", "D2"}}, {'R', {"FDMA"}}};
    const auto kept = kKept.find(id->system);
    if (kept == kKept.end() || std::find(kept->second.begin(), kept->second.end(), type) == kept->second.end()) {
      ++m_out.skipped[std::string(1, id->system) + " " + printable(type, 8)];
      return;
    }
    if (i + 1 >= next) {
      fail(l.number, "'> EPH' record of " + id->str() + " without data lines");
    }
    const SatId sat = satAt(m_lines[i + 1], 1);
    if (!(sat == *id)) {
      fail(m_lines[i + 1].number, "record of " + sat.str() + " under the record line of " + id->str());
    }
    record(sat, i + 1, next - i - 1, type);
  }

  std::vector<TextLine> m_lines;
  std::string m_name;
  NavFile m_out;
  Layout m_layout = kLayout3;
  std::uint64_t m_implausible = 0;
};

} // namespace

bool looksLikeRinexNav(std::string_view text) {
  const auto first = text.substr(0, text.find('\n'));
  if (first.size() < 80 || first.substr(60, 20) != "RINEX VERSION / TYPE") {
    return false;
  }
  return std::string_view("NGELH").find(first[20]) != std::string_view::npos;
}

NavFile parseRinexNav(std::string_view text, const std::string& name) { return NavParser(text, name).run(); }

NavFile readRinexNav(const std::filesystem::path& path) {
  return parseRinexNav(readDecompressedFile(path), path.string());
}

} // namespace gnssray
