#include "gnssray/core/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

namespace gnssray {

std::string_view trim(std::string_view s) {
  const auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && isSpace(s.front())) {
    s.remove_prefix(1);
  }
  while (!s.empty() && isSpace(s.back())) {
    s.remove_suffix(1);
  }
  return s;
}

std::optional<double> parseDouble(std::string_view s) {
  s = trim(s);
  if (s.empty()) {
    return std::nullopt;
  }
  std::string buf;
  if (s.find_first_of("dD") != std::string_view::npos) {
    buf.assign(s);
    for (char& c : buf) {
      if (c == 'd' || c == 'D') {
        c = 'e';
      }
    }
    s = buf;
  }
  if (s.front() == '+') {
    s.remove_prefix(1);
    if (s.empty() || s.front() == '-' || s.front() == '+') {
      return std::nullopt;
    }
  }
  double v = 0.0;
  const auto* first = s.data();
  const auto* last = s.data() + s.size();
  const auto res = std::from_chars(first, last, v, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr != last) {
    return std::nullopt;
  }
  return v;
}

std::optional<long long> parseInt(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
  }
  if (s.empty()) {
    return std::nullopt;
  }
  long long v = 0;
  const auto* last = s.data() + s.size();
  const auto res = std::from_chars(s.data(), last, v);
  if (res.ec != std::errc() || res.ptr != last) {
    return std::nullopt;
  }
  return v;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto pos = s.find(sep, start);
    if (pos == std::string_view::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, pos - start));
    start = pos + 1;
  }
}

std::string formatFixed(double value, int decimals) {
  if (std::isnan(value)) {
    return "nan";
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::fixed, decimals);
  if (res.ec != std::errc()) {
    return "nan";
  }
  std::string out(buf, res.ptr);
  if (out == "-0" || (out.rfind("-0.", 0) == 0 && out.find_first_not_of("-0.") == std::string::npos)) {
    out.erase(0, 1); // never print a negative zero
  }
  return out;
}

std::string toLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  return out;
}

namespace {

constexpr char kHex[] = "0123456789abcdef";

void appendEscaped(std::string& out, unsigned char u) {
  out += "\\x";
  out += kHex[u >> 4];
  out += kHex[u & 0xf];
}

// Length of the well-formed UTF-8 sequence at the start of `s` whose code point is printable
// (U+00A0 and above: no C1 control, no surrogate, no overlong form); 0 when there is none.
std::size_t printableUtf8(std::string_view s) {
  const auto b0 = static_cast<unsigned char>(s[0]);
  std::size_t len = 0;
  char32_t cp = 0;
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    len = 2;
    cp = b0 & 0x1fu;
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    len = 3;
    cp = b0 & 0x0fu;
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    len = 4;
    cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (s.size() < len) {
    return 0;
  }
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[k]);
    if ((b & 0xc0u) != 0x80u) {
      return 0;
    }
    cp = (cp << 6) | (b & 0x3fu);
  }
  const char32_t minimum = len == 2 ? 0xa0 : len == 3 ? 0x800 : 0x10000;
  if (cp < minimum || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) {
    return 0;
  }
  return len;
}

// Appends `s` with printable ASCII and printable UTF-8 kept, every other byte as \xhh; bytes in
// `keep` (e.g. "\n") are kept as they are. Stops before input byte `maxChars` (never inside a
// UTF-8 sequence) and returns whether it stopped early.
bool appendPrintable(std::string& out, std::string_view s, std::size_t maxChars, std::string_view keep) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto u = static_cast<unsigned char>(s[i]);
    std::size_t len = 1;
    if (u >= 0x80) {
      len = std::max<std::size_t>(1, printableUtf8(s.substr(i)));
    }
    if (i + len > maxChars) {
      return true;
    }
    if ((u >= 0x20 && u < 0x7f) || len > 1 || keep.find(static_cast<char>(u)) != std::string_view::npos) {
      out.append(s.substr(i, len));
    } else {
      appendEscaped(out, u);
    }
    i += len;
  }
  return false;
}

} // namespace

std::string printable(std::string_view s, std::size_t maxChars) {
  std::string out;
  if (appendPrintable(out, s, maxChars, {})) {
    out += "...";
  }
  return out;
}

std::string printableMessage(std::string_view message) {
  std::string out;
  if (appendPrintable(out, message, kMaxMessageBytes, "\n")) {
    out += "... (message cut at " + std::to_string(kMaxMessageBytes) + " bytes)";
  }
  return out;
}

std::string escapeBytes(std::string_view bytes) {
  std::string out;
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      appendEscaped(out, u);
    }
  }
  return out;
}

std::string xmlEscape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16) |
                            (std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8) |
                            static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) {
      out += kDigits[(v >> s) & 63];
    }
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const std::uint32_t v = (std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16) |
                            (two ? std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8 : 0u);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += two ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

} // namespace gnssray
