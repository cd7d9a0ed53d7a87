#pragma once
// One line naming the files of an orbit store, for Ephemeris::description():
// "RINEX navigation file brdc1820.10n", "3 YUMA almanacs, a.alm, b.alm, c.alm",
// "5 TLE files, a.tle, b.tle, c.tle (+2 more)".

#include "gnssray/core/text.hpp"

#include <algorithm>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

inline std::string describeSources(const std::vector<std::string>& paths, const std::string& singular,
                                   const std::string& plural) {
  const auto name = [](const std::string& p) { return std::filesystem::path(p).filename().string(); };
  if (paths.size() == 1) {
    return singular + " " + name(paths.front());
  }
  const auto shown = std::span(paths).first(std::min<std::size_t>(paths.size(), 3));
  std::string out = std::to_string(paths.size()) + " " + plural + ", " + join(shown, ", ", name);
  if (paths.size() > 3) {
    out += " (+" + std::to_string(paths.size() - 3) + " more)";
  }
  return out;
}

} // namespace gnssray
