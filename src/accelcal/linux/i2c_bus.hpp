// SPDX-License-Identifier: MIT
// accelcal::linux_drivers: LinuxI2cBus, a chip on /dev/i2c-N, each register
// access ONE I2C_RDWR ioctl (a repeated START, no other bus user in between).
// See docs/drivers.md, "I2C: `/dev/i2c-N`".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/linux/host_clock.hpp"
#include "accelcal/linux/linux_bus.hpp"
#include "accelcal/linux/sys_calls.hpp"

namespace accelcal::linux_drivers {

class LinuxI2cBus final : public LinuxBus {
 public:
  /// i2c-dev refuses a message longer than this (drivers/i2c/i2c-dev.c,
  /// i2cdev_ioctl_rdwr: "len > 8192" gives EINVAL); checked before the call.
  static constexpr std::size_t kMaxMessageBytes = 8192;

  explicit LinuxI2cBus(SysCalls& sys = libc_sys_calls(), Clock& clock = host_clock()) noexcept
      : LinuxBus(sys, clock) {}

  /// Opens `path` (e.g. "/dev/i2c-1") for the 7-bit `address` (0x08-0x77;
  /// the others are reserved by the I2C specification, NXP UM10204 3.1.12)
  /// and checks with I2C_FUNCS that the adapter does plain I2C
  /// (I2C_FUNC_I2C), not only SMBus. Nothing is sent to the chip.
  ///   kInvalidArgument  address out of range
  ///   kUnavailable      cannot open (no such device, permission denied...)
  ///   kUnsupported      not an I2C adapter, or an SMBus-only one
  Expected<void> open(const std::string& path, std::uint16_t address);

  BusKind kind() const noexcept override { return BusKind::kI2c; }

  std::uint16_t address() const noexcept { return address_; }
  /// The adapter's I2C_FUNCS mask, read at open.
  unsigned long functionality() const noexcept { return funcs_; }
  std::string describe() const override;

 private:
  Status do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                           std::chrono::microseconds timeout) noexcept override;
  Status do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                            std::chrono::microseconds timeout) noexcept override;
  Status transfer(void* msgs, unsigned count, const char* what, std::chrono::microseconds timeout);

  std::uint16_t address_ = 0;
  unsigned long funcs_ = 0;
  std::vector<std::uint8_t> write_buffer_;  // register byte + data, one message
};

}  // namespace accelcal::linux_drivers
