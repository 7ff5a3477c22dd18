// SPDX-License-Identifier: MIT
// accelcal: Lis3dh, the Accelerometer driver of the STMicroelectronics LIS3DH
// (cited below as "DS": data sheet DocID17530 Rev 2; self-test per AN3308).
// What it writes, data layout, self-test: docs/drivers.md, "LIS3DH".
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

namespace lis3dh_reg {

// --- Bus (DS section 6) ------------------------------------------------------
/// 7-bit I2C slave address with SDO/SA0 low (DS 6.1.1, I2C operation: 0011000b).
inline constexpr std::uint8_t kDefaultI2cAddress = 0x18;
/// With SDO/SA0 high (0011001b).
inline constexpr std::uint8_t kAlternateI2cAddress = 0x19;
/// I2C: SUB(7) set auto-increments the sub-address in a multi-byte transfer
/// (DS 6.1.1).
inline constexpr std::uint8_t kI2cAutoIncrement = 0x80;
/// SPI: bit 0 of the first byte (MSB first) is RW (1 = read), bit 1 is MS
/// (1 = auto-increment) (DS 6.2, SPI bus interface).
inline constexpr std::uint8_t kSpiRead = 0x80;
inline constexpr std::uint8_t kSpiAutoIncrement = 0x40;
/// SPI clock polarity and phase: the clock idles high, data are captured on
/// the rising edge: mode 3 (DS 6.2); SPC at most 10 MHz (DS 2.4.1, SPI timing).
inline constexpr std::uint8_t kSpiMode = 3;
inline constexpr std::uint32_t kSpiMaxHz = 10000000;

// --- Register addresses (DS section 7, register address map) -----------------
inline constexpr std::uint8_t kStatusRegAux = 0x07;
inline constexpr std::uint8_t kOutAdc1L = 0x08;
inline constexpr std::uint8_t kOutAdc3L = 0x0C;
inline constexpr std::uint8_t kOutAdc3H = 0x0D;
inline constexpr std::uint8_t kWhoAmI = 0x0F;
inline constexpr std::uint8_t kCtrlReg0 = 0x1E;
inline constexpr std::uint8_t kTempCfgReg = 0x1F;
inline constexpr std::uint8_t kCtrlReg1 = 0x20;
inline constexpr std::uint8_t kCtrlReg2 = 0x21;
inline constexpr std::uint8_t kCtrlReg3 = 0x22;
inline constexpr std::uint8_t kCtrlReg4 = 0x23;
inline constexpr std::uint8_t kCtrlReg5 = 0x24;
inline constexpr std::uint8_t kCtrlReg6 = 0x25;
inline constexpr std::uint8_t kReference = 0x26;
inline constexpr std::uint8_t kStatusReg = 0x27;
inline constexpr std::uint8_t kOutXL = 0x28;
inline constexpr std::uint8_t kOutXH = 0x29;
inline constexpr std::uint8_t kOutYL = 0x2A;
inline constexpr std::uint8_t kOutYH = 0x2B;
inline constexpr std::uint8_t kOutZL = 0x2C;
inline constexpr std::uint8_t kOutZH = 0x2D;
inline constexpr std::uint8_t kFifoCtrlReg = 0x2E;
inline constexpr std::uint8_t kFifoSrcReg = 0x2F;
inline constexpr std::uint8_t kInt1Cfg = 0x30;
inline constexpr std::uint8_t kInt1Src = 0x31;
inline constexpr std::uint8_t kInt2Src = 0x35;
inline constexpr std::uint8_t kClickSrc = 0x39;
inline constexpr std::uint8_t kActDur = 0x3F;
/// Registers 0x00..0x3F exist on the bus (0x00-0x06 and 0x10-0x1D reserved).
inline constexpr std::size_t kRegisterCount = 0x40;

/// WHO_AM_I reads 0x33 (DS section 8, WHO_AM_I (0Fh)).
inline constexpr std::uint8_t kIdentityValue = 0x33;

// --- Power-on values (DS section 7, register address map, "Default") ---------
inline constexpr std::uint8_t kCtrlReg0Default = 0x10;
/// Power-down, X, Y and Z enabled.
inline constexpr std::uint8_t kCtrlReg1Default = 0x07;

// --- CTRL_REG1 (DS section 8, CTRL_REG1 (20h)) -------------------------------
inline constexpr std::uint8_t kOdrShift = 4;
inline constexpr std::uint8_t kOdrMask = 0xF0;
inline constexpr std::uint8_t kLpEn = 0x08;
inline constexpr std::uint8_t kZen = 0x04;
inline constexpr std::uint8_t kYen = 0x02;
inline constexpr std::uint8_t kXen = 0x01;
inline constexpr std::uint8_t kXyzEnable = kXen | kYen | kZen;

/// One output data rate of CTRL_REG1 ODR[3:0] (DS, CTRL_REG1 data
/// rate configuration table).
struct RateCode {
  float hz;
  std::uint8_t code;
};
/// The rates of normal and high-resolution mode (same table): 1.344 kHz is
/// code 1001 with LPen = 0; the low-power-only rates (1.6 kHz with code
/// 1000, 5.376 kHz with code 1001 and LPen = 1) are not offered, because the
/// driver always runs in high-resolution mode.
inline constexpr RateCode kRates[] = {
    {1.0F, 0x1},   {10.0F, 0x2},  {25.0F, 0x3},  {50.0F, 0x4},
    {100.0F, 0x5}, {200.0F, 0x6}, {400.0F, 0x7}, {1344.0F, 0x9},
};
inline constexpr std::size_t kRateCount = sizeof(kRates) / sizeof(kRates[0]);
/// A requested rate may lie this factor beyond the table's ends (and is
/// then clamped to the end); further out it is rejected.
inline constexpr float kRateTolerance = 1.5F;
/// ODR code of low-power 1.6 kHz, and of 1.344 kHz / low-power 5.376 kHz.
inline constexpr std::uint8_t kOdrCodeLowPower1600 = 0x8;
inline constexpr std::uint8_t kOdrCode1344 = 0x9;

// --- CTRL_REG3 (DS section 8, CTRL_REG3 (22h)) -------------------------------
/// ZYXDA (new data) interrupt on INT1.
inline constexpr std::uint8_t kI1Zyxda = 0x10;

// --- CTRL_REG4 (DS section 8, CTRL_REG4 (23h)) -------------------------------
inline constexpr std::uint8_t kBdu = 0x80;
inline constexpr std::uint8_t kBle = 0x40;
inline constexpr std::uint8_t kFsShift = 4;
inline constexpr std::uint8_t kFsMask = 0x30;
inline constexpr std::uint8_t kHr = 0x08;
inline constexpr std::uint8_t kStMask = 0x06;
/// ST[1:0] = 01: self-test 0 (positive direction on every axis).
inline constexpr std::uint8_t kSelfTest0 = 0x02;
/// ST[1:0] = 10: self-test 1 (negative direction).
inline constexpr std::uint8_t kSelfTest1 = 0x04;
inline constexpr std::uint8_t kSim = 0x01;

/// The full scales, FS[1:0] = 00..11 (DS, CTRL_REG4 description).
inline constexpr std::uint8_t kRangesG[] = {2, 4, 8, 16};
inline constexpr std::size_t kRangeCount = sizeof(kRangesG) / sizeof(kRangesG[0]);
/// Sensitivity in mg/digit in high-resolution mode, per FS (DS Table 4, So).
inline constexpr double kHrSensitivityMg[] = {1.0, 2.0, 4.0, 12.0};
/// The full scale in high-resolution counts, per FS: 2 g / 1 mg ... 16 g /
/// 12 mg, rounded down (1333 of the 12 bits' 2047 at ±16 g). The data sheet
/// gives the full scale, not the code at which a chip's output stops; taken
/// as the limit, a reading beyond it (up to 2047) is flagged as saturated,
/// which errs on the safe side.
inline constexpr std::int32_t kHrFullScaleCounts[] = {2000, 2000, 2000, 1333};
/// In normal (10-bit) mode (DS Table 4 and 3.2.1).
inline constexpr double kNormalSensitivityMg[] = {4.0, 8.0, 16.0, 48.0};
/// In low-power (8-bit) mode (DS 3.2.1).
inline constexpr double kLowPowerSensitivityMg[] = {16.0, 32.0, 64.0, 192.0};
/// Left justification: unused low bits of the 16-bit output word in
/// high-resolution (12-bit), normal (10-bit) and low-power (8-bit) mode.
inline constexpr unsigned kHrShift = 4;
inline constexpr unsigned kNormalShift = 6;
inline constexpr unsigned kLowPowerShift = 8;

// --- CTRL_REG5 (DS section 8, CTRL_REG5 (24h)) -------------------------------
inline constexpr std::uint8_t kBoot = 0x80;
inline constexpr std::uint8_t kFifoEn = 0x40;

// --- CTRL_REG6 (DS section 8, CTRL_REG6 (25h)) -------------------------------
/// INT_POLARITY: 1 = interrupts active low. The driver leaves it 0.
inline constexpr std::uint8_t kIntPolarity = 0x02;

// --- STATUS_REG (DS section 8, STATUS_REG (27h)) -----------------------------
inline constexpr std::uint8_t kZyxor = 0x80;
inline constexpr std::uint8_t kZyxda = 0x08;
inline constexpr std::uint8_t kZda = 0x04;
inline constexpr std::uint8_t kYda = 0x02;
inline constexpr std::uint8_t kXda = 0x01;

// --- FIFO_CTRL_REG (2Eh), FIFO_SRC_REG (2Fh) (DS section 8; AN3308 "FIFO") ---
inline constexpr std::uint8_t kFifoModeMask = 0xC0;
inline constexpr std::uint8_t kFifoBypass = 0x00;
inline constexpr std::uint8_t kFifoFifoMode = 0x40;
inline constexpr std::uint8_t kFifoStream = 0x80;
inline constexpr std::uint8_t kFifoStreamToFifo = 0xC0;
inline constexpr std::uint8_t kFifoWtm = 0x80;
inline constexpr std::uint8_t kFifoOvrn = 0x40;
inline constexpr std::uint8_t kFifoEmpty = 0x20;
inline constexpr std::uint8_t kFifoFssMask = 0x1F;
/// 32 levels of X, Y, Z (DS, features and FIFO description). FSS[4:0]
/// counts 0..31; OVRN_FIFO says all 32 are filled (AN3308, FIFO_SRC_REG).
inline constexpr std::size_t kFifoDepth = 32;

// --- TEMP_CFG_REG (DS section 8, TEMP_CFG_REG (1Fh)) -------------------------
inline constexpr std::uint8_t kAdcEn = 0x80;
inline constexpr std::uint8_t kTempEn = 0x40;

// --- Self-test (DS 3.2.2, Table 4; AN3308, "Self-test") ----------------------
/// The output change limits, Vst, in LSb at FS = ±2 g in normal (10-bit)
/// mode: 17..360 LSb at 4 mg/LSb (DS Table 4 gives LSb; the 10-bit mode is
/// the one of AN3308's procedure and ST's reference code).
inline constexpr int kSelfTestMinLsb = 17;
inline constexpr int kSelfTestMaxLsb = 360;
inline constexpr float kSelfTestMinG = 0.068F;  // 17 LSb x 4 mg
inline constexpr float kSelfTestMaxG = 1.440F;  // 360 LSb x 4 mg
/// The procedure's rate (50 Hz), settling time after each mode change
/// (90 ms), and number of averaged samples (5, after one discarded).
inline constexpr std::uint8_t kSelfTestOdrCode = 0x4;
inline constexpr std::chrono::microseconds kSelfTestSettle{90000};
inline constexpr int kSelfTestSamples = 5;

}  // namespace lis3dh_reg

