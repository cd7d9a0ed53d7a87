// Hatanaka-compressed RINEX (Compact RINEX 1.0 for RINEX 2, 3.0 for RINEX 3; Hatanaka 2008,
// Bulletin of the GSI 55): written back as plain RINEX so the ordinary reader parses it.
//
// The format, as decoded here:
// - two CRINEX header lines, then the RINEX header unchanged up to END OF HEADER;
// - per epoch an epoch line as a text difference against the previous one (a space keeps the old
//   character, '&' puts a space, anything else replaces it); a line starting with '>' (3.0) or
//   '&' (1.0) is given in full. The satellites are listed on that line without continuation
//   lines, from column 42 (3.0) or 33 (1.0), three characters each;
// - then one line for the receiver clock offset (ignored here), then one data line per
//   satellite: the observation fields separated by single spaces, each empty (no value),
//   "M&v" (start of an arc with difference order M and value v), or the M-th order difference
//   of the value, all integers in units of 0.001; after them the LLI/SSI flags of every field as
//   a text difference against that satellite's previous flags.
#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"

#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

namespace gnssray {

namespace {

struct Arc {
  bool active = false;
  int order = 0;
  int count = 0;                // differences taken so far (up to order)
  std::vector<long long> terms; // terms[0] the value, terms[k] its k-th difference
};

struct CrxSatellite {
  std::vector<Arc> arcs;
  std::string flags;
};

void applyTextDiff(std::string& old, std::string_view diff) {
  if (old.size() < diff.size()) {
    old.resize(diff.size(), ' ');
  }
  for (std::size_t k = 0; k < diff.size(); ++k) {
    if (diff[k] == '&') {
      old[k] = ' ';
    } else if (diff[k] != ' ') {
      old[k] = diff[k];
    }
  }
}

std::string fixed3(long long v) {
  const bool neg = v < 0;
  const unsigned long long a = neg ? static_cast<unsigned long long>(-(v + 1)) + 1 : static_cast<unsigned long long>(v);
  std::string frac = std::to_string(a % 1000);
  frac.insert(0, 3 - frac.size(), '0');
  return (neg ? "-" : "") + std::to_string(a / 1000) + "." + frac;
}

std::string padLeft(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

} // namespace

namespace {

/// The decoder's state over the file's lines: one phase per method (header, epoch line, data
/// records), each writing plain RINEX to `out`.
class CrxDecoder {
public:
  CrxDecoder(std::string_view text, const std::string& source) : m_source(source) {
    for (std::size_t pos = 0; pos < text.size();) {
      const auto end = text.find('\n', pos);
      auto line = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
      if (!line.empty() && line.back() == '\r') {
        line.remove_suffix(1);
      }
      m_lines.push_back(line);
      pos = end == std::string_view::npos ? text.size() : end + 1;
    }
  }

  std::string run() {
    readVersion();
    copyHeader();
    while (m_k < m_lines.size()) {
      epoch();
    }
    return std::move(m_out);
  }

private:
  [[noreturn]] void fail(std::size_t k, const std::string& what) const { throw InputError(m_source, k + 1, what); }

  void readVersion() {
    if (m_lines.size() < 3 || m_lines[0].find("CRINEX VERS") == std::string_view::npos) {
      fail(0, "expected 'CRINEX VERS   / TYPE' on the first line of a Hatanaka-compressed file");
    }
    const auto crxVersion = parseDouble(m_lines[0].substr(0, std::min<std::size_t>(9, m_lines[0].size())));
    if (!crxVersion || (*crxVersion != 1.0 && *crxVersion != 3.0)) {
      fail(0, "CRINEX version '" + printable(m_lines[0].substr(0, 9)) + "' is not supported (expected 1.0 or 3.0)");
    }
    m_v3 = *crxVersion == 3.0;
    m_k = 2;
  }

