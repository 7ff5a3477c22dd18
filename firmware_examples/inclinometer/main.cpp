// SPDX-License-Identifier: MIT
// Example 1: an inclinometer. Reads the ADXL345 through the board's I2C,
// applies the calibration stored in flash as the core's blob (CRC checked at
// boot; a bad blob falls back to raw readings and says so) and prints roll,
// pitch and tilt from vertical in degrees, one line per sample:
//
//   cal <index> <roll> <pitch> <tilt>      (or "raw ..." without calibration)
//
// Then it prints the stack's high-water mark and, built with
// ACCELCAL_FW_TIMING (image fw_inclinometer_timing), the instructions per
// sample of the correction and of the angles (timer ticks under QEMU
// -icount, converted by a loop of known length).
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

#include "accelcal/axis3.hpp"
#include "accelcal/blob.hpp"
#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/orientation.hpp"
#include "board/board.hpp"
#include "common/console.hpp"

namespace {

using accelcal_fw::print;
using accelcal_fw::print_fixed;
using accelcal_fw::print_uint;
using Vec3 = accelcal::Vector3<float>;

constexpr float kDeg = 180.0F / accelcal::impl::pi<float>();

// The hot path, kept out of line so that its cost can be timed.
__attribute__((noinline)) Vec3 correct(const accelcal::Axis3Correction<float>& c, const Vec3& r) {
  const auto g = accelcal::correct_axis3(c, r);
  return g.ok() ? *g : r;
}
struct Angles {
  float roll, pitch, tilt;
};
__attribute__((noinline)) Angles angles(const Vec3& g) {
  const auto rp = accelcal::roll_pitch_from_gravity(g);
  const auto t = accelcal::tilt_from_vertical(g);
  if (!rp.ok() || !t.ok()) return {0.0F, 0.0F, 0.0F};
  return {rp->roll, rp->pitch, *t};
}

#ifdef ACCELCAL_FW_TIMING
// Instructions per call of `f`, from timer ticks (QEMU -icount: the timer
// runs on instruction time) scaled by a loop of known instruction count.
template <typename F>
std::uint32_t instructions_per_call(F f, std::uint32_t calls) {
  constexpr std::uint32_t kLoop = 500000;  // 2·kLoop + 1 instructions
  std::uint32_t t0 = board::timer_now();
  board::run_instructions(kLoop);
  const std::uint32_t ref = board::timer_elapsed(t0, board::timer_now());
  t0 = board::timer_now();
  for (std::uint32_t i = 0; i < calls; ++i) f(i);
  const std::uint32_t work = board::timer_elapsed(t0, board::timer_now());
  if (ref == 0) return 0;
  const float per_tick = (2.0F * static_cast<float>(kLoop) + 1.0F) / static_cast<float>(ref);
  return static_cast<std::uint32_t>(
      static_cast<float>(work) * per_tick / static_cast<float>(calls) + 0.5F);
}
#endif

}  // namespace

int app_main() {
  board::init();
  print("accelcal inclinometer\n");

  // The calibration: validated once at boot.
  const auto blob =
      accelcal::decode_axis3_blob(board::calibration_page(), board::calibration_page_size());
  const bool calibrated = blob.ok();
  accelcal::Axis3Correction<float> cal{accelcal::Matrix3<float>::Identity(), Vec3::Zero()};
  if (calibrated) {
    cal = *blob;
    print("calibration: blob ok\n");
  } else {
    print("calibration: blob invalid (");
    print(accelcal::to_string(blob.status().code()));
    print(": ");
    print(blob.status().message());
    print("): using raw readings\n");
  }

  accelcal::Adxl345 accel(board::accel_bus(), board::clock());
  if (!accel.probe().ok()) {
    print("FAILED: no ADXL345\n");
    return 1;
  }
  accelcal::AccelConfig config;
  config.range_g = 2;
  config.rate_hz = 100.0F;
  if (!accel.configure(config).ok()) {
    print("FAILED: configure\n");
    return 1;
  }
  // Full resolution: 256 LSB/g on every range (accel.g_per_count() says the
  // same as a double; the float constant spares the double-to-float helper).
  constexpr float g_per_count = 1.0F / accelcal::adxl345_reg::kCountsPerG;

  std::uint32_t index = 0;
  Vec3 last = Vec3::UnitZ();
  while (!board::input_exhausted()) {
    const auto ready = accel.data_ready();
    if (!ready.ok()) {
      print("FAILED: bus\n");
      return 1;
    }
    if (!*ready) continue;
    accelcal::RawSample s;
    if (!accel.read(&s).ok()) {
      print("FAILED: read\n");
      return 1;
    }
    const Vec3 r(static_cast<float>(s.x) * g_per_count, static_cast<float>(s.y) * g_per_count,
                 static_cast<float>(s.z) * g_per_count);
    last = r;
    const Vec3 g = calibrated ? correct(cal, r) : r;
    const Angles a = angles(g);
    print(calibrated ? "cal " : "raw ");
    print_uint(index++);
    print_fixed(a.roll * kDeg, 4);
    print_fixed(a.pitch * kDeg, 4);
    print_fixed(a.tilt * kDeg, 4);
    print("\n");
  }
  print("samples ");
  print_uint(index);
  print("\n");

#ifdef ACCELCAL_FW_TIMING
  // Cost per sample (the loop's own overhead included: a few instructions).
  volatile float sink = 0.0F;
  const std::uint32_t n_correct = instructions_per_call(
      [&](std::uint32_t i) {
        const Vec3 r = last + Vec3::Constant(static_cast<float>(i & 7U) * 1e-3F);
        sink = correct(cal, r)(0);
      },
      1000);
  const std::uint32_t n_angles = instructions_per_call(
      [&](std::uint32_t i) {
        const Vec3 g = last + Vec3::Constant(static_cast<float>(i & 7U) * 1e-3F);
        sink = angles(g).tilt;
      },
      1000);
  print("instructions per sample: correction ");
  print_uint(n_correct);
  print(", roll+pitch+tilt ");
  print_uint(n_angles);
  print("\n");
#else
  (void)last;
#endif
  print("stack used ");
  print_uint(static_cast<std::uint32_t>(board::stack_used()));
  print(" bytes\n");
  return 0;
}
