// SPDX-License-Identifier: MIT
#include "accelcal/simulation/sim_mpu6050.hpp"

#include <cmath>

#include "accelcal/drivers/mpu6050.hpp"

namespace accelcal::simulation {

namespace r = accelcal::mpu6050_reg;

namespace {

/// Gyroscope start-up is not modelled; XG_TEST..ZG_TEST codes the factory
/// would have written (any 5-bit values).
constexpr std::uint8_t kGyroTrim[3] = {0x0C, 0x11, 0x09};
/// Pulse width of the INT pin with LATCH_INT_EN = 0 ([RM] 4.14).
constexpr double kIntPulseS = 50e-6;

bool read_only(std::uint8_t reg) noexcept {
  return (reg >= r::kSelfTestX && reg <= r::kSelfTestA) || reg == r::kI2cMstStatus ||
         reg == r::kIntStatus || (reg >= r::kAccelXoutH && reg <= r::kExtSensData23) ||
         reg == r::kFifoCountH || reg == r::kFifoCountL || reg == r::kWhoAmI;
}

void put_be16(std::uint8_t* out, std::int32_t value) noexcept {
  const auto u = static_cast<std::uint16_t>(value & 0xFFFF);
  out[0] = static_cast<std::uint8_t>(u >> 8);
  out[1] = static_cast<std::uint8_t>(u & 0xFFU);
}

}  // namespace

SimMpu6050::SimMpu6050(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz)
    : SimChip(kind, clock, device, bus_hz) {
  power_on_reset();
}

void SimMpu6050::set_factory_trim(std::uint8_t xa, std::uint8_t ya, std::uint8_t za) noexcept {
  trim_[0] = static_cast<std::uint8_t>(xa & 0x1FU);
  trim_[1] = static_cast<std::uint8_t>(ya & 0x1FU);
  trim_[2] = static_cast<std::uint8_t>(za & 0x1FU);
  write_trim();
}

void SimMpu6050::write_trim() noexcept {
  // [RM] 4.1: SELF_TEST_X/Y/Z bits 7:5 = xA_TEST[4:2], bits 4:0 = xG_TEST;
  // SELF_TEST_A bits 5:4 / 3:2 / 1:0 = XA/YA/ZA_TEST[1:0].
  std::uint8_t a = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const unsigned code = trim_[axis];
    regs_[static_cast<std::size_t>(r::kSelfTestX + axis)] =
        static_cast<std::uint8_t>(((code >> 2) << 5) | kGyroTrim[axis]);
    a = static_cast<std::uint8_t>(a | ((code & 0x03U) << (4 - 2 * axis)));
  }
  regs_[r::kSelfTestA] = a;
}

void SimMpu6050::power_on_reset() noexcept {
  regs_.fill(0);
  regs_[r::kPwrMgmt1] = r::kPwrMgmt1PowerOn;
  regs_[r::kWhoAmI] = r::kIdentityValue;
  write_trim();
  int_status_ = 0;
  int_set_s_ = -1.0;
  pulse_unseen_ = false;
  fifo_clear();
  fifo_last_ = 0;
}

std::uint8_t SimMpu6050::identity_register() const noexcept {
  return r::kWhoAmI;
}

SimChip::Access SimMpu6050::decode(std::uint8_t first, bool read, std::size_t n) const noexcept {
  (void)read;
  (void)n;
  // I2C: the byte after SLA+W is the register address ([PS] 9.3). On SPI
  // there is no decoder (read_reg/write_reg see the bus kind).
  Access access;
  access.reg = first;
  access.increment = true;
  return access;
}

std::uint8_t SimMpu6050::next_reg(std::uint8_t reg) const noexcept {
  if (reg == r::kFifoRw) return reg;  // a burst of FIFO_R_W drains the FIFO
  return static_cast<std::uint8_t>(reg + 1U);
}

