// SPDX-License-Identifier: MIT
#include "accelcal/linux/host_clock.hpp"

#include <thread>

namespace accelcal::linux_drivers {

std::chrono::microseconds HostClock::now() noexcept {
  return std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now().time_since_epoch());
}

void HostClock::sleep_for(std::chrono::microseconds d) noexcept {
  if (d.count() > 0) std::this_thread::sleep_for(d);
}

HostClock& host_clock() noexcept {
  static HostClock instance;
  return instance;
}

}  // namespace accelcal::linux_drivers
