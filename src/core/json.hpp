#pragma once
// gnssray's JSON: nlohmann-json reads and writes every document. This header is private to the
// library (src/, never installed), so nlohmann types do not reach the public headers in
// include/gnssray. What it adds is small: numbers rounded to a number of decimals, and a parse
// that turns nlohmann's errors into InputError with the file, line and column and refuses
// nesting deeper than kMaxJsonDepth.

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace gnssray {

/// A JSON document; objects keep the order in which members were added (or read).
using Json = nlohmann::ordered_json;

/// `v` rounded to `decimals` digits after the point, as a plain JSON number: the double nearest to
/// the text formatFixed(v, decimals), so that nlohmann's shortest round-trip output shows at most
/// that many decimals ("1.5" for 1.5 at 3 decimals, never "1.5000000000000002") and never -0.
/// NaN and infinities become null (JSON has no NaN).
inline Json jsonRounded(double v, int decimals) {
  if (!std::isfinite(v)) {
    return nullptr;
  }
  const std::string text = formatFixed(v, decimals);
  double rounded = 0.0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), rounded);
  // formatFixed writes "nan" for a value too long for its 64 bytes, which has no fraction left.
  return res.ec == std::errc() && std::isfinite(rounded) ? rounded : v;
}

/// `doc` as nlohmann-json writes it, ending with a line feed: on one line (`indent` -1) or with
/// every array and object expanded, `indent` spaces per level. Strings are escaped by nlohmann;
/// bytes that are not valid UTF-8 are written as U+FFFD.
inline std::string jsonText(const Json& doc, int indent = -1) {
  return doc.dump(indent, ' ', false, Json::error_handler_t::replace) + '\n';
}

/// Deepest nesting of arrays and objects parseJson() accepts.
inline constexpr int kMaxJsonDepth = 512;

namespace detail {

struct JsonTooDeep {};

// The 1-based line and column of byte `offset` of `text`.
inline std::pair<std::uint64_t, std::uint64_t> jsonLineColumn(std::string_view text, std::size_t offset) {
  const std::string_view before = text.substr(0, std::min(offset, text.size()));
  const auto lineStart = before.rfind('\n') + 1; // npos + 1 == 0 on the first line
  return {1 + static_cast<std::uint64_t>(std::count(before.begin(), before.end(), '\n')),
          before.size() - lineStart + 1};
}

// Outside strings, the offset of the first bracket nested deeper than kMaxJsonDepth (`token`
// empty) or of the first token that is `token`; text.size() when there is none. Only asked
// about text nlohmann has parsed up to that point, so strings there are well formed.
inline std::size_t jsonFind(std::string_view text, std::string_view token) {
  int depth = 0;
  bool inString = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      i += c == '\\' ? 1 : 0;
      inString = c != '"';
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth && token.empty()) {
        return i;
      }
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (!token.empty() && text.substr(i, token.size()) == token &&
               (i == 0 || std::string_view("0123456789+-.eE").find(text[i - 1]) == std::string_view::npos)) {
      return i;
    }
  }
  return text.size();
}

// "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..." -> "syntax
// error ..."; nlohmann says what it expected except for a bad literal, where we say it.
inline std::string jsonParseReason(const std::string& what) {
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

} // namespace detail

/// Parses a JSON document (RFC 8259) with nlohmann-json. Throws InputError naming `sourceName`,
/// the line, the column and what was expected; nesting deeper than kMaxJsonDepth arrays/objects
/// is refused at the first bracket too deep.
inline Json parseJson(std::string_view text, const std::string& sourceName) {
  const auto error = [&](std::size_t offset, const std::string& what) {
    const auto [line, column] = detail::jsonLineColumn(text, offset);
    return InputError(sourceName, line, "invalid JSON at column " + std::to_string(column) + ": " + what);
  };
  const Json::parser_callback_t depthLimit = [](int depth, Json::parse_event_t e, Json&) {
    const bool opens = e == Json::parse_event_t::object_start || e == Json::parse_event_t::array_start;
    if (opens && depth >= kMaxJsonDepth) {
      throw detail::JsonTooDeep{};
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), depthLimit);
  } catch (const detail::JsonTooDeep&) {
    throw error(detail::jsonFind(text, {}), "nesting deeper than " + std::to_string(kMaxJsonDepth) + " arrays/objects");
  } catch (const Json::parse_error& e) {
    throw error(e.byte > 0 ? e.byte - 1 : 0, detail::jsonParseReason(e.what())); // e.byte counts the bad byte
  } catch (const Json::out_of_range& e) {
    // A number beyond double's range (2e308): nlohmann names its text ("... parsing '2e308'") but
    // not its place, and throws out_of_range 406, not a parse error. Found by fuzz_plan_geojson.
    const std::string what = e.what();
    const auto open = what.find('\''), close = what.rfind('\'');
    const std::string token = open < close ? what.substr(open + 1, close - open - 1) : std::string();
    throw error(token.empty() ? text.size() : detail::jsonFind(text, token), "a number out of range (" + what + ")");
  }
}

} // namespace gnssray
