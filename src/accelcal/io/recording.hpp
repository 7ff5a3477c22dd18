// SPDX-License-Identifier: MIT
// accelcal::io: the recording CSV, one parser used two ways: RecordingReader
// pulls one Sample at a time in constant memory (apply), read_recording()
// loads a whole file column-wise on top of it (calibrate, report), so both
// accept and refuse exactly the same, with the same Errors (codes in
// accelcal/io/errors.hpp). See docs/contract.md, "Recording CSV".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/expected.hpp"

namespace accelcal::io {

/// The columns accelcal knows, in the order the writer puts them.
enum class Column : std::uint8_t {
  kT,
  kAx,
  kAy,
  kAz,
  kTempC,
  kPose,
  kAngleDeg,
  kPhiDeg,
  kRefX,
  kRefY,
  kRefZ,
};
inline constexpr std::size_t kColumnCount = 11;

/// The contract's name of a column ("t", "ax", ..., "ref_z").
const char* column_name(Column c) noexcept;
/// The column called `name`, if accelcal knows it (case-sensitive).
std::optional<Column> column_from_name(const std::string& name) noexcept;

/// Which columns a recording has, and so which model it is for.
struct RecordingLayout {
  /// 1, 2 or 3: picked by the axis columns present.
  int axes = 0;
  /// present[static_cast<size_t>(Column::kX)]: the column exists.
  std::array<bool, kColumnCount> present{};
  /// The header's names, in file order (unknown ones included).
  std::vector<std::string> header;
  /// Header names that are not accelcal columns (ignored).
  std::vector<std::string> unknown_columns;

  bool has(Column c) const noexcept { return present[static_cast<std::size_t>(c)]; }
  /// A layout with `axes` axis columns plus `t` and the given optional columns.
  static RecordingLayout make(int axes, std::initializer_list<Column> optional = {});
  /// The known columns present, in writer order.
  std::vector<Column> columns() const;
};

/// Where a recording's readings pin, in their own unit: a reading at or
/// beyond `low` or `high` is saturated (the chip's output at its full
/// scale), so it says only "at least this much". From the comment
/// "# full-scale: LOW HIGH" before the header (two numbers, LOW < HIGH);
/// a comment that starts so but does not hold them is ignored with a
/// warning, and so is a second one.
struct FullScale {
  double low = 0.0;
  double high = 0.0;
  bool saturated(double reading) const noexcept { return reading <= low || reading >= high; }
};

/// "full-scale: LOW HIGH" (without the '#'), the numbers written to read
/// back exactly: the comment a recorder writes.
std::string full_scale_comment(const FullScale& fs);

/// One row. Fields of absent columns are NaN (pose: 0).
struct Sample {
  static constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();
  double t = kAbsent;
  double ax = kAbsent, ay = kAbsent, az = kAbsent;
  double temp_c = kAbsent;
  double angle_deg = kAbsent;
  double phi_deg = kAbsent;
  double ref_x = kAbsent, ref_y = kAbsent, ref_z = kAbsent;
  std::int32_t pose = 0;

  double get(Column c) const noexcept;
  void set(Column c, double v) noexcept;  // pose: v must be an int32 value
};

/// A whole recording, column-wise: each vector has size() entries when its
/// column is present and is empty otherwise. About 8 bytes per sample per
/// column (4 for pose): a 3-axis recording with t costs 32 bytes a sample.
struct Recording {
  /// The file as named in messages ("<stdin>" for "-").
  std::string source;
  RecordingLayout layout;
  std::vector<double> t, ax, ay, az;
  std::vector<double> temp_c;
  std::vector<std::int32_t> pose;
  std::vector<double> angle_deg, phi_deg;
  std::vector<double> ref_x, ref_y, ref_z;
  /// Warnings for the user (e.g. ignored columns), already "FILE:LINE: ...".
  std::vector<std::string> warnings;
  /// Notes on how a layout other than the contract's was read.
  std::vector<std::string> notes;
  /// Where the readings pin, when the recording says so.
  std::optional<FullScale> full_scale;

