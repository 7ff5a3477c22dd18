// SPDX-License-Identifier: MIT
// Test support: how many repetitions a statistical test runs.
//
// A native build runs every one. The emulated (aarch64, armhf under
// qemu-user) and sanitized test presets set ACCELCAL_TEST_EFFORT to a
// fraction: there each repetition costs 10 to 50 times more, and the
// question is whether the code computes the same on that target or under the
// checks, while the statistics keep their full power in the native run. A
// test that runs fewer repetitions widens its tolerance as the standard
// error grows, by √(full / ran): the same test, at the confidence it had.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace accelcal::test {

/// The fraction of repetitions to run: ACCELCAL_TEST_EFFORT in (0, 1], 1 if
/// unset or not a number in that range.
inline double test_effort() {
  const char* text = std::getenv("ACCELCAL_TEST_EFFORT");
  if (text == nullptr) return 1.0;
  char* end = nullptr;
  const double f = std::strtod(text, &end);
  return (end != text && f > 0.0 && f <= 1.0) ? f : 1.0;
}

/// `full` scaled by the effort, never fewer than `at_least` (nor than 1).
inline int repetitions(int full, int at_least = 1) {
  const int n = static_cast<int>(std::lround(full * test_effort()));
  return std::min(full, std::max({n, at_least, 1}));
}

/// A tolerance chosen for `full` repetitions, for `ran` of them.
inline double widened(double tolerance, int full, int ran) {
  return ran >= full ? tolerance
                     : tolerance * std::sqrt(static_cast<double>(full) / static_cast<double>(ran));
}

}  // namespace accelcal::test
