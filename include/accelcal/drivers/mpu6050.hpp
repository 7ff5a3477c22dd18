// SPDX-License-Identifier: MIT
// accelcal: Mpu6050, the Accelerometer driver of the InvenSense/TDK MPU-6050
// (cited below as [PS] Product Specification rev 3.4, [RM] Register Map rev 4.2).
// What it writes, data-ready and FIFO rules, self-test: docs/drivers.md, "MPU-6050".
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"
#include "accelcal/try.hpp"

namespace accelcal {

namespace mpu6050_reg {

// --- Bus addresses and identity ([PS] 9.2, [RM] 4.32) -----------------------
inline constexpr std::uint8_t kDefaultI2cAddress = 0x68;    ///< AD0 low
inline constexpr std::uint8_t kAlternateI2cAddress = 0x69;  ///< AD0 high
/// WHO_AM_I reads 0x68 whatever AD0 is (bits 6:1 hold 0x34; [RM] 4.32).
inline constexpr std::uint8_t kIdentityValue = 0x68;

// --- Register addresses ([RM] section 3, "Register Map") ---------------------
inline constexpr std::uint8_t kSelfTestX = 0x0D;  ///< XA_TEST[4:2] in 7:5, XG_TEST in 4:0
inline constexpr std::uint8_t kSelfTestY = 0x0E;
inline constexpr std::uint8_t kSelfTestZ = 0x0F;
inline constexpr std::uint8_t kSelfTestA = 0x10;  ///< XA_TEST[1:0] 5:4, YA 3:2, ZA 1:0
inline constexpr std::uint8_t kSmplrtDiv = 0x19;
inline constexpr std::uint8_t kConfig = 0x1A;
inline constexpr std::uint8_t kGyroConfig = 0x1B;
inline constexpr std::uint8_t kAccelConfig = 0x1C;
inline constexpr std::uint8_t kFifoEn = 0x23;
inline constexpr std::uint8_t kI2cMstStatus = 0x36;
inline constexpr std::uint8_t kIntPinCfg = 0x37;
inline constexpr std::uint8_t kIntEnable = 0x38;
inline constexpr std::uint8_t kIntStatus = 0x3A;
inline constexpr std::uint8_t kAccelXoutH = 0x3B;  ///< ..0x40 ACCEL_ZOUT_L
inline constexpr std::uint8_t kTempOutH = 0x41;    ///< TEMP_OUT_L at 0x42
inline constexpr std::uint8_t kGyroXoutH = 0x43;   ///< ..0x48 GYRO_ZOUT_L
inline constexpr std::uint8_t kExtSensData00 = 0x49;
inline constexpr std::uint8_t kExtSensData23 = 0x60;
inline constexpr std::uint8_t kUserCtrl = 0x6A;
inline constexpr std::uint8_t kPwrMgmt1 = 0x6B;
inline constexpr std::uint8_t kPwrMgmt2 = 0x6C;
inline constexpr std::uint8_t kFifoCountH = 0x72;
inline constexpr std::uint8_t kFifoCountL = 0x73;
inline constexpr std::uint8_t kFifoRw = 0x74;
inline constexpr std::uint8_t kWhoAmI = 0x75;
/// The last register of the map.
inline constexpr std::uint8_t kLastRegister = 0x75;

// --- Bits -------------------------------------------------------------------
// CONFIG ([RM] 4.3)
inline constexpr std::uint8_t kDlpfCfgMask = 0x07;
// ACCEL_CONFIG ([RM] 4.5)
inline constexpr std::uint8_t kXaSt = 0x80;
inline constexpr std::uint8_t kYaSt = 0x40;
inline constexpr std::uint8_t kZaSt = 0x20;
inline constexpr std::uint8_t kAfsSelShift = 3;
inline constexpr std::uint8_t kAfsSelMask = 0x18;
// FIFO_EN ([RM] 4.7)
inline constexpr std::uint8_t kTempFifoEn = 0x80;
inline constexpr std::uint8_t kXgFifoEn = 0x40;
inline constexpr std::uint8_t kYgFifoEn = 0x20;
inline constexpr std::uint8_t kZgFifoEn = 0x10;
inline constexpr std::uint8_t kAccelFifoEn = 0x08;
// INT_PIN_CFG ([RM] 4.14)
inline constexpr std::uint8_t kIntLevel = 0x80;    ///< 1: active low
inline constexpr std::uint8_t kIntOpen = 0x40;     ///< 1: open drain
inline constexpr std::uint8_t kLatchIntEn = 0x20;  ///< 1: held until cleared; 0: 50 us pulse
inline constexpr std::uint8_t kIntRdClear = 0x10;  ///< 1: any read clears; 0: INT_STATUS read
// INT_ENABLE and INT_STATUS ([RM] 4.15, 4.16)
inline constexpr std::uint8_t kFifoOflowInt = 0x10;
inline constexpr std::uint8_t kI2cMstInt = 0x08;
inline constexpr std::uint8_t kDataRdyInt = 0x01;
// USER_CTRL ([RM] 4.27)
inline constexpr std::uint8_t kUserFifoEn = 0x40;
inline constexpr std::uint8_t kI2cMstEn = 0x20;
inline constexpr std::uint8_t kFifoReset = 0x04;  ///< resets the FIFO while FIFO_EN = 0
inline constexpr std::uint8_t kI2cMstReset = 0x02;
inline constexpr std::uint8_t kSigCondReset = 0x01;
// PWR_MGMT_1 ([RM] 4.28)
inline constexpr std::uint8_t kDeviceReset = 0x80;
inline constexpr std::uint8_t kSleep = 0x40;
inline constexpr std::uint8_t kCycle = 0x20;
inline constexpr std::uint8_t kTempDis = 0x08;
inline constexpr std::uint8_t kClkSelMask = 0x07;
inline constexpr std::uint8_t kClkSelPllXGyro = 0x01;
/// PWR_MGMT_1 after power-on or DEVICE_RESET: asleep, internal 8 MHz clock.
inline constexpr std::uint8_t kPwrMgmt1PowerOn = 0x40;
// PWR_MGMT_2 ([RM] 4.29)
inline constexpr std::uint8_t kLpWakeCtrlShift = 6;
inline constexpr std::uint8_t kStbyXa = 0x20;
inline constexpr std::uint8_t kStbyYa = 0x10;
inline constexpr std::uint8_t kStbyZa = 0x08;

// --- Ranges ([RM] 4.5, [PS] 6.2) ----------------------------------------------
inline constexpr std::uint8_t kRangesG[4] = {2, 4, 8, 16};  ///< index = AFS_SEL
inline constexpr std::int32_t kCountsPerG[4] = {16384, 8192, 4096, 2048};

// --- Rates ([RM] 4.2, 4.3) ----------------------------------------------------
/// Gyroscope output rate with the DLPF on (DLPF_CFG 1..6); 8 kHz with it off.
inline constexpr float kGyroRateDlpfOnHz = 1000.0F;
inline constexpr float kGyroRateDlpfOffHz = 8000.0F;
/// The accelerometer's own output rate: 1 kHz at most ([RM] 4.2 note).
inline constexpr float kMaxRateHz = 1000.0F;
/// SMPLRT_DIV = 255.
inline constexpr float kMinRateHz = kGyroRateDlpfOnHz / 256.0F;
/// Requests further than this factor outside [kMinRateHz, kMaxRateHz] are
/// refused.
inline constexpr float kRateTolerance = 1.5F;
/// The rate table: the output data rate for a sample-rate divider, DLPF on.
constexpr float rate_for_divider(std::uint8_t smplrt_div) noexcept {
  return kGyroRateDlpfOnHz / (1.0F + static_cast<float>(smplrt_div));
}
/// DLPF_CFG 0..6: accelerometer bandwidth in Hz ([RM] 4.3 table).
inline constexpr float kDlpfAccelBandwidthHz[7] = {260.0F, 184.0F, 94.0F, 44.0F,
                                                   21.0F,  10.0F,  5.0F};

// --- FIFO ([RM] 4.7, 4.31-4.33, [PS] 7.17) ------------------------------------
inline constexpr std::size_t kFifoBytes = 1024;
inline constexpr std::size_t kFifoSampleBytes = 6;  ///< accelerometer X, Y, Z
inline constexpr std::size_t kFifoCapacitySamples = kFifoBytes / kFifoSampleBytes;  // 170

// --- Self-test ([RM] 4.1, [PS] 6.1) --------------------------------------------
inline constexpr std::uint8_t kSelfTestRangeG = 8;
inline constexpr std::uint8_t kSelfTestAfsSel = 2;
inline constexpr float kSelfTestCountsPerG = 4096.0F;
/// The factory trim's span: code 1 → 0.34 g, code 31 → 0.92 g.
inline constexpr float kSelfTestTrimLowG = 0.34F;
inline constexpr float kSelfTestTrimHighG = 0.92F;
/// Allowed change from the factory trim: ±14 %.
inline constexpr float kSelfTestTolerance = 0.14F;
/// The factory trim of a 5-bit accelerometer self-test code, in g at ±8 g
/// (FT/4096 of [RM] 4.1); 0 for code 0 (no trim stored).
inline float factory_trim_g(std::uint8_t code) noexcept {
  if (code == 0) return 0.0F;
  const float exponent = (static_cast<float>(code) - 1.0F) / 30.0F;
  return kSelfTestTrimLowG * std::pow(kSelfTestTrimHighG / kSelfTestTrimLowG, exponent);
}
/// The three 5-bit accelerometer codes from SELF_TEST_X, _Y, _Z, _A.
constexpr void decode_accel_trim(const std::uint8_t regs[4], std::uint8_t codes[3]) noexcept {
  for (int axis = 0; axis < 3; ++axis) {
    const unsigned high = (static_cast<unsigned>(regs[axis]) >> 5) & 0x07U;           // [4:2]
    const unsigned low = (static_cast<unsigned>(regs[3]) >> (4 - 2 * axis)) & 0x03U;  // [1:0]
    codes[axis] = static_cast<std::uint8_t>((high << 2) | low);
  }
}

// --- Thermometer ([RM] 4.18) ---------------------------------------------------
inline constexpr float kTempCountsPerC = 340.0F;
inline constexpr float kTempOffsetC = 36.53F;

// --- Timing ---------------------------------------------------------------------
/// Gyroscope start-up time from sleep, typical 30 ms ([PS] 6.1): the PLL
/// clock source runs from the X gyro.
inline constexpr std::chrono::microseconds kWakeDelay{30000};
/// Settling after switching self-test on or off (the DLPF at 184 Hz
/// settles in a few ms; the data sheet gives no number).
inline constexpr std::chrono::microseconds kSelfTestSettle{20000};
inline constexpr int kSelfTestSamples = 50;

}  // namespace mpu6050_reg

class Mpu6050 final : public Accelerometer {
 public:
  Mpu6050(RegisterBus& bus, Clock& clock) noexcept
      : Accelerometer(kMessages), bus_(bus), clock_(clock) {}