class Lis3dh final : public Accelerometer {
 public:
  Lis3dh(RegisterBus& bus, Clock& clock) noexcept
      : Accelerometer(kMessages), bus_(&bus), clock_(&clock) {}

  /// The first byte for a read of `n` bytes at `reg` on `kind`
  /// (register_bus.hpp table; DS 6.1.1 and 6.2).
  static constexpr std::uint8_t read_first(BusKind kind, std::uint8_t reg, std::size_t n) noexcept {
    if (kind == BusKind::kSpi) {
      return static_cast<std::uint8_t>(lis3dh_reg::kSpiRead |
                                       (n > 1 ? lis3dh_reg::kSpiAutoIncrement : 0U) | reg);
    }
    return static_cast<std::uint8_t>((n > 1 ? lis3dh_reg::kI2cAutoIncrement : 0U) | reg);
  }
  /// The first byte for a write of `n` bytes at `reg`.
  static constexpr std::uint8_t write_first(BusKind kind, std::uint8_t reg,
                                            std::size_t n) noexcept {
    if (kind == BusKind::kSpi) {
      return static_cast<std::uint8_t>((n > 1 ? lis3dh_reg::kSpiAutoIncrement : 0U) | reg);
    }
    return static_cast<std::uint8_t>((n > 1 ? lis3dh_reg::kI2cAutoIncrement : 0U) | reg);
  }

