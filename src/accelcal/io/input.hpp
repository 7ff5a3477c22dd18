// SPDX-License-Identifier: MIT
// accelcal::io: InputFile, a file or stdin read in large blocks (one read(2)
// each, for the CSV reader's speed); its Errors name the file (codes in
// accelcal/io/errors.hpp). See docs/performance.md, "Recording CSV".
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "accelcal/expected.hpp"

namespace accelcal::io {

class InputFile {
 public:
  /// Opens `path` ("-" = stdin). kUnavailable "FILE: cannot open: ..." when
  /// it does not exist or cannot be opened, "FILE: cannot read: is a
  /// directory" for a folder.
  static Expected<InputFile> open(const std::string& path);
  /// Reads from memory instead (tests, text already in hand); `name` is used
  /// in messages. The text is copied.
  static InputFile from_string(std::string text, std::string name);

  InputFile(InputFile&& other) noexcept;
  InputFile& operator=(InputFile&& other) noexcept;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  ~InputFile();

  /// Up to `size` bytes into `buffer`; 0 only at the end. Retries EINTR.
  /// kUnavailable "FILE: cannot read: ..." on a read error.
  Expected<std::size_t> read(char* buffer, std::size_t size);

  /// The name for messages ("<stdin>" for "-").
  const std::string& name() const noexcept { return name_; }
  /// The size of a regular file (or of the text), for reserving memory.
  std::optional<std::uint64_t> size_hint() const noexcept { return size_hint_; }

 private:
  InputFile() = default;
  int fd_ = -1;
  bool owns_fd_ = false;
  std::string name_;
  std::string text_;  // from_string: the bytes, consumed from text_pos_
  std::size_t text_pos_ = 0;
  std::optional<std::uint64_t> size_hint_;
};

/// The whole content of `path` ("-" = stdin), for small files such as a
/// calibration JSON. Errors as for InputFile.
Expected<std::string> read_whole_file(const std::string& path);

}  // namespace accelcal::io
