// SPDX-License-Identifier: MIT
// accelcal: Adxl345, the Accelerometer driver of the Analog Devices ADXL345
// (ADXL345 data sheet, Rev. E; each constant names its table or section).
// What it writes, self-test limits, quirks: docs/drivers.md, "ADXL345".
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"
#include "accelcal/try.hpp"

namespace accelcal {

namespace adxl345_reg {

// --- Addresses and bus ("Serial Communications") ---------------------------
/// 7-bit I2C address with SDO/ALT ADDRESS low (the tool's default).
inline constexpr std::uint8_t kDefaultI2cAddress = 0x53;
/// 7-bit I2C address with SDO/ALT ADDRESS high.
inline constexpr std::uint8_t kAlternateI2cAddress = 0x1D;
/// SPI mode 3 (CPOL = 1, CPHA = 1), 4-wire.
inline constexpr std::uint8_t kSpiMode = 3;
/// Maximum SPI clock (Table 1 / "SPI": 5 MHz with 100 pF load).
inline constexpr std::uint32_t kSpiMaxHz = 5000000;
/// SPI first byte: bit 7 = read, bit 6 = multiple bytes, bits 5:0 address.
inline constexpr std::uint8_t kSpiRead = 0x80;
inline constexpr std::uint8_t kSpiMultiByte = 0x40;
inline constexpr std::uint8_t kSpiAddressMask = 0x3F;

// --- Register map (Table 19) -------------------------------------------------
inline constexpr std::uint8_t kDevid = 0x00;  ///< R, 0xE5
inline constexpr std::uint8_t kThreshTap = 0x1D;
inline constexpr std::uint8_t kOfsx = 0x1E;  ///< R/W, offset, 15.6 mg/LSB two's complement
inline constexpr std::uint8_t kOfsy = 0x1F;
inline constexpr std::uint8_t kOfsz = 0x20;
inline constexpr std::uint8_t kDur = 0x21;
inline constexpr std::uint8_t kLatent = 0x22;
inline constexpr std::uint8_t kWindow = 0x23;
inline constexpr std::uint8_t kThreshAct = 0x24;
inline constexpr std::uint8_t kThreshInact = 0x25;
inline constexpr std::uint8_t kTimeInact = 0x26;
inline constexpr std::uint8_t kActInactCtl = 0x27;
inline constexpr std::uint8_t kThreshFf = 0x28;
inline constexpr std::uint8_t kTimeFf = 0x29;
inline constexpr std::uint8_t kTapAxes = 0x2A;
inline constexpr std::uint8_t kActTapStatus = 0x2B;  ///< R
inline constexpr std::uint8_t kBwRate = 0x2C;        ///< R/W, reset 0x0A
inline constexpr std::uint8_t kPowerCtl = 0x2D;      ///< R/W, reset 0x00
inline constexpr std::uint8_t kIntEnable = 0x2E;     ///< R/W, reset 0x00
inline constexpr std::uint8_t kIntMap = 0x2F;        ///< R/W, reset 0x00 (1 = INT2)
inline constexpr std::uint8_t kIntSource = 0x30;     ///< R, reset 0x02
inline constexpr std::uint8_t kDataFormat = 0x31;    ///< R/W, reset 0x00
inline constexpr std::uint8_t kDatax0 = 0x32;        ///< R, X LSB (little-endian pairs)
inline constexpr std::uint8_t kDatax1 = 0x33;
inline constexpr std::uint8_t kDatay0 = 0x34;
inline constexpr std::uint8_t kDatay1 = 0x35;
inline constexpr std::uint8_t kDataz0 = 0x36;
inline constexpr std::uint8_t kDataz1 = 0x37;
inline constexpr std::uint8_t kFifoCtl = 0x38;     ///< R/W, reset 0x00
inline constexpr std::uint8_t kFifoStatus = 0x39;  ///< R, reset 0x00
inline constexpr std::uint8_t kLastRegister = 0x39;
/// DATAX0..DATAZ1.
inline constexpr std::size_t kDataBytes = 6;

// --- Power-on values (Table 19, "Reset Value") -------------------------------
inline constexpr std::uint8_t kIdentityValue = 0xE5;   ///< DEVID
inline constexpr std::uint8_t kBwRateReset = 0x0A;     ///< 100 Hz, normal power
inline constexpr std::uint8_t kIntSourceReset = 0x02;  ///< watermark (samples = 0)
inline constexpr std::uint8_t kDataFormatReset = 0x00;
inline constexpr std::uint8_t kPowerCtlReset = 0x00;  ///< standby

// --- BW_RATE (0x2C, Table 7) ---------------------------------------------------
inline constexpr std::uint8_t kBwRateLowPower = 0x10;
inline constexpr std::uint8_t kBwRateCodeMask = 0x0F;
/// Output data rate of each rate code 0x0..0xF: 3200 Hz / 2^(15 − code).
/// Table 7 prints them rounded (0.10, 0.20, 0.39, 0.78, 1.56, 3.13, 6.25,
/// 12.5, 25, 50, 100, 200, 400, 800, 1600, 3200 Hz).
inline constexpr float kRateHz[16] = {0.09765625F, 0.1953125F, 0.390625F, 0.78125F, 1.5625F, 3.125F,
                                      6.25F,       12.5F,      25.0F,     50.0F,    100.0F,  200.0F,
                                      400.0F,      800.0F,     1600.0F,   3200.0F};
inline constexpr std::size_t kRateCount = 16;
/// configure() accepts rates within this factor of the table's ends.
inline constexpr float kRateTolerance = 1.5F;

// --- POWER_CTL (0x2D) ------------------------------------------------------------
inline constexpr std::uint8_t kPowerCtlLink = 0x20;
inline constexpr std::uint8_t kPowerCtlAutoSleep = 0x10;
inline constexpr std::uint8_t kPowerCtlMeasure = 0x08;
inline constexpr std::uint8_t kPowerCtlSleep = 0x04;
inline constexpr std::uint8_t kPowerCtlWakeupMask = 0x03;  ///< 8, 4, 2, 1 Hz in sleep

// --- INT_ENABLE / INT_MAP / INT_SOURCE (0x2E..0x30) --------------------------
inline constexpr std::uint8_t kIntDataReady = 0x80;
inline constexpr std::uint8_t kIntSingleTap = 0x40;
inline constexpr std::uint8_t kIntDoubleTap = 0x20;
inline constexpr std::uint8_t kIntActivity = 0x10;
inline constexpr std::uint8_t kIntInactivity = 0x08;
inline constexpr std::uint8_t kIntFreeFall = 0x04;
inline constexpr std::uint8_t kIntWatermark = 0x02;
inline constexpr std::uint8_t kIntOverrun = 0x01;

// --- DATA_FORMAT (0x31) --------------------------------------------------------
inline constexpr std::uint8_t kDataFormatSelfTest = 0x80;
inline constexpr std::uint8_t kDataFormatSpi3Wire = 0x40;
inline constexpr std::uint8_t kDataFormatIntInvert = 0x20;  ///< 1: interrupts active low
inline constexpr std::uint8_t kDataFormatFullRes = 0x08;
inline constexpr std::uint8_t kDataFormatJustify = 0x04;  ///< 1: left-justified (MSB)
inline constexpr std::uint8_t kDataFormatRangeMask = 0x03;
/// Range bits 0..3 → ±2, ±4, ±8, ±16 g (Table 21).
inline constexpr std::uint8_t kRangesG[4] = {2, 4, 8, 16};

// --- FIFO_CTL (0x38) / FIFO_STATUS (0x39) ------------------------------------
inline constexpr std::uint8_t kFifoModeMask = 0xC0;
inline constexpr std::uint8_t kFifoModeBypass = 0x00;
inline constexpr std::uint8_t kFifoModeFifo = 0x40;
inline constexpr std::uint8_t kFifoModeStream = 0x80;
inline constexpr std::uint8_t kFifoModeTrigger = 0xC0;
inline constexpr std::uint8_t kFifoTriggerInt2 = 0x20;
inline constexpr std::uint8_t kFifoSamplesMask = 0x1F;
inline constexpr std::uint8_t kFifoStatusTrigger = 0x80;
inline constexpr std::uint8_t kFifoEntriesMask = 0x3F;
/// 32 levels ("FIFO").
inline constexpr std::size_t kFifoDepth = 32;
/// Watermark level configure() programs in stream mode (interrupt not used).
inline constexpr std::uint8_t kFifoWatermark = 16;
/// At least 5 µs between the end of a data-register read and the next read
/// of the FIFO or FIFO_STATUS ("Retrieving Data from FIFO").
inline constexpr std::chrono::microseconds kFifoPopDelay{5};

// --- Scale and self-test -----------------------------------------------------
/// Full resolution: 256 LSB/g (3.9 mg/LSB) on every range (Table 1).
inline constexpr double kGPerCountFullRes = 1.0 / 256.0;
/// 1 g in full-resolution counts, for the self-test limits below.
inline constexpr float kCountsPerG = 256.0F;
/// Self-test output change limits in full-resolution LSB, X, Y, Z, for
/// VS = 2.5 V, TA = 25 °C, VDD I/O = 1.8 V (Table 15; Table 1 gives the same
/// in g: X 0.20..2.10, Y −2.10..−0.20, Z 0.30..3.40 g).
inline constexpr float kSelfTestMinLsb[3] = {50.0F, -540.0F, 75.0F};
inline constexpr float kSelfTestMaxLsb[3] = {540.0F, -50.0F, 875.0F};
/// Self-test conditions: 100 Hz (the limits hold at 100..800 Hz and
/// 3200 Hz, "Self-Test"), ±16 g full resolution (DATA_FORMAT 0x0B).
inline constexpr std::uint8_t kSelfTestRateCode = 0x0A;
inline constexpr std::uint8_t kSelfTestRangeBits = 0x03;
/// Samples averaged with self-test off and on.
inline constexpr int kSelfTestSamples = 16;
/// Output settles 4 τ after SELF_TEST changes (Table 1, note on the self-test
/// output change, τ = 1/ODR); the turn-on time is 1.1 ms + 1/ODR. The
/// driver waits 5 τ plus 2 ms, then discards one sample.
inline constexpr std::chrono::microseconds kSelfTestSettle{52000};

}  // namespace adxl345_reg

class Adxl345 final : public Accelerometer {
 public:
  Adxl345(RegisterBus& bus, Clock& clock) noexcept
      : Accelerometer(kMessages), bus_(&bus), clock_(&clock) {}

