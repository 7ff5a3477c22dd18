// SPDX-License-Identifier: MIT
#include "accelcal/linux/sys_calls.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

namespace accelcal::linux_drivers {
namespace {

class LibcSysCalls final : public SysCalls {
 public:
  int open(const char* path, int flags) noexcept override {
    const int fd = ::open(path, flags);
    return fd < 0 ? -errno : fd;
  }
  int close(int fd) noexcept override { return ::close(fd) < 0 ? -errno : 0; }
  int ioctl(int fd, unsigned long request, void* arg) noexcept override {
    const int r = ::ioctl(fd, request, arg);
    return r < 0 ? -errno : r;
  }
};

}  // namespace

SysCalls& libc_sys_calls() noexcept {
  static LibcSysCalls instance;
  return instance;
}

}  // namespace accelcal::linux_drivers
