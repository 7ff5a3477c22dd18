// SPDX-License-Identifier: MIT
// accelcal::linux_drivers: GpioDataReady, a chip's data-ready pin on a GPIO
// line named by path or label, through libgpiod (v1 or v2, chosen at build
// time). See docs/drivers.md, "Data-ready GPIO (libgpiod)".
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "accelcal/drivers/data_ready.hpp"
#include "accelcal/expected.hpp"
#include "accelcal/linux/gpiod_api.hpp"
#include "accelcal/status.hpp"

namespace accelcal::linux_drivers {

/// Which line: `chip` is a path when it starts with '/', else a label.
struct GpioLineSpec {
  std::string chip;
  unsigned offset = 0;
  bool by_label() const noexcept { return chip.empty() || chip.front() != '/'; }
};

/// Parses "CHIP:LINE" (the contract's --drdy), splitting at the last ':'
/// (LINE a decimal offset). kInvalidArgument if malformed.
Expected<GpioLineSpec> parse_gpio_line_spec(const std::string& text);

class GpioDataReady final : public DataReadyLine {
 public:
  /// Uses the libgpiod this library was built against.
  GpioDataReady();
  /// Uses `api` (a test fake); null means the real libgpiod.
  explicit GpioDataReady(std::unique_ptr<GpiodApi> api);
  GpioDataReady(const GpioDataReady&) = delete;
  GpioDataReady& operator=(const GpioDataReady&) = delete;
  ~GpioDataReady();

  /// Opens the chip and requests rising-edge events on the line.
  ///   kUnavailable      no such chip or label, permission denied, line busy
  ///   kInvalidArgument  offset beyond the chip's lines
  Expected<void> open(const GpioLineSpec& spec, const char* consumer = "accelcal");
  bool is_open() const noexcept { return open_; }
  void close() noexcept;

  /// See DataReadyLine. A negative timeout is treated as 0.
  Status wait_edge(std::chrono::microseconds timeout) noexcept override;

  /// Kernel timestamp of the last edge consumed by wait_edge, in ns.
  std::uint64_t last_edge_ns() const noexcept { return last_edge_ns_; }
  /// The last failed wait_edge() in words, with chip, line and errno (its
  /// Status text is static: DataReadyLine is the firmware's interface);
  /// never cleared by a success. open() reports through its Error.
  const std::string& last_error() const noexcept { return last_error_; }
  /// "gpio pinctrl-rp1 line 17".
  std::string describe() const;
  /// The libgpiod in use, e.g. "libgpiod 1.6.3 (v1 API)".
  std::string library_version() const { return api_->version(); }

 private:
  Status fail(Status status, std::string text);

  std::unique_ptr<GpiodApi> api_;
  GpioLineSpec spec_;
  bool open_ = false;
  std::uint64_t last_edge_ns_ = 0;
  std::string last_error_;
};

}  // namespace accelcal::linux_drivers
