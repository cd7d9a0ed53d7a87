#pragma once
// A minimal streaming JSON writer: correct escaping, locale-independent numbers, NaN and
// infinities written as null (JSON has no NaN).

#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

class JsonWriter {
public:
  /// @param indent  spaces per level; 0 writes everything on one line
  explicit JsonWriter(int indent = 2) : m_indent(indent) {}

  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  /// The key of the next member (inside an object).
  JsonWriter& key(std::string_view k);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }
  /// A number with up to `decimals` digits after the point (trailing zeros kept); NaN -> null.
  JsonWriter& value(double v, int decimals);
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(unsigned long long v);
  JsonWriter& value(unsigned long v) { return value(static_cast<unsigned long long>(v)); }
  JsonWriter& value(bool b);
  JsonWriter& null();

  /// The document; ends with a newline.
  std::string str() const { return m_out + "\n"; }

  static std::string escape(std::string_view s);

private:
  void beforeValue();
  JsonWriter& close(char bracket);
  void newline();
  std::string m_out;
  std::vector<bool> m_first; // per open container: no member written yet
  bool m_afterKey = false;
  int m_indent;
};

} // namespace gnssray
