// SPDX-License-Identifier: MIT
// SimMpu6050: the MPU-6050's register map behind a SimChip (accelerometer,
// thermometer, interrupt logic and FIFO; the gyroscope reads 0).
//
// Facts from the MPU-6000/MPU-6050 Register Map rev 4.2 ([RM]) and Product
// Specification rev 3.4 ([PS]); see include/accelcal/drivers/mpu6050.hpp.
//   - Power-on: every register 0x00 except PWR_MGMT_1 = 0x40 (asleep) and
//     WHO_AM_I = 0x68 ([RM] 3); SELF_TEST_X..A hold the factory trim.
//   - I2C: the first byte is the register; bursts increment, except at
//     FIFO_R_W (0x74), where a burst keeps popping the FIFO ([RM] 4.33).
//     The MPU-6050 has no SPI ([PS] 9): on a kSpi bus nothing drives MISO,
//     every byte reads 0xFF and writes go nowhere.
//   - Measures while PWR_MGMT_1.SLEEP = 0 and not all accelerometer axes are
//     in standby (PWR_MGMT_2), at 1 kHz (DLPF_CFG 1..6) or 8 kHz (0, 7)
//     divided by 1 + SMPLRT_DIV ([RM] 4.2); in CYCLE mode at LP_WAKE_CTRL's
//     1.25/5/20/40 Hz ([RM] 4.29). The DLPF's filtering is not simulated.
//   - Counts: 16-bit two's complement, big-endian, 16384/8192/4096/2048
//     LSB/g by AFS_SEL, saturated at -32768..32767. TEMP_OUT =
//     (T − 36.53)·340 ([RM] 4.18).
//   - INT_STATUS: DATA_RDY_INT is set at each sample ONLY WHILE
//     INT_ENABLE.DATA_RDY_EN is on (the silicon sets the status bit of a
//     disabled data-ready interrupt unreliably; the simulation never sets
//     it, so a driver that polls DATA_RDY_INT without enabling it sees no
//     data), FIFO_OFLOW_INT at an overflow; reading INT_STATUS clears it,
//     and with INT_RD_CLEAR any read does ([RM] 4.14, 4.15, 4.16). There is
//     no status-only setting: DATA_RDY_EN also routes the bit to the INT
//     pin. The INT pin is asserted while an enabled status bit
//     is set (LATCH_INT_EN = 1) or, in pulse mode, as a 50 us pulse per
//     sample (seen high once; see data_ready_pin()); INT_LEVEL = 1 inverts
//     it (active low). Open drain is treated like push-pull.
//   - FIFO: 1024 bytes; each sample appends, in register order, the
//     accelerometer (ACCEL_FIFO_EN), TEMP_OUT (TEMP_FIFO_EN) and the
//     enabled gyro axes (0) while USER_CTRL.FIFO_EN = 1; when full the oldest
//     bytes are dropped and FIFO_OFLOW_INT is set ([RM] 4.33). FIFO_COUNTH/L
//     give the level, FIFO_R_W reads pop (an empty FIFO repeats the last
//     byte), USER_CTRL.FIFO_RESET empties it while FIFO_EN = 0.
//   - Self-test: while XA_ST/YA_ST/ZA_ST are set, that axis reads the
//     factory trim's response (FT of [RM] 4.1, in g) times
//     self_test_gain() more.
//   - Writes to read-only registers (SELF_TEST trim, I2C_MST_STATUS,
//     INT_STATUS, the data registers, FIFO_COUNT, WHO_AM_I) are ignored.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/simulation/sim_chip.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"

namespace accelcal::simulation {

class SimMpu6050 final : public SimChip {
 public:
  SimMpu6050(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz = 400000);

  ChipId chip() const noexcept override { return ChipId::kMpu6050; }

  /// Scales the self-test deflection (1: the factory trim's response; 0:
  /// no response, so the self-test fails).
  void set_self_test_gain(double gain) noexcept { self_test_gain_ = gain; }
  double self_test_gain() const noexcept { return self_test_gain_; }
  /// The 5-bit factory-trim codes of the accelerometer axes (stored in
  /// SELF_TEST_X..A; kept across resets). Defaults 16, 12, 20.
  void set_factory_trim(std::uint8_t xa, std::uint8_t ya, std::uint8_t za) noexcept;

  /// A register's content without a read's side effects (INT_STATUS and the
  /// FIFO registers show their live values).
  std::uint8_t peek(std::uint8_t reg) const noexcept;
  /// Bytes in the FIFO.
  std::size_t fifo_level() const noexcept { return fifo_size_; }

 protected:
  Access decode(std::uint8_t first, bool read, std::size_t n) const noexcept override;
  std::uint8_t read_reg(std::uint8_t reg) noexcept override;
  void write_reg(std::uint8_t reg, std::uint8_t value) noexcept override;
  std::uint8_t next_reg(std::uint8_t reg) const noexcept override;
  double sample_period_s() const noexcept override;
  void on_sample(const Eigen::Vector3d& g, double temp_c) noexcept override;
  bool data_ready_pin() const noexcept override;
  void power_on_reset() noexcept override;
  std::uint8_t identity_register() const noexcept override;

 private:
  void write_trim() noexcept;
  void fifo_push(std::uint8_t byte) noexcept;
  std::uint8_t fifo_pop() noexcept;
  void fifo_clear() noexcept;

  std::array<std::uint8_t, 128> regs_{};
  std::uint8_t int_status_ = 0;
  /// Time DATA_RDY_INT/FIFO_OFLOW_INT were last set (pulse mode), s.
  double int_set_s_ = -1.0;
  /// Pulse mode: the pulse of the latest sample has not been looked at yet.
  mutable bool pulse_unseen_ = false;
  std::array<std::uint8_t, 1024> fifo_{};
  std::size_t fifo_head_ = 0;
  std::size_t fifo_size_ = 0;
  std::uint8_t fifo_last_ = 0;
  std::uint8_t trim_[3] = {16, 12, 20};
  double self_test_gain_ = 1.0;
};

}  // namespace accelcal::simulation
