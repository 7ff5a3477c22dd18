// SPDX-License-Identifier: MIT
#include "recording_input.hpp"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cstdint>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "progress.hpp"

namespace accelcal::tool {

io::ReadOptions InputOptions::read_options() const {
  io::ReadOptions o;
  if (rate != 0.0) o.rate = rate;
  o.time_column = time_column;
  o.columns = columns;
  if (skip_lines >= 0) o.skip_lines = skip_lines;
  return o;
}

void add_input_options(CLI::App* app, InputOptions& options) {
  app->add_option("--rate", options.rate,
                  "samples per second, for a recording without a t column (t = row index / "
                  "rate) or with --time-column holding a sample index (t = index / rate)")
      ->check(CLI::PositiveNumber);
  app->add_option("--time-column", options.time_column,
                  "the column holding the time instead of t: seconds, or a sample index with "
                  "--rate; rows out of time order are sorted by it");
  app->add_option("--columns", options.columns,
                  "the axis columns by name: X,Y,Z (3 axes), X,Z (2) or X (1); default: found "
                  "by name (ax, acc_x, AccX, a_x, x, ...; never gx or gyr_x)")
      ->delimiter(',')
      ->expected(1, 3);
  app->add_option("--skip-lines", options.skip_lines,
                  "lines before the header to skip; default: the header is found after "
                  "metadata lines")
      ->check(CLI::NonNegativeNumber);
}

namespace {

void print_messages(const std::vector<std::string>& notes,
                    const std::vector<std::string>& warnings) {
  for (const std::string& n : notes) std::cerr << "note: " << n << "\n";
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
}

}  // namespace

io::RecordingReader open_input_reader(const std::string& input, const InputOptions& options) {
  io::RecordingReader reader =
      checked_input(io::RecordingReader::open(input, options.read_options()));
  for (const std::string& n : reader.notes()) std::cerr << "note: " << n << "\n";
  return reader;
}

io::Recording read_input_recording(const std::string& input, const std::string& command,
                                   const InputOptions& options) {
  Progress bar(command + ": reading");
  io::Recording rec = checked_input(io::read_recording(
      input, options.read_options(),
      [&bar](std::uint64_t done, std::optional<std::uint64_t> total) { bar.update(done, total); }));
  bar.finish();
  print_messages(rec.notes, rec.warnings);
  if (rec.size() == 0)
    throw ToolError(kExitBadInput, rec.source + ": the recording has no samples");
  return rec;
}

void require_same_axes(int recording_axes, const std::string& recording, int calibration_axes,
                       const std::string& calibration) {
  if (recording_axes == calibration_axes) return;
  throw ToolError(kExitBadInput,
                  fmt::format("{}: a {}-axis recording, but {} is a {}-axis calibration", recording,
                              recording_axes, calibration, calibration_axes));
}

}  // namespace accelcal::tool
