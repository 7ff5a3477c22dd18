// SPDX-License-Identifier: MIT
#include "accelcal/io/input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "accelcal/io/errors.hpp"
#include "accelcal/io/failure.hpp"

namespace accelcal::io {

Expected<InputFile> InputFile::open(const std::string& path) {
  InputFile f;
  f.name_ = input_display_name(path);
  if (path == "-") {
    f.fd_ = STDIN_FILENO;
  } else {
    f.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (f.fd_ < 0) return impl::file_error(f.name_, "open", errno);
    f.owns_fd_ = true;
  }
  struct stat st {};
  if (::fstat(f.fd_, &st) == 0) {
    // A directory opens fine on Linux and only fails at read(); say it plainly.
    if (S_ISDIR(st.st_mode)) {
      return impl::file_error(StatusCode::kUnavailable, f.name_, "read: is a directory");
    }
    if (S_ISREG(st.st_mode)) f.size_hint_ = static_cast<std::uint64_t>(st.st_size);
  }
  return f;
}

InputFile InputFile::from_string(std::string text, std::string name) {
  InputFile f;
  f.name_ = std::move(name);
  f.size_hint_ = text.size();
  f.text_ = std::move(text);
  return f;
}

InputFile::InputFile(InputFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      owns_fd_(std::exchange(other.owns_fd_, false)),
      name_(std::move(other.name_)),
      text_(std::move(other.text_)),
      text_pos_(other.text_pos_),
      size_hint_(other.size_hint_) {}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    if (owns_fd_ && fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    owns_fd_ = std::exchange(other.owns_fd_, false);
    name_ = std::move(other.name_);
    text_ = std::move(other.text_);
    text_pos_ = other.text_pos_;
    size_hint_ = other.size_hint_;
  }
  return *this;
}

InputFile::~InputFile() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

Expected<std::size_t> InputFile::read(char* buffer, std::size_t size) {
  if (fd_ < 0) {
    const std::size_t n = std::min(size, text_.size() - text_pos_);
    std::memcpy(buffer, text_.data() + text_pos_, n);
    text_pos_ += n;
    return n;
  }
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno == EINTR) continue;
    return impl::file_error(name_, "read", errno);
  }
}

Expected<std::string> read_whole_file(const std::string& path) {
  ACCELCAL_TRY_ASSIGN(InputFile in, InputFile::open(path));
  std::string text;
  if (auto hint = in.size_hint()) text.reserve(static_cast<std::size_t>(*hint));
  char block[65536];
  for (;;) {
    ACCELCAL_TRY_ASSIGN(const std::size_t n, in.read(block, sizeof block));
    if (n == 0) break;
    text.append(block, n);
  }
  return text;
}

}  // namespace accelcal::io