  /// The table rate nearest to `hz` (by ratio), or false when `hz` is not
  /// positive or lies more than kRateTolerance beyond the table's ends.
  static bool nearest_rate(float hz, std::size_t* index) noexcept {
    using namespace lis3dh_reg;
    if (!(hz > 0.0F)) return false;  // also NaN
    if (hz < kRates[0].hz / kRateTolerance) return false;
    if (!(hz <= kRates[kRateCount - 1].hz * kRateTolerance)) return false;  // also +inf
    std::size_t best = 0;
    float best_ratio = 0.0F;
    for (std::size_t i = 0; i < kRateCount; ++i) {
      const float r = kRates[i].hz > hz ? kRates[i].hz / hz : hz / kRates[i].hz;
      if (i == 0 || r < best_ratio) {
        best = i;
        best_ratio = r;
      }
    }
    *index = best;
    return true;
  }

 private:
  static constexpr RefusalMessages kMessages{
      "lis3dh: configure() first", "lis3dh: FIFO off", "lis3dh: null output",
      "lis3dh: no FIFO buffer", "lis3dh: temperature sensor is relative only (no absolute offset)"};

  ChipId do_chip() const noexcept override { return ChipId::kLis3dh; }

  Status do_probe() noexcept override {
    std::uint8_t id = 0;
    ACCELCAL_TRY(read_regs(lis3dh_reg::kWhoAmI, &id, 1));
    identity_ = id;
    if (id != lis3dh_reg::kIdentityValue) {
      return Status(StatusCode::kUnavailable, "lis3dh: WHO_AM_I is not 0x33 (wrong chip?)");
    }
    return Status::Ok();
  }
  std::uint8_t do_identity_read() const noexcept override { return identity_; }

