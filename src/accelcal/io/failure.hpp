// SPDX-License-Identifier: MIT
// accelcal::io, internal (not installed): the Errors io returns, and Failure,
// the exception its parsers throw deep inside and every public function
// turns back into its Error. See src/accelcal/io/errors.hpp for the codes.
#pragma once

#include <exception>
#include <string>
#include <type_traits>
#include <utility>

#include "accelcal/expected.hpp"

namespace accelcal::io::impl {

/// Bad content: "FILE:LINE: problem", or "FILE: problem" for line 0.
Error input_error(const std::string& file, long long line, const std::string& problem);
inline Error input_error(const std::string& file, const std::string& problem) {
  return input_error(file, 0, problem);
}
/// A file that cannot be used: "FILE: cannot ACTION" and ": strerror" when
/// errnum is not 0; the code from errnum (kUnavailable unless ENOSPC,
/// EDQUOT or EFBIG).
Error file_error(const std::string& file, const std::string& action, int errnum);
Error file_error(StatusCode code, const std::string& file, const std::string& action);

/// An Error on its way out of a parser, caught at io's public boundary.
class Failure : public std::exception {
 public:
  explicit Failure(Error error) : error_(std::move(error)) {}
  const char* what() const noexcept override { return error_.message().c_str(); }
  Error& error() noexcept { return error_; }

 private:
  Error error_;
};

/// `f()` as an Expected: its value, or the Error of a Failure it threw.
template <typename F>
auto guarded(F&& f) -> Expected<std::invoke_result_t<F&>> {
  try {
    if constexpr (std::is_void_v<std::invoke_result_t<F&>>) {
      f();
      return {};
    } else {
      return f();
    }
  } catch (Failure& e) {
    return std::move(e.error());
  }
}

/// The value of `e`, or its Error thrown as a Failure (inside io only).
template <typename T>
T value_or_throw(Expected<T>&& e) {
  if (!e.ok()) throw Failure(std::move(e).error());
  if constexpr (!std::is_void_v<T>) return std::move(e).value();
}

}  // namespace accelcal::io::impl