  /// The RINEX header, unchanged, with the observation types counted per system. Every satellite
  /// record allocates one arc per observation type: the count a header claims is checked against
  /// the types it lists (9 per line in RINEX 2, 13 in RINEX 3) before any record.
  void copyHeader() {
    std::map<char, std::size_t> listed;
    std::map<char, std::size_t> countLine;
    char typeSystem = 0;
    const auto count = [](std::string_view line, std::size_t first, std::size_t step, std::size_t fields) {
      std::size_t n = 0;
      for (std::size_t f = 0; f < fields && first + step * f < line.size(); ++f) {
        n += trim(line.substr(first + step * f, std::min<std::size_t>(step, 60 - (first + step * f)))).empty() ? 0 : 1;
      }
      return n;
    };
    for (; m_k < m_lines.size(); ++m_k) {
      const auto line = m_lines[m_k];
      m_out.append(line).push_back('\n');
      const std::string_view label = line.size() > 60 ? trim(line.substr(60)) : std::string_view{};
      if (label == "END OF HEADER") {
        ++m_k;
        break;
      }
      const bool v3Types = label == "SYS / # / OBS TYPES";
      if (!v3Types && label != "# / TYPES OF OBSERV") {
        continue;
      }
      const std::string_view countField = v3Types ? line.substr(3, 3) : line.substr(0, 6);
      if (v3Types ? line[0] != ' ' : !trim(countField).empty()) {
        typeSystem = v3Types ? line[0] : ' ';
        const auto n = parseInt(countField);
        if (!n || *n < 0) {
          fail(m_k, std::string("expected the number of observation types (") + std::string(label) + ") in columns " +
                        (v3Types ? "4-6" : "1-6") + ", got '" + printable(countField) + "'");
        }
        m_typeCount[typeSystem] = static_cast<std::size_t>(*n);
        listed[typeSystem] = 0;
        countLine[typeSystem] = m_k;
      } else if (typeSystem == 0) {
        fail(m_k, "continuation of " + std::string(label) + " without a count line before it");
      }
      listed[typeSystem] += v3Types ? count(line, 7, 4, 13) : count(line, 6, 6, 9);
    }
    for (const auto& [sys, n] : m_typeCount) {
      if (n > listed[sys]) {
        fail(countLine[sys], "the header claims " + std::to_string(n) + " observation types" +
                                 (sys == ' ' ? std::string() : " for system " + std::string(1, sys)) + " (" +
                                 (sys == ' ' ? "# / TYPES OF OBSERV" : "SYS / # / OBS TYPES") + ") but lists " +
                                 std::to_string(listed[sys]));
      }
    }
  }

  /// One epoch: its line (a text difference against the previous one), its special records or
  /// its clock line and one data record per satellite.
  void epoch() {
    const auto diff = m_lines[m_k];
    if (diff.empty() && m_epochLine.empty()) {
      ++m_k;
      return;
    }
    const char init = m_v3 ? '>' : '&';
    if (!diff.empty() && diff[0] == init) {
      m_epochLine.assign(diff);
      if (!m_v3) {
        m_epochLine[0] = ' ';
      }
    } else if (m_epochLine.empty()) {
      fail(m_k, std::string("expected an epoch line starting with '") + init + "'");
    } else {
      applyTextDiff(m_epochLine, diff);
    }
    const std::size_t flagCol = m_v3 ? 31 : 28;
    if (m_epochLine.size() < flagCol + 4) {
      fail(m_k, "epoch line too short: expected the epoch flag and the number of satellites in columns " +
                    std::to_string(flagCol + 1) + "-" + std::to_string(flagCol + 4) + ", got '" +
                    printable(m_epochLine) + "'");
    }
    const int flag = m_epochLine[flagCol] - '0';
    const auto count = parseInt(m_epochLine.substr(flagCol + 1, 3));
    if (!count || *count < 0) {
      fail(m_k, "expected the number of satellites in the epoch line, got '" + printable(m_epochLine) + "'");
    }
    ++m_k;
    if (flag >= 2 && flag <= 5) { // event: the special records follow unchanged
      m_out.append(trim(m_epochLine.substr(0, flagCol + 4)).empty() ? "" : m_epochLine.substr(0, flagCol + 4))
          .push_back('\n');
      for (long long j = 0; j < *count && m_k < m_lines.size(); ++j, ++m_k) {
        m_out.append(m_lines[m_k]).push_back('\n');
      }
      return;
    }
    if (m_k >= m_lines.size()) {
      fail(m_k, "file ends where the receiver clock line was expected");
    }
    ++m_k; // receiver clock offset: not used
    const std::vector<std::string> sats = satellites(*count);
    writeEpochLine(sats);
    std::map<std::string, CrxSatellite> next;
    for (const auto& id : sats) {
      if (m_k >= m_lines.size()) {
        fail(m_k, "file ends where the data line of " + id +
                      " was expected (the epoch line's number of satellites claims " + std::to_string(sats.size()) +
                      ")");
      }
      next[id] = record(id);
      ++m_k;
    }
    m_state = std::move(next);
  }

  /// The satellites listed on the epoch line without continuation lines, three characters each.
  std::vector<std::string> satellites(long long count) const {
    const std::size_t satColumn = m_v3 ? 41 : 32;
    std::vector<std::string> sats;
    for (long long j = 0; j < count; ++j) {
      const std::size_t col = satColumn + 3 * static_cast<std::size_t>(j);
      if (col + 3 > m_epochLine.size()) {
        fail(m_k - 2,
             "epoch line lists fewer satellites than its number of satellites claims (" + std::to_string(count) + ")");
      }
      std::string id = m_epochLine.substr(col, 3);
      if (id[0] == ' ') {
        id[0] = 'G';
      }
      sats.push_back(id);
    }
    return sats;
  }

