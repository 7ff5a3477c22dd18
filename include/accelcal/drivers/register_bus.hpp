// SPDX-License-Identifier: MIT
// accelcal: RegisterBus, what a chip driver needs from an I2C or SPI bus.
//
// Every accelerometer accelcal drives is a bank of 8-bit registers behind
// one byte of "address" (I2C: the sub-address written after the slave
// address; SPI: the command byte clocked out first). A driver needs exactly
// two operations on it, each one bus transaction:
//
//   read_registers(first, out, n)   I2C: START, SLA+W, first, repeated START,
//                                        SLA+R, n bytes (ACK..., NACK), STOP
//                                   SPI: CS low, first out, n bytes in
//                                        (0x00 clocked out), CS high
//   write_registers(first, data, n) I2C: START, SLA+W, first, n bytes, STOP
//                                   SPI: CS low, first and n bytes out, CS high
//
// The bus sends `first` VERBATIM. It never sets a read bit, a multi-byte
// bit or an auto-increment bit: those belong to the chip, so the driver puts
// them into `first`. It asks kind() which transport it has. For the chips of
// accelcal (register facts from their datasheets):
//
//   chip     bus  read of n bytes from reg           write of n bytes to reg
//   ADXL345  I2C  first = reg (I2C reads and writes  first = reg
//                 auto-increment)
//   ADXL345  SPI  first = 0x80 | (n > 1 ? 0x40 : 0)  first = (n > 1 ? 0x40 : 0)
//                 | reg  (bit 7 R/W, bit 6 MB)        | reg
//                 SPI mode 3 (CPOL = 1, CPHA = 1), at most 5 MHz
//                 (ADXL345 data sheet, "Serial Communications": SPI, Figures
//                 37-39, and I2C)
//   LIS3DH   I2C  first = (n > 1 ? 0x80 : 0) | reg   same
//                 (SUB(7) = 1 auto-increments the sub-address)
//   LIS3DH   SPI  first = 0x80 | (n > 1 ? 0x40 : 0)  first = (n > 1 ? 0x40 : 0)
//                 | reg  (bit 7 RW, bit 6 MS)         | reg
//                 SPI clock idles high: mode 3, at most 10 MHz
//                 (LIS3DH data sheet DocID17530, section 6: "Digital
//                 interfaces", I2C and SPI bus interface)
//   MPU-6050 I2C  first = reg (burst reads and writes auto-increment, except
//                 that a burst read of FIFO_R_W (0x74) returns successive
//                 FIFO bytes; MPU-6000/6050 Product Specification, "I2C
//                 Interface", and Register Map, FIFO_R_W)
//
// A board that wants accelcal's drivers in firmware implements this class
// on its HAL (e.g. a memory read with a timeout for I2C, a CS-framed
// transmit/receive for SPI): see docs/drivers.md, "Porting to a board".
//
// No heap, no exceptions, no RTTI; the destructor is protected and not
// virtual, so no operator delete is needed (host code that owns buses through
// a base pointer uses accelcal::linux_drivers::LinuxBus, which has a virtual
// destructor).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "accelcal/status.hpp"

namespace accelcal {

/// The transport under a RegisterBus; the driver picks the bits of the
/// first byte from it (see the table above).
enum class BusKind : std::uint8_t {
  kI2c = 0,
  kSpi = 1,
};

constexpr const char* to_string(BusKind kind) noexcept {
  switch (kind) {
    case BusKind::kI2c: return "i2c";
    case BusKind::kSpi: return "spi";
  }
  return "unknown";
}

/// One chip's registers on one bus (I2C: a bus and a slave address; SPI: a
/// bus and a chip select). Not thread-safe: one driver uses one bus object.
///
/// Status codes of read_registers() and write_registers():
///   kOk                 the transaction completed (on SPI "completed" says
///                       nothing about the chip: SPI has no ACK, so a missing
///                       chip reads as 0x00 or 0xFF; drivers check identity).
///   kInvalidArgument    a null buffer with n > 0, n == 0 on a read, or n
///                       beyond what the bus can move in one transaction.
///   kUnavailable        no ACK (no device at the address, or it stopped
///                       answering), bus error, lost arbitration after the
///                       retries, device gone, bus not open.
///   kDeadlineExceeded   the transaction did not finish within `timeout`
///                       (or within the platform's own bus timeout).
///   kUnsupported        the bus controller cannot do this transaction.
///   kInternal           a bug in the bus implementation.
/// On failure the contents of `out` are unspecified.
class RegisterBus {
 public:
  virtual BusKind kind() const noexcept = 0;

  /// Sends `first` (verbatim) and reads `n` bytes into `out`, in one
  /// transaction: a repeated START on I2C, one chip-select frame on SPI.
  /// Requires n >= 1 and out != nullptr.
  virtual Status read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                std::chrono::microseconds timeout) noexcept = 0;

  /// Sends `first` (verbatim) followed by the `n` bytes of `data`, in one
  /// transaction. n == 0 sends `first` alone (data may then be null).
  virtual Status write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                 std::chrono::microseconds timeout) noexcept = 0;

 protected:
  RegisterBus() = default;
  RegisterBus(const RegisterBus&) = default;
  RegisterBus& operator=(const RegisterBus&) = default;
  ~RegisterBus() = default;
};

/// Convenience: one register.
inline Status read_register(RegisterBus& bus, std::uint8_t first, std::uint8_t* value,
                            std::chrono::microseconds timeout) noexcept {
  return bus.read_registers(first, value, 1, timeout);
}
inline Status write_register(RegisterBus& bus, std::uint8_t first, std::uint8_t value,
                             std::chrono::microseconds timeout) noexcept {
  return bus.write_registers(first, &value, 1, timeout);
}

}  // namespace accelcal