  /// The BW_RATE rate code `rate_hz` maps to (nearest by ratio), or −1 when
  /// it is not finite and positive or beyond the table by more than
  /// kRateTolerance.
  static constexpr int nearest_rate_code(float rate_hz) noexcept {
    using adxl345_reg::kRateHz;
    if (!(rate_hz > 0.0F)) return -1;  // also NaN
    if (rate_hz < kRateHz[0] / adxl345_reg::kRateTolerance) return -1;
    if (!(rate_hz <= kRateHz[adxl345_reg::kRateCount - 1] * adxl345_reg::kRateTolerance)) {
      return -1;  // also +inf
    }
    int best = 0;
    float best_ratio = 0.0F;
    for (std::size_t code = 0; code < adxl345_reg::kRateCount; ++code) {
      const float r = kRateHz[code];
      const float ratio = rate_hz > r ? rate_hz / r : r / rate_hz;
      if (code == 0 || ratio < best_ratio) {
        best = static_cast<int>(code);
        best_ratio = ratio;
      }
    }
    return best;
  }

 private:
  static constexpr RefusalMessages kMessages{"adxl345: configure() first", "adxl345: FIFO off",
                                             "adxl345: null output", "adxl345: no FIFO buffer",
                                             "adxl345: no thermometer"};

