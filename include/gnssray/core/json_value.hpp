#pragma once
// A small JSON reader (RFC 8259) for the inputs gnssray takes as JSON: GeoJSON plans today,
// CityJSON building models next. Numbers are parsed locale-independently.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace gnssray {

class JsonValue {
public:
  using Array = std::vector<JsonValue>;
  using Object = std::vector<std::pair<std::string, JsonValue>>; // keeps the document's order

  JsonValue() = default;
  explicit JsonValue(std::nullptr_t) {}
  explicit JsonValue(bool b) : m_v(b) {}
  explicit JsonValue(double d) : m_v(d) {}
  explicit JsonValue(std::string s) : m_v(std::move(s)) {}
  explicit JsonValue(Array a) : m_v(std::move(a)) {}
  explicit JsonValue(Object o) : m_v(std::move(o)) {}

  bool isNull() const { return std::holds_alternative<std::monostate>(m_v); }
  bool isBool() const { return std::holds_alternative<bool>(m_v); }
  bool isNumber() const { return std::holds_alternative<double>(m_v); }
  bool isString() const { return std::holds_alternative<std::string>(m_v); }
  bool isArray() const { return std::holds_alternative<Array>(m_v); }
  bool isObject() const { return std::holds_alternative<Object>(m_v); }

  bool asBool() const { return std::get<bool>(m_v); }
  double asNumber() const { return std::get<double>(m_v); }
  const std::string& asString() const { return std::get<std::string>(m_v); }
  const Array& asArray() const { return std::get<Array>(m_v); }
  const Object& asObject() const { return std::get<Object>(m_v); }

  /// Member of an object, or nullptr when absent or when this is not an object.
  const JsonValue* find(std::string_view key) const;

private:
  std::variant<std::monostate, bool, double, std::string, Array, Object> m_v;
};

/// Parses a JSON document. Throws InputError naming `sourceName`, the line and what was
/// expected. Nesting deeper than 512 levels is refused (no stack exhaustion on hostile input).
JsonValue parseJson(std::string_view text, const std::string& sourceName);

} // namespace gnssray
