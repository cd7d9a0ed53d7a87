#pragma once
// A one-line progress bar on stderr for long work, shared by the commands:
//   voxelize [##########..........]  48%  1.2M/2.5M points  2.1M/s  0:01 left
// It draws only when enabled and stderr is a terminal, and only once the work has lasted half a
// second, so short runs and logs stay clean.

#include "gnssray/core/io.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace gnssray::app {

class ProgressBar {
public:
  /// @param label    shown first, e.g. the command name
  /// @param unit     what is counted, e.g. "points"
  /// @param enabled  false draws nothing (--quiet)
  ProgressBar(std::string label, std::string unit, bool enabled);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar(); ///< clears the line if one was drawn

  /// Records progress; redraws at most 10 times a second. total = 0 when unknown.
  void update(std::uint64_t done, std::uint64_t total);
  /// Clears the bar's line (call before printing results).
  void finish();
  /// A ProgressFn that updates this bar (the bar must outlive it).
  ProgressFn callback();

  /// The text of the line for these numbers, without the leading carriage return (for tests).
  static std::string render(const std::string& label, const std::string& unit, std::uint64_t done, std::uint64_t total,
                            double elapsedS);

private:
  std::string m_label;
  std::string m_unit;
  bool m_enabled;
  bool m_drawn = false;
  std::size_t m_width = 0;
  std::chrono::steady_clock::time_point m_start;
  std::chrono::steady_clock::time_point m_last;
};

/// "1.23M", "45.6k", "789": counts in three significant digits.
std::string humanCount(double n);

} // namespace gnssray::app