  /// The SMPLRT_DIV and DLPF_CFG configure() chose (0 before configure()).
  std::uint8_t sample_rate_divider() const noexcept { return smplrt_div_; }
  std::uint8_t dlpf_cfg() const noexcept { return dlpf_cfg_; }

  /// Nearest divider of the rate table for `rate_hz` (> 0).
  static std::uint8_t nearest_divider(float rate_hz) noexcept {
    std::uint8_t best = 0;
    float best_err = -1.0F;
    // The table is short (256 entries): scan it, no rounding subtleties.
    for (unsigned d = 0; d <= 255U; ++d) {
      const float err =
          std::fabs(mpu6050_reg::rate_for_divider(static_cast<std::uint8_t>(d)) - rate_hz);
      if (best_err < 0.0F || err < best_err) {
        best_err = err;
        best = static_cast<std::uint8_t>(d);
      }
    }
    return best;
  }
  /// The widest DLPF bandwidth at or below rate/2 (DLPF_CFG 1..6; 6 when
  /// even 5 Hz is too wide).
  static std::uint8_t dlpf_for_rate(float rate_hz) noexcept {
    for (std::uint8_t cfg = 1; cfg <= 6; ++cfg) {
      if (mpu6050_reg::kDlpfAccelBandwidthHz[cfg] <= 0.5F * rate_hz) return cfg;
    }
    return 6;
  }

