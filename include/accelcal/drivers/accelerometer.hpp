// SPDX-License-Identifier: MIT
// accelcal: Accelerometer, what every chip driver offers (ADXL345, MPU-6050,
// LIS3DH), so that `accelcal capture`, `accelcal guide` and a firmware loop
// are written once for all chips, and one conformance suite
// (tests/drivers/test_conformance.cpp) checks every driver.
//
// A driver owns no bus and no clock: it is handed a RegisterBus (one chip on
// one I2C address or SPI chip select) and a Clock, and keeps only a few
// bytes of state (the configuration it wrote). No heap, no exceptions, no
// RTTI; the destructor is protected and not virtual (see register_bus.hpp).
//
// Status codes, the same for every driver and every call:
//   kOk                 done.
//   kUnavailable        the bus failed (NACK, device gone), or probe() read
//                       a wrong identity (identity_read() tells what it read).
//   kDeadlineExceeded   the bus did not finish in time.
//   kInvalidArgument    a range or rate the chip does not have, a null
//                       buffer, zero capacity.
//   kFailedPrecondition the call needs configure() first, or
//                       verify_configuration() found the chip's registers
//                       back at their power-on values (the chip was reset).
//   kUnsupported        the chip lacks the feature (a thermometer).
//   kOutOfRange         self_test(): the response is outside the data
//                       sheet's limits (the report says by how much).
// Bus failures keep the bus's own code; the tool prints the bus's
// description (path, address) beside the driver's static message.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"

namespace accelcal {

enum class ChipId : std::uint8_t {
  kAdxl345 = 0,
  kMpu6050 = 1,
  kLis3dh = 2,
};

/// Lower-case name as in the contract's device specs ("adxl345", ...).
constexpr const char* to_string(ChipId chip) noexcept {
  switch (chip) {
    case ChipId::kAdxl345: return "adxl345";
    case ChipId::kMpu6050: return "mpu6050";
    case ChipId::kLis3dh: return "lis3dh";
  }
  return "unknown";
}

/// One reading in the chip's counts, sign-extended and right-justified
/// (whatever the chip's justification and endianness on the wire); multiply
/// by g_per_count() for g. Axes are the chip's own x, y, z.
struct RawSample {
  std::int16_t x = 0;
  std::int16_t y = 0;
  std::int16_t z = 0;
};

/// Where a configured chip's output pins: the data sheet's full scale
/// (±range_g) in counts, within what the converter's bits can hold. A count
/// at or beyond a limit is saturated: the acceleration may be larger, so the
/// reading says only "at least this much" (the issue #11 rule: such poses
/// are not used).
struct OutputLimits {
  std::int16_t lowest = 0;
  std::int16_t highest = 0;
  /// True for a count at or beyond either limit (always false while both
  /// are 0, before configure()).
  constexpr bool saturated(std::int16_t count) const noexcept {
    return (lowest != 0 || highest != 0) && (count <= lowest || count >= highest);
  }
};

/// The limits of a `bits`-bit two's-complement output whose full scale
/// (±range_g) is `full_scale_counts`: the smaller of that and the
/// converter's codes. ADXL345 full resolution at ±2 g: 512 counts in 10 bits
/// give −512..511; LIS3DH high resolution at ±2 g, 1 mg/digit: −2000..2000
/// of the 12 bits' −2048..2047. Integers only: a Cortex-M4F has no double
/// unit, and this must not pull in a software one.
constexpr OutputLimits output_limits_of(unsigned bits, std::int32_t full_scale_counts) noexcept {
  if (bits < 2 || bits > 16 || full_scale_counts <= 0) return {};
  const std::int32_t code_max = (std::int32_t{1} << (bits - 1U)) - 1;
  const std::int32_t scale = full_scale_counts < code_max + 1 ? full_scale_counts : code_max + 1;
  OutputLimits out;
  out.highest = static_cast<std::int16_t>(scale < code_max ? scale : code_max);
  out.lowest = static_cast<std::int16_t>(-scale);
  return out;
}

/// What configure() sets.
struct AccelConfig {
  /// Full scale ±range_g: 2, 4, 8 or 16 on every chip of accelcal.
  std::uint8_t range_g = 2;
  /// Requested output data rate; the chip takes the nearest rate it has
  /// (rate_hz() then says which). Must be within the chip's range.
  float rate_hz = 100.0F;
  /// Route "new data" to the chip's interrupt pin (ADXL345 INT1, MPU-6050
  /// INT, LIS3DH INT1), active high, so a DataReadyLine can wait for it.
  bool data_ready_interrupt = false;
  /// Let the FIFO collect samples (stream mode, oldest dropped on overflow)
  /// for read_fifo(). Off: the FIFO is bypassed and read() gives the latest.
  bool fifo = false;
};

/// The data sheet's self-test: the output change when the built-in
/// actuation is switched on, and the limits it must fall in (in g, for the
/// range and supply the test runs at; the driver documents which).
struct SelfTestReport {
  float change_g[3] = {0.0F, 0.0F, 0.0F};
  float min_g[3] = {0.0F, 0.0F, 0.0F};
  float max_g[3] = {0.0F, 0.0F, 0.0F};
  bool passed = false;
};

class Accelerometer {
 public:
  virtual ChipId chip() const noexcept = 0;

