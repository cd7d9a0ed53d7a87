#pragma once
// Locale-independent number parsing for every text format gnssray reads (SP3, CSV, NMEA,
// command-line values). Uses std::from_chars, so a decimal-comma locale changes nothing. Also the
// small text helpers every module shares: ASCII case folding, text fit for an error message, XML
// escaping and joining names into a list.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// Strips leading and trailing ASCII whitespace.
std::string_view trim(std::string_view s);

/// Parses the whole of `s` (after trimming) as a decimal or exponent number; nullopt when any
/// character is left over or the text is empty. Accepts a Fortran 'D' exponent.
std::optional<double> parseDouble(std::string_view s);

/// Parses the whole of `s` (after trimming) as a base-10 integer; nullopt otherwise.
std::optional<long long> parseInt(std::string_view s);

/// Splits on a single separator character, keeping empty fields.
std::vector<std::string_view> split(std::string_view s, char sep);

/// Formats a double with `decimals` digits after the point, independent of the locale.
std::string formatFixed(double value, int decimals);

/// `s` with ASCII 'A'-'Z' lowered; every other byte (UTF-8 included) unchanged, whatever the locale.
std::string toLower(std::string_view s);

/// Text from a file quoted in a message: printable ASCII (0x20-0x7e) and well-formed UTF-8 of
/// printable characters (U+00A0 and above) kept; every other byte (control bytes, DEL, C1
/// controls, stray or malformed UTF-8) as \xhh. Text longer than `maxChars` input bytes is cut
/// there (never inside a UTF-8 character) with "..." appended.
std::string printable(std::string_view s, std::size_t maxChars = 80);

/// Longest message printableMessage() keeps, in bytes of the original message.
inline constexpr std::size_t kMaxMessageBytes = 2000;

/// A whole error message made safe to print: as printable(), but line feeds kept (messages may
/// have several lines) and the cut at kMaxMessageBytes says so. Every gnssray::Error applies it
/// to its message, so no reader can echo raw bytes from a file to a terminal.
std::string printableMessage(std::string_view message);

/// Raw bytes quoted in a message: printable ASCII (0x20-0x7e) kept, every other byte as \xhh.
std::string escapeBytes(std::string_view bytes);

/// `s` for XML text or a double-quoted attribute value: & < > " as entities.
std::string xmlEscape(std::string_view s);

/// Standard base64 (RFC 4648, with padding) of bytes, for data: URLs in pages.
std::string base64(const std::string& bytes);

/// The items' texts with `separator` between them ("a, b, c"); `text` maps an item to its text
/// (default: the item itself). An empty range gives "".
template <typename Range, typename Text = std::identity>
std::string join(const Range& items, std::string_view separator = ", ", Text text = {}) {
  std::string out;
  bool first = true;
  for (const auto& item : items) {
    if (!first) {
      out += separator;
    }
    first = false;
    out += std::invoke(text, item);
  }
  return out;
}

} // namespace gnssray