 private:
  static constexpr RefusalMessages kMessages{"mpu6050: configure() first", "mpu6050: FIFO off",
                                             "mpu6050: null output", "mpu6050: no FIFO buffer",
                                             "mpu6050: no thermometer"};

  ChipId do_chip() const noexcept override { return ChipId::kMpu6050; }

  Status do_probe() noexcept override {
    if (bus_.kind() != BusKind::kI2c) return spi_refused();
    std::uint8_t id = 0;
    ACCELCAL_TRY(read_regs(mpu6050_reg::kWhoAmI, &id, 1));
    identity_ = id;
    if (id != mpu6050_reg::kIdentityValue) {
      return Status(StatusCode::kUnavailable, "mpu6050: wrong WHO_AM_I (expected 0x68)");
    }
    return Status::Ok();
  }
  std::uint8_t do_identity_read() const noexcept override { return identity_; }

  Status do_configure(const AccelConfig& config) noexcept override {
    namespace r = mpu6050_reg;
    if (bus_.kind() != BusKind::kI2c) return spi_refused();
    const int afs = afs_of(config.range_g);
    if (afs < 0) {
      return Status(StatusCode::kInvalidArgument, "mpu6050: range must be 2, 4, 8 or 16 g");
    }
    const float rate = config.rate_hz;
    if (!(rate >= r::kMinRateHz / r::kRateTolerance && rate <= r::kMaxRateHz * r::kRateTolerance)) {
      return Status(StatusCode::kInvalidArgument, "mpu6050: rate outside 3.9..1000 Hz");
    }
    const std::uint8_t div = nearest_divider(rate);
    const float actual = r::rate_for_divider(div);
    const std::uint8_t dlpf = dlpf_for_rate(actual);
    const auto afs_sel = static_cast<std::uint8_t>(afs);
    const auto accel_config = static_cast<std::uint8_t>(afs_sel << r::kAfsSelShift);

    pending_ = false;
    std::uint8_t pwr = 0;
    ACCELCAL_TRY(read_regs(r::kPwrMgmt1, &pwr, 1));
    // Keep the pin quiet while the chip is reconfigured.
    ACCELCAL_TRY(write_reg(r::kIntEnable, 0));
    ACCELCAL_TRY(write_reg(r::kSmplrtDiv, div));
    ACCELCAL_TRY(write_reg(r::kConfig, dlpf));
    ACCELCAL_TRY(write_reg(r::kAccelConfig, accel_config));
    ACCELCAL_TRY(write_reg(r::kIntPinCfg, kIntPinCfgValue));
    // Wake (PLL on the X gyro) and give the gyro its start-up time if it slept.
    ACCELCAL_TRY(write_reg(r::kPwrMgmt1, r::kClkSelPllXGyro));
    if ((pwr & r::kSleep) != 0) clock_.sleep_for(r::kWakeDelay);
    // FIFO: reset it (FIFO_RESET works while USER_CTRL.FIFO_EN = 0, [RM]
    // 4.27), choose what it stores, then enable it (or leave it bypassed).
    ACCELCAL_TRY(write_reg(r::kUserCtrl, r::kFifoReset));
    ACCELCAL_TRY(write_reg(r::kFifoEn, config.fifo ? r::kAccelFifoEn : 0));
    ACCELCAL_TRY(write_reg(r::kUserCtrl, config.fifo ? r::kUserFifoEn : 0));
    // Discard the stale sample: the burst from INT_STATUS clears
    // DATA_RDY_INT, so the next sample is fresh.
    std::uint8_t stale[kStatusAndSampleBytes];
    ACCELCAL_TRY(read_regs(r::kIntStatus, stale, sizeof stale));
    // Enable data-ready last: its first rising edge is then a fresh
    // sample's (enabling it while DATA_RDY_INT was still set from the old
    // configuration would raise the pin at once). Always, not only for
    // data_ready_interrupt: DATA_RDY_INT needs DATA_RDY_EN (see the top).
    ACCELCAL_TRY(write_reg(r::kIntEnable, r::kDataRdyInt));

    afs_sel_ = afs_sel;
    smplrt_div_ = div;
    dlpf_cfg_ = dlpf;
    rate_hz_ = actual;
    g_per_count_ = 1.0 / static_cast<double>(r::kCountsPerG[afs]);
    return Status::Ok();
  }