std::uint8_t SimMpu6050::peek(std::uint8_t reg) const noexcept {
  switch (reg) {
    case r::kIntStatus: return int_status_;
    case r::kFifoCountH: return static_cast<std::uint8_t>(fifo_size_ >> 8);
    case r::kFifoCountL: return static_cast<std::uint8_t>(fifo_size_ & 0xFFU);
    case r::kFifoRw: return fifo_size_ > 0 ? fifo_[fifo_head_] : fifo_last_;
    default: break;
  }
  return reg < regs_.size() ? regs_[reg] : std::uint8_t{0};
}

std::uint8_t SimMpu6050::read_reg(std::uint8_t reg) noexcept {
  if (kind() != BusKind::kI2c) return 0xFF;  // no SPI: MISO floats high
  std::uint8_t value = 0;
  switch (reg) {
    case r::kIntStatus:
      value = int_status_;
      int_status_ = 0;  // [RM] 4.16: cleared by reading INT_STATUS
      break;
    case r::kFifoRw: value = fifo_pop(); break;
    default: value = peek(reg); break;
  }
  // [RM] 4.14 INT_RD_CLEAR: any read clears the interrupt status.
  if ((regs_[r::kIntPinCfg] & r::kIntRdClear) != 0) int_status_ = 0;
  return value;
}

void SimMpu6050::write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
  if (kind() != BusKind::kI2c) return;  // no SPI: nobody listens
  if (reg > r::kLastRegister || read_only(reg)) return;
  switch (reg) {
    case r::kPwrMgmt1:
      if ((value & r::kDeviceReset) != 0) {  // [RM] 4.28: self-clearing
        power_on_reset();
        return;
      }
      break;
    case r::kUserCtrl:
      // [RM] 4.27: FIFO_RESET acts while FIFO_EN = 0; the reset bits clear
      // themselves. SIG_COND_RESET also clears the sensor registers.
      if ((value & r::kFifoReset) != 0 && (value & r::kUserFifoEn) == 0) fifo_clear();
      if ((value & r::kSigCondReset) != 0) {
        for (std::size_t i = r::kAccelXoutH; i < static_cast<std::size_t>(r::kExtSensData00); ++i) {
          regs_[i] = 0;
        }
      }
      value =
          static_cast<std::uint8_t>(value & ~(r::kFifoReset | r::kI2cMstReset | r::kSigCondReset));
      break;
    case r::kFifoRw: fifo_push(value); return;
    default: break;
  }
  regs_[reg] = value;
}

double SimMpu6050::sample_period_s() const noexcept {
  const std::uint8_t pwr1 = regs_[r::kPwrMgmt1];
  const std::uint8_t pwr2 = regs_[r::kPwrMgmt2];
  if ((pwr1 & r::kSleep) != 0) return 0.0;
  constexpr std::uint8_t kAllStandby = r::kStbyXa | r::kStbyYa | r::kStbyZa;
  if ((pwr2 & kAllStandby) == kAllStandby) return 0.0;
  if ((pwr1 & r::kCycle) != 0) {
    // [RM] 4.29 LP_WAKE_CTRL: 1.25, 5, 20, 40 Hz.
    constexpr double kWakeHz[4] = {1.25, 5.0, 20.0, 40.0};
    return 1.0 / kWakeHz[(pwr2 >> r::kLpWakeCtrlShift) & 0x03U];
  }
  const unsigned dlpf = regs_[r::kConfig] & r::kDlpfCfgMask;
  const double gyro_hz = (dlpf == 0 || dlpf == 7) ? 8000.0 : 1000.0;
  return (1.0 + static_cast<double>(regs_[r::kSmplrtDiv])) / gyro_hz;
}

