// SPDX-License-Identifier: MIT
// accelcal: RegisterBus, one chip's registers on an I2C or SPI bus, as the
// chip drivers use it and a board implements it (private do_* operations).
// Transactions, first-byte rules per chip, porting: docs/drivers.md, "The register bus".
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "accelcal/status.hpp"

namespace accelcal {

/// The transport under a RegisterBus; the driver picks the bits of the
/// first byte from it (docs/drivers.md, "The register bus").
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
/// The bus sends `first` verbatim: read, multi-byte and auto-increment bits
/// are the chip's, so its driver sets them (from kind()).
///
/// Status codes of read_registers() and write_registers():
///   kOk                 the transaction completed (on SPI "completed" says
///                       nothing about the chip: SPI has no ACK, so a missing
///                       chip reads as 0x00 or 0xFF; drivers check identity).
///   kInvalidArgument    a null buffer with n > 0, n == 0 on a read (checked
///                       here, for every bus), or n beyond what the bus can
///                       move in one transaction (checked by the bus).
///   kUnavailable        no ACK (no device at the address, or it stopped
///                       answering), bus error, lost arbitration after the
///                       retries, device gone, bus not open.
///   kDeadlineExceeded   the transaction did not finish within `timeout`
///                       (or within the platform's own bus timeout).
///   kUnsupported        the bus controller cannot do this transaction.
///   kInternal           a bug in the bus implementation.
/// On failure the contents of `out` are unspecified.
///
/// A bus implements the private do_read_registers() and
/// do_write_registers(), which are called only with valid arguments.
class RegisterBus {
 public:
  virtual BusKind kind() const noexcept = 0;

  /// Sends `first` and reads `n` bytes into `out`, in one transaction: a
  /// repeated START on I2C, one chip-select frame on SPI. Requires n >= 1
  /// and out != nullptr.
  Status read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                        std::chrono::microseconds timeout) noexcept {
    if (out == nullptr || n == 0) {
      return Status(StatusCode::kInvalidArgument, "bus: read of no bytes or into a null buffer");
    }
    return do_read_registers(first, out, n, timeout);
  }

  /// Sends `first` followed by the `n` bytes of `data`, in one transaction.
  /// n == 0 sends `first` alone (data may then be null).
  Status write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                         std::chrono::microseconds timeout) noexcept {
    if (data == nullptr && n > 0) {
      return Status(StatusCode::kInvalidArgument, "bus: write from a null buffer");
    }
    return do_write_registers(first, data, n, timeout);
  }

 protected:
  RegisterBus() = default;
  RegisterBus(const RegisterBus&) = default;
  RegisterBus& operator=(const RegisterBus&) = default;
  ~RegisterBus() = default;

 private:
  /// `out` is not null and n >= 1.
  virtual Status do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                   std::chrono::microseconds timeout) noexcept = 0;
  /// `data` is not null unless n == 0.
  virtual Status do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                    std::chrono::microseconds timeout) noexcept = 0;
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
