// SPDX-License-Identifier: MIT
// Ctrl-C and SIGTERM during long device work (capture, guide): a flag the
// loop checks, so the command stops cleanly and says what it kept.
#pragma once

namespace accelcal::tool {

/// While alive, SIGINT and SIGTERM set interrupted() instead of killing the
/// process; the previous handlers come back when it is destroyed.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  static bool interrupted();

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

/// The exit code of a command stopped by Ctrl-C (128 + SIGINT, as shells use).
inline constexpr int kExitInterrupted = 130;

}  // namespace accelcal::tool
