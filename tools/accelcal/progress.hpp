// SPDX-License-Identifier: MIT
// A progress bar on stderr for long work — only when stderr is a terminal, so
// logs, pipes and CI never see carriage returns.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace accelcal::tool {

class Progress {
 public:
  /// `enabled` false (or stderr not a terminal) makes every call a no-op.
  explicit Progress(std::string label, bool enabled = true);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();  ///< clears the bar's line

  /// Work done of `total` (bytes, rows: any unit); without a total it shows
  /// the amount done. Redraws at most ten times a second.
  void update(std::uint64_t done, std::optional<std::uint64_t> total);
  /// Removes the bar (so the next message starts on a clean line).
  void finish();

  /// Whether stderr is a terminal (what enables the bar).
  static bool stderr_is_terminal();

 private:
  std::string label_;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace accelcal::tool