  Result<bool> do_data_ready() noexcept override {
    if (pending_) return true;
    std::uint8_t status = 0;
    ACCELCAL_TRY(read_regs(mpu6050_reg::kIntStatus, &status, 1));
    if ((status & mpu6050_reg::kDataRdyInt) != 0) pending_ = true;
    return pending_;
  }

  Status do_read(RawSample& out) noexcept override {
    // INT_STATUS and ACCEL_XOUT_H..ACCEL_ZOUT_L in one burst: the sample,
    // and the status read that releases the latched pin.
    std::uint8_t b[kStatusAndSampleBytes];
    ACCELCAL_TRY(read_regs(mpu6050_reg::kIntStatus, b, sizeof b));
    out = decode_sample(b + 1);
    pending_ = false;
    return Status::Ok();
  }

  Result<std::size_t> do_read_fifo(RawSample* out, std::size_t capacity) noexcept override {
    namespace r = mpu6050_reg;
    // INT_STATUS first: releases the latched pin (a sample after this read
    // raises it again), and the drain delivers what data_ready() announced.
    std::uint8_t status = 0;
    ACCELCAL_TRY(read_regs(r::kIntStatus, &status, 1));
    pending_ = false;
    std::uint8_t c[2];
    ACCELCAL_TRY(read_regs(r::kFifoCountH, c, sizeof c));
    std::size_t count = (static_cast<std::size_t>(c[0]) << 8) | c[1];
    if (count > r::kFifoBytes) count = r::kFifoBytes;  // never more than the FIFO holds
    // An overflow cut the oldest sample: drop its remaining bytes.
    const std::size_t partial = count % r::kFifoSampleBytes;
    std::uint8_t buf[kFifoChunkSamples * r::kFifoSampleBytes];
    if (partial > 0) {
      ACCELCAL_TRY(read_regs(r::kFifoRw, buf, partial));
    }
    std::size_t samples = count / r::kFifoSampleBytes;
    if (samples > capacity) samples = capacity;
    std::size_t done = 0;
    while (done < samples) {
      std::size_t chunk = samples - done;
      if (chunk > kFifoChunkSamples) chunk = kFifoChunkSamples;
      ACCELCAL_TRY(read_regs(r::kFifoRw, buf, chunk * r::kFifoSampleBytes));
      for (std::size_t i = 0; i < chunk; ++i) {
        out[done + i] = decode_sample(buf + i * r::kFifoSampleBytes);
      }
      done += chunk;
    }
    return done;
  }