  std::size_t size() const noexcept { return t.size(); }
  int axes() const noexcept { return layout.axes; }
  bool has(Column c) const noexcept { return layout.has(c); }
  /// Row i as a Sample (absent columns as in Sample).
  Sample sample(std::size_t i) const;
  /// Appends a row, filling only the present columns.
  void push_back(const Sample& s);
  /// The vector of a double column (not pose); empty when absent.
  const std::vector<double>& column(Column c) const;
  std::vector<double>& column(Column c);
  void reserve(std::size_t n);
};

/// How to read a recording that is not in the contract's layout (the
/// tool's --rate, --time-column, --columns, --skip-lines; docs/contract.md,
/// "Recordings in other layouts"). The default reads the contract's layout,
/// with axis columns also found by their common names and the header found
/// after metadata lines.
struct ReadOptions {
  /// Samples per second. Without `time_column`, for a recording without a
  /// `t` column: t = row index / rate (the first row at 0). With it: that
  /// column holds a sample index and t = index / rate.
  std::optional<double> rate;
  /// The column that holds the time (seconds; a sample index with `rate`)
  /// instead of `t`. Its rows may be out of time order: read_recording()
  /// sorts them (stably), the streaming reader keeps the file's order; both
  /// warn.
  std::string time_column;
  /// The axis columns by name, exactly: {x}, {x, z} or {x, y, z}. Empty:
  /// found by name (the contract's or a common alias).
  std::vector<std::string> columns;
  /// Lines skipped before the header. Unset: the header is the first line
  /// that is neither a comment nor blank if that is a usable header, or
  /// failing that the first later usable header followed by a numeric row
  /// (the lines before it skipped, with a note).
  std::optional<long long> skip_lines;
};

/// The axis that a header name stands for by the alias table (case-
/// insensitive: "acc_x", "AccX", "a_x", "x", "ax", ...), if any. Gyroscope
/// and apply's output names (gx, gyr_x, ...) are never axes.
std::optional<Column> axis_from_alias(const std::string& name);

/// The first row of a recording whose time is below the row's before it
/// (only allowed with ReadOptions::time_column).
struct TimeReversal {
  long long line = 0;
  double t = 0.0;
  double previous = 0.0;
};

/// Called while a recording loads: bytes read so far and, when known, the
/// input's size (a file; not a pipe). For progress bars.
using ReadProgress = std::function<void(std::uint64_t done, std::optional<std::uint64_t> total)>;

/// Streaming reader: parses the header when opened, then one sample per
/// next(). Memory stays constant (one block buffer, 1 MiB, larger only for
/// a longer line). Bad content is kInvalidArgument "FILE:LINE: ...", bad
/// options "FILE: ...", an unreadable file kUnavailable "FILE: cannot ...".
class RecordingReader {
 public:
  /// Opens `path` ("-" = stdin) and reads up to and including the header.
  static Expected<RecordingReader> open(const std::string& path, const ReadOptions& options = {});
  /// Same over text in memory, named `name` in messages.
  static Expected<RecordingReader> from_string(std::string text, std::string name,
                                               const ReadOptions& options = {});

  RecordingReader(RecordingReader&&) noexcept;
  RecordingReader& operator=(RecordingReader&&) noexcept;
  ~RecordingReader();

  const RecordingLayout& layout() const noexcept;
  /// Warnings so far, already "FILE:LINE: ..." (unknown columns, a
  /// full-scale comment that is not one).
  const std::vector<std::string>& warnings() const noexcept;
  /// Notes, already "FILE:LINE: ...": how a layout other than the contract's
  /// was read (the columns taken as axes and time, lines skipped).
  const std::vector<std::string>& notes() const noexcept;
  /// The first row whose time went backwards, if one did so far.
  const std::optional<TimeReversal>& time_reversal() const noexcept;
  /// The recording's "# full-scale:" comment, if it has one.
  const std::optional<FullScale>& full_scale() const noexcept;
  /// The file as named in messages.
  const std::string& source() const noexcept;

  /// The next sample into `out`; false at the end of the file. The first
  /// Error ends the reading: later calls return it again.
  Expected<bool> next(Sample& out);
  /// Up to `max_rows` samples appended to `chunk` (which is cleared first and
  /// gets this reader's layout); returns the number read, 0 at the end.
  Expected<std::size_t> next_chunk(Recording& chunk, std::size_t max_rows);

  /// Line number of the last line read (the last sample's, after next()).
  long long line() const noexcept;
  /// Bytes of the input consumed so far, and the input's size if known:
  /// together they let read_recording() reserve its columns once.
  std::uint64_t bytes_consumed() const noexcept;
  std::optional<std::uint64_t> size_hint() const noexcept;

 private:
  struct Impl;
  explicit RecordingReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  // It sorts what it reads, so the reader's warning says so.
  friend Expected<Recording> read_recording(RecordingReader& reader, const ReadProgress& progress);
};

/// The whole recording at `path` ("-" = stdin).
Expected<Recording> read_recording(const std::string& path, const ReadProgress& progress = {});
Expected<Recording> read_recording(const std::string& path, const ReadOptions& options,
                                   const ReadProgress& progress = {});
/// The rest of `reader`'s samples, sorted by time when they were not in
/// time order (see ReadOptions::time_column).
Expected<Recording> read_recording(RecordingReader& reader, const ReadProgress& progress = {});
/// From text in memory (tests, tools that already hold the bytes).
Expected<Recording> parse_recording(std::string text, std::string name,
                                    const ReadOptions& options = {});

}  // namespace accelcal::io
