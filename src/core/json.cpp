#include "core/json.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <vector>

namespace gnssray {

namespace {

// jsonFixed() stores its text as a binary value with this subtype; no JSON input can produce
// binary values, so the marker cannot collide with data.
constexpr std::uint64_t kFixedNumberSubtype = 0x67726e; // "grn"

constexpr auto kInvalidUtf8 = Json::error_handler_t::replace;

std::string quoted(const Json& s) { return s.dump(-1, ' ', false, kInvalidUtf8); }

class Dumper {
public:
  explicit Dumper(JsonLayout layout) : m_layout(layout) {}

  void write(std::string& out, const Json& v, int depth) const {
    switch (v.type()) {
    case Json::value_t::object:
    case Json::value_t::array: container(out, v, depth); break;
    case Json::value_t::string: out += quoted(v); break;
    case Json::value_t::binary: {
      const auto& b = v.get_binary();
      if (!b.has_subtype() || b.subtype() != kFixedNumberSubtype) {
        throw std::logic_error("dumpJson: binary values have no JSON text");
      }
      out.append(b.begin(), b.end());
      break;
    }
    case Json::value_t::discarded: throw std::logic_error("dumpJson: discarded value");
    default: out += v.dump(); // null, booleans, integers, shortest round-trip floats
    }
  }

private:
  bool expanded(const Json& v, int depth) const {
    switch (m_layout) {
    case JsonLayout::Compact: return false;
    case JsonLayout::Indented: return true;
    case JsonLayout::Shallow:
      return depth == 0 ||
             (depth == 1 && std::any_of(v.begin(), v.end(), [](const Json& c) { return c.is_structured(); }));
    }
    return false;
  }

  void container(std::string& out, const Json& v, int depth) const {
    const bool object = v.is_object();
    out += object ? '{' : '[';
    if (v.empty()) {
      out += object ? '}' : ']';
      return;
    }
    const bool expand = expanded(v, depth);
    const std::string itemSep = m_layout == JsonLayout::Compact ? "," : expand ? "," : ", ";
    const std::string keySep = m_layout == JsonLayout::Compact ? ":" : ": ";
    bool first = true;
    const auto before = [&] {
      out += first ? "" : itemSep;
      first = false;
      if (expand) {
        out += '\n';
        out.append(static_cast<std::size_t>(2 * (depth + 1)), ' ');
      }
    };
    if (object) {
      for (const auto& [key, child] : v.get_ref<const Json::object_t&>()) {
        before();
        out += quoted(Json(key));
        out += keySep;
        write(out, child, depth + 1);
      }
    } else {
      for (const auto& child : v) {
        before();
        write(out, child, depth + 1);
      }
    }
    if (expand) {
      out += '\n';
      out.append(static_cast<std::size_t>(2 * depth), ' ');
    }
    out += object ? '}' : ']';
  }

  JsonLayout m_layout;
};

// Reads the text through a plain pointer while recording the furthest byte nlohmann's lexer has
// consumed, so that the parser callback knows where in the text it is.
class TrackingIterator {
public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator() = default;
  TrackingIterator(const char* p, const char** furthest) : m_p(p), m_furthest(furthest) {}
  reference operator*() const { return *m_p; }
  TrackingIterator& operator++() {
    ++m_p;
    if (m_furthest && m_p > *m_furthest) {
      *m_furthest = m_p;
    }
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return m_p == o.m_p; }

private:
  const char* m_p = nullptr;
  const char** m_furthest = nullptr;
};

// Line and column (1-based) of byte `offset`; offsets only grow between calls.
class LineCounter {
public:
  explicit LineCounter(std::string_view text) : m_s(text) {}
  std::pair<std::uint64_t, std::uint64_t> at(std::size_t offset) {
    offset = std::min(offset, m_s.size());
    for (; m_pos < offset; ++m_pos) {
      if (m_s[m_pos] == '\n') {
        ++m_line;
        m_lineStart = m_pos + 1;
      }
    }
    return {m_line, offset - m_lineStart + 1};
  }

private:
  std::string_view m_s;
  std::size_t m_pos = 0, m_lineStart = 0;
  std::uint64_t m_line = 1;
};

struct TooDeep {
  std::size_t offset;
};

// Follows the parser's events to know the JSON Pointer of each value and record its line.
class PointerTracker {
public:
  PointerTracker(JsonLines& lines, LineCounter& counter) : m_lines(lines), m_counter(counter) {}

