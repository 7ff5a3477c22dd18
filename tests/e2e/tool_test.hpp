// SPDX-License-Identifier: MIT
// Running the built accelcal as a user or a script would: each test in a
// folder of its own, stdout and stderr captured.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

namespace accelcal_e2e {

namespace fs = std::filesystem;

/// The value of an io call that must succeed (an accelcal::Expected); its
/// Error's message fails the test otherwise.
template <typename E>
auto ok(E&& result) -> typename std::decay_t<E>::value_type {
  if (!result.ok()) throw std::runtime_error(result.error().message());
  return std::forward<E>(result).value();
}

struct Outcome {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class ToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("accelcal_e2e_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }

  // Runs `accelcal ARGS` in the test's folder, capturing stdout and stderr.
  Outcome run(const std::string& args, const std::string& stdin_text = "") const {
    return run_after("", args, stdin_text);
  }

  // The same with every file it writes limited to `blocks` × 512 bytes
  // (ulimit -f) and SIGXFSZ ignored: a write beyond the limit then fails
  // with EFBIG, as one on a full disk fails with ENOSPC.
  Outcome run_with_file_limit(const std::string& args, int blocks) const {
    return run_after("ulimit -f " + std::to_string(blocks) + " && trap '' XFSZ && ", args, "");
  }

 private:
  Outcome run_after(const std::string& prefix, const std::string& args,
                    const std::string& stdin_text) const {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr", in = dir_ / ".stdin";
    std::ofstream(in) << stdin_text;
    const std::string cmd = "cd '" + dir_.string() + "' && " + prefix + ACCELCAL_TOOL_COMMAND +
                            " " + args + " <'" + in.string() + "' >'" + out.string() + "' 2>'" +
                            err.string() + "'";
    const int status = std::system(cmd.c_str());
    Outcome r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

 protected:
  // Starts `accelcal ARGS` in the test's folder (stdout to out.txt, stderr
  // to err.txt), sends SIGINT after `delay_ms` and returns its exit code
  // (-1 if it did not exit normally).
  int run_and_interrupt(const std::string& args, int delay_ms) const {
    const std::string cmd = "cd '" + dir_.string() + "' && exec " + ACCELCAL_TOOL_COMMAND + " " +
                            args + " >out.txt 2>err.txt";
    const pid_t pid = ::fork();
    if (pid < 0) return -1;
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGINT);
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
  }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }

  fs::path dir_;
};

}  // namespace accelcal_e2e