  ChipId do_chip() const noexcept override { return ChipId::kAdxl345; }

  Status do_probe() noexcept override {
    std::uint8_t id = 0;
    ACCELCAL_TRY(read_regs(adxl345_reg::kDevid, &id, 1));
    identity_ = id;
    if (id != adxl345_reg::kIdentityValue) {
      return Status(StatusCode::kUnavailable, "adxl345: DEVID is not 0xE5 (wrong chip or wiring)");
    }
    return Status::Ok();
  }

  std::uint8_t do_identity_read() const noexcept override { return identity_; }

  Status do_configure(const AccelConfig& config) noexcept override {
    const int range_bits = range_bits_of(config.range_g);
    if (range_bits < 0) {
      return Status(StatusCode::kInvalidArgument, "adxl345: range must be 2, 4, 8 or 16 g");
    }
    const int code = nearest_rate_code(config.rate_hz);
    if (code < 0) {
      return Status(StatusCode::kInvalidArgument, "adxl345: rate outside 0.1..3200 Hz");
    }
    const auto rate_code = static_cast<std::uint8_t>(code);
    const auto format = static_cast<std::uint8_t>(adxl345_reg::kDataFormatFullRes |
                                                  static_cast<std::uint8_t>(range_bits));
    ACCELCAL_TRY(apply(rate_code, format, config.data_ready_interrupt, config.fifo));
    rate_code_ = rate_code;
    data_format_ = format;
    return Status::Ok();
  }

