// SPDX-License-Identifier: MIT
// GpiodApi on libgpiod >= 2.0 (written against 2.1's gpiod.h). The v2 API
// has no "open by label": chips are scanned in /dev and compared by
// gpiod_chip_info_get_label. A request is built from line settings (input,
// rising edge) in a line config, plus a request config for the consumer.
// Functions return NULL or -1 and set errno.
#include <dirent.h>
#include <gpiod.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "accelcal/linux/gpiod_api.hpp"

#if !defined(ACCELCAL_LIBGPIOD_MAJOR) || ACCELCAL_LIBGPIOD_MAJOR < 2
#error "gpiod_v2.cpp is for libgpiod >= 2.0; CMake picks the file from the pkg-config version"
#endif

namespace accelcal::linux_drivers {
namespace {

int neg_errno() noexcept {
  return errno != 0 ? -errno : -EIO;
}

// Owners for the v2 objects that are freed after building a request.
struct SettingsFree {
  void operator()(gpiod_line_settings* p) const noexcept { ::gpiod_line_settings_free(p); }
};
struct LineConfigFree {
  void operator()(gpiod_line_config* p) const noexcept { ::gpiod_line_config_free(p); }
};
struct RequestConfigFree {
  void operator()(gpiod_request_config* p) const noexcept { ::gpiod_request_config_free(p); }
};
struct ChipInfoFree {
  void operator()(gpiod_chip_info* p) const noexcept { ::gpiod_chip_info_free(p); }
};

class GpiodV2 final : public GpiodApi {
 public:
  ~GpiodV2() override { close(); }

  int open_chip(const std::string& chip, bool by_label) noexcept override {
    close();
    if (!by_label) {
      errno = 0;
      chip_ = ::gpiod_chip_open(chip.c_str());
      return chip_ != nullptr ? 0 : neg_errno();
    }
    return open_by_label(chip);
  }

  unsigned num_lines() noexcept override {
    if (chip_ == nullptr) return 0;
    std::unique_ptr<gpiod_chip_info, ChipInfoFree> info(::gpiod_chip_get_info(chip_));
    return info != nullptr ? static_cast<unsigned>(::gpiod_chip_info_get_num_lines(info.get()))
                           : 0u;
  }
  std::string chip_label() override {
    if (chip_ == nullptr) return {};
    std::unique_ptr<gpiod_chip_info, ChipInfoFree> info(::gpiod_chip_get_info(chip_));
    return info != nullptr ? std::string(::gpiod_chip_info_get_label(info.get())) : std::string();
  }
  std::string chip_path() override {
    return chip_ != nullptr ? std::string(::gpiod_chip_get_path(chip_)) : std::string();
  }

  int request_rising_edges(unsigned offset, const char* consumer) noexcept override {
    if (chip_ == nullptr) return -EBADF;
    errno = 0;
    std::unique_ptr<gpiod_line_settings, SettingsFree> settings(::gpiod_line_settings_new());
    std::unique_ptr<gpiod_line_config, LineConfigFree> line_config(::gpiod_line_config_new());
    std::unique_ptr<gpiod_request_config, RequestConfigFree> request_config(
        ::gpiod_request_config_new());
    if (settings == nullptr || line_config == nullptr || request_config == nullptr) {
      return neg_errno();
    }
    if (::gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_INPUT) < 0 ||
        ::gpiod_line_settings_set_edge_detection(settings.get(), GPIOD_LINE_EDGE_RISING) < 0) {
      return neg_errno();
    }
    const unsigned int offsets[1] = {offset};
    if (::gpiod_line_config_add_line_settings(line_config.get(), offsets, 1, settings.get()) < 0) {
      return neg_errno();
    }
    ::gpiod_request_config_set_consumer(request_config.get(), consumer);
    request_ = ::gpiod_chip_request_lines(chip_, request_config.get(), line_config.get());
    if (request_ == nullptr) return neg_errno();
    buffer_ = ::gpiod_edge_event_buffer_new(1);
    if (buffer_ == nullptr) {
      const int err = neg_errno();
      ::gpiod_line_request_release(request_);
      request_ = nullptr;
      return err;
    }
    return 0;
  }

  int wait(std::chrono::nanoseconds timeout) noexcept override {
    if (request_ == nullptr) return -EBADF;
    errno = 0;
    const int r = ::gpiod_line_request_wait_edge_events(
        request_,
        static_cast<std::int64_t>(std::max<std::chrono::nanoseconds::rep>(timeout.count(), 0)));
    return r < 0 ? neg_errno() : r;
  }

  int read_event(std::uint64_t* timestamp_ns) noexcept override {
    if (request_ == nullptr || buffer_ == nullptr) return -EBADF;
    errno = 0;
    const int n = ::gpiod_line_request_read_edge_events(request_, buffer_, 1);
    if (n < 0) return neg_errno();
    if (n == 0) return -EAGAIN;
    gpiod_edge_event* event = ::gpiod_edge_event_buffer_get_event(buffer_, 0);
    if (event == nullptr) return neg_errno();
    if (timestamp_ns != nullptr) *timestamp_ns = ::gpiod_edge_event_get_timestamp_ns(event);
    return 0;
  }

  void close() noexcept override {
    if (buffer_ != nullptr) {
      ::gpiod_edge_event_buffer_free(buffer_);
      buffer_ = nullptr;
    }
    if (request_ != nullptr) {
      ::gpiod_line_request_release(request_);
      request_ = nullptr;
    }
    if (chip_ != nullptr) {
      ::gpiod_chip_close(chip_);
      chip_ = nullptr;
    }
  }

  std::string version() override {
    return std::string("libgpiod ") + ::gpiod_api_version() + " (v2 API, built against " +
           libgpiod_build_version() + ")";
  }

 private:
  // Scans /dev/gpiochip* in name order; the first chip with the label wins.
  // -ENOENT when none has it, or the first open error (e.g. -EACCES) if a
  // chip could not be inspected, since that is likely why.
  int open_by_label(const std::string& label) noexcept {
    std::vector<std::string> paths;
    if (DIR* dir = ::opendir("/dev")) {
      while (const dirent* entry = ::readdir(dir)) {
        if (std::strncmp(entry->d_name, "gpiochip", 8) == 0) {
          paths.push_back(std::string("/dev/") + entry->d_name);
        }
      }
      ::closedir(dir);
    }
    std::sort(paths.begin(), paths.end());
    int first_error = 0;
    for (const std::string& path : paths) {
      if (!::gpiod_is_gpiochip_device(path.c_str())) continue;
      errno = 0;
      gpiod_chip* chip = ::gpiod_chip_open(path.c_str());
      if (chip == nullptr) {
        if (first_error == 0) first_error = neg_errno();
        continue;
      }
      std::unique_ptr<gpiod_chip_info, ChipInfoFree> info(::gpiod_chip_get_info(chip));
      if (info != nullptr && label == ::gpiod_chip_info_get_label(info.get())) {
        chip_ = chip;
        return 0;
      }
      ::gpiod_chip_close(chip);
    }
    return first_error != 0 ? first_error : -ENOENT;
  }

  gpiod_chip* chip_ = nullptr;
  gpiod_line_request* request_ = nullptr;
  gpiod_edge_event_buffer* buffer_ = nullptr;
};

}  // namespace

std::unique_ptr<GpiodApi> make_libgpiod_api() {
  return std::make_unique<GpiodV2>();
}

const char* libgpiod_build_version() noexcept {
  return ACCELCAL_LIBGPIOD_VERSION;
}

}  // namespace accelcal::linux_drivers
