// SPDX-License-Identifier: MIT
// accelcal: the chips accelcal drives, by ChipId: their identity values and
// default I2C addresses (facts from each driver's header, where the data
// sheet is cited).
#pragma once

#include <cstdint>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/drivers/lis3dh.hpp"
#include "accelcal/drivers/mpu6050.hpp"

namespace accelcal {

/// The value the chip's identity register holds (ADXL345 DEVID, MPU-6050
/// and LIS3DH WHO_AM_I).
constexpr std::uint8_t identity_value(ChipId chip) noexcept {
  switch (chip) {
    case ChipId::kAdxl345: return adxl345_reg::kIdentityValue;
    case ChipId::kMpu6050: return mpu6050_reg::kIdentityValue;
    case ChipId::kLis3dh: return lis3dh_reg::kIdentityValue;
  }
  return 0;
}

/// The I2C address with the address pin low (ADXL345 SDO/ALT ADDRESS,
/// MPU-6050 AD0, LIS3DH SA0): the contract's default.
constexpr std::uint8_t default_i2c_address(ChipId chip) noexcept {
  switch (chip) {
    case ChipId::kAdxl345: return adxl345_reg::kDefaultI2cAddress;
    case ChipId::kMpu6050: return mpu6050_reg::kDefaultI2cAddress;
    case ChipId::kLis3dh: return lis3dh_reg::kDefaultI2cAddress;
  }
  return 0;
}

/// Whether the chip has an SPI interface (the MPU-6050 has not).
constexpr bool has_spi(ChipId chip) noexcept {
  return chip != ChipId::kMpu6050;
}

}  // namespace accelcal
