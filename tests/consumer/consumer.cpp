// SPDX-License-Identifier: MIT
// Uses each installed part that this accelcal build provides, so a missing
// header, library or dependency in the installed package fails to build here.
#include <accelcal/result.hpp>
#include <accelcal/version.hpp>

#include <cstdio>
#include <string>

#if CONSUMER_WITH_IO
#include <accelcal/io/recording.hpp>
#endif
#if CONSUMER_WITH_CERES
#include <accelcal/calibration/transient_fit.hpp>
#endif
#if CONSUMER_WITH_SIMULATION
#include <accelcal/simulation/virtual_accelerometer.hpp>
#endif
#if CONSUMER_WITH_LINUX
#include <accelcal/linux/i2c_bus.hpp>
#endif

int main() {
  const accelcal::Result<double> r(2.0);
  if (!r.ok()) return 1;
#if CONSUMER_WITH_IO
  const auto rec = accelcal::io::parse_recording("t,ax\n0,1\n", "inline");
  if (!rec.ok() || rec->size() != 1 || rec->axes() != 1) return 2;
  const auto bad = accelcal::io::parse_recording("t,ax\n0,x\n", "inline");
  if (bad.ok() || bad.error().code() != accelcal::StatusCode::kInvalidArgument) return 2;
#endif
#if CONSUMER_WITH_CERES
  Eigen::VectorXd x(8);
  x << 1.0, 1.1, 0.9, 1.05, 0.95, 1.02, 0.98, 9.0;  // one outlier
  const auto m = accelcal::calibration::robust_mean(x);
  if (!m.ok() || m->mean < 0.9 || m->mean > 1.1) return 5;
#endif
#if CONSUMER_WITH_SIMULATION
  if (accelcal::simulation::find_preset("mems-3axis") == nullptr) return 3;
#endif
#if CONSUMER_WITH_LINUX
  accelcal::linux_drivers::LinuxI2cBus bus(accelcal::linux_drivers::libc_sys_calls(),
                                           accelcal::linux_drivers::host_clock());
  if (bus.is_open()) return 4;
#endif
  std::printf("accelcal %s ok\n", accelcal::kVersion);
  return 0;
}
