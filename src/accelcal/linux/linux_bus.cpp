// SPDX-License-Identifier: MIT
#include "accelcal/linux/linux_bus.hpp"

#include <fcntl.h>

#include <fmt/format.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

namespace accelcal::linux_drivers {

namespace detail {

std::string errno_name(int err) {
  switch (err) {
    case EPERM: return "EPERM";
    case ENOENT: return "ENOENT";
    case EINTR: return "EINTR";
    case EIO: return "EIO";
    case ENXIO: return "ENXIO";
    case EBADF: return "EBADF";
    case EAGAIN: return "EAGAIN";
    case ENOMEM: return "ENOMEM";
    case EACCES: return "EACCES";
    case EFAULT: return "EFAULT";
    case EBUSY: return "EBUSY";
    case ENODEV: return "ENODEV";
    case ENOTDIR: return "ENOTDIR";
    case EISDIR: return "EISDIR";
    case EINVAL: return "EINVAL";
    case ENFILE: return "ENFILE";
    case EMFILE: return "EMFILE";
    case ENOTTY: return "ENOTTY";
    case EROFS: return "EROFS";
    case EPROTO: return "EPROTO";
    case EBADMSG: return "EBADMSG";
    case EMSGSIZE: return "EMSGSIZE";
    case EOPNOTSUPP: return "EOPNOTSUPP";
    case ESHUTDOWN: return "ESHUTDOWN";
    case ETIMEDOUT: return "ETIMEDOUT";
    case EREMOTEIO: return "EREMOTEIO";
    default: break;
  }
  return fmt::format("errno {}", err);
}

std::string errno_text(int err) {
  return errno_name(err) + ": " + std::strerror(err);
}

std::string hex_byte(unsigned value) {
  return fmt::format("0x{:02x}", value);
}

}  // namespace detail

LinuxBus::~LinuxBus() {
  close();
}

void LinuxBus::close() noexcept {
  if (fd_ >= 0) {
    (void)sys_.close(fd_);
    fd_ = -1;
  }
}

Status LinuxBus::fail(Status status, std::string text) {
  last_error_ = std::move(text);
  return status;
}

Expected<void> LinuxBus::open_device(const std::string& path, const char* group,
                                     const char* enable_hint) {
  close();
  path_ = path;
  const int fd = sys_.open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd >= 0) {
    fd_ = fd;
    return {};
  }
  const int err = -fd;
  const std::string why = " (" + detail::errno_text(err) + ")";
  switch (err) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return Error(Status(StatusCode::kUnavailable, "no such device"),
                   path + ": no such device" + why + "; " + enable_hint);
    case EACCES:
    case EPERM:
      return Error(Status(StatusCode::kUnavailable, "permission denied"),
                   path + ": permission denied" + why + "; add yourself to the '" + group +
                       "' group (sudo usermod -aG " + group +
                       " $USER, then log in again) or install a udev rule (docs/drivers.md)");
    case EBUSY:
      return Error(Status(StatusCode::kUnavailable, "device busy"), path + ": device busy" + why);
    default:
      return Error(Status(StatusCode::kUnavailable, "cannot open device"),
                   path + ": cannot open" + why);
  }
}

int LinuxBus::ioctl_with_retry(unsigned long request, void* arg, std::chrono::microseconds timeout,
                               int* attempts) noexcept {
  const Deadline deadline(clock_, timeout);
  int r = 0;
  int attempt = 0;
  while (true) {
    ++attempt;
    r = sys_.ioctl(fd_, request, arg);
    const bool retryable = r == -EAGAIN || r == -EINTR;
    if (!retryable || attempt >= kMaxAttempts || deadline.expired()) break;
    if (r == -EAGAIN) clock_.sleep_for(std::min(kRetryBackoff, deadline.remaining()));
  }
  if (attempts != nullptr) *attempts = attempt;
  return r;
}

}  // namespace accelcal::linux_drivers