  Result<bool> do_data_ready() noexcept override {
    std::uint8_t source = 0;
    // INT_SOURCE D7: DATA_READY; reading INT_SOURCE does not clear it (the
    // data-register read does, "Register 0x30—INT_SOURCE").
    ACCELCAL_TRY(read_regs(adxl345_reg::kIntSource, &source, 1));
    return (source & adxl345_reg::kIntDataReady) != 0;
  }

  Status do_read(RawSample& out) noexcept override { return read_sample(&out); }

  Result<std::size_t> do_read_fifo(RawSample* out, std::size_t capacity) noexcept override {
    std::uint8_t status = 0;
    ACCELCAL_TRY(read_regs(adxl345_reg::kFifoStatus, &status, 1));
    // FIFO_STATUS D5:D0: entries stored ("Register 0x39—FIFO_STATUS").
    std::size_t entries = status & adxl345_reg::kFifoEntriesMask;
    if (entries > capacity) entries = capacity;
    for (std::size_t i = 0; i < entries; ++i) {
      // One burst of the six data bytes pops one level.
      ACCELCAL_TRY(read_sample(&out[i]));
      clock_->sleep_for(adxl345_reg::kFifoPopDelay);
    }
    return entries;
  }

  Status do_self_test(SelfTestReport& report) noexcept override {
    const AccelConfig saved = config();
    float off[3] = {0.0F, 0.0F, 0.0F};
    float on[3] = {0.0F, 0.0F, 0.0F};
    const Status measured = run_self_test(off, on);
    // Restore the configuration whatever happened (best effort after a
    // bus failure; the first failure is the one reported).
    const Status restored = configure(saved);
    ACCELCAL_TRY(measured);
    ACCELCAL_TRY(restored);
    bool passed = true;
    for (int axis = 0; axis < 3; ++axis) {
      const float change = (on[axis] - off[axis]) / adxl345_reg::kCountsPerG;
      const float lo = adxl345_reg::kSelfTestMinLsb[axis] / adxl345_reg::kCountsPerG;
      const float hi = adxl345_reg::kSelfTestMaxLsb[axis] / adxl345_reg::kCountsPerG;
      report.change_g[axis] = change;
      report.min_g[axis] = lo;
      report.max_g[axis] = hi;
      if (!(change >= lo && change <= hi)) passed = false;
    }
    report.passed = passed;
    if (!passed) {
      return Status(StatusCode::kOutOfRange,
                    "adxl345: self-test change outside the data sheet's limits (VS = 2.5 V)");
    }
    return Status::Ok();
  }

