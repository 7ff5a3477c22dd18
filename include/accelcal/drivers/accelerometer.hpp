// SPDX-License-Identifier: MIT
// accelcal: Accelerometer, what every chip driver offers, and how a driver
// plugs in (private do_* operations behind checked public calls).
// Contract, status codes and message convention: docs/drivers.md, "The chip drivers".
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"
#include "accelcal/try.hpp"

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
/// reading says only "at least this much", so calibration does not use
/// such poses.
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

/// The messages of the interface's own refusals (the checks every driver
/// shares), so that they follow the drivers' convention: each starts with
/// the chip's contract name. A driver passes its own to the constructor;
/// literals, since Status keeps only the pointer.
struct RefusalMessages {
  const char* not_configured;
  const char* fifo_off;
  const char* null_output;
  const char* empty_fifo_buffer;
  const char* no_thermometer;
};

/// A chip driver. The public calls are not virtual: each checks its
/// arguments and the driver's state once, for every driver, and only then
/// calls the driver's private do_* operation (docs/drivers.md, "Writing a
/// driver"). The checks, in order: null outputs and capacity 0
/// (kInvalidArgument), configure() first (kFailedPrecondition), FIFO enabled
/// for read_fifo() (kFailedPrecondition), has_thermometer() for
/// read_temperature() (kUnsupported, before its null check).
///
/// Status codes, the same for every driver and every call:
///   kOk                 done.
///   kUnavailable        the bus failed (NACK, device gone), or probe() read
///                       a wrong identity (identity_read() tells what it read).
///   kDeadlineExceeded   the bus did not finish in time.
///   kInvalidArgument    a range or rate the chip does not have, a null
///                       output, zero capacity.
///   kFailedPrecondition the call needs configure() first, or
///                       verify_configuration() found the chip's registers
///                       back at their power-on values (the chip was reset).
///   kUnsupported        the chip lacks the feature (a thermometer).
///   kOutOfRange         self_test(): the response is outside the data
///                       sheet's limits (the report says by how much).
/// Bus failures keep the bus's own code and message. Every message a driver
/// makes starts with the chip's contract name and ": " ("adxl345: ...",
/// see to_string(ChipId)).
class Accelerometer {
 public:
  ChipId chip() const noexcept { return do_chip(); }

  /// Reads the identity register and compares it with the data sheet's
  /// value. kUnavailable on a wrong value (identity_read() has it) or a
  /// failed bus; kDeadlineExceeded.
  Status probe() noexcept { return do_probe(); }
  /// The value probe() last read (0 before any probe).
  std::uint8_t identity_read() const noexcept { return do_identity_read(); }

  /// Puts the chip into measurement at `config` (range, nearest rate,
  /// resolution as fine as the chip has, interrupt and FIFO routing) and
  /// discards whatever it held, so the next sample is fresh.
  /// kInvalidArgument for a range or rate the chip lacks (the chip and the
  /// driver then stay as they were); bus codes (the driver is then
  /// unconfigured).
  Status configure(const AccelConfig& config) noexcept {
    const Status s = do_configure(config);
    if (s.ok()) {
      config_ = config;
      configured_ = true;
    } else if (s.code() != StatusCode::kInvalidArgument && s.code() != StatusCode::kUnsupported) {
      // The chip was (partly) written: the old configuration is gone.
      configured_ = false;
    }
    return s;
  }

  /// True when a sample newer than the last read() is waiting (the chip's
  /// status register). kFailedPrecondition before configure(); bus codes.
  Result<bool> data_ready() noexcept {
    if (!configured_) return refuse(StatusCode::kFailedPrecondition, messages_->not_configured);
    return do_data_ready();
  }

  /// The latest sample, read in one burst (so its axes belong together).
  /// kInvalidArgument for a null `out`; kFailedPrecondition before
  /// configure(); bus codes.
  Status read(RawSample* out) noexcept {
    if (out == nullptr) return refuse(StatusCode::kInvalidArgument, messages_->null_output);
    if (!configured_) return refuse(StatusCode::kFailedPrecondition, messages_->not_configured);
    return do_read(*out);
  }

  /// Drains up to `capacity` samples from the FIFO, oldest first, and
  /// returns how many (0 when empty). kInvalidArgument for a null buffer or
  /// capacity 0; kFailedPrecondition unless configured with fifo = true.
  Result<std::size_t> read_fifo(RawSample* out, std::size_t capacity) noexcept {
    if (out == nullptr || capacity == 0)
      return refuse(StatusCode::kInvalidArgument, messages_->empty_fifo_buffer);
    if (!configured_ || !config_.fifo)
      return refuse(StatusCode::kFailedPrecondition, messages_->fifo_off);
    return do_read_fifo(out, capacity);
  }

