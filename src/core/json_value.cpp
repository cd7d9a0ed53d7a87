#include "gnssray/core/json_value.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <cctype>

namespace gnssray {

const JsonValue* JsonValue::find(std::string_view key) const {
  if (!isObject()) {
    return nullptr;
  }
  for (const auto& [k, v] : asObject()) {
    if (k == key) {
      return &v;
    }
  }
  return nullptr;
}

namespace {

class Parser {
public:
  Parser(std::string_view text, const std::string& name) : m_s(text), m_name(name) {}

  JsonValue document() {
    skipSpace();
    JsonValue v = value(0);
    skipSpace();
    if (m_pos != m_s.size()) {
      fail("unexpected text after the JSON document");
    }
    return v;
  }

private:
  [[noreturn]] void fail(const std::string& what) const {
    std::uint64_t line = 1;
    for (std::size_t i = 0; i < m_pos && i < m_s.size(); ++i) {
      line += m_s[i] == '\n' ? 1 : 0;
    }
    throw InputError(m_name, line, "invalid JSON: " + what);
  }

  void skipSpace() {
    while (m_pos < m_s.size() &&
           (m_s[m_pos] == ' ' || m_s[m_pos] == '\t' || m_s[m_pos] == '\n' || m_s[m_pos] == '\r')) {
      ++m_pos;
    }
  }

  bool consume(std::string_view word) {
    if (m_s.substr(m_pos, word.size()) == word) {
      m_pos += word.size();
      return true;
    }
    return false;
  }

  JsonValue value(int depth) {
    if (depth > 512) {
      fail("nesting deeper than 512 levels");
    }
    if (m_pos >= m_s.size()) {
      fail("unexpected end of input, expected a value");
    }
    const char c = m_s[m_pos];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') return JsonValue(string());
    if (consume("true")) return JsonValue(true);
    if (consume("false")) return JsonValue(false);
    if (consume("null")) return JsonValue(nullptr);
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) return JsonValue(number());
    fail(std::string("unexpected character '") + c + "', expected a value");
  }

  JsonValue object(int depth) {
    ++m_pos;
    JsonValue::Object members;
    skipSpace();
    if (m_pos < m_s.size() && m_s[m_pos] == '}') {
      ++m_pos;
      return JsonValue(std::move(members));
    }
    while (true) {
      skipSpace();
      if (m_pos >= m_s.size() || m_s[m_pos] != '"') {
        fail("expected a member name in quotes");
      }
      std::string k = string();
      skipSpace();
      if (m_pos >= m_s.size() || m_s[m_pos] != ':') {
        fail("expected ':' after member name \"" + k + "\"");
      }
      ++m_pos;
      skipSpace();
      members.emplace_back(std::move(k), value(depth + 1));
      skipSpace();
      if (m_pos < m_s.size() && m_s[m_pos] == ',') {
        ++m_pos;
        continue;
      }
      if (m_pos < m_s.size() && m_s[m_pos] == '}') {
        ++m_pos;
        return JsonValue(std::move(members));
      }
      fail("expected ',' or '}' in object");
    }
  }

  JsonValue array(int depth) {
    ++m_pos;
    JsonValue::Array items;
    skipSpace();
    if (m_pos < m_s.size() && m_s[m_pos] == ']') {
      ++m_pos;
      return JsonValue(std::move(items));
    }
    while (true) {
      skipSpace();
      items.push_back(value(depth + 1));
      skipSpace();
      if (m_pos < m_s.size() && m_s[m_pos] == ',') {
        ++m_pos;
        continue;
      }
      if (m_pos < m_s.size() && m_s[m_pos] == ']') {
        ++m_pos;
        return JsonValue(std::move(items));
      }
      fail("expected ',' or ']' in array");
    }
  }

  static void appendUtf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  unsigned hex4() {
    if (m_pos + 4 > m_s.size()) {
      fail("truncated \\u escape");
    }
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = m_s[m_pos++];
      v <<= 4;
      if (h >= '0' && h <= '9')
        v |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        v |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        v |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("bad hex digit in \\u escape");
    }
    return v;
  }

  std::string string() {
    ++m_pos; // opening quote
    std::string out;
    while (true) {
      if (m_pos >= m_s.size()) {
        fail("unterminated string");
      }
      const char c = m_s[m_pos++];
      if (c == '"') {
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) {
        fail("control character inside a string");
      }
      if (c != '\\') {
        out += c;
        continue;
      }
      if (m_pos >= m_s.size()) {
        fail("unterminated escape");
      }
      const char e = m_s[m_pos++];
      switch (e) {
      case '"': out += '"'; break;
      case '\\': out += '\\'; break;
      case '/': out += '/'; break;
      case 'b': out += '\b'; break;
      case 'f': out += '\f'; break;
      case 'n': out += '\n'; break;
      case 'r': out += '\r'; break;
      case 't': out += '\t'; break;
      case 'u': {
        unsigned cp = hex4();
        if (cp >= 0xD800 && cp < 0xDC00 && consume("\\u")) {
          const unsigned lo = hex4();
          cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        }
        appendUtf8(out, cp);
        break;
      }
      default: fail(std::string("unknown escape \\") + e);
      }
    }
  }

  double number() {
    const std::size_t start = m_pos;
    while (m_pos < m_s.size() && (std::isdigit(static_cast<unsigned char>(m_s[m_pos])) || m_s[m_pos] == '-' ||
                                  m_s[m_pos] == '+' || m_s[m_pos] == '.' || m_s[m_pos] == 'e' || m_s[m_pos] == 'E')) {
      ++m_pos;
    }
    const auto v = parseDouble(m_s.substr(start, m_pos - start));
    if (!v) {
      fail("malformed number '" + std::string(m_s.substr(start, m_pos - start)) + "'");
    }
    return *v;
  }

  std::string_view m_s;
  const std::string& m_name;
  std::size_t m_pos = 0;
};

} // namespace

JsonValue parseJson(std::string_view text, const std::string& sourceName) {
  return Parser(text, sourceName).document();
}

} // namespace gnssray
