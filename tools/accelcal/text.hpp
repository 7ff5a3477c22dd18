// SPDX-License-Identifier: MIT
// Numbers in the tool's messages and summaries.
#pragma once

#include <cstdio>
#include <string>

namespace accelcal::tool {

/// `v` with `decimals` digits after the point ("0.300" for 0.3, 3).
inline std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace accelcal::tool