  Status do_self_test(SelfTestReport& report) noexcept override {
    report = SelfTestReport{};
    const AccelConfig saved = config();
    const Status measured = run_self_test(&report);
    // Restore the caller's configuration whatever happened.
    const Status restored = configure(saved);
    ACCELCAL_TRY(measured);
    ACCELCAL_TRY(restored);
    if (!report.passed) {
      return Status(StatusCode::kOutOfRange,
                    "mpu6050: self-test response outside factory trim ±14%");
    }
    return Status::Ok();
  }

  bool do_has_thermometer() const noexcept override { return true; }

  Status do_read_temperature(float& celsius) noexcept override {
    // Asleep (before configure()) the chip does not convert.
    if (!configured()) return Status(StatusCode::kFailedPrecondition, kMessages.not_configured);
    std::uint8_t b[2];
    ACCELCAL_TRY(read_regs(mpu6050_reg::kTempOutH, b, sizeof b));
    const std::int16_t raw = be16(b);
    celsius = static_cast<float>(raw) / mpu6050_reg::kTempCountsPerC + mpu6050_reg::kTempOffsetC;
    return Status::Ok();
  }

  Status do_verify_configuration() noexcept override {
    namespace r = mpu6050_reg;
    std::uint8_t pwr = 0;
    ACCELCAL_TRY(read_regs(r::kPwrMgmt1, &pwr, 1));
    if (pwr == r::kPwrMgmt1PowerOn) {
      return Status(StatusCode::kFailedPrecondition, "mpu6050: configuration lost (chip reset?)");
    }
    std::uint8_t cfg[4];  // SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG
    ACCELCAL_TRY(read_regs(r::kSmplrtDiv, cfg, sizeof cfg));
    if (pwr != r::kClkSelPllXGyro || cfg[0] != smplrt_div_ || cfg[1] != dlpf_cfg_ ||
        cfg[3] != static_cast<std::uint8_t>(afs_sel_ << r::kAfsSelShift)) {
      return Status(StatusCode::kFailedPrecondition,
                    "mpu6050: configuration changed (registers differ from configure())");
    }
    return Status::Ok();
  }

