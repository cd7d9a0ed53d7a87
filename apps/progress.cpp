#include "progress.hpp"

#include "gnssray/core/text.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace gnssray::app {

std::string humanCount(double n) {
  const char* suffix = "";
  if (n >= 1e9) {
    n /= 1e9, suffix = "G";
  } else if (n >= 1e6) {
    n /= 1e6, suffix = "M";
  } else if (n >= 1e3) {
    n /= 1e3, suffix = "k";
  } else {
    return formatFixed(n, 0);
  }
  return formatFixed(n, n < 10 ? 2 : (n < 100 ? 1 : 0)) + suffix;
}

ProgressBar::ProgressBar(std::string label, std::string unit, bool enabled)
    : m_label(std::move(label)), m_unit(std::move(unit)), m_enabled(enabled && isatty(STDERR_FILENO) == 1),
      m_start(std::chrono::steady_clock::now()), m_last(m_start) {}

ProgressBar::~ProgressBar() { finish(); }

std::string ProgressBar::render(const std::string& label, const std::string& unit, std::uint64_t done,
                                std::uint64_t total, double elapsedS) {
  const double rate = elapsedS > 0.0 ? static_cast<double>(done) / elapsedS : 0.0;
  std::string line = label + " ";
  if (total > 0) {
    const double f = std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
    constexpr int kCells = 20;
    const int full = static_cast<int>(f * kCells);
    line += "[" + std::string(static_cast<std::size_t>(full), '#') +
            std::string(static_cast<std::size_t>(kCells - full), '.') + "] " + formatFixed(100.0 * f, 0) + "%  " +
            humanCount(static_cast<double>(done)) + "/" + humanCount(static_cast<double>(total)) + " " + unit;
  } else {
    line += humanCount(static_cast<double>(done)) + " " + unit;
  }
  if (rate > 0.0) {
    line += "  " + humanCount(rate) + "/s";
    if (total > done) {
      const auto left = static_cast<long long>(std::ceil(static_cast<double>(total - done) / rate));
      line +=
          "  " + std::to_string(left / 60) + ":" + (left % 60 < 10 ? "0" : "") + std::to_string(left % 60) + " left";
    }
  }
  return line;
}

void ProgressBar::update(std::uint64_t done, std::uint64_t total) {
  if (!m_enabled) {
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - m_start < std::chrono::milliseconds(500) || (m_drawn && now - m_last < std::chrono::milliseconds(100))) {
    return;
  }
  m_last = now;
  std::string line = render(m_label, m_unit, done, total, std::chrono::duration<double>(now - m_start).count());
  const std::size_t width = line.size();
  if (line.size() < m_width) {
    line.resize(m_width, ' '); // overwrite a longer previous line
  }
  m_width = width;
  std::fprintf(stderr, "\r%s", line.c_str());
  std::fflush(stderr);
  m_drawn = true;
}

void ProgressBar::finish() {
  if (m_drawn) {
    std::fprintf(stderr, "\r%s\r", std::string(m_width, ' ').c_str());
    std::fflush(stderr);
    m_drawn = false;
  }
}

ProgressFn ProgressBar::callback() {
  return [this](std::uint64_t done, std::uint64_t total) { update(done, total); };
}

} // namespace gnssray::app
