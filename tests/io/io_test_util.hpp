// SPDX-License-Identifier: MIT
// Helpers shared by the accelcal::io tests: a private temp folder per test
// and checks that a call succeeds, or fails with the expected Error.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "accelcal/expected.hpp"
#include "accelcal/io/errors.hpp"

namespace accelcal::io::test {

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "accelcal-io-" + std::to_string(::getpid()) + "-" +
                       std::to_string(counter++) + "-" + (info != nullptr ? info->name() : "x");
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }
  /// Names in the folder (to check that no temporary is left behind).
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
  ASSERT_TRUE(f.good()) << path;
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The value of an io call that must succeed; its Error's message fails
/// the test otherwise.
template <typename T>
T ok(Expected<T> result) {
  if (!result.ok()) throw std::runtime_error(result.error().message());
  if constexpr (!std::is_void_v<T>) return std::move(result).value();
}

/// The line an io message names: N for "FILE:N: ...", 0 for "FILE: ...".
inline long long line_of(const std::string& message) {
  const std::size_t colon = message.find(':');
  if (colon == std::string::npos) return -1;
  std::size_t i = colon + 1;
  long long line = 0;
  while (i < message.size() && message[i] >= '0' && message[i] <= '9') {
    line = line * 10 + (message[i] - '0');
    ++i;
  }
  return i > colon + 1 && i < message.size() && message[i] == ':' ? line : 0;
}

/// `result` must be an Error with `code`, naming `line` (0: none), whose
/// message contains `needle`. Returns the full message.
template <typename T>
std::string expect_input_error(const Expected<T>& result, long long line, const std::string& needle,
                               StatusCode code = StatusCode::kInvalidArgument) {
  if (result.ok()) {
    ADD_FAILURE() << "no Error (expected line " << line << ", '" << needle << "')";
    return {};
  }
  const std::string& msg = result.error().message();
  EXPECT_EQ(result.error().code(), code) << msg;
  EXPECT_EQ(line_of(msg), line) << msg;
  EXPECT_NE(msg.find(needle), std::string::npos)
      << "message: " << msg << "\nexpected to contain: " << needle;
  return msg;
}

}  // namespace accelcal::io::test
