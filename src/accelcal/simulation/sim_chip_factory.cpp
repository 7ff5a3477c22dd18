// SPDX-License-Identifier: MIT
#include "accelcal/simulation/sim_adxl345.hpp"
#include "accelcal/simulation/sim_chip.hpp"
#include "accelcal/simulation/sim_lis3dh.hpp"
#include "accelcal/simulation/sim_mpu6050.hpp"

namespace accelcal::simulation {

std::unique_ptr<SimChip> make_sim_chip(ChipId chip, BusKind kind, VirtualClock& clock,
                                       HandDevice& device) {
  // The contract's bus clocks: I2C fast mode, SPI at its default 1 MHz.
  const std::uint32_t hz = kind == BusKind::kI2c ? 400000U : 1000000U;
  switch (chip) {
    case ChipId::kAdxl345: return std::make_unique<SimAdxl345>(kind, clock, device, hz);
    case ChipId::kLis3dh: return std::make_unique<SimLis3dh>(kind, clock, device, hz);
    case ChipId::kMpu6050:
      // I2C only: the MPU-6000 is the SPI sibling.
      if (kind != BusKind::kI2c) return nullptr;
      return std::make_unique<SimMpu6050>(kind, clock, device, hz);
  }
  return nullptr;
}

}  // namespace accelcal::simulation
