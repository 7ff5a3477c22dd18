// SPDX-License-Identifier: MIT
// Test support: ../shared/real, recordings of real sensors that other
// projects published (their README and licences are there). A user's clone
// has no ../shared: tests that need it are skipped with a message, except
// under CI=true, where a missing folder is a failure.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace accelcal::test {

inline std::filesystem::path real_dir() {
  return std::filesystem::path(ACCELCAL_SOURCE_DIR "/../shared/real");
}

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace accelcal::test

/// First statement of a test (or fixture SetUp) that reads ../shared/real.
#define ACCELCAL_NEED_REAL_DATA()                                                          \
  do {                                                                                     \
    if (!std::filesystem::is_directory(accelcal::test::real_dir())) {                      \
      if (accelcal::test::in_ci())                                                         \
        FAIL() << accelcal::test::real_dir() << " is missing, and CI needs the real data"; \
      GTEST_SKIP() << "no real recordings at " << accelcal::test::real_dir()               \
                   << " (not part of a clone; see docs/development.md)";                   \
    }                                                                                      \
  } while (false)
