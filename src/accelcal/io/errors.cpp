// SPDX-License-Identifier: MIT
#include "accelcal/io/errors.hpp"

#include <fmt/format.h>
#include <cerrno>
#include <cstring>

#include "accelcal/io/failure.hpp"

namespace accelcal::io {

namespace impl {

Error input_error(const std::string& file, long long line, const std::string& problem) {
  if (line > 0)
    return Error(StatusCode::kInvalidArgument, fmt::format("{}:{}: {}", file, line, problem));
  return Error(StatusCode::kInvalidArgument, fmt::format("{}: {}", file, problem));
}

Error file_error(const std::string& file, const std::string& action, int errnum) {
  const bool full = errnum == ENOSPC || errnum == EDQUOT || errnum == EFBIG;
  const StatusCode code = full ? StatusCode::kResourceExhausted : StatusCode::kUnavailable;
  if (errnum == 0) return file_error(code, file, action);
  return Error(code, fmt::format("{}: cannot {}: {}", file, action, std::strerror(errnum)));
}

Error file_error(StatusCode code, const std::string& file, const std::string& action) {
  return Error(code, fmt::format("{}: cannot {}", file, action));
}

}  // namespace impl

std::string input_display_name(const std::string& path) {
  return path == "-" ? "<stdin>" : path;
}
std::string output_display_name(const std::string& path) {
  return path == "-" ? "<stdout>" : path;
}

std::string quote_excerpt(const char* begin, std::size_t size, std::size_t max) {
  std::string s = "'";
  if (size <= max) {
    s.append(begin, size);
  } else {
    s.append(begin, max);
    s += "...";
  }
  s += "'";
  return s;
}

}  // namespace accelcal::io
