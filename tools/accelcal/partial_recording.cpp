// SPDX-License-Identifier: MIT
#include "partial_recording.hpp"

#include <algorithm>
#include <cmath>

#include "command.hpp"

namespace accelcal::tool {

PartialRecording::PartialRecording(const std::string& path, const io::RecordingLayout& layout,
                                   const std::vector<std::string>& comments, double rate_hz)
    : out_(checked_output(io::AtomicOutput::open(path, io::AtomicOutput::Mode::kPartial))),
      writer_(out_, layout, comments),
      flush_every_(static_cast<std::uint64_t>(std::max(1.0, std::floor(rate_hz / 4.0)))) {}

Expected<void> PartialRecording::write(const Reading& r) {
  Expected<void> done = writer_.write(recording_row(r));
  if (done.ok()) ++written_;
  if (done.ok() && written_ % flush_every_ == 0) {
    done = out_.flush();
    if (done.ok()) on_disk_ = written_;
  }
  return done;
}

std::uint64_t PartialRecording::keep() noexcept {
  // After a failed write the output refuses to flush: the file then ends at
  // the previous flush, which on_disk_ counts.
  if (out_.flush().ok()) on_disk_ = written_;
  out_.keep_partial(on_disk_ > 0);
  return on_disk_;
}

Expected<void> PartialRecording::commit() {
  return out_.commit();
}

}  // namespace accelcal::tool
