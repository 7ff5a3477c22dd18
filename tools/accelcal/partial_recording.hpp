// SPDX-License-Identifier: MIT
// A recording written while samples arrive (capture, guide --record): to
// OUT.partial, handed to the OS at row boundaries a few times a second, and
// renamed to OUT when complete; after a fault it stays as a valid recording
// up to its last flush. See docs/contract.md, "The safe-output rule".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "sampler.hpp"

namespace accelcal::tool {

class PartialRecording {
 public:
  /// Creates OUT.partial and writes the header. Throws ToolError (exit 4).
  PartialRecording(const std::string& path, const io::RecordingLayout& layout,
                   const std::vector<std::string>& comments, double rate_hz);

  /// Appends a row; every quarter second of samples the rows go to the OS.
  /// The Error when writing fails: OUT.partial then ends at the last
  /// flush (keep() says how many samples that is).
  Expected<void> write(const Reading& r);
  /// After a stop: flushes what it still can and keeps OUT.partial if it
  /// holds a sample (else removes it). Returns the samples it holds.
  std::uint64_t keep() noexcept;
  /// Complete: renamed to OUT.
  Expected<void> commit();

  const std::string& working_path() const noexcept { return out_.working_path(); }
  std::uint64_t samples_written() const noexcept { return written_; }

 private:
  io::AtomicOutput out_;
  io::RecordingWriter writer_;
  std::uint64_t flush_every_;
  std::uint64_t written_ = 0;
  std::uint64_t on_disk_ = 0;  // samples in OUT.partial at the last flush
};

}  // namespace accelcal::tool