  /// Reads the identity register and compares it with the data sheet's
  /// value. kUnavailable on a wrong value (identity_read() has it) or a
  /// failed bus; kDeadlineExceeded.
  virtual Status probe() noexcept = 0;
  /// The value probe() last read (0 before any probe).
  virtual std::uint8_t identity_read() const noexcept = 0;

  /// Puts the chip into measurement at `config` (range, nearest rate,
  /// resolution as fine as the chip has, interrupt and FIFO routing) and
  /// discards whatever it held, so the next sample is fresh.
  /// kInvalidArgument for a range or rate the chip lacks; bus codes.
  virtual Status configure(const AccelConfig& config) noexcept = 0;

  /// True when a sample newer than the last read() is waiting (the chip's
  /// status register). kFailedPrecondition before configure(); bus codes.
  virtual Result<bool> data_ready() noexcept = 0;

  /// The latest sample, read in one burst (so its axes belong together).
  /// kFailedPrecondition before configure(); bus codes.
  virtual Status read(RawSample* out) noexcept = 0;

  /// Drains up to `capacity` samples from the FIFO, oldest first, and
  /// returns how many (0 when empty). kFailedPrecondition unless configured
  /// with fifo = true; kInvalidArgument for a null buffer or capacity 0.
  virtual Result<std::size_t> read_fifo(RawSample* out, std::size_t capacity) noexcept = 0;

  /// Runs the data sheet's self-test (the chip must be still), fills
  /// `report` and restores the configuration. kOutOfRange when it fails
  /// (the report is filled); kFailedPrecondition before configure(); bus codes.
  virtual Status self_test(SelfTestReport* report) noexcept = 0;

  /// True when the chip has a thermometer read_temperature() can read.
  virtual bool has_thermometer() const noexcept = 0;
  /// The die temperature. kUnsupported without a thermometer.
  virtual Status read_temperature(float* celsius) noexcept = 0;

  /// Reads back a configuration register: kFailedPrecondition when the chip
  /// has lost its configuration (a reset or brown-out), bus codes.
  virtual Status verify_configuration() noexcept = 0;

  /// g per count at the configured range and resolution (0 before configure()).
  virtual double g_per_count() const noexcept = 0;
  /// The rate the chip runs at (0 before configure()).
  virtual float rate_hz() const noexcept = 0;
  virtual std::uint8_t range_g() const noexcept = 0;
  /// Where the configured output pins (both 0 before configure()).
  virtual OutputLimits output_limits() const noexcept = 0;
  /// The FIFO's depth in samples (for sizing read_fifo() buffers).
  virtual std::size_t fifo_capacity() const noexcept = 0;

 protected:
  Accelerometer() = default;
  Accelerometer(const Accelerometer&) = default;
  Accelerometer& operator=(const Accelerometer&) = default;
  ~Accelerometer() = default;
};

/// Bus timeout of one driver transaction.
inline constexpr std::chrono::microseconds kDriverBusTimeout{20000};

}  // namespace accelcal