  Status do_configure(const AccelConfig& config) noexcept override {
    std::uint8_t fs = 0;
    if (!range_code(config.range_g, &fs)) {
      return Status(StatusCode::kInvalidArgument, "lis3dh: range must be 2, 4, 8 or 16 g");
    }
    std::size_t rate_index = 0;
    if (!nearest_rate(config.rate_hz, &rate_index)) {
      return Status(StatusCode::kInvalidArgument, "lis3dh: rate outside 1..1344 Hz");
    }
    using namespace lis3dh_reg;
    const auto ctrl1 = static_cast<std::uint8_t>(
        static_cast<unsigned>(kRates[rate_index].code << kOdrShift) | kXyzEnable);
    const auto ctrl4 =
        static_cast<std::uint8_t>(kBdu | static_cast<unsigned>(fs << kFsShift) | kHr);
    // Stop measuring while the mode changes (ODR = 0000: power-down).
    ACCELCAL_TRY(write_reg(kCtrlReg1, kXyzEnable));
    // CTRL_REG2 = 0: high-pass filter bypassed (DS, CTRL_REG2).
    ACCELCAL_TRY(write_reg(kCtrlReg2, 0x00));
    ACCELCAL_TRY(write_reg(kCtrlReg3, config.data_ready_interrupt ? kI1Zyxda : 0x00));
    ACCELCAL_TRY(write_reg(kCtrlReg4, ctrl4));
    ACCELCAL_TRY(write_reg(kCtrlReg5, config.fifo ? kFifoEn : 0x00));
    ACCELCAL_TRY(write_reg(kCtrlReg6, 0x00));
    // Bypass mode empties the FIFO; stream mode then keeps the newest 32
    // samples, dropping the oldest (AN3308, "FIFO": bypass and stream modes).
    ACCELCAL_TRY(write_reg(kFifoCtrlReg, kFifoBypass));
    if (config.fifo) {
      ACCELCAL_TRY(write_reg(kFifoCtrlReg, kFifoStream));
    }
    ACCELCAL_TRY(write_reg(kCtrlReg1, ctrl1));
    ctrl1_ = ctrl1;
    ctrl4_ = ctrl4;
    shift_ = kHrShift;
    rate_hz_ = kRates[rate_index].hz;
    g_per_count_ = kHrSensitivityMg[fs] * 1e-3;
    // Discard stale data: one read of the outputs clears ZYXDA, so the
    // level-triggered INT1 can rise again on the next sample.
    std::uint8_t stale[6];
    return read_regs(kOutXL, stale, sizeof(stale));
  }

