// SPDX-License-Identifier: MIT
#include "accelcal/linux/spi_bus.hpp"

#include <linux/spi/spidev.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstring>
#include <limits>

#include "accelcal/try.hpp"

namespace accelcal::linux_drivers {

namespace {
constexpr std::uint8_t kClockModeMask = SPI_CPOL | SPI_CPHA;
constexpr const char* kEnableHint =
    "enable SPI (raspi-config: Interface Options > SPI, or dtparam=spi=on in config.txt)";

std::uint64_t user_pointer(const void* p) noexcept {
  return static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(p));
}
}  // namespace

std::string LinuxSpiBus::describe() const {
  return fmt::format("spi {} mode {} {} Hz", path_, mode_ & kClockModeMask, speed_hz_);
}

Expected<void> LinuxSpiBus::open(const std::string& path, std::uint8_t mode,
                                 std::uint32_t speed_hz) {
  close();
  mode_ = 0;
  speed_hz_ = 0;
  if (mode > 3 || speed_hz == 0) {
    path_ = path;
    return Error(Status(StatusCode::kInvalidArgument, "spi: bad mode or speed"),
                 fmt::format("{}: SPI mode {} at {} Hz refused (mode 0-3, speed > 0)", path, mode,
                             speed_hz));
  }
  ACCELCAL_TRY(open_device(path, "spi", kEnableHint));
  Expected<void> s = setup(mode, speed_hz);
  if (!s.ok()) close();
  return s;
}

Expected<void> LinuxSpiBus::setup(std::uint8_t mode, std::uint32_t speed_hz) {
  const auto ioctl_failed = [this](const char* what, int r) {
    const int err = -r;
    // ENOSYS: the request is unknown to what handles it (qemu-user passes
    // no spidev ioctls to the kernel), which for this file means the same.
    if (err == ENOTTY || err == EINVAL || err == ENOSYS) {
      return Error(Status(StatusCode::kUnsupported, "spi: setting refused"),
                   path_ + ": " + what + " refused (" + detail::errno_text(err) +
                       "); is this an spidev device?");
    }
    return Error(Status(StatusCode::kUnavailable, "spi: setup failed"),
                 path_ + ": " + what + " failed (" + detail::errno_text(err) + ")");
  };

  std::uint8_t current = 0;
  if (int r = sys_.ioctl(fd_, SPI_IOC_RD_MODE, &current); r < 0) {
    return ioctl_failed("SPI_IOC_RD_MODE", r);
  }
  std::uint8_t wanted = static_cast<std::uint8_t>((current & ~kClockModeMask) | mode);
  if (int r = sys_.ioctl(fd_, SPI_IOC_WR_MODE, &wanted); r < 0) {
    return ioctl_failed("SPI_IOC_WR_MODE", r);
  }
  std::uint8_t got_mode = 0;
  if (int r = sys_.ioctl(fd_, SPI_IOC_RD_MODE, &got_mode); r < 0) {
    return ioctl_failed("SPI_IOC_RD_MODE", r);
  }
  if ((got_mode & kClockModeMask) != mode) {
    return Error(Status(StatusCode::kUnsupported, "spi: mode did not stick"),
                 fmt::format("{}: asked for SPI mode {}, device reports {}", path_, mode,
                             got_mode & kClockModeMask));
  }

  std::uint8_t bits = 8;
  if (int r = sys_.ioctl(fd_, SPI_IOC_WR_BITS_PER_WORD, &bits); r < 0) {
    return ioctl_failed("SPI_IOC_WR_BITS_PER_WORD", r);
  }
  std::uint8_t got_bits = 0;
  if (int r = sys_.ioctl(fd_, SPI_IOC_RD_BITS_PER_WORD, &got_bits); r < 0) {
    return ioctl_failed("SPI_IOC_RD_BITS_PER_WORD", r);
  }
  if (got_bits != 8 && got_bits != 0) {  // 0 means the default, 8
    return Error(Status(StatusCode::kUnsupported, "spi: 8 bits per word refused"),
                 fmt::format("{}: asked for 8 bits per word, device reports {}", path_, got_bits));
  }

  std::uint32_t speed = speed_hz;
  if (int r = sys_.ioctl(fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed); r < 0) {
    return ioctl_failed("SPI_IOC_WR_MAX_SPEED_HZ", r);
  }
  std::uint32_t got_speed = 0;
  if (int r = sys_.ioctl(fd_, SPI_IOC_RD_MAX_SPEED_HZ, &got_speed); r < 0) {
    return ioctl_failed("SPI_IOC_RD_MAX_SPEED_HZ", r);
  }
  if (got_speed == 0 || got_speed > speed_hz) {
    return Error(Status(StatusCode::kUnsupported, "spi: speed did not stick"),
                 fmt::format("{}: asked for at most {} Hz, device reports {} Hz", path_, speed_hz,
                             got_speed));
  }
  mode_ = got_mode;
  speed_hz_ = got_speed;
  return {};
}