  double do_g_per_count() const noexcept override { return g_per_count_; }
  float do_rate_hz() const noexcept override { return rate_hz_; }
  /// 16-bit outputs; every range's sensitivity fills them (register map 4.17).
  OutputLimits do_output_limits() const noexcept override {
    return output_limits_of(
        16U, std::int32_t{mpu6050_reg::kRangesG[afs_sel_]} * mpu6050_reg::kCountsPerG[afs_sel_]);
  }
  std::size_t do_fifo_capacity() const noexcept override {
    return mpu6050_reg::kFifoCapacitySamples;
  }

  /// Active high, push-pull, latched until INT_STATUS is read (no INT_RD_CLEAR).
  static constexpr std::uint8_t kIntPinCfgValue = mpu6050_reg::kLatchIntEn;
  static constexpr std::size_t kFifoChunkSamples = 32;  // 192 bytes on the stack
  /// INT_STATUS (0x3A) and ACCEL_XOUT_H..ACCEL_ZOUT_L (0x3B..0x40).
  static constexpr std::size_t kStatusAndSampleBytes = 7;

  static Status spi_refused() noexcept {
    return Status(StatusCode::kUnsupported, "mpu6050: I2C only (no SPI interface)");
  }
  /// AFS_SEL of `range_g`, or −1 when the chip has no such range.
  static int afs_of(std::uint8_t range_g) noexcept {
    for (int i = 0; i < 4; ++i) {
      if (mpu6050_reg::kRangesG[i] == range_g) return i;
    }
    return -1;
  }
  static std::int16_t be16(const std::uint8_t* b) noexcept {
    return static_cast<std::int16_t>(
        static_cast<std::uint16_t>((static_cast<unsigned>(b[0]) << 8) | b[1]));
  }
  static RawSample decode_sample(const std::uint8_t* b) noexcept {
    RawSample s;
    s.x = be16(b);
    s.y = be16(b + 2);
    s.z = be16(b + 4);
    return s;
  }

  Status read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept {
    return bus_.read_registers(reg, out, n, kDriverBusTimeout);
  }
  Status write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
    return bus_.write_registers(reg, &value, 1, kDriverBusTimeout);
  }

