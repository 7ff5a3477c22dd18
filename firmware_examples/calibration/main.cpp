// SPDX-License-Identifier: MIT
// Example 2: calibration on the device. Reads the ADXL345 while the device
// is turned through still poses, finds the poses with the core's
// StaticDetector, and solves on the microcontroller, in float:
//  - the fixture-free gravity-norm fit (accelcal/gravity_norm_fit.hpp:
//    Levenberg–Marquardt, fixed memory), ‖C(r − b)‖ = 1 g with C upper
//    triangular, the host calibrator's convention;
//  - the six-position closed form on the six face poses.
// Prints the parameters (g units) for the check against the host (Ceres)
// and writes the result as the core's blob, ready for the flash page.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

#include "accelcal/axis3.hpp"
#include "accelcal/blob.hpp"
#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/gravity_norm_fit.hpp"
#include "board/board.hpp"
#include "common/console.hpp"
#include "common/pipeline.hpp"

namespace {

using accelcal_fw::print;
using accelcal_fw::print_fixed;
using accelcal_fw::print_uint;

constexpr std::size_t kMaxPoses = 32;
accelcal_fw::PoseCollector<float, kMaxPoses> g_poses;  // ~1 KB: in .bss, not on the stack

void print_values(const char* key, const float* v, int n) {
  print(key);
  for (int i = 0; i < n; ++i) print_fixed(v[i], 7);
  print("\n");
}

}  // namespace

int app_main() {
  board::init();
  print("accelcal calibration on the device\n");
  accelcal::Adxl345 accel(board::accel_bus(), board::clock());
  accelcal::AccelConfig config;
  config.range_g = 2;
  config.rate_hz = 100.0F;
  if (!accel.probe().ok() || !accel.configure(config).ok()) {
    print("FAILED: no ADXL345\n");
    return 1;
  }

  std::size_t k = 0;
  while (!board::input_exhausted()) {
    const auto ready = accel.data_ready();
    if (!ready.ok()) return 1;
    if (!*ready) continue;
    accelcal::RawSample s;
    if (!accel.read(&s).ok()) return 1;
    g_poses.push(k++, s.x, s.y, s.z);
  }
  g_poses.flush();
  print("samples ");
  print_uint(static_cast<std::uint32_t>(k));
  print("\nposes ");
  print_uint(static_cast<std::uint32_t>(g_poses.count()));
  print("\n");

  // Gravity-norm, timed (instructions under QEMU -icount).
  const std::uint32_t t0 = board::timer_now();
  const auto fit = accelcal::fit_gravity_norm(g_poses.poses(), g_poses.count());
  const std::uint32_t ticks = board::timer_elapsed(t0, board::timer_now());
  if (!fit.ok()) {
    print("FAILED: gravity-norm: ");
    print(fit.status().message());
    print("\n");
    return 1;
  }
  const auto& c = fit->correction.C;
  const float gn_c[6] = {c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)};
  print_values("gn_C", gn_c, 6);
  print_values("gn_b", fit->correction.b.data(), 3);
  print("gn_rms");
  print_fixed(fit->residual_rms, 7);
  print("\ngn_iterations ");
  print_uint(static_cast<std::uint32_t>(fit->iterations));
  print("\n");

  // Ticks to instructions: a loop of known length.
  const std::uint32_t t1 = board::timer_now();
  board::run_instructions(500000);
  const std::uint32_t ref = board::timer_elapsed(t1, board::timer_now());
  if (ref > 0) {
    print("instructions: gravity-norm fit ");
    print_uint(static_cast<std::uint32_t>(static_cast<float>(ticks) * 1000001.0F /
                                          static_cast<float>(ref)));
    print("\n");
  }

  const auto six = accelcal_fw::six_position_from_poses(g_poses.poses(), g_poses.count());
  const auto six_c = six.ok() ? accelcal::make_axis3_correction(*six)
                              : accelcal::Result<accelcal::Axis3Correction<float>>(six.status());
  if (!six_c.ok()) {
    print("FAILED: six-position: ");
    print(six_c.status().message());
    print("\n");
    return 1;
  }
  float six_row[9];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) six_row[3 * i + j] = six_c->C(i, j);
  }
  print_values("six_C", six_row, 9);
  print_values("six_b", six_c->b.data(), 3);

  // The blob a device would write to its calibration page.
  std::uint8_t blob[accelcal::kBlobMaxSize];
  const auto n = accelcal::encode_blob(fit->correction, blob, sizeof blob);
  const bool blob_ok = n.ok() && accelcal::decode_axis3_blob(blob, sizeof blob).ok();
  print(blob_ok ? "blob ok\n" : "FAILED: blob\n");
  print("stack used ");
  print_uint(static_cast<std::uint32_t>(board::stack_used()));
  print(" bytes\n");
  return blob_ok ? 0 : 1;
}
