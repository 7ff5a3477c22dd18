// SPDX-License-Identifier: MIT
// accelcal::io: writing CSV in the recording format (and apply's output),
// numbers in the shortest form that reads back to the same double. See
// docs/contract.md, "Recording CSV", and docs/performance.md, "Recording CSV".
#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"

namespace accelcal::io {

/// The shortest decimal text that reads back as exactly `v` ("nan", "inf"
/// for those, which the recording reader refuses). Writes at most 32 chars
/// into `buf` and returns the end.
char* format_double(char* buf, double v) noexcept;
std::string format_double(double v);
/// `v` with exactly `decimals` (0–9) digits after the point, rounded; the
/// shortest form for |v| ≥ ~1e15 / 10^decimals and non-finite values (or
/// decimals out of range). Several times faster than the shortest form:
/// for outputs whose precision is known (calibrated g, angles).
char* format_fixed(char* buf, double v, int decimals) noexcept;

/// A CSV with fixed columns: optional "# " comment lines, the header, rows.
/// The comments and header are written by the constructor; a failure there
/// stays in `out` (AtomicOutput's sticky Error), returned by the first row().
class CsvWriter {
 public:
  /// `columns` must be non-empty names without ',', '"', CR, LF, not starting
  /// with '#' (std::invalid_argument otherwise). Each comment becomes one or
  /// more "# ..." lines (split at line ends).
  CsvWriter(AtomicOutput& out, std::vector<std::string> columns,
            const std::vector<std::string>& comments = {});

  /// One row; `size` must equal the column count (std::invalid_argument).
  /// The Error is the output's (AtomicOutput::write).
  Expected<void> row(const double* values, std::size_t size);
  Expected<void> row(std::initializer_list<double> values) {
    return row(values.begin(), values.size());
  }
  Expected<void> row(const std::vector<double>& values) {
    return row(values.data(), values.size());
  }

  /// Writes column vectors as rows; all must have the column count's number
  /// of vectors and equal lengths.
  Expected<void> columns(const std::vector<const std::vector<double>*>& cols);

  /// Per column: digits after the point (format_fixed), or −1 for the
  /// shortest round-trip form (the default for every column).
  void set_decimals(std::vector<int> decimals) { decimals_ = std::move(decimals); }

  const std::vector<std::string>& column_names() const noexcept { return columns_; }
  std::size_t rows_written() const noexcept { return rows_; }
  AtomicOutput& output() noexcept { return out_; }

 private:
  AtomicOutput& out_;
  std::vector<std::string> columns_;
  std::vector<int> decimals_;
  std::size_t rows_ = 0;
};

/// Streaming writer of recordings: the layout's known columns in the
/// standard order (t, ax, ay, az, temp_c, pose, angle_deg, phi_deg, ref_*),
/// pose as an integer. Used by simulate and capture.
class RecordingWriter {
 public:
  /// Writes the comments and header as CsvWriter does (a failure sticky).
  RecordingWriter(AtomicOutput& out, const RecordingLayout& layout,
                  const std::vector<std::string>& comments = {});
  Expected<void> write(const Sample& s);
  std::size_t rows_written() const noexcept { return rows_; }

 private:
  AtomicOutput& out_;
  std::vector<Column> cols_;
  std::size_t rows_ = 0;
};

/// A whole recording to `out` (not committed) or to `path` (committed).
Expected<void> write_recording(AtomicOutput& out, const Recording& rec,
                               const std::vector<std::string>& comments = {});
Expected<void> write_recording(const std::string& path, const Recording& rec,
                               const std::vector<std::string>& comments = {});

}  // namespace accelcal::io
