// SPDX-License-Identifier: MIT
// GpiodApi on libgpiod 1.x (tested with 1.6.3). API: gpiod.h of libgpiod
// v1.6: gpiod_chip_open / gpiod_chip_open_by_label, gpiod_chip_get_line,
// gpiod_line_request_rising_edge_events, gpiod_line_event_wait,
// gpiod_line_event_read. Functions return NULL or -1 and set errno.
#include <gpiod.h>

#include <cerrno>
#include <ctime>
#include <memory>
#include <string>

#include "accelcal/linux/gpiod_api.hpp"

#if !defined(ACCELCAL_LIBGPIOD_MAJOR) || ACCELCAL_LIBGPIOD_MAJOR != 1
#error "gpiod_v1.cpp is for libgpiod 1.x; CMake picks the file from the pkg-config version"
#endif

namespace accelcal::linux_drivers {
namespace {

int neg_errno() noexcept {
  return errno != 0 ? -errno : -EIO;
}

class GpiodV1 final : public GpiodApi {
 public:
  ~GpiodV1() override { close(); }

  int open_chip(const std::string& chip, bool by_label) noexcept override {
    close();
    errno = 0;
    chip_ = by_label ? ::gpiod_chip_open_by_label(chip.c_str()) : ::gpiod_chip_open(chip.c_str());
    if (chip_ == nullptr) return errno != 0 ? -errno : -ENOENT;
    path_ = by_label ? std::string("/dev/") + ::gpiod_chip_name(chip_) : chip;
    return 0;
  }
  unsigned num_lines() noexcept override {
    return chip_ != nullptr ? ::gpiod_chip_num_lines(chip_) : 0u;
  }
  std::string chip_label() override {
    return chip_ != nullptr ? std::string(::gpiod_chip_label(chip_)) : std::string();
  }
  std::string chip_path() override { return path_; }

  int request_rising_edges(unsigned offset, const char* consumer) noexcept override {
    if (chip_ == nullptr) return -EBADF;
    errno = 0;
    gpiod_line* line = ::gpiod_chip_get_line(chip_, offset);
    if (line == nullptr) return neg_errno();
    if (::gpiod_line_request_rising_edge_events(line, consumer) < 0) return neg_errno();
    line_ = line;
    return 0;
  }

  int wait(std::chrono::nanoseconds timeout) noexcept override {
    if (line_ == nullptr) return -EBADF;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1000000000);
    ts.tv_nsec = static_cast<long>(timeout.count() % 1000000000);
    errno = 0;
    const int r = ::gpiod_line_event_wait(line_, &ts);
    return r < 0 ? neg_errno() : r;
  }

  int read_event(std::uint64_t* timestamp_ns) noexcept override {
    if (line_ == nullptr) return -EBADF;
    gpiod_line_event event;
    errno = 0;
    if (::gpiod_line_event_read(line_, &event) < 0) return neg_errno();
    if (timestamp_ns != nullptr) {
      *timestamp_ns = static_cast<std::uint64_t>(event.ts.tv_sec) * 1000000000u +
                      static_cast<std::uint64_t>(event.ts.tv_nsec);
    }
    return 0;
  }

  void close() noexcept override {
    if (line_ != nullptr) {
      ::gpiod_line_release(line_);
      line_ = nullptr;
    }
    if (chip_ != nullptr) {
      ::gpiod_chip_close(chip_);
      chip_ = nullptr;
    }
    path_.clear();
  }

  std::string version() override {
    return std::string("libgpiod ") + ::gpiod_version_string() + " (v1 API, built against " +
           libgpiod_build_version() + ")";
  }

 private:
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;  // owned by chip_; released before it closes
  std::string path_;
};

}  // namespace

std::unique_ptr<GpiodApi> make_libgpiod_api() {
  return std::make_unique<GpiodV1>();
}

const char* libgpiod_build_version() noexcept {
  return ACCELCAL_LIBGPIOD_VERSION;
}

}  // namespace accelcal::linux_drivers
