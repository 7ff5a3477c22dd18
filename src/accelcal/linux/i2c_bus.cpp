// SPDX-License-Identifier: MIT
#include "accelcal/linux/i2c_bus.hpp"

#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstring>

#include "accelcal/try.hpp"

namespace accelcal::linux_drivers {

namespace {
constexpr std::uint16_t kFirstAddress = 0x08;
constexpr std::uint16_t kLastAddress = 0x77;
// "1" for "/dev/i2c-1", for the i2cdetect hint.
std::string bus_number(const std::string& path) {
  const std::size_t dash = path.rfind('-');
  return dash == std::string::npos ? std::string("N") : path.substr(dash + 1);
}

constexpr const char* kEnableHint =
    "enable I2C (raspi-config: Interface Options > I2C, or dtparam=i2c_arm=on in "
    "config.txt) and check that i2c-dev is loaded (modprobe i2c-dev)";
}  // namespace

std::string LinuxI2cBus::describe() const {
  return "i2c " + path_ + " address " + detail::hex_byte(address_);
}

Expected<void> LinuxI2cBus::open(const std::string& path, std::uint16_t address) {
  close();
  address_ = address;
  funcs_ = 0;
  if (address < kFirstAddress || address > kLastAddress) {
    path_ = path;
    return Error(Status(StatusCode::kInvalidArgument, "i2c address out of range"),
                 path + ": I2C address " + detail::hex_byte(address) +
                     " is outside 0x08-0x77 (7-bit, reserved addresses excluded)");
  }
  ACCELCAL_TRY(open_device(path, "i2c", kEnableHint));

  unsigned long funcs = 0;
  const int r = sys_.ioctl(fd_, I2C_FUNCS, &funcs);
  if (r < 0) {
    const int err = -r;
    close();
    // ENOSYS: the request is unknown to what handles it (qemu-user passes
    // no I2C ioctls to the kernel), which for this file means the same.
    if (err == ENOTTY || err == EINVAL || err == ENOSYS) {
      return Error(Status(StatusCode::kUnsupported, "not an i2c adapter"),
                   path + ": not an I2C adapter (I2C_FUNCS: " + detail::errno_text(err) + ")");
    }
    return Error(Status(StatusCode::kUnavailable, "i2c: I2C_FUNCS failed"),
                 path + ": I2C_FUNCS failed (" + detail::errno_text(err) + ")");
  }
  if ((funcs & I2C_FUNC_I2C) == 0) {
    close();
    const std::string mask = fmt::format("0x{:08x}", funcs);
    return Error(Status(StatusCode::kUnsupported, "i2c adapter is SMBus-only"),
                 path + ": the adapter cannot do plain I2C transfers (I2C_FUNCS = " + mask +
                     " lacks I2C_FUNC_I2C; SMBus-only adapters cannot do a repeated-start "
                     "burst read)");
  }
  funcs_ = funcs;
  return {};
}

Status LinuxI2cBus::do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                      std::chrono::microseconds timeout) noexcept {
  if (n > kMaxMessageBytes) {
    return fail(
        Status(StatusCode::kInvalidArgument, "i2c: read too long"),
        fmt::format("{}: read of {} bytes refused (at most {})", path_, n, kMaxMessageBytes));
  }
  std::uint8_t reg = first;
  i2c_msg msgs[2];
  msgs[0].addr = address_;
  msgs[0].flags = 0;
  msgs[0].len = 1;
  msgs[0].buf = &reg;
  msgs[1].addr = address_;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = static_cast<__u16>(n);
  msgs[1].buf = out;
  return transfer(msgs, 2, "read", timeout);
}

Status LinuxI2cBus::do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                       std::chrono::microseconds timeout) noexcept {
  // One message carries the register byte too, so one byte less than a read.
  if (n >= kMaxMessageBytes) {
    return fail(
        Status(StatusCode::kInvalidArgument, "i2c: write too long"),
        fmt::format("{}: write of {} bytes refused (at most {})", path_, n, kMaxMessageBytes - 1));
  }
  write_buffer_.resize(n + 1);
  write_buffer_[0] = first;
  if (n > 0) std::memcpy(write_buffer_.data() + 1, data, n);
  i2c_msg msg;
  msg.addr = address_;
  msg.flags = 0;
  msg.len = static_cast<__u16>(n + 1);
  msg.buf = write_buffer_.data();
  return transfer(&msg, 1, "write", timeout);
}

Status LinuxI2cBus::transfer(void* msgs, unsigned count, const char* what,
                             std::chrono::microseconds timeout) {
  if (fd_ < 0) {
    return fail(Status(StatusCode::kUnavailable, "i2c: bus not open"),
                (path_.empty() ? std::string("i2c") : path_) + ": bus not open");
  }
  i2c_rdwr_ioctl_data data;
  data.msgs = static_cast<i2c_msg*>(msgs);
  data.nmsgs = count;
  int attempts = 0;
  const int r = ioctl_with_retry(I2C_RDWR, &data, timeout, &attempts);
  const std::string where = path_ + ": " + what + " at " + detail::hex_byte(address_);
  if (r >= 0) {
    // i2c_transfer returns the number of messages done; fewer is a failure
    // the adapter did not name.
    if (static_cast<unsigned>(r) == count) return Status::Ok();
    return fail(Status(StatusCode::kUnavailable, "i2c: incomplete transfer"),
                fmt::format("{}: only {} of {} messages transferred", where, r, count));
  }
  const int err = -r;
  const std::string why = " (" + detail::errno_text(err) + ")";
  switch (err) {
    case ENXIO:
    case EREMOTEIO:
    case ENODEV:
      return fail(Status(StatusCode::kUnavailable, "i2c: no ACK"),
                  std::string("no ACK from ") + detail::hex_byte(address_) + " on " + path_ + " (" +
                      what + ", " + detail::errno_text(err) +
                      "); check the wiring, the power and the "
                      "address: i2cdetect -y " +
                      bus_number(path_) + " lists the devices");
    case ETIMEDOUT:
      return fail(Status(StatusCode::kDeadlineExceeded, "i2c: timed out"),
                  where + ": timed out" + why +
                      "; SDA or SCL held low, or a chip stretching the clock too long");
    case EAGAIN:
    case EINTR:
      return fail(Status(StatusCode::kUnavailable, "i2c: bus busy"),
                  fmt::format("{}: bus busy after {} attempts{} (lost arbitration or another user "
                              "of the bus)",
                              where, attempts, why));
    case EBUSY:
      return fail(Status(StatusCode::kUnavailable, "i2c: bus busy"), where + ": bus busy" + why);
    case EOPNOTSUPP:
      return fail(Status(StatusCode::kUnsupported, "i2c: transfer not supported by adapter"),
                  where + ": the adapter cannot do this transfer" + why);
    case EINVAL:
      return fail(Status(StatusCode::kInvalidArgument, "i2c: transfer refused by kernel"),
                  where + ": the kernel refused the transfer" + why);
    case ESHUTDOWN:
      return fail(Status(StatusCode::kUnavailable, "i2c: adapter suspended"),
                  where + ": adapter suspended" + why);
    default:
      return fail(Status(StatusCode::kUnavailable, "i2c: bus error"), where + ": failed" + why);
  }
}

}  // namespace accelcal::linux_drivers
