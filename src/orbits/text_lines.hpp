#pragma once
// The lines of a text file with their 1-based numbers, for the line-oriented orbit readers
// (RINEX navigation, almanacs, two-line elements): a trailing carriage return is dropped, so
// files written on Windows read the same.

#include <cstdint>
#include <string_view>
#include <vector>

namespace gnssray {

struct TextLine {
  std::string_view text;
  std::uint64_t number = 0;
};

/// Every line of `text` (a final line without a newline included); empty when the text is
/// blank throughout. The views point into `text`.
inline std::vector<TextLine> splitTextLines(std::string_view text) {
  std::vector<TextLine> out;
  std::uint64_t number = 0;
  std::size_t pos = 0;
  bool nonBlank = false;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    out.push_back({line, ++number});
    for (char c : line) {
      nonBlank = nonBlank || (c != ' ' && c != '\t');
    }
    if (nl == std::string_view::npos) {
      break;
    }
    pos = nl + 1;
  }
  if (!nonBlank) {
    out.clear();
  }
  return out;
}

} // namespace gnssray
