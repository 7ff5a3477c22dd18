// Uses each installed part that this accelcal build provides.
#include <accelcal/result.hpp>
#include <accelcal/version.hpp>

#include <cstdio>

int main() {
  const accelcal::Result<double> r(2.0);
  if (!r.ok()) return 1;
  std::printf("accelcal %s ok\n", accelcal::kVersion);
  return 0;
}
