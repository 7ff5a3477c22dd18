// SPDX-License-Identifier: MIT
// Built by the install test with nothing but `pkg-config --cflags accelcal`.
#include <accelcal/result.hpp>
#include <accelcal/version.hpp>

#include <cstdio>

int main() {
  const accelcal::Result<float> r(1.0f);
  std::printf("accelcal %s core %s\n", accelcal::kVersion, r.ok() ? "ok" : "broken");
  return r.ok() ? 0 : 1;
}
