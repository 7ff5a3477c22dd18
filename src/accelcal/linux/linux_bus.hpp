// SPDX-License-Identifier: MIT
// accelcal::linux_drivers: LinuxBus, what the Linux I2C and SPI back ends
// share (not accelcal::linux: `linux` is a macro in GNU modes). See
// docs/drivers.md, "The Linux back ends".
#pragma once

#include <chrono>
#include <string>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/expected.hpp"
#include "accelcal/linux/sys_calls.hpp"
#include "accelcal/status.hpp"

namespace accelcal::linux_drivers {

/// A RegisterBus on a Linux character device (/dev/i2c-N, /dev/spidevB.C).
///
/// open() returns an Expected whose Error tells the whole story (the device
/// path, the errno name and text, what to do). A register operation returns
/// the RegisterBus Status, whose text is static because the drivers above it
/// are the firmware's; its story (path, address, errno) is in last_error(),
/// for the tool to print. Unlike RegisterBus it has a virtual destructor, so the tool can
/// own "some bus" through std::unique_ptr<LinuxBus>.
///
/// Timeouts: the kernel cannot abort an i2c-dev or spidev transfer from user
/// space; a transfer is bounded by the controller driver's own timeout
/// (reported as kDeadlineExceeded). `timeout` bounds the retries: no retry
/// starts after it has passed, so timeout <= 0 means exactly one attempt.
class LinuxBus : public RegisterBus {
 public:
  /// Attempts per transfer when the kernel says "try again" (EAGAIN: lost
  /// arbitration or bus in use; EINTR).
  static constexpr int kMaxAttempts = 3;
  /// Pause before a retry (clamped to the time left).
  static constexpr std::chrono::microseconds kRetryBackoff{1000};

  LinuxBus(const LinuxBus&) = delete;
  LinuxBus& operator=(const LinuxBus&) = delete;
  virtual ~LinuxBus();

  bool is_open() const noexcept { return fd_ >= 0; }
  /// The device path given to open().
  const std::string& path() const noexcept { return path_; }
  /// The last failed register operation in words, e.g. "/dev/i2c-1: no ACK
  /// from 0x53 (EREMOTEIO: Remote I/O error): ...". Never cleared by a
  /// success; empty if none failed yet. open() reports through its Error.
  const std::string& last_error() const noexcept { return last_error_; }
  /// One line naming the device, e.g. "i2c /dev/i2c-1 address 0x53".
  virtual std::string describe() const = 0;
  /// Closes the device; idempotent. The destructor calls it.
  void close() noexcept;

 protected:
  LinuxBus(SysCalls& sys, Clock& clock) noexcept : sys_(sys), clock_(clock) {}

  /// Opens `path` read-write with O_CLOEXEC; on failure maps errno to an
  /// Error. `group` and `enable_hint` go into its message ("i2c", "enable
  /// I2C: ...").
  Expected<void> open_device(const std::string& path, const char* group, const char* enable_hint);
  /// A failed register operation: records `text` as last_error() and
  /// returns `status`.
  Status fail(Status status, std::string text);
  /// Runs ioctl(fd, request, arg), retrying EAGAIN and EINTR at most
  /// kMaxAttempts times in all and never after `timeout`; returns the
  /// ioctl's result (>= 0) or -errno of the last attempt.
  int ioctl_with_retry(unsigned long request, void* arg, std::chrono::microseconds timeout,
                       int* attempts) noexcept;

  SysCalls& sys_;
  Clock& clock_;
  int fd_ = -1;
  std::string path_;
  std::string last_error_;
};

namespace detail {
/// "ENOENT", "EREMOTEIO", ...; "errno 123" for codes not in the table.
std::string errno_name(int err);
/// "ENOENT: No such file or directory".
std::string errno_text(int err);
/// "0x53".
std::string hex_byte(unsigned value);
}  // namespace detail

}  // namespace accelcal::linux_drivers
