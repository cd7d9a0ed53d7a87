// KML footprints: a small XML tokenizer (elements, attributes, text, CDATA, comments,
// processing instructions, the five named entities and character references; namespace
// prefixes dropped) and the walk over Placemarks that collects their polygons.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include "mesh/footprint_source.hpp"

#include <cctype>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

namespace {

/// Pulls XML tokens from a text. Start tags give their local name and attributes; an empty
/// element (<a/>) gives a Start then an End.
class XmlTokens {
public:
  enum class Kind { Start, End, Text, Eof };

  XmlTokens(std::string_view text, std::string file) : m_s(text), m_file(std::move(file)) {}

  Kind next() {
    if (m_pendingEnd) {
      m_pendingEnd = false;
      return Kind::End;
    }
    m_text.clear();
    m_attributes.clear();
    while (m_pos < m_s.size()) {
      if (m_s[m_pos] != '<') return readText();
      if (startsWith("<!--")) {
        skipPast("-->", "comment");
      } else if (startsWith("<![CDATA[")) {
        m_tokenLine = m_line;
        const std::size_t begin = m_pos + 9;
        skipPast("]]>", "CDATA section");
        m_text.assign(m_s.substr(begin, m_pos - 3 - begin));
        return Kind::Text;
      } else if (startsWith("<?")) {
        skipPast("?>", "processing instruction");
      } else if (startsWith("<!")) {
        skipDeclaration();
      } else {
        return readTag();
      }
    }
    return Kind::Eof;
  }

  const std::string& name() const { return m_name; }
  const std::string& text() const { return m_text; }
  /// The line where the current token started (1-based).
  std::uint64_t line() const { return m_tokenLine; }
  std::string attribute(std::string_view key) const {
    for (const auto& [k, v] : m_attributes) {
      if (k == key) return v;
    }
    return "";
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(m_file, m_tokenLine, what); }

private:
  bool startsWith(std::string_view p) const { return m_s.substr(m_pos, p.size()) == p; }

  void advance(std::size_t to) {
    for (; m_pos < to && m_pos < m_s.size(); ++m_pos) {
      if (m_s[m_pos] == '\n') ++m_line;
    }
  }

  void skipPast(std::string_view end, const char* what) {
    m_tokenLine = m_line;
    const std::size_t at = m_s.find(end, m_pos + 2);
    if (at == std::string_view::npos)
      fail(std::string("unterminated ") + what + " (expected " + std::string(end) + ")");
    advance(at + end.size());
  }

  void skipDeclaration() { // <!DOCTYPE ...> with an optional [internal subset]
    m_tokenLine = m_line;
    int brackets = 0;
    for (std::size_t i = m_pos + 2; i < m_s.size(); ++i) {
      if (m_s[i] == '[') ++brackets;
      if (m_s[i] == ']') --brackets;
      if (m_s[i] == '>' && brackets <= 0) {
        advance(i + 1);
        return;
      }
    }
    fail("unterminated declaration (expected >)");
  }

  /// Decodes entities of [begin, end) into out.
  void decode(std::size_t begin, std::size_t end, std::string& out) const {
    for (std::size_t i = begin; i < end; ++i) {
      if (m_s[i] != '&') {
        out += m_s[i];
        continue;
      }
      const std::size_t semi = m_s.find(';', i);
      if (semi == std::string_view::npos || semi >= end || semi - i > 12) fail("'&' without a closing ';'");
      const std::string_view ref = m_s.substr(i + 1, semi - i - 1);
      if (ref == "lt")
        out += '<';
      else if (ref == "gt")
        out += '>';
      else if (ref == "amp")
        out += '&';
      else if (ref == "quot")
        out += '"';
      else if (ref == "apos")
        out += '\'';
      else if (!ref.empty() && ref[0] == '#')
        appendCodePoint(ref, out);
      else
        fail("unknown entity &" + printable(ref) + "; (expected &lt; &gt; &amp; &quot; &apos; or &#N;)");
      i = semi;
    }
  }

  void appendCodePoint(std::string_view ref, std::string& out) const {
    const bool hex = ref.size() > 1 && (ref[1] == 'x' || ref[1] == 'X');
    unsigned long cp = 0;
    const std::string_view digits = ref.substr(hex ? 2 : 1);
    if (digits.empty()) fail("empty character reference &" + printable(ref) + ";");
    for (char c : digits) {
      const int d = std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                    : hex && std::isxdigit(static_cast<unsigned char>(c))
                        ? std::tolower(static_cast<unsigned char>(c)) - 'a' + 10
                        : -1;
      if (d < 0 || cp > 0x10FFFF) fail("bad character reference &" + printable(ref) + ";");
      cp = cp * (hex ? 16 : 10) + static_cast<unsigned long>(d);
    }
    if (cp == 0 || cp > 0x10FFFF) fail("bad character reference &" + printable(ref) + ";");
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

  Kind readText() {
    m_tokenLine = m_line;
    std::size_t end = m_s.find('<', m_pos);
    if (end == std::string_view::npos) end = m_s.size();
    decode(m_pos, end, m_text);
    advance(end);
    return Kind::Text;
  }

  static bool nameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == ':' ||
           static_cast<unsigned char>(c) >= 0x80;
  }