  /// The epoch line in plain RINEX (RINEX 2: 12 satellites per line, continuation lines after).
  void writeEpochLine(const std::vector<std::string>& sats) {
    if (m_v3) {
      m_out.append(m_epochLine.substr(0, 35)).push_back('\n');
      return;
    }
    std::string head = m_epochLine.substr(0, 32);
    for (std::size_t j = 0; j < sats.size(); ++j) {
      if (j > 0 && j % 12 == 0) {
        m_out.append(head).push_back('\n');
        head = std::string(32, ' ');
      }
      head += m_epochLine.substr(32 + 3 * j, 3);
    }
    m_out.append(head).push_back('\n');
  }

  /// One field of a data line: empty (no value), "M&v" (an arc of order M starts at v) or the
  /// next difference of an open arc; the value, when there is one.
  std::optional<long long> field(std::string_view text, Arc& arc, const std::string& id) const {
    if (text.empty()) {
      arc.active = false;
      return std::nullopt;
    }
    const auto amp = text.find('&');
    if (amp != std::string_view::npos) {
      const auto order = parseInt(text.substr(0, amp));
      const auto v = parseInt(text.substr(amp + 1));
      if (!order || !v || *order < 0 || *order > 9) {
        fail(m_k, "expected M&VALUE to start an arc of " + id + ", got '" + printable(text) + "'");
      }
      arc.active = true;
      arc.order = static_cast<int>(*order);
      arc.count = 0;
      arc.terms.assign(static_cast<std::size_t>(arc.order) + 1, 0);
      arc.terms[0] = *v;
      return arc.terms[0];
    }
    const auto d = parseInt(text);
    if (!d || !arc.active) {
      fail(m_k, "expected a difference of an open arc of " + id + ", got '" + printable(text) + "'");
    }
    if (arc.count < arc.order) {
      ++arc.count;
    }
    const auto c = static_cast<std::size_t>(arc.count);
    arc.terms[c] = *d;
    for (std::size_t j = c; j-- > 0;) {
      arc.terms[j] += arc.terms[j + 1];
    }
    return arc.terms[0];
  }

  /// One satellite's data line decoded against its state, written as a plain record (F14.3, LLI,
  /// SSI per field); returns its new state.
  CrxSatellite record(const std::string& id) {
    const auto data = m_lines[m_k];
    const auto it = m_typeCount.find(m_v3 ? id[0] : ' ');
    if (it == m_typeCount.end()) {
      fail(m_k, "satellite " + id + " of a system without observation types in the header");
    }
    const std::size_t n = it->second;
    CrxSatellite s = m_state.count(id) ? m_state[id] : CrxSatellite{};
    s.arcs.resize(n);
    std::size_t pos = 0;
    std::vector<std::optional<long long>> values(n);
    for (std::size_t f = 0; f < n; ++f) {
      if (pos > data.size()) {
        s.arcs[f].active = false;
        continue;
      }
      const auto sp = data.find(' ', pos);
      const auto text = data.substr(pos, sp == std::string_view::npos ? std::string_view::npos : sp - pos);
      pos = sp == std::string_view::npos ? data.size() + 1 : sp + 1;
      values[f] = field(text, s.arcs[f], id);
    }
    if (pos <= data.size()) {
      applyTextDiff(s.flags, data.substr(pos));
    }
    s.flags.resize(std::max(s.flags.size(), 2 * n), ' ');
    std::string rec = m_v3 ? id : "";
    for (std::size_t f = 0; f < n; ++f) {
      if (!m_v3 && f > 0 && f % 5 == 0) {
        m_out.append(rec).push_back('\n');
        rec.clear();
      }
      rec += values[f] ? padLeft(fixed3(*values[f]), 14) + s.flags.substr(2 * f, 2) : std::string(16, ' ');
    }
    m_out.append(rec).push_back('\n');
    return s;
  }

  const std::string& m_source;
  std::vector<std::string_view> m_lines;
  std::size_t m_k = 0;
  bool m_v3 = false;
  std::string m_out;
  std::map<char, std::size_t> m_typeCount; // RINEX 3: per system; RINEX 2: key ' '
  std::string m_epochLine;
  std::map<std::string, CrxSatellite> m_state;
};

} // namespace

std::string decompressHatanaka(std::string_view text, const std::string& source) {
  return CrxDecoder(text, source).run();
}

} // namespace gnssray
