// SPDX-License-Identifier: MIT
#include "accelcal/io/output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <streambuf>

#include "accelcal/io/errors.hpp"

namespace accelcal::io {
namespace {

constexpr std::size_t kBufferSize = std::size_t{1} << 20;

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The mode a newly created file gets: the existing target's, else 0666 less
// the umask (mkstemp creates 0600, which would surprise the user).
mode_t final_mode(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return st.st_mode & 07777;
  const mode_t mask = ::umask(0);  // umask can only be read by setting it
  ::umask(mask);
  return static_cast<mode_t>(0666 & ~mask);
}

}  // namespace

// Unbuffered: it forwards to AtomicOutput, which buffers.
class AtomicOutput::StreamBuf : public std::streambuf {
 public:
  explicit StreamBuf(AtomicOutput& out) : out_(out) {}

 protected:
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    const char c = traits_type::to_char_type(ch);
    out_.write(&c, 1);
    return ch;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.write(s, static_cast<std::size_t>(n));
    return n;
  }

 private:
  AtomicOutput& out_;
};

AtomicOutput::AtomicOutput(std::string path, Mode mode)
    : path_(std::move(path)), name_(output_display_name(path_)), mode_(mode) {
  if (path_.empty()) throw OutputError("\"\"", "create an output with an empty name", 0);
  buf_.resize(kBufferSize);
  if (path_ == "-") {
    fd_ = STDOUT_FILENO;
    direct_ = true;
    work_path_ = path_;
    return;
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail("write: it is a directory", 0);
    if (!S_ISREG(st.st_mode)) {
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) fail("open", errno);
      direct_ = true;
      work_path_ = path_;
      return;
    }
  }
  const mode_t perms = final_mode(path_);
  if (mode_ == Mode::kPartial) {
    work_path_ = path_ + ".partial";
    fd_ = ::open(work_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, perms);
    if (fd_ < 0) fail("create " + work_path_, errno);
  } else {
    std::string templ = dir_of(path_) + "/." + base_of(path_) + ".tmp.XXXXXX";
    fd_ = ::mkostemp(templ.data(), O_CLOEXEC);
    if (fd_ < 0) fail("create a temporary file in " + dir_of(path_), errno);
    work_path_ = templ;
    if (::fchmod(fd_, perms) != 0) {
      const int err = errno;
      discard();  // the destructor does not run for a throwing constructor
      fail("set the permissions of " + work_path_, err);
    }
  }
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) discard();
}

void AtomicOutput::discard() noexcept {
  // Buffered bytes are dropped: an uncommitted output is a failed one.
  if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
  fd_ = -1;
  used_ = 0;
  const bool keep = mode_ == Mode::kPartial && keep_partial_ && (!failed_ || cut_back_);
  if (!direct_ && !work_path_.empty() && !keep) {
    ::unlink(work_path_.c_str());
  }
}

void AtomicOutput::fail(const std::string& action, int errnum) {
  failed_ = true;
  throw OutputError(name_, action, errnum);
}

void AtomicOutput::write_out(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      // A partial stays a valid prefix: whatever part of a row reached the
      // disk after the last flush() goes again (ENOSPC, EFBIG, EIO alike).
      if (mode_ == Mode::kPartial && !direct_) {
        cut_back_ = ::ftruncate(fd_, static_cast<off_t>(last_flush_)) == 0 &&
                    ::lseek(fd_, static_cast<off_t>(last_flush_), SEEK_SET) >= 0;
      }
      fail("write", err);
    }
    on_disk_ += static_cast<std::uint64_t>(n);
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicOutput::write(std::string_view bytes) {
  if (committed_ || fd_ < 0) fail("write: the output is already closed", 0);
  total_ += bytes.size();
  if (bytes.size() > buf_.size() - used_) {
    flush_buffer();
    if (bytes.size() >= buf_.size()) {
      write_out(bytes.data(), bytes.size());
      return;
    }
  }
  std::memcpy(buf_.data() + used_, bytes.data(), bytes.size());
  used_ += bytes.size();
}

std::ostream& AtomicOutput::stream() {
  if (!stream_) {
    sbuf_ = std::make_unique<StreamBuf>(*this);
    stream_ = std::make_unique<std::ostream>(sbuf_.get());
    stream_->exceptions(std::ios::badbit);
  }
  return *stream_;
}

void AtomicOutput::flush_buffer() {
  if (fd_ < 0) return;
  if (used_ > 0) {
    const std::size_t n = used_;
    used_ = 0;  // even on failure: do not write the same bytes twice
    write_out(buf_.data(), n);
  }
}

void AtomicOutput::flush() {
  if (failed_) return;  // after a write error the file ends at the last flush
  flush_buffer();
  last_flush_ = on_disk_;
}

void AtomicOutput::commit() {
  if (committed_) return;
  if (fd_ < 0) fail("write: the output is already closed", 0);
  if (failed_) fail("write: an earlier write failed", 0);
  flush();
  if (direct_) {
    // fsync fails with EINVAL on pipes and terminals: nothing to sync there.
    if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS && errno != ENOTSUP) {
      fail("sync", errno);
    }
    if (fd_ != STDOUT_FILENO && ::close(fd_) != 0) {
      fd_ = -1;
      fail("close", errno);
    }
    fd_ = -1;
    committed_ = true;
    return;
  }
  if (::fsync(fd_) != 0) fail("sync " + work_path_, errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close " + work_path_, errno);
  if (::rename(work_path_.c_str(), path_.c_str()) != 0)
    fail("rename " + work_path_ + " to it", errno);
  committed_ = true;
  // Make the rename itself durable; a failure here loses nothing already done.
  const int dir = ::open(dir_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomically(const std::string& path, std::string_view text) {
  AtomicOutput out(path);
  out.write(text);
  out.commit();
}

}  // namespace accelcal::io
