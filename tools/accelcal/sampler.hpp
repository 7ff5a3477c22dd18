// SPDX-License-Identifier: MIT
// Samples from an open device, one at a time, however the chip is read:
// waiting for data-ready edges, polling its status register, or draining its
// FIFO. Shared by capture and guide.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/io/recording.hpp"
#include "command.hpp"
#include "device.hpp"

namespace accelcal::tool {

enum class ReadMode { kEdge, kPoll, kFifo };

/// "data-ready edges", "status polling", "FIFO".
const char* to_string(ReadMode mode);

/// The mode for `text` (auto, edge, poll, fifo) on `device` at `rate_hz`:
/// auto takes edges when there is a data-ready line, else polling up to
/// 200 Hz, else the FIFO. Throws ToolError (exit 2) for an unknown text or
/// edges without a line.
ReadMode pick_read_mode(const std::string& text, Device& device, double rate_hz);

/// A device failure while sampling (exit 4): the message names the device.
class DeviceFault : public ToolError {
 public:
  explicit DeviceFault(const std::string& what) : ToolError(kExitDevice, what) {}
};

struct Reading {
  double t = 0.0;  ///< s since the first sample
  RawSample raw;
  /// In g (or counts with `raw`).
  double x = 0.0, y = 0.0, z = 0.0;
  double temp_c = 0.0;  ///< NaN without a thermometer
};

/// The row a recording keeps of a reading (t, ax, ay, az, temp_c).
io::Sample recording_row(const Reading& r);

class Sampler {
 public:
  /// Configures the chip (range ±range_g, the nearest rate to rate_hz) for
  /// `mode`. Throws ToolError: exit 2 for a range or rate the chip lacks,
  /// DeviceFault otherwise.
  Sampler(Device& device, ReadMode mode, int range_g, double rate_hz, bool raw_counts);

  /// The next sample. Throws DeviceFault when the chip stops answering or
  /// delivering (a reset is named as one).
  Reading next();

  double rate_hz() const { return rate_; }
  double g_per_count() const { return device_.driver().g_per_count(); }
  bool has_thermometer() const { return thermometer_; }
  /// Where readings pin, in the unit they come in (g, or counts with `raw`):
  /// the chip's output limits at the configured range.
  io::FullScale full_scale() const;
  ReadMode mode() const { return mode_; }
  std::uint64_t samples() const { return n_; }
  /// One line for the recording's comments: chip, range, rate, mode, unit.
  std::string describe() const;

 private:
  [[noreturn]] void fail(const std::string& what, const Status& s);
  Reading make(const RawSample& r, std::chrono::microseconds when);

  Device& device_;
  Accelerometer& chip_;
  ReadMode mode_;
  bool raw_;
  double rate_ = 0.0;
  std::chrono::microseconds period_{0};
  std::chrono::microseconds wait_limit_{0};
  double scale_ = 1.0;
  bool thermometer_ = false;
  std::uint64_t n_ = 0;
  std::uint64_t verify_every_ = 1;
  double temp_c_ = 0.0;
  std::chrono::microseconds t0_{-1};
  std::vector<RawSample> fifo_;
  std::size_t fifo_next_ = 0;
  std::size_t fifo_count_ = 0;
};

}  // namespace accelcal::tool