  /// Runs the data sheet's self-test (the chip must be still), fills
  /// `report` and restores the configuration. kOutOfRange when it fails
  /// (the report is filled); kInvalidArgument for a null report;
  /// kFailedPrecondition before configure(); bus codes.
  Status self_test(SelfTestReport* report) noexcept {
    if (report == nullptr) return refuse(StatusCode::kInvalidArgument, messages_->null_output);
    if (!configured_) return refuse(StatusCode::kFailedPrecondition, messages_->not_configured);
    return do_self_test(*report);
  }

  /// True when the chip has a thermometer read_temperature() can read.
  bool has_thermometer() const noexcept { return do_has_thermometer(); }
  /// The die temperature. kUnsupported without a thermometer;
  /// kInvalidArgument for a null `celsius`.
  Status read_temperature(float* celsius) noexcept {
    if (!do_has_thermometer()) return refuse(StatusCode::kUnsupported, messages_->no_thermometer);
    if (celsius == nullptr) return refuse(StatusCode::kInvalidArgument, messages_->null_output);
    return do_read_temperature(*celsius);
  }

  /// Reads back a configuration register: kFailedPrecondition before
  /// configure() or when the chip has lost its configuration (a reset or
  /// brown-out), bus codes.
  Status verify_configuration() noexcept {
    if (!configured_) return refuse(StatusCode::kFailedPrecondition, messages_->not_configured);
    return do_verify_configuration();
  }

  /// g per count at the configured range and resolution (0 before configure()).
  double g_per_count() const noexcept { return configured_ ? do_g_per_count() : 0.0; }
  /// The rate the chip runs at (0 before configure()).
  float rate_hz() const noexcept { return configured_ ? do_rate_hz() : 0.0F; }
  /// The range configure() set (0 before configure()).
  std::uint8_t range_g() const noexcept { return configured_ ? config_.range_g : 0; }
  /// Where the configured output pins (both 0 before configure()).
  OutputLimits output_limits() const noexcept {
    return configured_ ? do_output_limits() : OutputLimits{};
  }
  /// The FIFO's depth in samples (for sizing read_fifo() buffers).
  std::size_t fifo_capacity() const noexcept { return do_fifo_capacity(); }

 protected:
  /// `messages` must outlive the driver (a constexpr of the driver's class).
  explicit constexpr Accelerometer(const RefusalMessages& messages) noexcept
      : messages_(&messages) {}
  Accelerometer() = default;
  Accelerometer(const Accelerometer&) = default;
  Accelerometer& operator=(const Accelerometer&) = default;
  ~Accelerometer() = default;

  /// For the operations: whether configure() last succeeded, and what it set.
  bool configured() const noexcept { return configured_; }
  const AccelConfig& config() const noexcept { return config_; }

 private:
  // The driver's operations, called only once the checks above passed:
  // configured where the public call requires it, outputs non-null,
  // capacity >= 1. Codes and messages as documented on the class.
  virtual ChipId do_chip() const noexcept = 0;
  virtual Status do_probe() noexcept = 0;
  virtual std::uint8_t do_identity_read() const noexcept = 0;
  /// Refuses a configuration the chip cannot take with kInvalidArgument (or
  /// kUnsupported) before writing anything, so the old one stays; after any
  /// other failure the driver counts as unconfigured.
  virtual Status do_configure(const AccelConfig& config) noexcept = 0;
  virtual Result<bool> do_data_ready() noexcept = 0;
  virtual Status do_read(RawSample& out) noexcept = 0;
  virtual Result<std::size_t> do_read_fifo(RawSample* out, std::size_t capacity) noexcept = 0;
  virtual Status do_self_test(SelfTestReport& report) noexcept = 0;
  /// A chip without a thermometer overrides neither of these two.
  virtual bool do_has_thermometer() const noexcept { return false; }
  /// Called only when do_has_thermometer() is true.
  virtual Status do_read_temperature(float& /*celsius*/) noexcept {
    return refuse(StatusCode::kUnsupported, messages_->no_thermometer);
  }
  virtual Status do_verify_configuration() noexcept = 0;
  virtual double do_g_per_count() const noexcept = 0;
  virtual float do_rate_hz() const noexcept = 0;
  virtual OutputLimits do_output_limits() const noexcept = 0;
  virtual std::size_t do_fifo_capacity() const noexcept = 0;

  static constexpr Status refuse(StatusCode code, const char* message) noexcept {
    return Status(code, message);
  }

  /// For a driver that passes none (a test's, say).
  static constexpr RefusalMessages kGenericMessages{
      "accelerometer: configure() first", "accelerometer: FIFO off", "accelerometer: null output",
      "accelerometer: no FIFO buffer", "accelerometer: no thermometer"};

  const RefusalMessages* messages_ = &kGenericMessages;
  AccelConfig config_{};
  bool configured_ = false;
};

/// Bus timeout of one driver transaction.
inline constexpr std::chrono::microseconds kDriverBusTimeout{20000};

}  // namespace accelcal
