#pragma once
// Helpers shared by the orbit tests: scratch files and SP3 text built by hand.
#include "gnssray/core/error.hpp"
#include "gnssray/orbits/sp3.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace gnssray::test {

/// The message of the InputError `f` throws, or "no error".
inline std::string inputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// The raw bytes of a file.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Lines of a text (without the newlines).
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) {
    out.push_back(l);
  }
  return out;
}

inline std::string joinLines(const std::vector<std::string>& ls) {
  std::string out;
  for (const auto& l : ls) {
    out += l + "\n";
  }
  return out;
}

/// A copy of `f` keeping one epoch in `step`, starting with epoch `phase`.
inline Sp3File subsample(const Sp3File& f, std::size_t step, std::size_t phase = 0) {
  Sp3File out = f;
  out.epochs.clear();
  for (std::size_t i = phase; i < f.epochs.size(); i += step) {
    out.epochs.push_back(f.epochs[i]);
  }
  out.intervalS = f.intervalS * static_cast<double>(step);
  return out;
}

/// One P record line of SP3-c: id, X Y Z in km, clock in microseconds.
inline std::string pLine(const std::string& id, double xKm, double yKm, double zKm, double clockUs) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "P%3s%14.6f%14.6f%14.6f%14.6f", id.c_str(), xKm, yKm, zKm, clockUs);
  return buf;
}

/// A minimal SP3-c header for `sats` (ids like "G01"), `epochs` epochs from the given start,
/// `intervalS` apart, epochs in time system `timeSystem`.
inline std::string sp3Header(const std::vector<std::string>& sats, int epochs, const std::string& start,
                             double intervalS, const std::string& timeSystem = "GPS", char version = 'c') {
  // start: "2019  4 12  0  0  0.00000000" (columns 4-31 of line 1)
  std::ostringstream h;
  char buf[128];
  std::snprintf(buf, sizeof buf, "#%cP%s %7d ORBIT IGS14 HLM  TST", version, start.c_str(), epochs);
  h << buf << "\n";
  std::snprintf(buf, sizeof buf, "## 2048 432000.00000000 %14.8f 58585 0.0000000000000", intervalS);
  h << buf << "\n";
  std::size_t k = 0;
  const std::size_t nLines = std::max<std::size_t>(5, (sats.size() + 16) / 17);
  for (std::size_t line = 0; line < nLines; ++line) {
    std::string l = line == 0 ? "+  " : "+        ";
    if (line == 0) {
      std::snprintf(buf, sizeof buf, "%3zu   ", sats.size());
      l += buf;
    }
    for (int c = 0; c < 17; ++c, ++k) {
      l += k < sats.size() ? sats[k] : std::string("  0");
    }
    h << l << "\n";
  }
  for (std::size_t line = 0; line < nLines; ++line) {
    h << "++         0  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0\n";
  }
  h << "%c M  cc " << timeSystem << " ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n";
  h << "%c cc cc ccc ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n";
  h << "%f  1.2500000  1.025000000  0.00000000000  0.000000000000000\n";
  h << "%f  0.0000000  0.000000000  0.00000000000  0.000000000000000\n";
  h << "%i    0    0    0    0      0      0      0      0         0\n";
  h << "%i    0    0    0    0      0      0      0      0         0\n";
  h << "/* gnssray test file\n";
  return h.str();
}

} // namespace gnssray::test
