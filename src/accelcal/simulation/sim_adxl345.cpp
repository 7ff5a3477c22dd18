// SPDX-License-Identifier: MIT
#include "accelcal/simulation/sim_adxl345.hpp"

#include <cmath>

namespace accelcal::simulation {

namespace reg = adxl345_reg;

namespace {
/// OFSX/OFSY/OFSZ scale: 15.6 mg/LSB, two's complement ("Register 0x1E,
/// Register 0x1F, Register 0x20—OFSX, OFSY, OFSZ").
constexpr double kOffsetGPerLsb = 0.0156;
/// POWER_CTL wakeup bits → reading rate in sleep mode (Table 20).
constexpr double kWakeupHz[4] = {8.0, 4.0, 2.0, 1.0};
}  // namespace

SimAdxl345::SimAdxl345(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz)
    : SimChip(kind, clock, device, bus_hz) {
  power_on_reset();
}

void SimAdxl345::power_on_reset() noexcept {
  // Table 19, "Reset Value".
  regs_.fill(0);
  regs_[reg::kDevid] = reg::kIdentityValue;
  regs_[reg::kBwRate] = reg::kBwRateReset;
  regs_[reg::kIntSource] = reg::kIntSourceReset;
  latest_.fill(0);
  shown_.fill(0);
  fifo_head_ = 0;
  fifo_count_ = 0;
}

SimChip::Access SimAdxl345::decode(std::uint8_t first, bool read, std::size_t n) const noexcept {
  (void)n;
  txn_latched_ = false;
  txn_ = Txn::kNormal;
  Access access;
  if (kind() == BusKind::kI2c) {
    // I2C: the byte after SLA+W is the register address; multi-byte reads
    // and writes auto-increment ("Serial Communications", I2C, Figure 41).
    access.reg = first;
    access.increment = true;
    return access;
  }
  // SPI: bit 7 R/W, bit 6 MB, bits 5:0 the address (Figures 37 to 39).
  const bool r_bit = (first & reg::kSpiRead) != 0;
  access.reg = static_cast<std::uint8_t>(first & reg::kSpiAddressMask);
  access.increment = (first & reg::kSpiMultiByte) != 0;
  if (read && !r_bit) txn_ = Txn::kReadAsWriteZeros;
  if (!read && r_bit) txn_ = Txn::kWriteIgnored;
  return access;
}

bool SimAdxl345::writable(std::uint8_t r) noexcept {
  // Table 19: R/W registers. DEVID, ACT_TAP_STATUS, INT_SOURCE, DATA*,
  // FIFO_STATUS are read-only; 0x01..0x1C are reserved.
  return (r >= reg::kThreshTap && r <= reg::kTapAxes) || (r >= reg::kBwRate && r <= reg::kIntMap) ||
         r == reg::kDataFormat || r == reg::kFifoCtl;
}

std::uint8_t SimAdxl345::fifo_mode() const noexcept {
  return static_cast<std::uint8_t>(regs_[reg::kFifoCtl] & reg::kFifoModeMask);
}

void SimAdxl345::set_flag(std::uint8_t bit, bool on) noexcept {
  if (on) {
    regs_[reg::kIntSource] = static_cast<std::uint8_t>(regs_[reg::kIntSource] | bit);
  } else {
    regs_[reg::kIntSource] =
        static_cast<std::uint8_t>(regs_[reg::kIntSource] & static_cast<std::uint8_t>(~bit));
  }
}

void SimAdxl345::update_fifo_flags() noexcept {
  // Watermark: entries >= the samples bits, in any mode (so samples = 0 sets
  // it at once, hence INT_SOURCE's reset value 0x02).
  const std::size_t samples = regs_[reg::kFifoCtl] & reg::kFifoSamplesMask;
  set_flag(reg::kIntWatermark, fifo_count_ >= samples);
  // In FIFO modes DATA_READY says "the FIFO holds data" ("FIFO").
  if (fifo_mode() != reg::kFifoModeBypass) set_flag(reg::kIntDataReady, fifo_count_ > 0);
}

std::uint8_t SimAdxl345::peek(std::uint8_t r) const noexcept {
  if (r >= reg::kDatax0 && r <= reg::kDataz1) return latest_[r - reg::kDatax0];
  if (r == reg::kFifoStatus) return static_cast<std::uint8_t>(fifo_count_);
  return r < regs_.size() ? regs_[r] : 0;
}

void SimAdxl345::latch_data() noexcept {
  // A multi-byte read holds the data still ("Register 0x32 to Register
  // 0x37"); in a FIFO mode the data registers show the oldest entry and
  // each read pops one level ("Retrieving Data from FIFO").
  if (fifo_mode() != reg::kFifoModeBypass) {
    if (fifo_count_ > 0) {
      shown_ = fifo_[fifo_head_];
      fifo_head_ = (fifo_head_ + 1) % reg::kFifoDepth;
      --fifo_count_;
    }
    set_flag(reg::kIntOverrun, false);
    update_fifo_flags();
    return;
  }
  shown_ = latest_;
  // DATA_READY and overrun are cleared by reading the data registers
  // ("Register 0x30—INT_SOURCE").
  set_flag(reg::kIntDataReady, false);
  set_flag(reg::kIntOverrun, false);
}

std::uint8_t SimAdxl345::read_reg(std::uint8_t r) noexcept {
  if (txn_ == Txn::kReadAsWriteZeros) {
    // SPI without R/W: the chip takes the clocked-out zeros as data.
    write_reg(r, 0x00);
    return 0x00;
  }
  if (r > reg::kLastRegister) return 0x00;
  if (r >= reg::kDatax0 && r <= reg::kDataz1) {
    if (!txn_latched_) {
      latch_data();
      txn_latched_ = true;
    }
    return shown_[r - reg::kDatax0];
  }
  if (r == reg::kFifoStatus) {
    // FIFO_TRIG is never set (trigger mode runs as stream mode here).
    return static_cast<std::uint8_t>(fifo_count_ & reg::kFifoEntriesMask);
  }
  return regs_[r];
}

void SimAdxl345::write_reg(std::uint8_t r, std::uint8_t value) noexcept {
  if (txn_ == Txn::kWriteIgnored) return;  // SPI read frame: MOSI is ignored
  if (r >= regs_.size() || !writable(r)) return;
  const std::uint8_t old_mode = fifo_mode();
  regs_[r] = value;
  if (r == reg::kFifoCtl) {
    if (fifo_mode() == reg::kFifoModeBypass) {
      // Bypass: the FIFO stays empty.
      fifo_head_ = 0;
      fifo_count_ = 0;
      if (old_mode != reg::kFifoModeBypass) set_flag(reg::kIntDataReady, false);
    }
    update_fifo_flags();
  }
}

double SimAdxl345::sample_period_s() const noexcept {
  const std::uint8_t power = regs_[reg::kPowerCtl];
  if ((power & reg::kPowerCtlMeasure) == 0) return 0.0;  // standby
  if ((power & reg::kPowerCtlSleep) != 0) {
    return 1.0 / kWakeupHz[power & reg::kPowerCtlWakeupMask];
  }
  const unsigned code = regs_[reg::kBwRate] & reg::kBwRateCodeMask;
  // Table 7: 3200 Hz / 2^(15 - code).
  return std::ldexp(1.0 / 3200.0, static_cast<int>(15U - code));
}

SimAdxl345::Frame SimAdxl345::encode(const Eigen::Vector3d& g) const noexcept {
  const std::uint8_t format = regs_[reg::kDataFormat];
  const unsigned range_bits = format & reg::kDataFormatRangeMask;
  const bool full_res = (format & reg::kDataFormatFullRes) != 0;
  // Full resolution: 256 LSB/g and 10 + range bits; 10-bit mode: the range
  // spread over 10 bits (Table 1, "Sensitivity").
  const int bits = full_res ? 10 + static_cast<int>(range_bits) : 10;
  const double g_per_count =
      full_res ? 1.0 / 256.0 : static_cast<double>(reg::kRangesG[range_bits]) / 512.0;
  const std::int32_t limit = (std::int32_t{1} << (bits - 1)) - 1;
  const bool left = (format & reg::kDataFormatJustify) != 0;
  Frame frame{};
  for (int axis = 0; axis < 3; ++axis) {
    const std::int32_t c = to_counts(g[axis], g_per_count, limit);
    std::uint32_t word = static_cast<std::uint32_t>(c) & 0xFFFFU;  // sign-extended, right
    if (left) word = (static_cast<std::uint32_t>(c) << (16 - bits)) & 0xFFFFU;
    // Little-endian: DATAx0 is the least significant byte.
    frame[static_cast<std::size_t>(2 * axis)] = static_cast<std::uint8_t>(word & 0xFFU);
    frame[static_cast<std::size_t>(2 * axis + 1)] = static_cast<std::uint8_t>(word >> 8);
  }
  return frame;
}

void SimAdxl345::on_sample(const Eigen::Vector3d& g, double temp_c) noexcept {
  (void)temp_c;  // no thermometer
  Eigen::Vector3d a = g;
  if ((regs_[reg::kDataFormat] & reg::kDataFormatSelfTest) != 0) {
    // The electrostatic force adds to the acceleration ("Self-Test").
    for (int axis = 0; axis < 3; ++axis) a[axis] += kSelfTestTypicalG[axis] * self_test_gain_;
  }
  const std::uint8_t ofs[3] = {regs_[reg::kOfsx], regs_[reg::kOfsy], regs_[reg::kOfsz]};
  for (int axis = 0; axis < 3; ++axis) {
    const int v = ofs[axis] >= 0x80 ? static_cast<int>(ofs[axis]) - 256 : ofs[axis];
    a[axis] += kOffsetGPerLsb * static_cast<double>(v);
  }
  latest_ = encode(a);
  const std::uint8_t mode = fifo_mode();
  if (mode == reg::kFifoModeBypass) {
    // Bypass: overrun when new data replace unread data.
    if ((regs_[reg::kIntSource] & reg::kIntDataReady) != 0) set_flag(reg::kIntOverrun, true);
    set_flag(reg::kIntDataReady, true);
    update_fifo_flags();
    return;
  }
  if (fifo_count_ == reg::kFifoDepth) {
    set_flag(reg::kIntOverrun, true);
    if (mode == reg::kFifoModeFifo) {
      update_fifo_flags();
      return;  // FIFO mode: full, stops collecting
    }
    // Stream (and trigger, simplified): keep the latest 32, drop the oldest.
    fifo_head_ = (fifo_head_ + 1) % reg::kFifoDepth;
    --fifo_count_;
  }
  fifo_[(fifo_head_ + fifo_count_) % reg::kFifoDepth] = latest_;
  ++fifo_count_;
  update_fifo_flags();
}

bool SimAdxl345::data_ready_pin() const noexcept {
  // INT1 carries the enabled interrupts whose INT_MAP bit is 0; active high
  // unless INT_INVERT ("Register 0x2F—INT_MAP", "Register 0x31").
  const unsigned active = static_cast<unsigned>(regs_[reg::kIntSource]) & regs_[reg::kIntEnable] &
                          ~static_cast<unsigned>(regs_[reg::kIntMap]) & 0xFFU;
  const bool invert = (regs_[reg::kDataFormat] & reg::kDataFormatIntInvert) != 0;
  return (active != 0) != invert;
}

}  // namespace accelcal::simulation