  Result<bool> do_data_ready() noexcept override {
    std::uint8_t status = 0;
    ACCELCAL_TRY(read_regs(lis3dh_reg::kStatusReg, &status, 1));
    return (status & lis3dh_reg::kZyxda) != 0;
  }

  Status do_read(RawSample& out) noexcept override {
    std::uint8_t b[6];
    ACCELCAL_TRY(read_regs(lis3dh_reg::kOutXL, b, sizeof(b)));
    out = decode(b, shift_);
    return Status::Ok();
  }

  Result<std::size_t> do_read_fifo(RawSample* out, std::size_t capacity) noexcept override {
    using namespace lis3dh_reg;
    std::uint8_t src = 0;
    ACCELCAL_TRY(read_regs(kFifoSrcReg, &src, 1));
    std::size_t level = 0;
    if ((src & kFifoOvrn) != 0) {
      level = kFifoDepth;  // full: FSS cannot count the 32nd level
    } else if ((src & kFifoEmpty) == 0) {
      level = static_cast<std::size_t>(src & kFifoFssMask);
    }
    const std::size_t n = level < capacity ? level : capacity;
    if (n == 0) return std::size_t{0};
    // With the FIFO enabled, auto-increment wraps from OUT_Z_H back to
    // OUT_X_L and each OUT_Z_H read pops one level (AN3308, "Retrieving data
    // from FIFO"): all n samples come in one burst.
    std::uint8_t b[kFifoDepth * 6];
    ACCELCAL_TRY(read_regs(kOutXL, b, n * 6));
    for (std::size_t i = 0; i < n; ++i) out[i] = decode(b + 6 * i, shift_);
    return n;
  }