  /// A name at m_pos, its namespace prefix dropped.
  std::string readName() {
    const std::size_t begin = m_pos;
    while (m_pos < m_s.size() && nameChar(m_s[m_pos]))
      ++m_pos;
    if (m_pos == begin) fail("expected an element or attribute name after '<'");
    std::string_view n = m_s.substr(begin, m_pos - begin);
    if (const auto colon = n.rfind(':'); colon != std::string_view::npos) n = n.substr(colon + 1);
    return std::string(n);
  }

  void skipSpace() {
    while (m_pos < m_s.size() && std::isspace(static_cast<unsigned char>(m_s[m_pos])))
      advance(m_pos + 1);
  }

  Kind readTag() {
    m_tokenLine = m_line;
    ++m_pos; // '<'
    const bool closing = m_pos < m_s.size() && m_s[m_pos] == '/';
    if (closing) ++m_pos;
    m_name = readName();
    while (true) {
      skipSpace();
      if (m_pos >= m_s.size()) fail("unterminated tag <" + printable(m_name) + "> (expected >)");
      const char c = m_s[m_pos];
      if (c == '>') {
        ++m_pos;
        return closing ? Kind::End : Kind::Start;
      }
      if (c == '/' && !closing && m_pos + 1 < m_s.size() && m_s[m_pos + 1] == '>') {
        m_pos += 2;
        m_pendingEnd = true;
        return Kind::Start;
      }
      if (closing) fail("unexpected '" + printable(std::string_view(&m_s[m_pos], 1)) + "' in </" + m_name + ">");
      readAttribute();
    }
  }

  void readAttribute() {
    std::string key = readName();
    skipSpace();
    if (m_pos >= m_s.size() || m_s[m_pos] != '=') fail("attribute " + printable(key) + " without '=\"value\"'");
    ++m_pos;
    skipSpace();
    if (m_pos >= m_s.size() || (m_s[m_pos] != '"' && m_s[m_pos] != '\'')) {
      fail("attribute " + printable(key) + ": expected a quoted value");
    }
    const char quote = m_s[m_pos];
    const std::size_t end = m_s.find(quote, m_pos + 1);
    if (end == std::string_view::npos) fail("attribute " + printable(key) + ": unterminated value");
    std::string value;
    decode(m_pos + 1, end, value);
    advance(end + 1);
    m_attributes.emplace_back(std::move(key), std::move(value));
  }

  std::string_view m_s;
  std::string m_file;
  std::size_t m_pos = 0;
  std::uint64_t m_line = 1;
  std::uint64_t m_tokenLine = 1;
  bool m_pendingEnd = false;
  std::string m_name;
  std::string m_text;
  std::vector<std::pair<std::string, std::string>> m_attributes;
};

/// "lon,lat[,alt] lon,lat[,alt] ..." into a ring (the closing repeat of the first vertex dropped).
std::vector<Eigen::Vector3d> parseCoordinates(const XmlTokens& xml, std::string_view text) {
  std::vector<Eigen::Vector3d> ring;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
      ++i;
    const std::size_t begin = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])))
      ++i;
    if (i == begin) break;
    const std::string_view tuple = text.substr(begin, i - begin);
    const auto parts = split(tuple, ',');
    std::optional<double> v[3];
    for (std::size_t k = 0; k < parts.size() && k < 3; ++k)
      v[k] = parseDouble(parts[k]);
    const bool ok = (parts.size() == 2 || parts.size() == 3) && v[0] && v[1] && (parts.size() == 2 || v[2]) &&
                    std::isfinite(*v[0]) && std::isfinite(*v[1]) && (parts.size() == 2 || std::isfinite(*v[2]));
    if (!ok) xml.fail("coordinates tuple '" + printable(tuple) + "': expected lon,lat[,alt] (degrees, metres)");
    if (std::abs(*v[1]) > 90.0 || std::abs(*v[0]) > 180.0) {
      xml.fail("coordinates tuple '" + printable(tuple) + "': longitude must lie in -180..180 and latitude in -90..90");
    }
    ring.emplace_back(*v[0], *v[1], parts.size() == 3 ? *v[2] : std::nan(""));
  }
  if (ring.size() > 1 && ring.front().head<2>() == ring.back().head<2>()) ring.pop_back();
  return ring;
}

/// The walk over the document: the element stack and the Placemark being read.
struct KmlWalk {
  KmlWalk(XmlTokens& tokens, FootprintFile& file) : xml(tokens), out(file) {}
  XmlTokens& xml;
  FootprintFile& out;
  std::vector<std::string> stack;
  bool inPlacemark = false;
  std::size_t placemarks = 0;
  Footprint current;
  std::string groupMode; ///< altitudeMode given on the MultiGeometry
  std::string ringMode;  ///< altitudeMode given on a LinearRing of the current polygon
  bool inPolygon = false;
  std::string dataName; ///< the name of the Data or SimpleData being read

