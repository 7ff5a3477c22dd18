// SPDX-License-Identifier: MIT
#include "partial_recording.hpp"

#include <algorithm>
#include <cmath>

#include "accelcal/io/errors.hpp"

namespace accelcal::tool {

PartialRecording::PartialRecording(const std::string& path, const io::RecordingLayout& layout,
                                   const std::vector<std::string>& comments, double rate_hz)
    : out_(path, io::AtomicOutput::Mode::kPartial),
      writer_(out_, layout, comments),
      flush_every_(static_cast<std::uint64_t>(std::max(1.0, std::floor(rate_hz / 4.0)))) {}

void PartialRecording::write(const Reading& r) {
  try {
    writer_.write(recording_row(r));
    ++written_;
    if (written_ % flush_every_ == 0) {
      out_.flush();
      on_disk_ = written_;
    }
  } catch (const io::OutputError&) {
    failed_ = true;
    throw;
  }
}

std::uint64_t PartialRecording::keep() noexcept {
  if (!failed_) {
    try {
      out_.flush();
      on_disk_ = written_;
    } catch (const io::OutputError&) {
      failed_ = true;  // the file ends at the previous flush
    }
  }
  out_.keep_partial(on_disk_ > 0);
  return on_disk_;
}

void PartialRecording::commit() {
  out_.commit();
}

}  // namespace accelcal::tool