  /// The procedure of AN3308 for the limits of DS Table 4: ±2 g, normal
  /// (10-bit) mode, 50 Hz, BDU; 90 ms to settle, one sample discarded, five
  /// averaged, first with ST = 00 and then with self-test 0 (ST = 01);
  /// change = on − off must lie in 17..360 LSb (0.068..1.44 g) on every
  /// axis. FIFO and interrupts are off meanwhile; configure() with the saved
  /// configuration restores the rest (and leaves ST = 00).
  Status do_self_test(SelfTestReport& report) noexcept override {
    using namespace lis3dh_reg;
    const AccelConfig saved = config();
    float off[3] = {0.0F, 0.0F, 0.0F};
    float on[3] = {0.0F, 0.0F, 0.0F};
    Status st = self_test_setup();
    if (st.ok()) st = self_test_average(off);
    if (st.ok()) st = write_reg(kCtrlReg4, static_cast<std::uint8_t>(kBdu | kSelfTest0));
    if (st.ok()) st = self_test_average(on);
    // Self-test off first, then the caller's configuration, whatever happened.
    const Status st_off = write_reg(kCtrlReg4, kBdu);
    const Status restored = configure(saved);
    ACCELCAL_TRY(st);
    ACCELCAL_TRY(st_off);
    ACCELCAL_TRY(restored);
    constexpr float kNormalG = 4.0e-3F;  // 4 mg/LSb at ±2 g, normal mode (DS Table 4)
    bool passed = true;
    for (int i = 0; i < 3; ++i) {
      report.change_g[i] = (on[i] - off[i]) * kNormalG;
      report.min_g[i] = kSelfTestMinG;
      report.max_g[i] = kSelfTestMaxG;
      if (!(report.change_g[i] >= kSelfTestMinG && report.change_g[i] <= kSelfTestMaxG)) {
        passed = false;
      }
    }
    report.passed = passed;
    if (!passed) {
      return Status(StatusCode::kOutOfRange, "lis3dh: self-test change outside 17..360 LSb");
    }
    return Status::Ok();
  }

  // No do_has_thermometer(): the LIS3DH's temperature sensor (TEMP_EN, read
  // through ADC3, DS 2.2 Table 5, and 3.2.3) gives only a relative change of
  // about 1 digit/°C with no specified absolute offset, so no degrees Celsius.

  /// Reads CTRL_REG1 and CTRL_REG4 back (one burst would also do, but the
  /// two single reads keep the first bytes simple to check).
  Status do_verify_configuration() noexcept override {
    using namespace lis3dh_reg;
    std::uint8_t ctrl1 = 0;
    ACCELCAL_TRY(read_regs(kCtrlReg1, &ctrl1, 1));
    std::uint8_t ctrl4 = 0;
    ACCELCAL_TRY(read_regs(kCtrlReg4, &ctrl4, 1));
    if (ctrl1 == kCtrlReg1Default || (ctrl1 & kOdrMask) == 0) {
      return Status(StatusCode::kFailedPrecondition, "lis3dh: configuration lost (chip reset?)");
    }
    if (ctrl1 != ctrl1_ || ctrl4 != ctrl4_) {
      return Status(StatusCode::kFailedPrecondition, "lis3dh: configuration registers changed");
    }
    return Status::Ok();
  }

  double do_g_per_count() const noexcept override { return g_per_count_; }
  float do_rate_hz() const noexcept override { return rate_hz_; }
  /// High resolution: 12 bits; at ±16 g its 12 mg/digit reach 1333 counts.
  OutputLimits do_output_limits() const noexcept override {
    std::size_t fs = 0;
    while (fs + 1 < lis3dh_reg::kRangeCount && lis3dh_reg::kRangesG[fs] != config().range_g) ++fs;
    return output_limits_of(16U - lis3dh_reg::kHrShift, lis3dh_reg::kHrFullScaleCounts[fs]);
  }
  std::size_t do_fifo_capacity() const noexcept override { return lis3dh_reg::kFifoDepth; }

  static bool range_code(std::uint8_t range_g, std::uint8_t* fs) noexcept {
    for (std::size_t i = 0; i < lis3dh_reg::kRangeCount; ++i) {
      if (lis3dh_reg::kRangesG[i] == range_g) {
        *fs = static_cast<std::uint8_t>(i);
        return true;
      }
    }
    return false;
  }

