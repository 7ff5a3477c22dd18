// SPDX-License-Identifier: MIT
#include "accelcal/linux/gpio_data_ready.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cerrno>
#include <utility>

#include "accelcal/linux/linux_bus.hpp"  // detail::errno_text

namespace accelcal::linux_drivers {

Expected<GpioLineSpec> parse_gpio_line_spec(const std::string& text) {
  const auto bad = [&text](const char* status_text, const char* why) {
    return Error(Status(StatusCode::kInvalidArgument, status_text),
                 fmt::format("'{}': {} (expected CHIP:LINE, e.g. /dev/gpiochip0:17 or "
                             "pinctrl-rp1:17)",
                             text, why));
  };
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    return bad("gpio: expected CHIP:LINE", "no chip or no line");
  }
  unsigned long offset = 0;
  for (std::size_t i = colon + 1; i < text.size(); ++i) {
    const char c = text[i];
    if (c < '0' || c > '9') return bad("gpio: LINE not a number", "LINE is not a number");
    offset = offset * 10 + static_cast<unsigned long>(c - '0');
    if (offset > 0xFFFFu) return bad("gpio: LINE too large", "LINE is too large");
  }
  return GpioLineSpec{text.substr(0, colon), static_cast<unsigned>(offset)};
}

GpioDataReady::GpioDataReady() : GpioDataReady(make_libgpiod_api()) {}
GpioDataReady::GpioDataReady(std::unique_ptr<GpiodApi> api) : api_(std::move(api)) {
  if (api_ == nullptr) api_ = make_libgpiod_api();
}
GpioDataReady::~GpioDataReady() {
  close();
}

void GpioDataReady::close() noexcept {
  if (api_ != nullptr) api_->close();
  open_ = false;
}

Status GpioDataReady::fail(Status status, std::string text) {
  last_error_ = std::move(text);
  return status;
}

std::string GpioDataReady::describe() const {
  return fmt::format("gpio {} line {}", spec_.chip, spec_.offset);
}

Expected<void> GpioDataReady::open(const GpioLineSpec& spec, const char* consumer) {
  close();
  spec_ = spec;
  if (spec.chip.empty()) {
    return Error(Status(StatusCode::kInvalidArgument, "gpio: empty chip name"),
                 "gpio: no chip given (a path such as /dev/gpiochip0 or a label such as "
                 "pinctrl-rp1)");
  }
  const bool by_label = spec.by_label();
  const std::string chip_words =
      by_label ? "GPIO chip labelled '" + spec.chip + "'" : "GPIO chip " + spec.chip;
  const int r = api_->open_chip(spec.chip, by_label);
  if (r < 0) {
    const int err = -r;
    const std::string why = " (" + detail::errno_text(err) + ")";
    switch (err) {
      case ENOENT:
      case ENODEV:
      case ENXIO:
        return Error(Status(StatusCode::kUnavailable, "gpio: no such chip"),
                     "no " + chip_words + why +
                         "; list the chips with gpiodetect (a Raspberry Pi 5 has its header "
                         "pins on pinctrl-rp1, earlier Pis on pinctrl-bcm2711 or "
                         "pinctrl-bcm2835)");
      case ENOTTY:
        return Error(Status(StatusCode::kUnavailable, "gpio: not a gpio chip"),
                     spec.chip + " is not a GPIO chip character device" + why +
                         "; list the chips with gpiodetect");
      case EACCES:
      case EPERM:
        return Error(Status(StatusCode::kUnavailable, "gpio: permission denied"),
                     chip_words + ": permission denied" + why +
                         "; add yourself to the 'gpio' group (sudo usermod -aG gpio $USER, "
                         "then log in again) or install a udev rule (docs/drivers.md)");
      default:
        return Error(Status(StatusCode::kUnavailable, "gpio: cannot open chip"),
                     chip_words + ": cannot open" + why);
    }
  }
  const std::string where =
      fmt::format("{} [{}] line {}", api_->chip_path(), api_->chip_label(), spec.offset);
  const unsigned lines = api_->num_lines();
  if (spec.offset >= lines) {
    api_->close();
    return Error(Status(StatusCode::kInvalidArgument, "gpio: line offset out of range"),
                 fmt::format("{}: no such line, the chip has {} lines (0-{})", where, lines,
                             lines == 0 ? 0 : lines - 1));
  }
  const int q = api_->request_rising_edges(spec.offset, consumer);
  if (q < 0) {
    const int err = -q;
    api_->close();
    const std::string why = " (" + detail::errno_text(err) + ")";
    if (err == EBUSY) {
      return Error(Status(StatusCode::kUnavailable, "gpio: line busy"),
                   where + ": line in use by another program or a kernel driver" + why +
                       "; gpioinfo shows the consumer");
    }
    if (err == EACCES || err == EPERM) {
      return Error(Status(StatusCode::kUnavailable, "gpio: permission denied"),
                   where + ": permission denied" + why + "; join the 'gpio' group");
    }
    return Error(Status(StatusCode::kUnavailable, "gpio: cannot request edge events"),
                 where + ": cannot request rising-edge events" + why);
  }
  open_ = true;
  return {};
}

Status GpioDataReady::wait_edge(std::chrono::microseconds timeout) noexcept {
  if (!open_) {
    return fail(Status(StatusCode::kFailedPrecondition, "gpio: line not open"),
                "gpio: wait on a data-ready line that is not open");
  }
  // Clamped to [0, nanoseconds::max()] so the conversion cannot overflow.
  constexpr std::chrono::microseconds kLongest =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::nanoseconds::max());
  const std::chrono::microseconds clamped =
      timeout.count() <= 0 ? std::chrono::microseconds(0) : std::min(timeout, kLongest);
  const std::chrono::nanoseconds ns(clamped);
  const int r = api_->wait(ns);
  if (r == 0) {
    return fail(Status(StatusCode::kDeadlineExceeded, "gpio: no data-ready edge in time"),
                fmt::format("{}: no rising edge within {} us; check the INT wiring and the "
                            "chip's interrupt configuration",
                            describe(), timeout.count()));
  }
  if (r < 0) {
    return fail(Status(StatusCode::kUnavailable, "gpio: wait failed"),
                describe() + ": waiting for an edge failed (" + detail::errno_text(-r) + ")");
  }
  std::uint64_t ts = 0;
  const int e = api_->read_event(&ts);
  if (e < 0) {
    return fail(Status(StatusCode::kUnavailable, "gpio: event read failed"),
                describe() + ": reading the edge event failed (" + detail::errno_text(-e) + ")");
  }
  last_edge_ns_ = ts;
  return Status::Ok();
}

}  // namespace accelcal::linux_drivers
