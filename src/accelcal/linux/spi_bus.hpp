// SPDX-License-Identifier: MIT
// accelcal::linux_drivers: LinuxSpiBus, a chip on /dev/spidevB.C, each
// register access ONE SPI_IOC_MESSAGE(2) with chip select held throughout.
// See docs/drivers.md, "SPI: `/dev/spidevB.C`".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/linux/host_clock.hpp"
#include "accelcal/linux/linux_bus.hpp"
#include "accelcal/linux/sys_calls.hpp"

namespace accelcal::linux_drivers {

class LinuxSpiBus final : public LinuxBus {
 public:
  /// spidev's default per-message limit (module parameter bufsiz, 4096
  /// bytes unless spidev.bufsiz= is given at boot); longer messages fail
  /// with EMSGSIZE (kInvalidArgument). Not checked here: it is configurable.
  static constexpr std::size_t kDefaultSpidevBufsiz = 4096;

  explicit LinuxSpiBus(SysCalls& sys = libc_sys_calls(), Clock& clock = host_clock()) noexcept
      : LinuxBus(sys, clock) {}

  /// Opens `path` (e.g. "/dev/spidev0.0"), sets the clock `mode` (0-3:
  /// CPOL << 1 | CPHA; ADXL345 and LIS3DH use 3), 8 bits per word and the
  /// maximum clock `speed_hz`, and reads each back. Mode bits other than
  /// CPOL/CPHA that the device tree set (CS_HIGH, 3WIRE...) are kept.
  ///   kInvalidArgument  mode > 3 or speed_hz == 0
  ///   kUnavailable      cannot open, or the device refused a setting
  ///   kUnsupported      not an spidev device, or a setting did not stick
  Expected<void> open(const std::string& path, std::uint8_t mode, std::uint32_t speed_hz);

  BusKind kind() const noexcept override { return BusKind::kSpi; }

  /// The full mode byte read back at open (CPOL/CPHA in bits 1 and 0).
  std::uint8_t mode() const noexcept { return mode_; }
  /// The maximum speed read back at open; every transfer asks for it.
  std::uint32_t speed_hz() const noexcept { return speed_hz_; }
  std::string describe() const override;

 private:
  Status do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                           std::chrono::microseconds timeout) noexcept override;
  Status do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                            std::chrono::microseconds timeout) noexcept override;
  Expected<void> setup(std::uint8_t mode, std::uint32_t speed_hz);
  Status message(const std::uint8_t* tx, std::uint8_t* rx, std::size_t n, const char* what,
                 std::chrono::microseconds timeout);

  std::uint8_t first_byte_ = 0;  // the first transfer's tx buffer
  std::uint8_t mode_ = 0;
  std::uint32_t speed_hz_ = 0;
};

}  // namespace accelcal::linux_drivers
