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
#include <utility>

#include "accelcal/io/errors.hpp"
#include "accelcal/io/failure.hpp"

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

// Unbuffered: it forwards to AtomicOutput, which buffers and keeps the
// first failure; a failed write sets the stream's badbit (no exception).
class AtomicOutput::StreamBuf : public std::streambuf {
 public:
  explicit StreamBuf(AtomicOutput* out) : out_(out) {}
  void rebind(AtomicOutput* out) noexcept { out_ = out; }

 protected:
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    const char c = traits_type::to_char_type(ch);
    return out_->write(&c, 1).ok() ? ch : traits_type::eof();
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return out_->write(s, static_cast<std::size_t>(n)).ok() ? n : 0;
  }

 private:
  AtomicOutput* out_;
};

AtomicOutput::AtomicOutput(std::string path, Mode mode)
    : path_(std::move(path)), name_(output_display_name(path_)), mode_(mode) {}

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : path_(std::move(other.path_)),
      name_(std::move(other.name_)),
      work_path_(std::exchange(other.work_path_, std::string())),
      mode_(other.mode_),
      fd_(std::exchange(other.fd_, -1)),
      direct_(other.direct_),
      committed_(other.committed_),
      keep_partial_(other.keep_partial_),
      error_(std::move(other.error_)),
      cut_back_(other.cut_back_),
      on_disk_(other.on_disk_),
      last_flush_(other.last_flush_),
      buf_(std::move(other.buf_)),
      used_(std::exchange(other.used_, 0)),
      total_(other.total_),
      sbuf_(std::move(other.sbuf_)),
      stream_(std::move(other.stream_)) {
  if (sbuf_) sbuf_->rebind(this);
}

Expected<AtomicOutput> AtomicOutput::open(std::string path, Mode mode) {
  AtomicOutput out(std::move(path), mode);
  // On failure `out` is destroyed, which removes a temporary already made.
  ACCELCAL_TRY(out.create());
  return out;
}

// The working path is set only once it exists, so that a failure never
// removes a file this object did not create.
Expected<void> AtomicOutput::create() {
  if (path_.empty()) {
    return impl::file_error(StatusCode::kInvalidArgument, "\"\"",
                            "create an output with an empty name");
  }
  buf_.resize(kBufferSize);
  if (path_ == "-") {
    fd_ = STDOUT_FILENO;
    direct_ = true;
    work_path_ = path_;
    return {};
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return fail("write: it is a directory", 0);
    if (!S_ISREG(st.st_mode)) {
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) return fail("open", errno);
      direct_ = true;
      work_path_ = path_;
      return {};
    }
  }
  const mode_t perms = final_mode(path_);
  if (mode_ == Mode::kPartial) {
    const std::string partial = path_ + ".partial";
    fd_ = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, perms);
    if (fd_ < 0) return fail("create " + partial, errno);
    work_path_ = partial;
    return {};
  }
  std::string templ = dir_of(path_) + "/." + base_of(path_) + ".tmp.XXXXXX";
  fd_ = ::mkostemp(templ.data(), O_CLOEXEC);
  if (fd_ < 0) return fail("create a temporary file in " + dir_of(path_), errno);
  work_path_ = templ;
  if (::fchmod(fd_, perms) != 0) {
    const int err = errno;
    return fail("set the permissions of " + work_path_, err);
  }
  return {};
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) discard();
}

void AtomicOutput::discard() noexcept {
  // Buffered bytes are dropped: an uncommitted output is a failed one.
  if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
  fd_ = -1;
  used_ = 0;
  const bool keep = mode_ == Mode::kPartial && keep_partial_ && (!error_ || cut_back_);
  if (!direct_ && !work_path_.empty() && !keep) {
    ::unlink(work_path_.c_str());
  }
}

Error AtomicOutput::fail(const std::string& action, int errnum) {
  if (!error_) error_ = impl::file_error(name_, action, errnum);
  return *error_;
}

Error AtomicOutput::fail(StatusCode code, const std::string& action) {
  if (!error_) error_ = impl::file_error(code, name_, action);
  return *error_;
}

Expected<void> AtomicOutput::state() const {
  if (error_) return *error_;
  return {};
}

Expected<void> AtomicOutput::write_out(const char* data, std::size_t size) {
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
      return fail("write", err);
    }
    on_disk_ += static_cast<std::uint64_t>(n);
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return {};
}

Expected<void> AtomicOutput::write(std::string_view bytes) {
  if (error_) return *error_;
  if (committed_ || fd_ < 0) {
    return fail(StatusCode::kFailedPrecondition, "write: the output is already closed");
  }
  total_ += bytes.size();
  if (bytes.size() > buf_.size() - used_) {
    ACCELCAL_TRY(flush_buffer());
    if (bytes.size() >= buf_.size()) return write_out(bytes.data(), bytes.size());
  }
  std::memcpy(buf_.data() + used_, bytes.data(), bytes.size());
  used_ += bytes.size();
  return {};
}

std::ostream& AtomicOutput::stream() {
  if (!stream_) {
    sbuf_ = std::make_unique<StreamBuf>(this);
    stream_ = std::make_unique<std::ostream>(sbuf_.get());
  }
  return *stream_;
}

Expected<void> AtomicOutput::flush_buffer() {
  if (fd_ < 0 || used_ == 0) return {};
  const std::size_t n = used_;
  used_ = 0;  // even on failure: do not write the same bytes twice
  return write_out(buf_.data(), n);
}

Expected<void> AtomicOutput::flush() {
  // After a write error the file ends at the last flush: nothing more goes.
  if (error_) return *error_;
  ACCELCAL_TRY(flush_buffer());
  last_flush_ = on_disk_;
  return {};
}

Expected<void> AtomicOutput::commit() {
  if (committed_) return {};
  if (error_) return *error_;
  if (fd_ < 0) return fail(StatusCode::kFailedPrecondition, "write: the output is already closed");
  ACCELCAL_TRY(flush());
  if (direct_) return commit_direct();
  if (::fsync(fd_) != 0) return fail("sync " + work_path_, errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) return fail("close " + work_path_, errno);
  if (::rename(work_path_.c_str(), path_.c_str()) != 0)
    return fail("rename " + work_path_ + " to it", errno);
  committed_ = true;
  // Make the rename itself durable; a failure here loses nothing already done.
  const int dir = ::open(dir_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
  return {};
}

// stdout or a device: written in place, nothing to rename.
Expected<void> AtomicOutput::commit_direct() {
  // fsync fails with EINVAL on pipes and terminals: nothing to sync there.
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS && errno != ENOTSUP) {
    return fail("sync", errno);
  }
  if (fd_ != STDOUT_FILENO && ::close(fd_) != 0) {
    fd_ = -1;
    return fail("close", errno);
  }
  fd_ = -1;
  committed_ = true;
  return {};
}

Expected<void> write_file_atomically(const std::string& path, std::string_view text) {
  ACCELCAL_TRY_ASSIGN(AtomicOutput out, AtomicOutput::open(path));
  ACCELCAL_TRY(out.write(text));
  return out.commit();
}

}  // namespace accelcal::io