  void event(int depth, Json::parse_event_t e, const Json& parsed, std::size_t offset) {
    using E = Json::parse_event_t;
    const auto d = static_cast<std::size_t>(depth);
    switch (e) {
    case E::object_start:
    case E::array_start:
      m_frames.resize(d);
      m_frames.push_back({pointerOfNext(d), e == E::array_start, 0, {}});
      m_lines[m_frames.back().pointer] = m_counter.at(offset).first;
      break;
    case E::key: m_frames.at(d - 1).key = escape(parsed.get_ref<const std::string&>()); break;
    case E::value: m_lines[pointerOfNext(d)] = m_counter.at(offset).first; break;
    case E::object_end:
    case E::array_end: m_frames.resize(d); break;
    }
  }

private:
  struct Frame {
    std::string pointer;
    bool array;
    std::size_t next;
    std::string key;
  };

  // The pointer of the value that starts now at `depth`, counting it as an array element.
  std::string pointerOfNext(std::size_t depth) {
    if (depth == 0 || m_frames.size() < depth) {
      return "";
    }
    Frame& parent = m_frames[depth - 1];
    return parent.pointer + "/" + (parent.array ? std::to_string(parent.next++) : parent.key);
  }

  static std::string escape(const std::string& key) {
    std::string out;
    for (char c : key) {
      out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    }
    return out;
  }

  JsonLines& m_lines;
  LineCounter& m_counter;
  std::vector<Frame> m_frames;
};

// "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..." -> "syntax error ..."
// nlohmann says what it expected except for a bad literal, where we say it.
std::string parseErrorReason(const std::string& what) {
  const auto column = what.find("column ");
  const auto colon = column == std::string::npos ? std::string::npos : what.find(": ", column);
  const auto bracket = what.find("] ");
  std::string reason = colon != std::string::npos     ? what.substr(colon + 2)
                       : bracket != std::string::npos ? what.substr(bracket + 2)
                                                      : what;
  if (reason.find("invalid literal") != std::string::npos) {
    reason += "; expected a value: true, false, null, a number, a string, an array or an object";
  }
  return reason;
}

} // namespace

Json jsonFixed(double v, int decimals) {
  if (!std::isfinite(v)) {
    return nullptr;
  }
  const std::string text = formatFixed(v, decimals);
  return Json::binary(std::vector<std::uint8_t>(text.begin(), text.end()), kFixedNumberSubtype);
}

std::string dumpJson(const Json& doc, JsonLayout layout) {
  std::string out;
  Dumper(layout).write(out, doc, 0);
  out += '\n';
  return out;
}

Json parseJson(std::string_view text, const std::string& sourceName, JsonLines* lines) {
  const char* furthest = text.data();
  LineCounter counter(text);
  std::optional<PointerTracker> tracker;
  if (lines) {
    lines->clear();
    tracker.emplace(*lines, counter);
  }
  // Where the lexer stands: just past the last byte it has read.
  const auto offset = [&] { return static_cast<std::size_t>(furthest - text.data()); };
  const Json::parser_callback_t callback = [&](int depth, Json::parse_event_t e, Json& parsed) {
    using E = Json::parse_event_t;
    const bool opens = e == E::object_start || e == E::array_start;
    if (opens && depth >= kMaxJsonDepth) {
      throw TooDeep{offset() > 0 ? offset() - 1 : 0}; // the bracket just read
    }
    if (tracker) {
      tracker->event(depth, e, parsed, opens && offset() > 0 ? offset() - 1 : offset());
    }
    return true;
  };
  try {
    return Json::parse(TrackingIterator(text.data(), &furthest), TrackingIterator(text.data() + text.size(), nullptr),
                       callback);
  } catch (const TooDeep& e) {
    const auto [line, column] = LineCounter(text).at(e.offset);
    throw InputError(sourceName, line,
                     "invalid JSON at column " + std::to_string(column) + ": nesting deeper than " +
                         std::to_string(kMaxJsonDepth) + " arrays/objects");
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte counts the bytes read, the offending one included.
    const auto [line, column] = LineCounter(text).at(e.byte > 0 ? e.byte - 1 : 0);
    throw InputError(sourceName, line,
                     "invalid JSON at column " + std::to_string(column) + ": " + parseErrorReason(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double's range (2e308): nlohmann reports it as out_of_range 406, not as a
    // parse error. Found by fuzz_plan_geojson.
    const auto [line, column] = LineCounter(text).at(offset() > 0 ? offset() - 1 : 0);
    throw InputError(sourceName, line,
                     "invalid JSON near column " + std::to_string(column) + ": a number out of range (" + e.what() +
                         ")");
  }
}

} // namespace gnssray
