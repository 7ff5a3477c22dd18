// SPDX-License-Identifier: MIT
// The accelcal tool: how subcommands plug into main and report failure.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "accelcal/expected.hpp"

// CLI11 only by name: the files that register options include <CLI/CLI.hpp>,
// the rest of the tool does not compile it (docs/development.md, "CI").
namespace CLI {
class App;
}  // namespace CLI

namespace accelcal::tool {

/// Exit codes of the contract (docs/contract.md), the same for every subcommand.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,
  kExitBadInput = 2,
  kExitUndetermined = 3,
  kExitDevice = 4,
};

/// A failure the user can act on: main prints "error: <what>" on stderr and
/// exits with `code`. Anything else that escapes a subcommand is a bug (1).
class ToolError : public std::runtime_error {
 public:
  ToolError(ExitCode code, const std::string& what) : std::runtime_error(what), code_(code) {}
  ExitCode code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

/// The value of `result`, else ToolError(code) with the Error's message.
template <typename T>
T value_or_exit(ExitCode code, Expected<T>&& result) {
  if (!result.ok()) throw ToolError(code, result.error().message());
  if constexpr (!std::is_void_v<T>) return std::move(result).value();
}
/// The exit code is the call site's: what reads the user's input (a
/// recording, a calibration) fails with 2, what writes an output with 4,
/// whatever the Error's code.
template <typename T>
T checked_input(Expected<T> result) {
  return value_or_exit(kExitBadInput, std::move(result));
}
template <typename T>
T checked_output(Expected<T> result) {
  return value_or_exit(kExitDevice, std::move(result));
}

/// A subcommand registers its options on `app` and returns what runs it.
using Runner = std::function<int()>;
struct Subcommand {
  CLI::App* app;
  Runner run;
};
using Registrar = Subcommand (*)(CLI::App& parent);

/// The registrars, one per subcommand file, in the order `--help` lists them.
std::vector<Registrar> subcommands();

}  // namespace accelcal::tool