  /// Waits for DATA_RDY_INT (polling INT_STATUS, sleeping a quarter period
  /// between polls) and reads the sample.
  Status wait_and_read(const float period_s, RawSample* out) noexcept {
    auto poll_us = static_cast<long long>(period_s * 250000.0F);
    if (poll_us < 1) poll_us = 1;
    const std::chrono::microseconds poll(poll_us);
    for (int i = 0; i < 40; ++i) {  // ten periods
      std::uint8_t status = 0;
      ACCELCAL_TRY(read_regs(mpu6050_reg::kIntStatus, &status, 1));
      if ((status & mpu6050_reg::kDataRdyInt) != 0) {
        std::uint8_t b[6];
        ACCELCAL_TRY(read_regs(mpu6050_reg::kAccelXoutH, b, sizeof b));
        *out = decode_sample(b);
        return Status::Ok();
      }
      clock_.sleep_for(poll);
    }
    return Status(StatusCode::kDeadlineExceeded, "mpu6050: no new sample during self-test");
  }

  Status average(float sum[3]) noexcept {
    sum[0] = sum[1] = sum[2] = 0.0F;
    const float period = 1.0F / rate_hz_;
    for (int i = 0; i < mpu6050_reg::kSelfTestSamples; ++i) {
      RawSample s;
      ACCELCAL_TRY(wait_and_read(period, &s));
      sum[0] += static_cast<float>(s.x);
      sum[1] += static_cast<float>(s.y);
      sum[2] += static_cast<float>(s.z);
    }
    for (int a = 0; a < 3; ++a) sum[a] /= static_cast<float>(mpu6050_reg::kSelfTestSamples);
    return Status::Ok();
  }

  Status run_self_test(SelfTestReport* report) noexcept {
    namespace r = mpu6050_reg;
    AccelConfig st;
    st.range_g = r::kSelfTestRangeG;
    st.rate_hz = r::kMaxRateHz;
    st.data_ready_interrupt = false;
    st.fifo = false;
    ACCELCAL_TRY(configure(st));
    std::uint8_t trim_regs[4];
    ACCELCAL_TRY(read_regs(r::kSelfTestX, trim_regs, sizeof trim_regs));
    std::uint8_t codes[3];
    r::decode_accel_trim(trim_regs, codes);

    const auto base = static_cast<std::uint8_t>(r::kSelfTestAfsSel << r::kAfsSelShift);
    clock_.sleep_for(r::kSelfTestSettle);
    float off[3];
    ACCELCAL_TRY(average(off));
    ACCELCAL_TRY(write_reg(r::kAccelConfig,
                           static_cast<std::uint8_t>(base | r::kXaSt | r::kYaSt | r::kZaSt)));
    clock_.sleep_for(r::kSelfTestSettle);
    float on[3];
    const Status measured = average(on);
    const Status off_again = write_reg(r::kAccelConfig, base);
    ACCELCAL_TRY(measured);
    ACCELCAL_TRY(off_again);

    bool passed = true;
    for (int a = 0; a < 3; ++a) {
      const float ft = r::factory_trim_g(codes[a]);
      report->change_g[a] = (on[a] - off[a]) / r::kSelfTestCountsPerG;
      report->min_g[a] = ft * (1.0F - r::kSelfTestTolerance);
      report->max_g[a] = ft * (1.0F + r::kSelfTestTolerance);
      // No factory trim stored (code 0): the test cannot pass.
      if (ft <= 0.0F || !(report->change_g[a] >= report->min_g[a]) ||
          !(report->change_g[a] <= report->max_g[a])) {
        passed = false;
      }
    }
    report->passed = passed;
    return Status::Ok();
  }

  RegisterBus& bus_;
  Clock& clock_;
  double g_per_count_ = 0.0;
  float rate_hz_ = 0.0F;
  std::uint8_t identity_ = 0;
  std::uint8_t afs_sel_ = 0;
  std::uint8_t smplrt_div_ = 0;
  std::uint8_t dlpf_cfg_ = 0;
  /// data_ready() saw DATA_RDY_INT (which its read cleared) and no read() since.
  bool pending_ = false;
};

}  // namespace accelcal
