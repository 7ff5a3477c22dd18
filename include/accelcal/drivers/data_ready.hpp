// SPDX-License-Identifier: MIT
// accelcal: DataReadyLine, a chip's data-ready (interrupt) output as seen by
// the code that reads samples.
//
// On Linux it is a GPIO line watched through libgpiod
// (accelcal::linux_drivers::GpioDataReady); in firmware the board wraps its
// EXTI/GPIO interrupt; a simulated chip raises it on virtual time. Without a
// line, a capture polls the chip's status register at the data rate instead.
//
// No heap, no exceptions, no RTTI; protected non-virtual destructor as for
// RegisterBus and Clock.
#pragma once

#include <chrono>

#include "accelcal/status.hpp"

namespace accelcal {

class DataReadyLine {
 public:
  /// Waits for the next rising edge and consumes it. Edges that arrived
  /// since the previous call count (they are queued, not lost), so a caller
  /// that is late returns at once.
  ///   kOk                an edge arrived
  ///   kDeadlineExceeded  none within `timeout` (0 polls without waiting)
  ///   kUnavailable       the line failed (GPIO chip gone, read error)
  ///   kFailedPrecondition the line is not open
  virtual Status wait_edge(std::chrono::microseconds timeout) noexcept = 0;

 protected:
  DataReadyLine() = default;
  DataReadyLine(const DataReadyLine&) = default;
  DataReadyLine& operator=(const DataReadyLine&) = default;
  ~DataReadyLine() = default;
};

}  // namespace accelcal
