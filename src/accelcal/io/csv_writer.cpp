// SPDX-License-Identifier: MIT
#include "accelcal/io/csv_writer.hpp"

#include <fmt/format.h>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace accelcal::io {
namespace {

constexpr std::size_t kMaxNumber = 32;  // "-2.2250738585072014e-308" is 24

void write_comments(AtomicOutput& out, const std::vector<std::string>& comments) {
  std::string text;
  for (const std::string& c : comments) {
    std::size_t start = 0;
    for (;;) {
      const std::size_t nl = c.find_first_of("\r\n", start);
      text += "# ";
      text.append(c, start, nl == std::string::npos ? std::string::npos : nl - start);
      text += '\n';
      if (nl == std::string::npos) break;
      start = nl + 1;
      if (c[nl] == '\r' && start < c.size() && c[start] == '\n') ++start;
    }
  }
  // A failure stays in `out` (sticky): the next row, flush or commit returns it.
  (void)out.write(text);
}

}  // namespace

char* format_double(char* buf, double v) noexcept {
  return std::to_chars(buf, buf + kMaxNumber, v).ptr;
}

char* format_fixed(char* buf, double v, int decimals) noexcept {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (decimals < 0 || decimals > 9) return format_double(buf, v);
  const double scaled = v * kPow10[decimals];
  // Beyond ~1e15 an integer of the scaled value loses digits; NaN and ±inf
  // keep the shortest form's spelling.
  if (!(std::abs(scaled) < 1e15)) return format_double(buf, v);
  long long q = std::llround(scaled);
  char* p = buf;
  if (q < 0 || (q == 0 && std::signbit(v) && scaled != 0.0)) *p++ = '-';
  const unsigned long long u =
      q < 0 ? 0ULL - static_cast<unsigned long long>(q) : static_cast<unsigned long long>(q);
  const auto unit = static_cast<unsigned long long>(kPow10[decimals]);
  p = std::to_chars(p, buf + kMaxNumber, u / unit).ptr;
  if (decimals > 0) {
    *p++ = '.';
    unsigned long long frac = u % unit;
    for (int d = decimals - 1; d >= 0; --d) {
      p[d] = static_cast<char>('0' + frac % 10);
      frac /= 10;
    }
    p += decimals;
  }
  return p;
}

std::string format_double(double v) {
  char buf[kMaxNumber];
  return std::string(buf, format_double(buf, v));
}

CsvWriter::CsvWriter(AtomicOutput& out, std::vector<std::string> columns,
                     const std::vector<std::string>& comments)
    : out_(out), columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvWriter: no columns");
  std::string header;
  for (const std::string& c : columns_) {
    if (c.empty() || c.front() == '#' || c.find_first_of(",\"\r\n") != std::string::npos) {
      throw std::invalid_argument("CsvWriter: bad column name '" + c + "'");
    }
    if (!header.empty()) header += ',';
    header += c;
  }
  header += '\n';
  write_comments(out_, comments);
  (void)out_.write(header);  // sticky, as above
}

Expected<void> CsvWriter::row(const double* values, std::size_t size) {
  if (size != columns_.size()) {
    throw std::invalid_argument(
        fmt::format("CsvWriter::row: {} values for {} columns", size, columns_.size()));
  }
  // Small rows go through a stack buffer; very wide ones through a string.
  constexpr std::size_t kStackColumns = 32;
  char stack[kStackColumns * (kMaxNumber + 1)];
  std::string heap;
  char* buf = stack;
  if (size > kStackColumns) {
    heap.resize(size * (kMaxNumber + 1));
    buf = heap.data();
  }
  char* p = buf;
  for (std::size_t i = 0; i < size; ++i) {
    p = i < decimals_.size() && decimals_[i] >= 0 ? format_fixed(p, values[i], decimals_[i])
                                                  : format_double(p, values[i]);
    *p++ = ',';
  }
  p[-1] = '\n';
  ACCELCAL_TRY(out_.write(buf, static_cast<std::size_t>(p - buf)));
  ++rows_;
  return {};
}

Expected<void> CsvWriter::columns(const std::vector<const std::vector<double>*>& cols) {
  if (cols.size() != columns_.size()) {
    throw std::invalid_argument("CsvWriter::columns: wrong number of columns");
  }
  const std::size_t n = cols.front()->size();
  for (const auto* c : cols) {
    if (c->size() != n) throw std::invalid_argument("CsvWriter::columns: unequal lengths");
  }
  std::vector<double> r(cols.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < cols.size(); ++j) r[j] = (*cols[j])[i];
    ACCELCAL_TRY(row(r));
  }
  return {};
}

RecordingWriter::RecordingWriter(AtomicOutput& out, const RecordingLayout& layout,
                                 const std::vector<std::string>& comments)
    : out_(out), cols_(layout.columns()) {
  if (layout.axes < 1 || layout.axes > 3 || !layout.has(Column::kT)) {
    throw std::invalid_argument("RecordingWriter: the layout needs t and 1, 2 or 3 axes");
  }
  std::vector<std::string> names;
  for (Column c : cols_) names.emplace_back(column_name(c));
  CsvWriter header(out_, names, comments);  // writes comments and header only
}

Expected<void> RecordingWriter::write(const Sample& s) {
  char buf[kColumnCount * (kMaxNumber + 1)];
  char* p = buf;
  for (Column c : cols_) {
    if (c == Column::kPose) {
      p = std::to_chars(p, p + kMaxNumber, s.pose).ptr;
    } else {
      p = format_double(p, s.get(c));
    }
    *p++ = ',';
  }
  p[-1] = '\n';
  ACCELCAL_TRY(out_.write(buf, static_cast<std::size_t>(p - buf)));
  ++rows_;
  return {};
}

Expected<void> write_recording(AtomicOutput& out, const Recording& rec,
                               const std::vector<std::string>& comments) {
  RecordingWriter w(out, rec.layout, comments);
  const std::size_t n = rec.size();
  for (std::size_t i = 0; i < n; ++i) ACCELCAL_TRY(w.write(rec.sample(i)));
  return out.state();  // the header's write, for an empty recording
}

Expected<void> write_recording(const std::string& path, const Recording& rec,
                               const std::vector<std::string>& comments) {
  ACCELCAL_TRY_ASSIGN(AtomicOutput out, AtomicOutput::open(path));
  ACCELCAL_TRY(write_recording(out, rec, comments));
  return out.commit();
}

}  // namespace accelcal::io
