// SPDX-License-Identifier: MIT
#include "accelcal/simulation/sim_lis3dh.hpp"

#include <algorithm>
#include <cmath>

namespace accelcal::simulation {

namespace reg = lis3dh_reg;

SimLis3dh::SimLis3dh(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz)
    : SimChip(kind, clock, device, bus_hz) {
  // The base cannot call the hook while it is being built.
  power_on_reset();
}

// DS section 7, register address map: the "Default" column. Everything not
// listed there powers up 0x00; the chip does not measure (ODR = 0000).
void SimLis3dh::power_on_reset() noexcept {
  regs_.fill(0);
  regs_[reg::kWhoAmI] = reg::kIdentityValue;
  regs_[reg::kCtrlReg0] = reg::kCtrlReg0Default;
  regs_[reg::kCtrlReg1] = reg::kCtrlReg1Default;
  latest_ = Words{};
  fifo_clear();
  status_ = 0;
  adc3_ = 0;
}

// DS 6.1.1 (I2C): the byte after SAD+W is the sub-address SUB(6:0); SUB(7)
// = 1 auto-increments it. DS 6.2 (SPI): bit 7 RW (1 = read), bit 6 MS
// (1 = auto-increment), bits 5:0 the address.
SimChip::Access SimLis3dh::decode(std::uint8_t first, bool read, std::size_t n) const noexcept {
  (void)n;
  Access a;
  spi_frame_is_write_ = false;
  spi_frame_is_read_ = false;
  if (kind() == BusKind::kI2c) {
    a.reg = static_cast<std::uint8_t>(first & 0x7FU);
    a.increment = (first & reg::kI2cAutoIncrement) != 0;
    return a;
  }
  a.reg = static_cast<std::uint8_t>(first & 0x3FU);
  a.increment = (first & reg::kSpiAutoIncrement) != 0;
  const bool rw_read = (first & reg::kSpiRead) != 0;
  spi_frame_is_write_ = read && !rw_read;
  spi_frame_is_read_ = !read && rw_read;
  return a;
}

bool SimLis3dh::writable(std::uint8_t r) noexcept {
  // DS section 7: r/w registers. The reserved ones (0x00-0x06, 0x10-0x1D)
  // must not be written on the chip; the simulation ignores such writes,
  // as it ignores writes to the read-only ones.
  if (r >= reg::kCtrlReg0 && r <= reg::kReference) return true;   // 1E..26
  if (r == reg::kFifoCtrlReg || r == reg::kInt1Cfg) return true;  // 2E, 30
  if (r >= 0x32 && r <= 0x34) return true;                        // INT1_THS, _DURATION, INT2_CFG
  if (r >= 0x36 && r <= 0x38) return true;                        // INT2_THS, _DURATION, CLICK_CFG
  if (r >= 0x3A && r <= reg::kActDur) return true;                // CLICK_THS .. ACT_DUR
  return false;
}

bool SimLis3dh::fifo_active() const noexcept {
  return (regs_[reg::kCtrlReg5] & reg::kFifoEn) != 0 &&
         (regs_[reg::kFifoCtrlReg] & reg::kFifoModeMask) != reg::kFifoBypass;
}

void SimLis3dh::fifo_clear() noexcept {
  fifo_head_ = 0;
  fifo_count_ = 0;
}

void SimLis3dh::fifo_pop() noexcept {
  if (fifo_count_ == 0) return;
  fifo_head_ = (fifo_head_ + 1) % reg::kFifoDepth;
  --fifo_count_;
}

const SimLis3dh::Words& SimLis3dh::shown() const noexcept {
  if (fifo_active() && fifo_count_ > 0) return fifo_[fifo_head_];
  return latest_;
}

// OUT_X_L..OUT_Z_H: BLE = 0 puts the LSB at the lower address, BLE = 1 the
// MSB (DS section 8, CTRL_REG4).
std::uint8_t SimLis3dh::output_byte(std::uint8_t r) const noexcept {
  const unsigned index = static_cast<unsigned>(r - reg::kOutXL);
  const std::uint16_t word = shown()[index / 2U];
  bool low = index % 2U == 0U;
  if ((regs_[reg::kCtrlReg4] & reg::kBle) != 0) low = !low;
  return static_cast<std::uint8_t>(low ? word & 0xFFU : word >> 8U);
}

// FIFO_SRC_REG (DS section 8; AN3308, "FIFO"): WTM when the content exceeds
// the FTH watermark, OVRN_FIFO when all 32 levels hold unread samples, EMPTY,
// FSS[4:0] the number of unread samples (which 5 bits cannot count to 32:
// the simulation then shows 31 with OVRN_FIFO set).
std::uint8_t SimLis3dh::fifo_src() const noexcept {
  unsigned v = 0;
  const std::size_t fth = regs_[reg::kFifoCtrlReg] & 0x1FU;
  if (fifo_count_ > fth) v |= reg::kFifoWtm;
  if (fifo_count_ >= reg::kFifoDepth) v |= reg::kFifoOvrn;
  if (fifo_count_ == 0) v |= reg::kFifoEmpty;
  v |= static_cast<unsigned>(std::min<std::size_t>(fifo_count_, reg::kFifoFssMask));
  return static_cast<std::uint8_t>(v);
}

std::uint8_t SimLis3dh::peek(std::uint8_t r) const noexcept {
  if (r >= reg::kRegisterCount) return 0;
  if (r == reg::kStatusReg) return status_;
  if (r == reg::kFifoSrcReg) return fifo_src();
  if (r >= reg::kOutXL && r <= reg::kOutZH) return output_byte(r);
  return regs_[r];
}

std::uint8_t SimLis3dh::read_reg(std::uint8_t r) noexcept {
  if (spi_frame_is_write_) {
    // SPI with RW = 0: the chip takes the 0x00 bytes the master clocks out
    // as data to write; MISO stays high-impedance (read here as 0x00).
    write_reg(r, 0x00);
    return 0x00;
  }
  if (r >= reg::kRegisterCount) return 0x00;
  switch (r) {
    case reg::kStatusReg: return status_;
    case reg::kFifoSrcReg: return fifo_src();
    case reg::kOutAdc3L:
    case reg::kOutAdc3H: {
      // DS 3.2.3 and TEMP_CFG_REG: with ADC_EN and TEMP_EN, ADC3 carries the
      // temperature sensor, left-justified like the acceleration data.
      const unsigned want = reg::kAdcEn | reg::kTempEn;
      if ((regs_[reg::kTempCfgReg] & want) != want) return 0x00;
      const std::uint16_t w = adc3_;
      return static_cast<std::uint8_t>(r == reg::kOutAdc3L ? w & 0xFFU : w >> 8U);
    }
    case reg::kOutXH:
    case reg::kOutYH:
    case reg::kOutZH: {
      const std::uint8_t value = output_byte(r);
      // STATUS_REG (DS section 8): an axis' DA/OR bits clear when its data
      // are read; the set flags ZYXDA/ZYXOR then no longer hold.
      const unsigned axis = static_cast<unsigned>(r - reg::kOutXH) / 2U;
      const unsigned da = 1U << axis;
      const unsigned ovr = 0x10U << axis;
      status_ = static_cast<std::uint8_t>(status_ & ~(da | ovr | reg::kZyxda | reg::kZyxor));
      // With the FIFO collecting, the read of OUT_Z_H takes the oldest
      // level out (AN3308, "Retrieving data from FIFO").
      if (r == reg::kOutZH && fifo_active()) fifo_pop();
      return value;
    }
    case reg::kOutXL:
    case reg::kOutYL:
    case reg::kOutZL: return output_byte(r);
    case reg::kInt1Src:
    case reg::kInt2Src:
    case reg::kClickSrc: return 0x00;  // no motion or click engines simulated
    default: return regs_[r];
  }
}

void SimLis3dh::write_reg(std::uint8_t r, std::uint8_t value) noexcept {
  if (spi_frame_is_read_) return;  // SPI with RW = 1: the chip sends, ignores MOSI
  if (r >= reg::kRegisterCount || !writable(r)) return;
  switch (r) {
    case reg::kCtrlReg5:
      // BOOT reloads the trimming and clears itself.
      regs_[r] = static_cast<std::uint8_t>(value & ~reg::kBoot);
      if ((value & reg::kFifoEn) == 0) fifo_clear();
      return;
    case reg::kFifoCtrlReg:
      regs_[r] = value;
      // Bypass mode keeps the FIFO empty (AN3308: switching to bypass
      // resets it).
      if ((value & reg::kFifoModeMask) == reg::kFifoBypass) fifo_clear();
      return;
    default: regs_[r] = value; return;
  }
}

// CTRL_REG1 ODR[3:0] (DS section 8, CTRL_REG1 data rate table).
double SimLis3dh::sample_period_s() const noexcept {
  const unsigned code = static_cast<unsigned>(regs_[reg::kCtrlReg1] >> reg::kOdrShift);
  const bool low_power = (regs_[reg::kCtrlReg1] & reg::kLpEn) != 0;
  double hz = 0.0;
  switch (code) {
    case 0x1: hz = 1.0; break;
    case 0x2: hz = 10.0; break;
    case 0x3: hz = 25.0; break;
    case 0x4: hz = 50.0; break;
    case 0x5: hz = 100.0; break;
    case 0x6: hz = 200.0; break;
    case 0x7: hz = 400.0; break;
    case reg::kOdrCodeLowPower1600: hz = 1600.0; break;  // low-power mode only
    case reg::kOdrCode1344: hz = low_power ? 5376.0 : 1344.0; break;
    default: hz = 0.0; break;  // 0000 power-down; 1010..1111 not defined
  }
  return hz > 0.0 ? 1.0 / hz : 0.0;
}

void SimLis3dh::on_sample(const Eigen::Vector3d& g, double temp_c) noexcept {
  const std::uint8_t ctrl1 = regs_[reg::kCtrlReg1];
  const std::uint8_t ctrl4 = regs_[reg::kCtrlReg4];
  const std::size_t fs = static_cast<std::size_t>((ctrl4 & reg::kFsMask) >> reg::kFsShift);
  // DS 3.2.1: LPen = 1 low-power 8-bit, HR = 1 high-resolution 12-bit,
  // neither normal 10-bit (both: not allowed; the simulation takes LPen).
  double mg = reg::kNormalSensitivityMg[fs];
  unsigned shift = reg::kNormalShift;
  if ((ctrl1 & reg::kLpEn) != 0) {
    mg = reg::kLowPowerSensitivityMg[fs];
    shift = reg::kLowPowerShift;
  } else if ((ctrl4 & reg::kHr) != 0) {
    mg = reg::kHrSensitivityMg[fs];
    shift = reg::kHrShift;
  }
  const double g_per_count = mg * 1e-3;
  // Saturation at the range's full scale, and at the converter's largest
  // code (16 g at 12 mg/digit is 1333 counts of 2047).
  const std::int32_t converter_max = (std::int32_t{1} << (15U - shift)) - 1;
  const auto full_scale = static_cast<std::int32_t>(
      std::floor(static_cast<double>(reg::kRangesG[fs]) / g_per_count + 1e-9));
  const std::int32_t limit = std::min(converter_max, full_scale);

  // Self-test (DS 3.2.2): the electrostatic force adds to the acceleration.
  double deflection = 0.0;
  switch (ctrl4 & reg::kStMask) {
    case reg::kSelfTest0: deflection = kSelfTestTypicalG * self_test_gain_; break;
    case reg::kSelfTest1: deflection = -kSelfTestTypicalG * self_test_gain_; break;
    default: break;
  }
  Words w{};
  for (int i = 0; i < 3; ++i) {
    std::int32_t counts = to_counts(g[i] + deflection, g_per_count, limit);
    // The range's full scale is symmetric, the converter's two's complement.
    if (full_scale <= converter_max) counts = std::max(counts, -full_scale);
    w[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>((static_cast<std::uint32_t>(counts) << shift) & 0xFFFFU);
  }
  // BDU keeps the two bytes of an axis together while one is read; a burst
  // read is atomic here (samples are produced only between transactions),
  // so there is nothing for BDU to hold back.
  latest_ = w;

  // STATUS_REG: new data on all axes; a set not yet read is overrun.
  if ((status_ & reg::kZyxda) != 0) status_ |= reg::kZyxor;
  status_ |= static_cast<std::uint8_t>(reg::kZyxda | reg::kXda | reg::kYda | reg::kZda);

  // FIFO (AN3308, "FIFO"): FIFO mode stops when full; stream and
  // stream-to-FIFO (no interrupt engine here, so it stays in stream) drop
  // the oldest level.
  if ((regs_[reg::kCtrlReg5] & reg::kFifoEn) != 0) {
    const unsigned mode = regs_[reg::kFifoCtrlReg] & reg::kFifoModeMask;
    if (mode != reg::kFifoBypass) {
      if (fifo_count_ < reg::kFifoDepth) {
        fifo_[(fifo_head_ + fifo_count_) % reg::kFifoDepth] = w;
        ++fifo_count_;
      } else if (mode != reg::kFifoFifoMode) {
        fifo_[fifo_head_] = w;  // the oldest slot becomes the newest
        fifo_head_ = (fifo_head_ + 1) % reg::kFifoDepth;
      }
    }
  }

  // Temperature through ADC3 (DS 2.2 Table 5: 1 digit/°C at 8 bits; the
  // ADCs have 10 bits except in low-power mode, left-justified like the
  // outputs). The data sheet gives no absolute offset (which is why the
  // driver offers no thermometer); the simulation reads 0 at 25 °C.
  const unsigned adc_shift = shift == reg::kLowPowerShift ? reg::kLowPowerShift : reg::kNormalShift;
  const double per_c = adc_shift == reg::kLowPowerShift ? 1.0 : 4.0;
  const double steps = std::nearbyint((temp_c - 25.0) * per_c);
  const double adc_max = adc_shift == reg::kLowPowerShift ? 127.0 : 511.0;
  const auto t = static_cast<std::int32_t>(std::clamp(steps, -adc_max - 1.0, adc_max));
  adc3_ = static_cast<std::uint16_t>((static_cast<std::uint32_t>(t) << adc_shift) & 0xFFFFU);
}

// INT1 with I1_ZYXDA follows ZYXDA: high from the new sample until the
// data are read (CTRL_REG3; CTRL_REG6 INT_POLARITY = 1 inverts it).
bool SimLis3dh::data_ready_pin() const noexcept {
  const bool asserted =
      (regs_[reg::kCtrlReg3] & reg::kI1Zyxda) != 0 && (status_ & reg::kZyxda) != 0;
  const bool active_low = (regs_[reg::kCtrlReg6] & reg::kIntPolarity) != 0;
  return active_low ? !asserted : asserted;
}

// Bursts: successive registers; with the FIFO enabled the address wraps from
// OUT_Z_H back to OUT_X_L, so one burst reads many FIFO levels (AN3308,
// "Retrieving data from FIFO"). The I2C sub-address has 7 bits.
std::uint8_t SimLis3dh::next_reg(std::uint8_t r) const noexcept {
  if (r == reg::kOutZH && (regs_[reg::kCtrlReg5] & reg::kFifoEn) != 0) return reg::kOutXL;
  return static_cast<std::uint8_t>((r + 1U) & 0x7FU);
}

}  // namespace accelcal::simulation
