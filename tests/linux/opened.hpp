// SPDX-License-Identifier: MIT
// Opened(): an open() that failed prints its Error's message in the test.
#pragma once

#include <gtest/gtest.h>

#include "accelcal/expected.hpp"

namespace accelcal::linux_drivers::testing {

inline ::testing::AssertionResult Opened(const Expected<void>& opened) {
  if (opened.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << opened.error().message();
}

}  // namespace accelcal::linux_drivers::testing
