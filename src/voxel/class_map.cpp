#include "gnssray/voxel/class_map.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"

#include <vector>

namespace gnssray {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

std::uint8_t parseClass(std::string_view text, std::string_view group) {
  const auto v = parseInt(text);
  if (!v || *v < 0 || *v > 255) {
    throw ConfigurationError("class map: '" + std::string(group) + "': expected a class number 0-255, got '" +
                             std::string(text) + "'");
  }
  return static_cast<std::uint8_t>(*v);
}

} // namespace

std::string_view classTargetName(ClassTarget target) {
  switch (target) {
  case ClassTarget::Building: return "building";
  case ClassTarget::Foliage: return "foliage";
  case ClassTarget::Ground: return "ground";
  case ClassTarget::Ignore: break;
  }
  return "ignore";
}

Layer layerOfTarget(ClassTarget target) {
  switch (target) {
  case ClassTarget::Building: return Layer::Building;
  case ClassTarget::Foliage: return Layer::Foliage;
  case ClassTarget::Ground:
  case ClassTarget::Ignore: break;
  }
  throw ProcessingError("class target '" + std::string(classTargetName(target)) + "' has no voxel layer");
}

ClassMap ClassMap::asprsDefault() {
  ClassMap m;
  m.set(6, ClassTarget::Building);
  m.set(3, ClassTarget::Foliage);
  m.set(4, ClassTarget::Foliage);
  m.set(5, ClassTarget::Foliage);
  m.set(2, ClassTarget::Ground);
  return m;
}

ClassMap ClassMap::parse(std::string_view text) {
  ClassMap m;
  std::array<bool, 256> assigned{};
  bool anyGroup = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && isSpace(text[pos])) {
      ++pos;
    }
    if (pos >= text.size()) {
      break;
    }
    std::size_t end = pos;
    while (end < text.size() && !isSpace(text[end])) {
      ++end;
    }
    const std::string_view group = text.substr(pos, end - pos);
    pos = end;
    anyGroup = true;
    const auto eq = group.find('=');
    if (eq == std::string_view::npos) {
      throw ConfigurationError(
          "class map: '" + std::string(group) +
          "': expected NAME=CLASSES with NAME building, foliage, ground or ignore (e.g. foliage=3-5)");
    }
    const std::string_view name = group.substr(0, eq);
    ClassTarget target = ClassTarget::Ignore;
    if (name == "building") {
      target = ClassTarget::Building;
    } else if (name == "foliage") {
      target = ClassTarget::Foliage;
    } else if (name == "ground") {
      target = ClassTarget::Ground;
    } else if (name != "ignore") {
      throw ConfigurationError("class map: unknown target '" + std::string(name) +
                               "', expected building, foliage, ground or ignore");
    }
    const std::string_view list = group.substr(eq + 1);
    if (list.empty()) {
      continue;
    }
    for (const auto item : split(list, ',')) {
      std::uint8_t lo = 0;
      std::uint8_t hi = 0;
      const auto dash = item.find('-');
      if (dash == std::string_view::npos) {
        lo = hi = parseClass(item, group);
      } else {
        lo = parseClass(item.substr(0, dash), group);
        hi = parseClass(item.substr(dash + 1), group);
        if (hi < lo) {
          throw ConfigurationError("class map: '" + std::string(group) + "': range " + std::string(item) +
                                   " is reversed");
        }
      }
      for (unsigned c = lo; c <= hi; ++c) {
        if (assigned[c] && m.m_target[c] != target) {
          throw ConfigurationError("class map: class " + std::to_string(c) + " is given to both " +
                                   std::string(classTargetName(m.m_target[c])) + " and " +
                                   std::string(classTargetName(target)));
        }
        assigned[c] = true;
        m.m_target[c] = target;
      }
    }
  }
  if (!anyGroup) {
    throw ConfigurationError("class map: empty text, expected e.g. \"building=6 foliage=3-5 ground=2\"");
  }
  return m;
}

std::string ClassMap::toString() const {
  std::string out;
  for (const auto target : {ClassTarget::Building, ClassTarget::Foliage, ClassTarget::Ground}) {
    if (!out.empty()) {
      out += ' ';
    }
    out += classTargetName(target);
    out += '=';
    bool first = true;
    unsigned c = 0;
    while (c < 256) {
      if (m_target[c] != target) {
        ++c;
        continue;
      }
      unsigned e = c;
      while (e + 1 < 256 && m_target[e + 1] == target) {
        ++e;
      }
      if (!first) {
        out += ',';
      }
      first = false;
      out += std::to_string(c);
      if (e > c) {
        out += (e == c + 1 ? "," : "-") + std::to_string(e);
      }
      c = e + 1;
    }
  }
  return out;
}

} // namespace gnssray