  Status do_verify_configuration() noexcept override {
    std::uint8_t format = 0;
    ACCELCAL_TRY(read_regs(adxl345_reg::kDataFormat, &format, 1));
    // configure() always sets FULL_RES, so the power-on 0x00 means a reset.
    if (format == adxl345_reg::kDataFormatReset) {
      return Status(StatusCode::kFailedPrecondition, "adxl345: configuration lost (chip reset?)");
    }
    if (format != data_format_) {
      return Status(StatusCode::kFailedPrecondition,
                    "adxl345: DATA_FORMAT changed behind the driver");
    }
    return Status::Ok();
  }

  double do_g_per_count() const noexcept override { return adxl345_reg::kGPerCountFullRes; }
  float do_rate_hz() const noexcept override { return adxl345_reg::kRateHz[rate_code_]; }
  /// Full resolution: 10 bits at ±2 g, one more per range step (Table 1).
  OutputLimits do_output_limits() const noexcept override {
    const std::uint8_t range_g = config().range_g;
    const auto range_bits = static_cast<unsigned>(range_bits_of(range_g));
    return output_limits_of(10U + range_bits, std::int32_t{range_g} * 256);
  }
  std::size_t do_fifo_capacity() const noexcept override { return adxl345_reg::kFifoDepth; }

  static constexpr int range_bits_of(std::uint8_t range_g) noexcept {
    for (int i = 0; i < 4; ++i) {
      if (adxl345_reg::kRangesG[i] == range_g) return i;
    }
    return -1;
  }

  Status read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept {
    std::uint8_t first = reg;
    if (bus_->kind() == BusKind::kSpi) {
      const unsigned multi = n > 1 ? unsigned{adxl345_reg::kSpiMultiByte} : 0U;
      first = static_cast<std::uint8_t>(unsigned{adxl345_reg::kSpiRead} | multi |
                                        (unsigned{reg} & unsigned{adxl345_reg::kSpiAddressMask}));
    }
    return bus_->read_registers(first, out, n, kDriverBusTimeout);
  }

  Status write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
    std::uint8_t first = reg;
    if (bus_->kind() == BusKind::kSpi) {
      // R/W = 0 (write), MB = 0 (one byte).
      first = static_cast<std::uint8_t>(unsigned{reg} & unsigned{adxl345_reg::kSpiAddressMask});
    }
    return bus_->write_registers(first, &value, 1, kDriverBusTimeout);
  }

  /// One burst of DATAX0..DATAZ1: little-endian pairs, right-justified and
  /// sign-extended in full resolution ("Register 0x32 to Register 0x37").
  Status read_sample(RawSample* out) noexcept {
    std::uint8_t b[adxl345_reg::kDataBytes] = {};
    ACCELCAL_TRY(read_regs(adxl345_reg::kDatax0, b, adxl345_reg::kDataBytes));
    out->x = to_int16(b[0], b[1]);
    out->y = to_int16(b[2], b[3]);
    out->z = to_int16(b[4], b[5]);
    return Status::Ok();
  }

  static std::int16_t to_int16(std::uint8_t lo, std::uint8_t hi) noexcept {
    const auto u = static_cast<std::uint16_t>((static_cast<unsigned>(hi) << 8U) | lo);
    // Two's complement without relying on implementation-defined narrowing.
    return u >= 0x8000U ? static_cast<std::int16_t>(static_cast<int>(u) - 0x10000)
                        : static_cast<std::int16_t>(u);
  }

