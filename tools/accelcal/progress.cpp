// SPDX-License-Identifier: MIT
#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace accelcal::tool {

bool Progress::stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), active_(enabled && stderr_is_terminal()) {}

Progress::~Progress() {
  finish();
}

void Progress::update(std::uint64_t done, std::optional<std::uint64_t> total) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  drawn_ = true;
  char line[160];
  if (total && *total > 0) {
    const double f = std::min(1.0, static_cast<double>(done) / static_cast<double>(*total));
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(f * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::snprintf(line, sizeof line, "\r%s [%s] %3.0f%%", label_.c_str(), bar.c_str(), 100.0 * f);
  } else {
    std::snprintf(line, sizeof line, "\r%s %.1f MB", label_.c_str(),
                  static_cast<double>(done) / 1e6);
  }
  std::fputs(line, stderr);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!active_ || !drawn_) return;
  // Blank the line and return to its start.
  std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size() + 40), "");
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace accelcal::tool
