#pragma once
// gnssray's JSON, read and written through nlohmann-json. This header is private to the library
// (src/, never installed): nlohmann types do not reach the public headers in include/gnssray.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace gnssray {

/// A JSON document; objects keep the order in which members were added (or read).
using Json = nlohmann::ordered_json;

/// A number written with exactly `decimals` digits after the point, trailing zeros kept and
/// never "-0" (as formatFixed); NaN and infinities become null (JSON has no NaN). Stored as a
/// pre-formatted value that only dumpJson() knows how to write.
Json jsonFixed(double v, int decimals);

/// How dumpJson() lays a document out.
enum class JsonLayout {
  Compact,  ///< one line, no spaces: {"a":1,"b":[1,2]}
  Indented, ///< every array and object expanded, two spaces per level, ": " after keys
  /// The top level and the depth-1 containers that hold containers are expanded, two spaces
  /// per level; everything deeper is on one line with ", " and ": " (orbits-info --format json).
  Shallow,
};

/// Writes `doc` (ending with a newline). Strings are escaped by nlohmann-json; bytes that are not
/// valid UTF-8 are written as U+FFFD. Floating-point numbers not made by jsonFixed() are written
/// in nlohmann's shortest round-trip form.
std::string dumpJson(const Json& doc, JsonLayout layout);

/// The 1-based line of every value of a parsed document, keyed by its JSON Pointer (RFC 6901,
/// "" for the root, "/features/0/geometry" for a member of an element).
using JsonLines = std::map<std::string, std::uint64_t>;

/// Deepest nesting of arrays and objects parseJson() accepts.
inline constexpr int kMaxJsonDepth = 512;

/// Parses a JSON document (RFC 8259). Throws InputError naming `sourceName`, the line, the column
/// and what was expected; nesting deeper than kMaxJsonDepth arrays/objects is refused. With
/// `lines`, also records the line of every value (for errors about the content).
Json parseJson(std::string_view text, const std::string& sourceName, JsonLines* lines = nullptr);

} // namespace gnssray