  /// The configuration sequence (the data sheet recommends configuring in
  /// standby and enabling measurement last, "Power Sequencing" / POWER_CTL).
  Status apply(std::uint8_t rate_code, std::uint8_t format, bool data_ready_int,
               bool fifo) noexcept {
    using namespace adxl345_reg;
    ACCELCAL_TRY(write_reg(kPowerCtl, 0x00));            // standby
    ACCELCAL_TRY(write_reg(kIntEnable, 0x00));           // no interrupts meanwhile
    ACCELCAL_TRY(write_reg(kFifoCtl, kFifoModeBypass));  // empties the FIFO
    ACCELCAL_TRY(write_reg(kBwRate, rate_code));         // normal power
    ACCELCAL_TRY(write_reg(kDataFormat, format));
    // INT_MAP before INT_ENABLE (Register 0x2E note): 0 routes all to INT1.
    ACCELCAL_TRY(write_reg(kIntMap, 0x00));
    if (fifo) {
      const auto ctl = static_cast<std::uint8_t>(kFifoModeStream | kFifoWatermark);
      ACCELCAL_TRY(write_reg(kFifoCtl, ctl));
    }
    ACCELCAL_TRY(write_reg(kPowerCtl, kPowerCtlMeasure));
    // Discard stale data: the read clears DATA_READY. Only then is the
    // interrupt enabled, so INT1 (level-triggered) rises on the first fresh
    // sample and not at once for an old one (the first sample comes 1.1 ms
    // + 1/ODR after Measure, Table 1 "Turn-On Time").
    RawSample stale;
    ACCELCAL_TRY(read_sample(&stale));
    if (data_ready_int) return write_reg(kIntEnable, kIntDataReady);
    return Status::Ok();
  }

  /// Waits (polling INT_SOURCE, sleeping on the clock) for a sample newer
  /// than the last read and reads it.
  Status read_fresh(RawSample* out, std::chrono::microseconds period) noexcept {
    const std::chrono::microseconds poll = period / 8;
    for (int attempt = 0; attempt < 40; ++attempt) {
      std::uint8_t source = 0;
      ACCELCAL_TRY(read_regs(adxl345_reg::kIntSource, &source, 1));
      if ((source & adxl345_reg::kIntDataReady) != 0) return read_sample(out);
      clock_->sleep_for(poll);
    }
    return Status(StatusCode::kDeadlineExceeded, "adxl345: no new sample during self-test");
  }

  Status average(float mean[3], std::chrono::microseconds period) noexcept {
    long sum[3] = {0, 0, 0};
    RawSample sample;
    ACCELCAL_TRY(read_sample(&sample));  // discard the settling one
    for (int i = 0; i < adxl345_reg::kSelfTestSamples; ++i) {
      ACCELCAL_TRY(read_fresh(&sample, period));
      sum[0] += sample.x;
      sum[1] += sample.y;
      sum[2] += sample.z;
    }
    for (int axis = 0; axis < 3; ++axis) {
      mean[axis] =
          static_cast<float>(sum[axis]) / static_cast<float>(adxl345_reg::kSelfTestSamples);
    }
    return Status::Ok();
  }

  /// "Self-Test": ±16 g full resolution at 100 Hz, normal power, FIFO
  /// bypassed, interrupts off; averages with SELF_TEST off, then on.
  Status run_self_test(float off[3], float on[3]) noexcept {
    using namespace adxl345_reg;
    const auto format = static_cast<std::uint8_t>(kDataFormatFullRes | kSelfTestRangeBits);
    const auto format_st = static_cast<std::uint8_t>(format | kDataFormatSelfTest);
    const std::chrono::microseconds period{10000};  // 100 Hz
    ACCELCAL_TRY(apply(kSelfTestRateCode, format, false, false));
    clock_->sleep_for(kSelfTestSettle);
    ACCELCAL_TRY(average(off, period));
    ACCELCAL_TRY(write_reg(kDataFormat, format_st));
    clock_->sleep_for(kSelfTestSettle);
    ACCELCAL_TRY(average(on, period));
    return write_reg(kDataFormat, format);
  }

  RegisterBus* bus_;
  Clock* clock_;
  std::uint8_t identity_ = 0;
  std::uint8_t rate_code_ = adxl345_reg::kBwRateReset;
  std::uint8_t data_format_ = adxl345_reg::kDataFormatReset;
};

}  // namespace accelcal