void SimMpu6050::on_sample(const Eigen::Vector3d& g, double temp_c) noexcept {
  const std::uint8_t accel_config = regs_[r::kAccelConfig];
  const unsigned afs = (accel_config & r::kAfsSelMask) >> r::kAfsSelShift;
  const double g_per_count = 1.0 / static_cast<double>(r::kCountsPerG[afs]);
  const std::uint8_t st_bits[3] = {r::kXaSt, r::kYaSt, r::kZaSt};
  for (int axis = 0; axis < 3; ++axis) {
    double value = g[axis];
    if ((accel_config & st_bits[axis]) != 0) {
      value += self_test_gain_ * static_cast<double>(r::factory_trim_g(trim_[axis]));
    }
    const std::int32_t counts = to_counts(value, g_per_count, 32767);
    put_be16(&regs_[static_cast<std::size_t>(r::kAccelXoutH + 2 * axis)], counts);
  }
  const double temp_counts = std::nearbyint((temp_c - static_cast<double>(r::kTempOffsetC)) *
                                            static_cast<double>(r::kTempCountsPerC));
  const double clamped = std::fmax(-32768.0, std::fmin(32767.0, temp_counts));
  put_be16(&regs_[r::kTempOutH], static_cast<std::int32_t>(clamped));
  for (std::size_t i = r::kGyroXoutH; i < r::kGyroXoutH + 6U; ++i) regs_[i] = 0;

  // FIFO ([RM] 4.7): the enabled sensor registers in register order.
  if ((regs_[r::kUserCtrl] & r::kUserFifoEn) != 0) {
    const std::uint8_t en = regs_[r::kFifoEn];
    if ((en & r::kAccelFifoEn) != 0) {
      for (std::size_t i = 0; i < 6; ++i) fifo_push(regs_[r::kAccelXoutH + i]);
    }
    if ((en & r::kTempFifoEn) != 0) {
      fifo_push(regs_[r::kTempOutH]);
      fifo_push(regs_[r::kTempOutH + 1U]);
    }
    const std::uint8_t gyro_bits[3] = {r::kXgFifoEn, r::kYgFifoEn, r::kZgFifoEn};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      if ((en & gyro_bits[axis]) != 0) {
        fifo_push(regs_[r::kGyroXoutH + 2 * axis]);
        fifo_push(regs_[r::kGyroXoutH + 2 * axis + 1]);
      }
    }
  }
  // DATA_RDY_INT only while DATA_RDY_EN is set (see the header).
  if ((regs_[r::kIntEnable] & r::kDataRdyInt) != 0) {
    int_status_ = static_cast<std::uint8_t>(int_status_ | r::kDataRdyInt);
    int_set_s_ = now_s();
    pulse_unseen_ = true;
  }
}

bool SimMpu6050::data_ready_pin() const noexcept {
  const std::uint8_t cfg = regs_[r::kIntPinCfg];
  const std::uint8_t enabled =
      regs_[r::kIntEnable] & (r::kDataRdyInt | r::kFifoOflowInt | r::kI2cMstInt);
  bool asserted = (int_status_ & enabled) != 0;
  if (asserted && (cfg & r::kLatchIntEn) == 0) {
    // Pulse mode: SimChip only looks at the pin after each sample and each
    // access, so a 50 us pulse is shown high at the first look after it
    // started and low afterwards; the base class then counts one rising
    // edge per pulse (pulses of samples caught up in one batch merge).
    asserted = pulse_unseen_ && now_s() - int_set_s_ < kIntPulseS;
    pulse_unseen_ = false;
  }
  const bool active_low = (cfg & r::kIntLevel) != 0;
  return active_low ? !asserted : asserted;
}

void SimMpu6050::fifo_push(std::uint8_t byte) noexcept {
  if (fifo_size_ == fifo_.size()) {
    // [RM] 4.33: on overflow the oldest data are lost.
    fifo_head_ = (fifo_head_ + 1) % fifo_.size();
    --fifo_size_;
    int_status_ = static_cast<std::uint8_t>(int_status_ | r::kFifoOflowInt);
  }
  fifo_[(fifo_head_ + fifo_size_) % fifo_.size()] = byte;
  ++fifo_size_;
}

std::uint8_t SimMpu6050::fifo_pop() noexcept {
  // [RM] 4.33: an empty FIFO reads the last byte read.
  if (fifo_size_ == 0) return fifo_last_;
  fifo_last_ = fifo_[fifo_head_];
  fifo_head_ = (fifo_head_ + 1) % fifo_.size();
  --fifo_size_;
  return fifo_last_;
}

void SimMpu6050::fifo_clear() noexcept {
  fifo_head_ = 0;
  fifo_size_ = 0;
}

}  // namespace accelcal::simulation