  const std::string& parent(std::size_t up = 1) const {
    static const std::string none;
    return stack.size() > up ? stack[stack.size() - 1 - up] : none;
  }

  void start() {
    const std::string& n = xml.name();
    if (n == "Placemark") {
      if (inPlacemark) xml.fail("a <Placemark> inside a <Placemark>");
      inPlacemark = true;
      ++placemarks;
      current = Footprint{};
      current.id = xml.attribute("id");
      if (current.id.empty()) current.id = out.path.stem().string() + "." + std::to_string(placemarks);
      current.where =
          out.path.string() + ":" + std::to_string(xml.line()) + " (Placemark " + std::to_string(placemarks) + ")";
      groupMode.clear();
    } else if (!inPlacemark) {
      return;
    } else if (n == "Polygon") {
      if (inPolygon) xml.fail("a <Polygon> inside a <Polygon>");
      inPolygon = true;
      ringMode.clear();
      current.polygons.emplace_back();
    } else if ((n == "Point" || n == "LineString" || n == "Model" || n == "Track" || n == "MultiTrack") && !inPolygon) {
      current.otherGeometries.push_back(n);
    } else if (n == "Data" || n == "SimpleData") {
      dataName = xml.attribute("name");
    }
  }

  void text() {
    if (!inPlacemark || stack.empty()) return;
    const std::string& n = stack.back();
    const std::string_view value = trim(xml.text());
    if (n == "coordinates" && inPolygon && (parent() == "LinearRing")) {
      const std::string& boundary = parent(2);
      auto& rings = current.polygons.back().rings;
      if (boundary == "outerBoundaryIs") {
        if (!rings.empty() && !rings.front().empty()) xml.fail("a <Polygon> with two outer boundaries");
        if (rings.empty()) rings.emplace_back();
        rings.front() = parseCoordinates(xml, value);
      } else if (boundary == "innerBoundaryIs") {
        if (rings.empty()) rings.emplace_back(); // the outer ring may follow its holes
        rings.push_back(parseCoordinates(xml, value));
      }
    } else if (n == "altitudeMode") {
      const std::string& p = parent();
      if (p == "Polygon")
        current.polygons.back().altitudeMode = std::string(value);
      else if (p == "LinearRing" && inPolygon)
        ringMode = std::string(value);
      else if (p == "MultiGeometry")
        groupMode = std::string(value);
    } else if (n == "name" && parent() == "Placemark") {
      current.attributes.push_back({"name", std::string(value), std::nullopt});
    } else if ((n == "value" && parent() == "Data") || n == "SimpleData") {
      VectorField f{dataName, std::string(value), std::nullopt};
      if (const auto number = parseDouble(value); number && std::isfinite(*number)) f.number = number;
      current.attributes.push_back(std::move(f));
    }
  }

  void end() {
    const std::string& n = xml.name();
    if (stack.empty() || stack.back() != n) {
      xml.fail("</" + printable(n) + "> closes " + (stack.empty() ? std::string("nothing") : "<" + stack.back() + ">"));
    }
    if (n == "Polygon" && inPolygon) {
      inPolygon = false;
      auto& poly = current.polygons.back();
      if (poly.altitudeMode.empty()) poly.altitudeMode = !ringMode.empty() ? ringMode : groupMode;
      if (poly.altitudeMode.empty()) poly.altitudeMode = "clampToGround"; // KML's default
    } else if (n == "Placemark" && inPlacemark) {
      inPlacemark = false;
      out.footprints.push_back(std::move(current));
    }
  }
};

} // namespace

FootprintFile parseKmlFootprints(std::string_view text, const std::string& file) {
  FootprintFile out;
  out.path = file;
  out.format = "KML";
  out.crs = "EPSG:9707"; // WGS 84 + EGM96 height: KML altitudes are above sea level (the EGM96 geoid)
  out.crsSource = "KML (WGS 84, altitudes above EGM96)";
  out.altitudeModes = true;
  XmlTokens xml(text, file);
  KmlWalk walk(xml, out);
  bool sawKml = false;
  constexpr std::size_t kMaxDepth = 256; // deeper nesting than any KML: a hostile file
  for (auto kind = xml.next(); kind != XmlTokens::Kind::Eof; kind = xml.next()) {
    switch (kind) {
    case XmlTokens::Kind::Start:
      if (walk.stack.empty() && xml.name() == "kml") sawKml = true;
      walk.stack.push_back(xml.name());
      if (walk.stack.size() > kMaxDepth) xml.fail("elements nested more than 256 deep");
      walk.start();
      break;
    case XmlTokens::Kind::End:
      walk.end();
      walk.stack.pop_back();
      break;
    case XmlTokens::Kind::Text: walk.text(); break;
    case XmlTokens::Kind::Eof: break;
    }
  }
  if (!walk.stack.empty()) xml.fail("the document ends inside <" + walk.stack.back() + ">");
  if (!sawKml) throw InputError(file, 0, "is not KML (expected a <kml> root element)");
  return out;
}

FootprintFile readKmlFootprints(const std::filesystem::path& path) {
  return parseKmlFootprints(readTextFile(path), path.string());
}

} // namespace gnssray