  /// One axis: little-endian (BLE = 0), left-justified by `shift` bits,
  /// sign-extended from 16 - shift bits.
  static std::int16_t decode_axis(std::uint8_t lo, std::uint8_t hi, unsigned shift) noexcept {
    const unsigned word = static_cast<unsigned>(hi) << 8U | lo;
    const unsigned bits = 16U - shift;
    std::int32_t v = static_cast<std::int32_t>(word >> shift);
    if ((v & (std::int32_t{1} << (bits - 1U))) != 0) v -= std::int32_t{1} << bits;
    return static_cast<std::int16_t>(v);
  }
  static RawSample decode(const std::uint8_t* b, unsigned shift) noexcept {
    RawSample s;
    s.x = decode_axis(b[0], b[1], shift);
    s.y = decode_axis(b[2], b[3], shift);
    s.z = decode_axis(b[4], b[5], shift);
    return s;
  }

  Status read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept {
    return bus_->read_registers(read_first(bus_->kind(), reg, n), out, n, kDriverBusTimeout);
  }
  Status write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
    return bus_->write_registers(write_first(bus_->kind(), reg, 1), &value, 1, kDriverBusTimeout);
  }

  /// ±2 g, normal mode, 50 Hz, BDU, FIFO bypassed, no interrupts.
  Status self_test_setup() noexcept {
    using namespace lis3dh_reg;
    ACCELCAL_TRY(write_reg(kCtrlReg1, kXyzEnable));
    ACCELCAL_TRY(write_reg(kCtrlReg3, 0x00));
    ACCELCAL_TRY(write_reg(kCtrlReg5, 0x00));
    ACCELCAL_TRY(write_reg(kFifoCtrlReg, kFifoBypass));
    ACCELCAL_TRY(write_reg(kCtrlReg4, kBdu));
    const auto ctrl1 = static_cast<std::uint8_t>(
        static_cast<unsigned>(kSelfTestOdrCode << kOdrShift) | kXyzEnable);
    ACCELCAL_TRY(write_reg(kCtrlReg1, ctrl1));
    shift_ = kNormalShift;
    return Status::Ok();
  }

  /// Waits until ZYXDA is set (polling at a tenth of the 50 Hz period).
  Status wait_new_sample() noexcept {
    const std::chrono::microseconds poll{2000};
    Deadline deadline(*clock_, std::chrono::microseconds(200000));
    for (;;) {
      std::uint8_t status = 0;
      ACCELCAL_TRY(read_regs(lis3dh_reg::kStatusReg, &status, 1));
      if ((status & lis3dh_reg::kZyxda) != 0) return Status::Ok();
      if (deadline.expired()) {
        return Status(StatusCode::kDeadlineExceeded, "lis3dh: no sample during self-test");
      }
      clock_->sleep_for(poll);
    }
  }

  /// Settles, discards one sample and averages kSelfTestSamples (in LSb).
  Status self_test_average(float* avg) noexcept {
    using namespace lis3dh_reg;
    clock_->sleep_for(kSelfTestSettle);
    RawSample s;
    ACCELCAL_TRY(wait_new_sample());
    ACCELCAL_TRY(read(&s));
    std::int32_t sum[3] = {0, 0, 0};
    for (int i = 0; i < kSelfTestSamples; ++i) {
      ACCELCAL_TRY(wait_new_sample());
      ACCELCAL_TRY(read(&s));
      sum[0] += s.x;
      sum[1] += s.y;
      sum[2] += s.z;
    }
    for (int i = 0; i < 3; ++i) {
      avg[i] = static_cast<float>(sum[i]) / static_cast<float>(kSelfTestSamples);
    }
    return Status::Ok();
  }

  RegisterBus* bus_;
  Clock* clock_;
  std::uint8_t identity_ = 0;
  std::uint8_t ctrl1_ = 0;
  std::uint8_t ctrl4_ = 0;
  unsigned shift_ = lis3dh_reg::kHrShift;
  float rate_hz_ = 0.0F;
  double g_per_count_ = 0.0;
};

}  // namespace accelcal
