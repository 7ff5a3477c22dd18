// SPDX-License-Identifier: MIT
// SimAdxl345: the ADXL345's register map behind a SimChip (ADXL345 data
// sheet, Analog Devices, Rev. E; register constants from
// accelcal/drivers/adxl345.hpp, namespace adxl345_reg).
//
// Modelled:
//   - power-on values (Table 19): DEVID 0xE5, BW_RATE 0x0A, INT_SOURCE 0x02,
//     all others 0; standby until POWER_CTL Measure is set;
//   - first byte: I2C = register address, bursts auto-increment; SPI bit 7
//     R/W, bit 6 MB (the address increments only with MB), bits 5:0 the
//     address. An SPI frame whose R/W bit disagrees with the transfer is
//     what the chip would make of it: a "read" without R/W writes the 0x00
//     bytes the master clocks out (and reads 0x00 back), a "write" with R/W
//     set writes nothing;
//   - rate from BW_RATE (3200 Hz / 2^(15 − code)); in sleep mode the wakeup
//     rate (8/4/2/1 Hz) of POWER_CTL;
//   - DATA_FORMAT: range, FULL_RES (256 LSB/g) or 10-bit (2 g: 256, 4 g:
//     128, 8 g: 64, 16 g: 32 LSB/g), saturation at the range's full scale,
//     right-justified sign-extended or left-justified (Justify), little-endian
//     pairs; OFSX/Y/Z added (15.6 mg/LSB);
//   - INT_SOURCE: DATA_READY set by a sample and cleared by a data-register
//     read (in a FIFO mode: set while the FIFO holds entries), watermark
//     (entries >= samples), overrun; reading INT_SOURCE clears nothing we
//     model (the tap/activity/free-fall bits are never set);
//   - INT1 pin: INT_SOURCE & INT_ENABLE & ~INT_MAP, inverted by INT_INVERT;
//     INT2 is not wired to anything here;
//   - FIFO: 32 levels; FIFO mode stops when full, stream and trigger modes
//     (trigger simplified to stream) drop the oldest; FIFO_STATUS entries;
//     a data-register read pops one level per transaction (the data sheet's
//     "each FIFO level is cleared after any read"); bypass empties it;
//   - self-test: while DATA_FORMAT SELF_TEST is set the typical deflection
//     (kSelfTestTypicalG, × set_self_test_gain()) is added to the reading;
//   - writes to read-only or reserved registers are ignored.
// Not modelled: the 33rd entry in the output filter, the 5 µs FIFO read
// spacing, low-power noise, tap/activity/free-fall detection, 3-wire SPI.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>

#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/simulation/sim_chip.hpp"

namespace accelcal::simulation {

class SimAdxl345 final : public SimChip {
 public:
  /// The typical self-test deflection in g (X, Y, Z) at VS = 2.5 V. The data
  /// sheet gives limits only (Table 15: X 50..540, Y −540..−50, Z 75..875 LSB
  /// at 256 LSB/g); this is the middle of each range.
  static constexpr double kSelfTestTypicalG[3] = {295.0 / 256.0, -295.0 / 256.0, 475.0 / 256.0};

  SimAdxl345(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz = 400000);

  ChipId chip() const noexcept override { return ChipId::kAdxl345; }

  /// Scales the self-test deflection (1: typical; 0: a dead actuator, so the
  /// self-test fails).
  void set_self_test_gain(double gain) noexcept { self_test_gain_ = gain; }
  double self_test_gain() const noexcept { return self_test_gain_; }

  /// Entries in the FIFO now (without a bus transaction).
  std::size_t fifo_entries() const noexcept { return fifo_count_; }
  /// A register's current value without side effects (for tests).
  std::uint8_t peek(std::uint8_t reg) const noexcept;

 protected:
  Access decode(std::uint8_t first, bool read, std::size_t n) const noexcept override;
  std::uint8_t read_reg(std::uint8_t reg) noexcept override;
  void write_reg(std::uint8_t reg, std::uint8_t value) noexcept override;
  double sample_period_s() const noexcept override;
  void on_sample(const Eigen::Vector3d& g, double temp_c) noexcept override;
  bool data_ready_pin() const noexcept override;
  void power_on_reset() noexcept override;
  std::uint8_t identity_register() const noexcept override { return adxl345_reg::kDevid; }

 private:
  using Frame = std::array<std::uint8_t, adxl345_reg::kDataBytes>;
  /// What the current transaction does with the register map (SPI framing).
  enum class Txn : std::uint8_t { kNormal, kReadAsWriteZeros, kWriteIgnored };

  static bool writable(std::uint8_t reg) noexcept;
  Frame encode(const Eigen::Vector3d& g) const noexcept;
  /// The first data-register read of a transaction: latches the frame the
  /// data registers show (the FIFO's oldest entry, popped, in a FIFO mode)
  /// and clears the flags the read clears.
  void latch_data() noexcept;
  void update_fifo_flags() noexcept;
  void set_flag(std::uint8_t bit, bool on) noexcept;
  std::uint8_t fifo_mode() const noexcept;

  std::array<std::uint8_t, 64> regs_{};
  Frame latest_{};
  Frame shown_{};
  std::array<Frame, adxl345_reg::kFifoDepth> fifo_{};
  std::size_t fifo_head_ = 0;
  std::size_t fifo_count_ = 0;
  double self_test_gain_ = 1.0;
  // Per-transaction state, set by decode() (called once at the start of
  // every transaction, hence mutable).
  mutable Txn txn_ = Txn::kNormal;
  mutable bool txn_latched_ = false;
};

}  // namespace accelcal::simulation
