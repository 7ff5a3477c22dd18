// SPDX-License-Identifier: MIT
// Fuzz harness: the recording CSV reader (src/accelcal/io/recording.hpp).
//
// Any bytes: the reader either refuses them with an Error "FILE:LINE: ..."
// (kInvalidArgument) or returns a recording that keeps the contract's promises (a model's
// axis set, finite numbers, t never decreasing). The streaming reader, in
// chunks, accepts and refuses exactly what the whole-file reader does, and
// what was read, written back in the shortest form, reads back bit for bit.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/recording.hpp"
#include "fuzz_check.hpp"

namespace io = accelcal::io;
using io::Column;

namespace {

constexpr Column kDoubleColumns[] = {
    Column::kT,        Column::kAx,     Column::kAy,   Column::kAz,   Column::kTempC,
    Column::kAngleDeg, Column::kPhiDeg, Column::kRefX, Column::kRefY, Column::kRefZ};

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void check_recording(const io::Recording& rec) {
  const io::RecordingLayout& l = rec.layout;
  FUZZ_CHECK(l.axes >= 1 && l.axes <= 3);
  FUZZ_CHECK(l.has(Column::kT) && l.has(Column::kAx));
  FUZZ_CHECK(l.has(Column::kAz) == (l.axes >= 2));
  FUZZ_CHECK(l.has(Column::kAy) == (l.axes == 3));
  FUZZ_CHECK(l.has(Column::kRefX) == l.has(Column::kRefY));
  FUZZ_CHECK(l.has(Column::kRefX) == l.has(Column::kRefZ));
  FUZZ_CHECK(l.header.size() == l.columns().size() + l.unknown_columns.size());
  // Warnings: one for unknown columns, and one per full-scale comment not
  // used (malformed, a second one, or after the header), each naming its line.
  std::size_t unknown = 0;
  for (const std::string& w : rec.warnings) {
    FUZZ_CHECK(w.rfind("fuzz.csv:", 0) == 0);
    // "fuzz.csv:LINE: what": classified by what comes right after the line
    // (a full-scale warning quotes its comment, which may say anything).
    std::size_t at = 9;
    while (at < w.size() && std::isdigit(static_cast<unsigned char>(w[at])) != 0) ++at;
    const std::string unknown_prefix = ": ignoring unknown column";
    if (w.compare(at, unknown_prefix.size(), unknown_prefix) == 0) {
      ++unknown;
    } else {
      FUZZ_CHECK(w.find("full-scale comment") != std::string::npos);
    }
  }
  FUZZ_CHECK(unknown == (l.unknown_columns.empty() ? 0U : 1U));
  if (rec.full_scale) {
    FUZZ_CHECK(std::isfinite(rec.full_scale->low) && std::isfinite(rec.full_scale->high));
    FUZZ_CHECK(rec.full_scale->low < rec.full_scale->high);
  }
  const std::size_t n = rec.size();
  for (Column c : kDoubleColumns) {
    const std::vector<double>& v = rec.column(c);
    FUZZ_CHECK(v.size() == (l.has(c) ? n : 0U));
    for (double x : v) FUZZ_CHECK(std::isfinite(x));
  }
  FUZZ_CHECK(rec.pose.size() == (l.has(Column::kPose) ? n : 0U));
  for (std::size_t i = 1; i < n; ++i) FUZZ_CHECK(rec.t[i - 1] <= rec.t[i]);
}

// Same layout of known columns and the same values, bit for bit.
void check_same(const io::Recording& a, const io::Recording& b) {
  FUZZ_CHECK(a.layout.axes == b.layout.axes);
  FUZZ_CHECK(a.layout.present == b.layout.present);
  FUZZ_CHECK(a.size() == b.size());
  for (Column c : kDoubleColumns) {
    const std::vector<double>& va = a.column(c);
    const std::vector<double>& vb = b.column(c);
    FUZZ_CHECK(va.size() == vb.size());
    for (std::size_t i = 0; i < va.size(); ++i) FUZZ_CHECK(same_bits(va[i], vb[i]));
  }
  FUZZ_CHECK(a.pose == b.pose);
}

// The known columns in the writer's order, numbers in the shortest form.
std::string rewrite(const io::Recording& rec) {
  const std::vector<Column> cols = rec.layout.columns();
  std::string text = "# rewritten\n";
  for (std::size_t j = 0; j < cols.size(); ++j) {
    text += (j ? "," : "");
    text += io::column_name(cols[j]);
  }
  text += "\n";
  for (std::size_t i = 0; i < rec.size(); ++i) {
    for (std::size_t j = 0; j < cols.size(); ++j) {
      text += (j ? "," : "");
      text += cols[j] == Column::kPose ? std::to_string(rec.pose[i])
                                       : io::format_double(rec.column(cols[j])[i]);
    }
    text += "\n";
  }
  return text;
}

// The line a refusal names: N in "fuzz.csv:N: ...", else 0.
long long line_of(const std::string& message) {
  const std::string prefix = "fuzz.csv:";
  if (message.rfind(prefix, 0) != 0) return 0;
  long long line = 0;
  std::size_t i = prefix.size();
  for (; i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])); ++i) {
    line = line * 10 + (message[i] - '0');
  }
  return i > prefix.size() && message.compare(i, 2, ": ") == 0 ? line : 0;
}

void append(io::Recording& all, const io::Recording& chunk) {
  for (std::size_t i = 0; i < chunk.size(); ++i) all.push_back(chunk.sample(i));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<io::Recording> whole;
  std::string refusal;
  if (accelcal::Expected<io::Recording> r = io::parse_recording(text, "fuzz.csv"); r.ok()) {
    whole = std::move(r).value();
  } else {
    // Every refusal names the file and a line that exists.
    refusal = r.error().message();
    FUZZ_CHECK(r.error().code() == accelcal::StatusCode::kInvalidArgument);
    const long long line = line_of(refusal);
    FUZZ_CHECK(line >= 1);
    const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    FUZZ_CHECK(static_cast<std::size_t>(line) <= lines + 1);
  }

  // The streaming reader, a few rows at a time, agrees with the whole read.
  const std::size_t rows_per_chunk = 1 + size % 5;
  std::string streamed_refusal;
  if (accelcal::Expected<io::RecordingReader> reader =
          io::RecordingReader::from_string(text, "fuzz.csv");
      reader.ok()) {
    io::Recording all;
    all.layout = reader->layout();
    io::Recording chunk;
    for (;;) {
      const accelcal::Expected<std::size_t> n = reader->next_chunk(chunk, rows_per_chunk);
      if (!n.ok()) streamed_refusal = n.error().message();
      if (!n.ok() || *n == 0) break;
      FUZZ_CHECK(chunk.size() <= rows_per_chunk);
      append(all, chunk);
    }
    if (streamed_refusal.empty()) {
      FUZZ_CHECK(whole.has_value());
      check_same(*whole, all);
    }
  } else {
    streamed_refusal = reader.error().message();
  }
  FUZZ_CHECK(whole.has_value() == streamed_refusal.empty());
  FUZZ_CHECK(refusal == streamed_refusal);

  if (whole) {
    check_recording(*whole);
    const accelcal::Expected<io::Recording> again =
        io::parse_recording(rewrite(*whole), "rewritten.csv");
    FUZZ_CHECK(again.ok());
    check_same(*whole, *again);
  }
  return 0;
}
