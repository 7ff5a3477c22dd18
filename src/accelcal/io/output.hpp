// SPDX-License-Identifier: MIT
// accelcal::io: AtomicOutput, the contract's safe output (a failed command
// never creates its output and never alters an existing one); every failure
// is an Error naming the target (codes in accelcal/io/errors.hpp), so the
// tool can exit 4. "-" is stdout. See docs/contract.md, "The safe-output rule".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "accelcal/expected.hpp"

namespace accelcal::io {

class AtomicOutput {
 public:
  enum class Mode {
    /// Hidden temporary ".NAME.tmp.XXXXXX", removed unless committed.
    kTemporary,
    /// "NAME.partial", flushed as it goes (capture): removed unless
    /// committed, or kept as a valid prefix once keep_partial(true) is set.
    /// A write that fails (a full disk) cuts the file back to what the last
    /// flush() wrote, so what is kept ends where the caller flushed.
    kPartial,
  };

  /// Creates the temporary (or takes stdout for "-").
  static Expected<AtomicOutput> open(std::string path, Mode mode = Mode::kTemporary);
  /// Movable (so open() can return it), as long as no writer or stream()
  /// user holds a reference to the one moved from.
  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&&) = delete;
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  /// Without commit(): removes the temporary (see Mode). Never throws.
  ~AtomicOutput();

  /// Buffered append (1 MiB buffer). A failure is sticky: this and every
  /// later write, flush and commit return the first Error.
  Expected<void> write(std::string_view bytes);
  Expected<void> write(const char* data, std::size_t size) {
    return write(std::string_view(data, size));
  }
  /// An ostream over write(), for code that formats with <<. It never
  /// throws: a failed write sets its badbit and is kept as state() (and
  /// returned by commit()), so nothing half-written is ever committed.
  std::ostream& stream();
  /// Hands the buffered bytes to the OS (write(2)); no fsync. Called
  /// where the content is whole (after a row): Mode::kPartial cuts back to
  /// there on a later write error.
  Expected<void> flush();
  /// Flushes, fsyncs and closes the temporary and renames it over the target.
  /// On failure (or after an earlier failed write, whose Error it returns)
  /// nothing is renamed; the temporary goes when the object does.
  Expected<void> commit();
  /// Success, or the first Error so far (a write through a CsvWriter or
  /// stream() included).
  Expected<void> state() const;
  /// Mode::kPartial: whether an uncommitted output stays as NAME.partial.
  void keep_partial(bool keep) noexcept { keep_partial_ = keep; }

  /// The target as given ("-" for stdout).
  const std::string& path() const noexcept { return path_; }
  /// The file being written: the temporary, or the target when direct.
  const std::string& working_path() const noexcept { return work_path_; }
  bool committed() const noexcept { return committed_; }
  bool failed() const noexcept { return error_.has_value(); }
  /// Bytes written so far (buffered included).
  std::size_t bytes_written() const noexcept { return total_; }

 private:
  AtomicOutput(std::string path, Mode mode);
  Expected<void> create();
  Expected<void> write_out(const char* data, std::size_t size);
  Expected<void> flush_buffer();
  Expected<void> commit_direct();
  void discard() noexcept;
  Error fail(const std::string& action, int errnum);
  Error fail(StatusCode code, const std::string& action);

  std::string path_;
  std::string name_;       // for messages
  std::string work_path_;  // temporary or target
  Mode mode_;
  int fd_ = -1;
  bool direct_ = false;  // stdout or a non-regular target: no temp, no rename
  bool committed_ = false;
  bool keep_partial_ = false;
  std::optional<Error> error_;    // the first failure, sticky
  bool cut_back_ = false;         // kPartial: failed, and truncated to the last flush()
  std::uint64_t on_disk_ = 0;     // bytes write(2) took
  std::uint64_t last_flush_ = 0;  // on_disk_ after the last flush()
  std::vector<char> buf_;
  std::size_t used_ = 0;
  std::size_t total_ = 0;
  class StreamBuf;
  std::unique_ptr<StreamBuf> sbuf_;
  std::unique_ptr<std::ostream> stream_;
};

/// Writes `text` to `path` through an AtomicOutput and commits it.
Expected<void> write_file_atomically(const std::string& path, std::string_view text);

}  // namespace accelcal::io
