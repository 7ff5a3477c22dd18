// SPDX-License-Identifier: MIT
// accelcal: Mpu6050, the accelerometer part of the InvenSense/TDK MPU-6050.
//
// Sources (cited as [PS] and [RM] below):
//   [PS] MPU-6000 and MPU-6050 Product Specification, PS-MPU-6000A-00 rev 3.4
//   [RM] MPU-6000 and MPU-6050 Register Map and Descriptions,
//        RM-MPU-6000A-00 rev 4.2
//
// What this driver does with the chip:
//   - I2C only ([PS] 6.4/9: the MPU-6050 has no SPI; its SPI sibling is the
//     MPU-6000). Address 0x68 with AD0 low, 0x69 with AD0 high ([PS] 9.2).
//     Every first byte is the plain register address: bursts auto-increment,
//     except that a burst read of FIFO_R_W keeps reading the FIFO ([RM] 4.33).
//     On an SPI bus probe() and configure() answer kUnsupported without
//     touching the bus.
//   - The chip powers up asleep (PWR_MGMT_1 = 0x40, [RM] 3 and 4.28).
//     configure() wakes it with the X-gyro PLL as clock source (the data
//     sheet's recommendation, [RM] 4.28) and waits the gyro start-up time
//     when it was asleep. The gyroscope itself is left at its defaults.
//   - Output data rate = 1 kHz / (1 + SMPLRT_DIV) with the digital low-pass
//     filter on ([RM] 4.2, 4.3), so rates run from 1000 Hz down to 3.906 Hz
//     (SMPLRT_DIV = 255); the DLPF bandwidth is the widest one at or below
//     half the rate (anti-aliasing), at least 5 Hz.
//   - Full scale ±2/4/8/16 g by AFS_SEL ([RM] 4.5), 16384/8192/4096/2048
//     LSB/g ([PS] 6.2). The data are always 16-bit two's complement,
//     big-endian (ACCEL_XOUT_H first, [RM] 4.17): the MPU-6050 has no
//     coarser or finer resolution mode to choose.
//   - Interrupt pin: INT_PIN_CFG = LATCH_INT_EN (INT_RD_CLEAR = 0), i.e.
//     active high, push-pull, held high until INT_STATUS is read; no other
//     read clears INT_STATUS ([RM] 4.14, 4.16). read() reads INT_STATUS and
//     the sample in one burst (INT_STATUS 0x3A is followed by ACCEL_XOUT_H
//     0x3B), so every read() lets the pin fall and the next sample raises
//     it again (a rising edge per sample as long as each sample is read);
//     read_fifo() reads INT_STATUS before draining, likewise.
//   - DATA_RDY_EN (INT_ENABLE) is ALWAYS set, whatever data_ready_interrupt
//     says: INT_STATUS.DATA_RDY_INT is only reliably set while DATA_RDY_EN
//     is on (as seen on real parts), and data_ready() and self_test() poll
//     that bit. The chip has no separate "status only" setting: INT_ENABLE
//     drives both the status bit and the INT pin, and INT_PIN_CFG can only
//     choose the pin's level, drive and latching ([RM] 4.14), not disable
//     it. So ON THE MPU-6050 THE INT PIN ALWAYS PULSES with new data, also with
//     data_ready_interrupt = false (harmless when INT is not connected;
//     a board that wires INT to an edge-triggered input must expect the
//     edges). data_ready_interrupt = false only means "the caller does not
//     rely on the pin".
//   - data_ready() reads INT_STATUS.DATA_RDY_INT ([RM] 4.16). The read
//     clears the bit on the chip, so the driver remembers a "yes" until the
//     next read() (or read_fifo(), which drains what the "yes" announced).
//     With INT_RD_CLEAR = 0 the other reads (read_temperature(),
//     verify_configuration()) leave INT_STATUS alone, so they do not hide a
//     waiting sample from data_ready() (the interface's promise; with
//     INT_RD_CLEAR = 1 they did).
//   - FIFO ([RM] 4.7, 4.15, 4.31-4.33): 1024 bytes; the driver stores only
//     the accelerometer (ACCEL_FIFO_EN: 6 bytes a sample, big-endian X, Y, Z),
//     so 170 whole samples fit. When it is full the chip drops the oldest
//     bytes ("stream" mode; FIFO_OFLOW_INT). The chip writes whole samples,
//     so a FIFO_COUNT that is not a multiple of 6 means the oldest sample
//     was cut by an overflow: read_fifo() drops those count % 6 bytes and
//     returns only whole samples.
//   - Self-test ([RM] 4.1, [PS] 6.1): at ±8 g, XA_ST/YA_ST/ZA_ST in
//     ACCEL_CONFIG; self-test response STR = output(on) − output(off), and
//     the factory trim FT = 4096·0.34·(0.92/0.34)^((A_TEST − 1)/30) LSB
//     (A_TEST the 5-bit code from SELF_TEST_X..A; 0 means no trim) must be
//     met within ±14 %: (STR − FT)/FT in [−0.14, +0.14]. The report gives the
//     change and the limits FT·0.86 .. FT·1.14 in g. The test runs at
//     1 kHz and averages kSelfTestSamples samples each way.
//   - Thermometer ([RM] 4.18): °C = TEMP_OUT/340 + 36.53.
//
// Header-only core code: no heap, no exceptions, no RTTI.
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
  Mpu6050(RegisterBus& bus, Clock& clock) noexcept : bus_(bus), clock_(clock) {}

  ChipId chip() const noexcept override { return ChipId::kMpu6050; }

  Status probe() noexcept override {
    if (bus_.kind() != BusKind::kI2c) return spi_refused();
    std::uint8_t id = 0;
    if (Status s = read_regs(mpu6050_reg::kWhoAmI, &id, 1); !s.ok()) return s;
    identity_ = id;
    if (id != mpu6050_reg::kIdentityValue) {
      return Status(StatusCode::kUnavailable, "MPU-6050: wrong WHO_AM_I (expected 0x68)");
    }
    return Status::Ok();
  }
  std::uint8_t identity_read() const noexcept override { return identity_; }

  Status configure(const AccelConfig& config) noexcept override {
    namespace r = mpu6050_reg;
    if (bus_.kind() != BusKind::kI2c) return spi_refused();
    int afs = -1;
    for (int i = 0; i < 4; ++i) {
      if (r::kRangesG[i] == config.range_g) afs = i;
    }
    if (afs < 0) {
      return Status(StatusCode::kInvalidArgument, "MPU-6050: range must be 2, 4, 8 or 16 g");
    }
    const float rate = config.rate_hz;
    if (!(rate >= r::kMinRateHz / r::kRateTolerance && rate <= r::kMaxRateHz * r::kRateTolerance)) {
      return Status(StatusCode::kInvalidArgument, "MPU-6050: rate outside 3.9..1000 Hz");
    }
    const std::uint8_t div = nearest_divider(rate);
    const float actual = r::rate_for_divider(div);
    const std::uint8_t dlpf = dlpf_for_rate(actual);
    const auto afs_sel = static_cast<std::uint8_t>(afs);
    const auto accel_config = static_cast<std::uint8_t>(afs_sel << r::kAfsSelShift);

    configured_ = false;
    pending_ = false;
    std::uint8_t pwr = 0;
    if (Status s = read_regs(r::kPwrMgmt1, &pwr, 1); !s.ok()) return s;
    // Keep the pin quiet while the chip is reconfigured.
    if (Status s = write_reg(r::kIntEnable, 0); !s.ok()) return s;
    if (Status s = write_reg(r::kSmplrtDiv, div); !s.ok()) return s;
    if (Status s = write_reg(r::kConfig, dlpf); !s.ok()) return s;
    if (Status s = write_reg(r::kAccelConfig, accel_config); !s.ok()) return s;
    if (Status s = write_reg(r::kIntPinCfg, kIntPinCfgValue); !s.ok()) return s;
    // Wake (PLL on the X gyro) and give the gyro its start-up time if it slept.
    if (Status s = write_reg(r::kPwrMgmt1, r::kClkSelPllXGyro); !s.ok()) return s;
    if ((pwr & r::kSleep) != 0) clock_.sleep_for(r::kWakeDelay);
    // FIFO: reset it (FIFO_RESET works while USER_CTRL.FIFO_EN = 0, [RM]
    // 4.27), choose what it stores, then enable it (or leave it bypassed).
    if (Status s = write_reg(r::kUserCtrl, r::kFifoReset); !s.ok()) return s;
    if (Status s = write_reg(r::kFifoEn, config.fifo ? r::kAccelFifoEn : 0); !s.ok()) return s;
    if (Status s = write_reg(r::kUserCtrl, config.fifo ? r::kUserFifoEn : 0); !s.ok()) return s;
    // Discard the stale sample: the burst from INT_STATUS clears
    // DATA_RDY_INT, so the next sample is fresh.
    std::uint8_t stale[kStatusAndSampleBytes];
    if (Status s = read_regs(r::kIntStatus, stale, sizeof stale); !s.ok()) return s;
    // Enable data-ready last: its first rising edge is then a fresh
    // sample's (enabling it while DATA_RDY_INT was still set from the old
    // configuration would raise the pin at once). Always, not only for
    // data_ready_interrupt: DATA_RDY_INT needs DATA_RDY_EN (see the top).
    if (Status s = write_reg(r::kIntEnable, r::kDataRdyInt); !s.ok()) return s;

    config_ = config;
    afs_sel_ = afs_sel;
    smplrt_div_ = div;
    dlpf_cfg_ = dlpf;
    rate_hz_ = actual;
    g_per_count_ = 1.0 / static_cast<double>(r::kCountsPerG[afs]);
    configured_ = true;
    return Status::Ok();
  }

  Result<bool> data_ready() noexcept override {
    if (!configured_) return not_configured();
    if (pending_) return true;
    std::uint8_t status = 0;
    if (Status s = read_regs(mpu6050_reg::kIntStatus, &status, 1); !s.ok()) return s;
    if ((status & mpu6050_reg::kDataRdyInt) != 0) pending_ = true;
    return pending_;
  }

  Status read(RawSample* out) noexcept override {
    if (out == nullptr) return Status(StatusCode::kInvalidArgument, "MPU-6050: null sample");
    if (!configured_) return not_configured();
    // INT_STATUS and ACCEL_XOUT_H..ACCEL_ZOUT_L in one burst: the sample,
    // and the status read that releases the latched pin.
    std::uint8_t b[kStatusAndSampleBytes];
    if (Status s = read_regs(mpu6050_reg::kIntStatus, b, sizeof b); !s.ok()) return s;
    *out = decode_sample(b + 1);
    pending_ = false;
    return Status::Ok();
  }

  Result<std::size_t> read_fifo(RawSample* out, std::size_t capacity) noexcept override {
    namespace r = mpu6050_reg;
    if (out == nullptr || capacity == 0) {
      return Status(StatusCode::kInvalidArgument, "MPU-6050: null or empty FIFO buffer");
    }
    if (!configured_ || !config_.fifo) {
      return Status(StatusCode::kFailedPrecondition, "MPU-6050: FIFO not configured");
    }
    // INT_STATUS first: releases the latched pin (a sample after this read
    // raises it again), and the drain delivers what data_ready() announced.
    std::uint8_t status = 0;
    if (Status s = read_regs(r::kIntStatus, &status, 1); !s.ok()) return s;
    pending_ = false;
    std::uint8_t c[2];
    if (Status s = read_regs(r::kFifoCountH, c, sizeof c); !s.ok()) return s;
    std::size_t count = (static_cast<std::size_t>(c[0]) << 8) | c[1];
    if (count > r::kFifoBytes) count = r::kFifoBytes;  // never more than the FIFO holds
    // An overflow cut the oldest sample: drop its remaining bytes.
    const std::size_t partial = count % r::kFifoSampleBytes;
    std::uint8_t buf[kFifoChunkSamples * r::kFifoSampleBytes];
    if (partial > 0) {
      if (Status s = read_regs(r::kFifoRw, buf, partial); !s.ok()) return s;
    }
    std::size_t samples = count / r::kFifoSampleBytes;
    if (samples > capacity) samples = capacity;
    std::size_t done = 0;
    while (done < samples) {
      std::size_t chunk = samples - done;
      if (chunk > kFifoChunkSamples) chunk = kFifoChunkSamples;
      if (Status s = read_regs(r::kFifoRw, buf, chunk * r::kFifoSampleBytes); !s.ok()) return s;
      for (std::size_t i = 0; i < chunk; ++i) {
        out[done + i] = decode_sample(buf + i * r::kFifoSampleBytes);
      }
      done += chunk;
    }
    return done;
  }

  Status self_test(SelfTestReport* report) noexcept override {
    if (report == nullptr) return Status(StatusCode::kInvalidArgument, "MPU-6050: null report");
    if (!configured_) return not_configured();
    *report = SelfTestReport{};
    const AccelConfig saved = config_;
    const Status measured = run_self_test(report);
    // Restore the caller's configuration whatever happened.
    const Status restored = configure(saved);
    if (!measured.ok()) return measured;
    if (!restored.ok()) return restored;
    if (!report->passed) {
      return Status(StatusCode::kOutOfRange,
                    "MPU-6050: self-test response outside factory trim ±14%");
    }
    return Status::Ok();
  }

  bool has_thermometer() const noexcept override { return true; }

  Status read_temperature(float* celsius) noexcept override {
    if (celsius == nullptr) return Status(StatusCode::kInvalidArgument, "MPU-6050: null output");
    // Asleep (before configure()) the chip does not convert.
    if (!configured_) return not_configured();
    std::uint8_t b[2];
    if (Status s = read_regs(mpu6050_reg::kTempOutH, b, sizeof b); !s.ok()) return s;
    const std::int16_t raw = be16(b);
    *celsius = static_cast<float>(raw) / mpu6050_reg::kTempCountsPerC + mpu6050_reg::kTempOffsetC;
    return Status::Ok();
  }

  Status verify_configuration() noexcept override {
    namespace r = mpu6050_reg;
    if (!configured_) return not_configured();
    std::uint8_t pwr = 0;
    if (Status s = read_regs(r::kPwrMgmt1, &pwr, 1); !s.ok()) return s;
    if (pwr == r::kPwrMgmt1PowerOn) {
      return Status(StatusCode::kFailedPrecondition, "configuration lost (chip reset?)");
    }
    std::uint8_t cfg[4];  // SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG
    if (Status s = read_regs(r::kSmplrtDiv, cfg, sizeof cfg); !s.ok()) return s;
    if (pwr != r::kClkSelPllXGyro || cfg[0] != smplrt_div_ || cfg[1] != dlpf_cfg_ ||
        cfg[3] != static_cast<std::uint8_t>(afs_sel_ << r::kAfsSelShift)) {
      return Status(StatusCode::kFailedPrecondition,
                    "configuration changed (MPU-6050 registers differ from configure())");
    }
    return Status::Ok();
  }

  double g_per_count() const noexcept override { return configured_ ? g_per_count_ : 0.0; }
  float rate_hz() const noexcept override { return configured_ ? rate_hz_ : 0.0F; }
  std::uint8_t range_g() const noexcept override {
    return configured_ ? mpu6050_reg::kRangesG[afs_sel_] : std::uint8_t{0};
  }
  /// 16-bit outputs; every range's sensitivity fills them (register map 4.17).
  OutputLimits output_limits() const noexcept override {
    if (!configured_) return {};
    return output_limits_of(
        16U, std::int32_t{mpu6050_reg::kRangesG[afs_sel_]} * mpu6050_reg::kCountsPerG[afs_sel_]);
  }
  std::size_t fifo_capacity() const noexcept override { return mpu6050_reg::kFifoCapacitySamples; }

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
  /// Active high, push-pull, latched until INT_STATUS is read (no INT_RD_CLEAR).
  static constexpr std::uint8_t kIntPinCfgValue = mpu6050_reg::kLatchIntEn;
  static constexpr std::size_t kFifoChunkSamples = 32;  // 192 bytes on the stack
  /// INT_STATUS (0x3A) and ACCEL_XOUT_H..ACCEL_ZOUT_L (0x3B..0x40).
  static constexpr std::size_t kStatusAndSampleBytes = 7;

  static Status spi_refused() noexcept {
    return Status(StatusCode::kUnsupported, "MPU-6050 is I2C only (no SPI interface)");
  }
  static Status not_configured() noexcept {
    return Status(StatusCode::kFailedPrecondition, "MPU-6050: configure() first");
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
      if (Status s = read_regs(mpu6050_reg::kIntStatus, &status, 1); !s.ok()) return s;
      if ((status & mpu6050_reg::kDataRdyInt) != 0) {
        std::uint8_t b[6];
        if (Status s = read_regs(mpu6050_reg::kAccelXoutH, b, sizeof b); !s.ok()) return s;
        *out = decode_sample(b);
        return Status::Ok();
      }
      clock_.sleep_for(poll);
    }
    return Status(StatusCode::kDeadlineExceeded, "MPU-6050: no new sample during self-test");
  }

  Status average(float sum[3]) noexcept {
    sum[0] = sum[1] = sum[2] = 0.0F;
    const float period = 1.0F / rate_hz_;
    for (int i = 0; i < mpu6050_reg::kSelfTestSamples; ++i) {
      RawSample s;
      if (Status st = wait_and_read(period, &s); !st.ok()) return st;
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
    if (Status s = configure(st); !s.ok()) return s;
    std::uint8_t trim_regs[4];
    if (Status s = read_regs(r::kSelfTestX, trim_regs, sizeof trim_regs); !s.ok()) return s;
    std::uint8_t codes[3];
    r::decode_accel_trim(trim_regs, codes);

    const auto base = static_cast<std::uint8_t>(r::kSelfTestAfsSel << r::kAfsSelShift);
    clock_.sleep_for(r::kSelfTestSettle);
    float off[3];
    if (Status s = average(off); !s.ok()) return s;
    if (Status s = write_reg(r::kAccelConfig,
                             static_cast<std::uint8_t>(base | r::kXaSt | r::kYaSt | r::kZaSt));
        !s.ok()) {
      return s;
    }
    clock_.sleep_for(r::kSelfTestSettle);
    float on[3];
    const Status measured = average(on);
    const Status off_again = write_reg(r::kAccelConfig, base);
    if (!measured.ok()) return measured;
    if (!off_again.ok()) return off_again;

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
  AccelConfig config_{};
  double g_per_count_ = 0.0;
  float rate_hz_ = 0.0F;
  std::uint8_t identity_ = 0;
  std::uint8_t afs_sel_ = 0;
  std::uint8_t smplrt_div_ = 0;
  std::uint8_t dlpf_cfg_ = 0;
  bool configured_ = false;
  /// data_ready() saw DATA_RDY_INT (which its read cleared) and no read() since.
  bool pending_ = false;
};

}  // namespace accelcal