Status LinuxSpiBus::do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                      std::chrono::microseconds timeout) noexcept {
  first_byte_ = first;
  return message(nullptr, out, n, "read", timeout);
}

Status LinuxSpiBus::do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                       std::chrono::microseconds timeout) noexcept {
  first_byte_ = first;
  return message(data, nullptr, n, "write", timeout);
}

Status LinuxSpiBus::message(const std::uint8_t* tx, std::uint8_t* rx, std::size_t n,
                            const char* what, std::chrono::microseconds timeout) {
  if (fd_ < 0) {
    return fail(Status(StatusCode::kUnavailable, "spi: bus not open"),
                (path_.empty() ? std::string("spi") : path_) + ": bus not open");
  }
  if (n > std::numeric_limits<std::uint32_t>::max() - 1) {
    return fail(Status(StatusCode::kInvalidArgument, "spi: transfer too long"),
                fmt::format("{}: {} of {} bytes is too long", path_, what, n));
  }
  spi_ioc_transfer xfer[2];
  std::memset(xfer, 0, sizeof xfer);  // delays, cs_change, tx/rx_nbits = 0
  xfer[0].tx_buf = user_pointer(&first_byte_);
  xfer[0].len = 1;
  xfer[0].speed_hz = speed_hz_;
  xfer[0].bits_per_word = 8;
  xfer[1].tx_buf = tx != nullptr ? user_pointer(tx) : 0;
  xfer[1].rx_buf = rx != nullptr ? user_pointer(rx) : 0;
  xfer[1].len = static_cast<std::uint32_t>(n);
  xfer[1].speed_hz = speed_hz_;
  xfer[1].bits_per_word = 8;
  const unsigned count = n > 0 ? 2u : 1u;

  int attempts = 0;
  const int r = ioctl_with_retry(count == 2 ? SPI_IOC_MESSAGE(2) : SPI_IOC_MESSAGE(1), xfer,
                                 timeout, &attempts);
  const std::string where = fmt::format("{}: {} of {} bytes", path_, what, n + 1);
  if (r >= 0) {
    // spidev returns the number of bytes moved.
    if (static_cast<std::size_t>(r) == n + 1) return Status::Ok();
    return fail(Status(StatusCode::kUnavailable, "spi: incomplete transfer"),
                fmt::format("{}: only {} bytes transferred", where, r));
  }
  const int err = -r;
  const std::string why = " (" + detail::errno_text(err) + ")";
  switch (err) {
    case EMSGSIZE:
      return fail(Status(StatusCode::kInvalidArgument, "spi: transfer longer than spidev bufsiz"),
                  where + ": longer than spidev's buffer" + why +
                      "; raise it with spidev.bufsiz= on the kernel command line");
    case ETIMEDOUT:
      return fail(Status(StatusCode::kDeadlineExceeded, "spi: timed out"),
                  where + ": timed out" + why);
    case ESHUTDOWN:
    case ENODEV:
      return fail(Status(StatusCode::kUnavailable, "spi: device gone"),
                  where + ": the SPI device went away" + why);
    case EAGAIN:
    case EINTR:
      return fail(Status(StatusCode::kUnavailable, "spi: bus busy"),
                  fmt::format("{}: bus busy after {} attempts{}", where, attempts, why));
    case EINVAL:
      return fail(Status(StatusCode::kInvalidArgument, "spi: transfer refused by kernel"),
                  where + ": the controller refused the transfer" + why +
                      " (speed, word size or mode not supported)");
    default:
      return fail(Status(StatusCode::kUnavailable, "spi: bus error"), where + ": failed" + why);
  }
}

}  // namespace accelcal::linux_drivers
