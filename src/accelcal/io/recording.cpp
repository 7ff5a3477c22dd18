#include <sys/mman.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "accelcal/io/errors.hpp"
#include "accelcal/io/input.hpp"
#include "accelcal/io/recording.hpp"

namespace accelcal::io {
namespace {

// The fuzz build (tests/fuzz) makes the block tiny, so that short inputs
// cross block boundaries and grow the buffer as big files do.
#ifdef ACCELCAL_IO_BLOCK_SIZE
constexpr std::size_t kBlockSize = ACCELCAL_IO_BLOCK_SIZE;
#else
constexpr std::size_t kBlockSize = std::size_t{1} << 20;
#endif
// A line this long is not a recording; stop before eating all memory.
constexpr std::size_t kMaxBuffer = std::size_t{64} << 20;
constexpr std::uint8_t kIgnore = 0xFF;

constexpr const char* kNames[kColumnCount] = {
    "t", "ax", "ay", "az", "temp_c", "pose", "angle_deg", "phi_deg", "ref_x", "ref_y", "ref_z"};

// Where each double column lands in a Sample (pose is the one integer).
constexpr double Sample::*kMembers[kColumnCount] = {
    &Sample::t,         &Sample::ax,      &Sample::ay,    &Sample::az,    &Sample::temp_c, nullptr,
    &Sample::angle_deg, &Sample::phi_deg, &Sample::ref_x, &Sample::ref_y, &Sample::ref_z};

constexpr std::size_t idx(Column c) noexcept {
  return static_cast<std::size_t>(c);
}

inline bool is_space(char c) noexcept {
  return c == ' ' || c == '\t';
}

inline void trim(const char*& b, const char*& e) noexcept {
  while (b < e && is_space(*b)) ++b;
  while (e > b && is_space(e[-1])) --e;
}

inline bool is_blank(const char* b, const char* e) noexcept {
  trim(b, e);
  return b == e;
}

enum class NumberStatus { kOk, kEmpty, kNotNumber, kNotFinite, kOutOfRange };

// from_chars does not take a '+'; accept one (but not "+-1" or "++1").
inline bool skip_plus(const char*& b, const char* e) noexcept {
  if (b < e && *b == '+') {
    ++b;
    if (b == e || *b == '+' || *b == '-') return false;
  }
  return true;
}

inline NumberStatus parse_double(const char* b, const char* e, double& out) noexcept {
  trim(b, e);
  if (b == e) return NumberStatus::kEmpty;
  if (!skip_plus(b, e)) return NumberStatus::kNotNumber;
  const auto r = std::from_chars(b, e, out, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (r.ec != std::errc() || r.ptr != e) return NumberStatus::kNotNumber;
  if (!std::isfinite(out)) return NumberStatus::kNotFinite;
  return NumberStatus::kOk;
}

inline NumberStatus parse_int32(const char* b, const char* e, std::int32_t& out) noexcept {
  trim(b, e);
  if (b == e) return NumberStatus::kEmpty;
  if (!skip_plus(b, e)) return NumberStatus::kNotNumber;
  const auto r = std::from_chars(b, e, out, 10);
  if (r.ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (r.ec != std::errc() || r.ptr != e) return NumberStatus::kNotNumber;
  return NumberStatus::kOk;
}

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::size_t count_fields(const char* b, const char* e) noexcept {
  return static_cast<std::size_t>(std::count(b, e, ',')) + 1;
}

std::string join_quoted(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) {
    if (!s.empty()) s += ", ";
    s += "'" + n + "'";
  }
  return s;
}

const char* const kAxisHelp = "expected ax (1-axis), ax,az (2-axis) or ax,ay,az (3-axis)";

}  // namespace

const char* column_name(Column c) noexcept {
  return kNames[idx(c)];
}

std::string full_scale_comment(const FullScale& fs) {
  return "full-scale: " + shortest(fs.low) + " " + shortest(fs.high);
}

std::optional<Column> column_from_name(const std::string& name) noexcept {
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    if (name == kNames[i]) return static_cast<Column>(i);
  }
  return std::nullopt;
}

RecordingLayout RecordingLayout::make(int axes, std::initializer_list<Column> optional) {
  if (axes < 1 || axes > 3)
    throw std::invalid_argument("RecordingLayout::make: axes must be 1, 2 or 3");
  RecordingLayout l;
  l.axes = axes;
  l.present[idx(Column::kT)] = true;
  l.present[idx(Column::kAx)] = true;
  if (axes >= 2) l.present[idx(Column::kAz)] = true;
  if (axes == 3) l.present[idx(Column::kAy)] = true;
  for (Column c : optional) l.present[idx(c)] = true;
  for (Column c : l.columns()) l.header.emplace_back(column_name(c));
  return l;
}

std::vector<Column> RecordingLayout::columns() const {
  std::vector<Column> cols;
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    if (present[i]) cols.push_back(static_cast<Column>(i));
  }
  return cols;
}

double Sample::get(Column c) const noexcept {
  if (c == Column::kPose) return static_cast<double>(pose);
  return this->*kMembers[idx(c)];
}

void Sample::set(Column c, double v) noexcept {
  if (c == Column::kPose) {
    pose = static_cast<std::int32_t>(v);
  } else {
    this->*kMembers[idx(c)] = v;
  }
}

// ---------------------------------------------------------------------------
// Recording

Sample Recording::sample(std::size_t i) const {
  const auto& p = layout.present;
  Sample s;
  s.t = t[i];
  s.ax = ax[i];
  if (p[idx(Column::kAy)]) s.ay = ay[i];
  if (p[idx(Column::kAz)]) s.az = az[i];
  if (p[idx(Column::kTempC)]) s.temp_c = temp_c[i];
  if (p[idx(Column::kPose)]) s.pose = pose[i];
  if (p[idx(Column::kAngleDeg)]) s.angle_deg = angle_deg[i];
  if (p[idx(Column::kPhiDeg)]) s.phi_deg = phi_deg[i];
  if (p[idx(Column::kRefX)]) {
    s.ref_x = ref_x[i];
    s.ref_y = ref_y[i];
    s.ref_z = ref_z[i];
  }
  return s;
}

const std::vector<double>& Recording::column(Column c) const {
  return const_cast<Recording*>(this)->column(c);
}

std::vector<double>& Recording::column(Column c) {
  switch (c) {
    case Column::kT: return t;
    case Column::kAx: return ax;
    case Column::kAy: return ay;
    case Column::kAz: return az;
    case Column::kTempC: return temp_c;
    case Column::kAngleDeg: return angle_deg;
    case Column::kPhiDeg: return phi_deg;
    case Column::kRefX: return ref_x;
    case Column::kRefY: return ref_y;
    case Column::kRefZ: return ref_z;
    case Column::kPose: break;
  }
  throw std::invalid_argument("Recording::column: pose is an integer column, use Recording::pose");
}

void Recording::push_back(const Sample& s) {
  const auto& p = layout.present;
  t.push_back(s.t);
  ax.push_back(s.ax);
  if (p[idx(Column::kAy)]) ay.push_back(s.ay);
  if (p[idx(Column::kAz)]) az.push_back(s.az);
  if (p[idx(Column::kTempC)]) temp_c.push_back(s.temp_c);
  if (p[idx(Column::kPose)]) pose.push_back(s.pose);
  if (p[idx(Column::kAngleDeg)]) angle_deg.push_back(s.angle_deg);
  if (p[idx(Column::kPhiDeg)]) phi_deg.push_back(s.phi_deg);
  if (p[idx(Column::kRefX)]) {
    ref_x.push_back(s.ref_x);
    ref_y.push_back(s.ref_y);
    ref_z.push_back(s.ref_z);
  }
}

namespace {

// Large columns are fresh anonymous memory; on Linux, asking for transparent
// huge pages there cuts the page faults of filling them by ~500x (they were
// half the time of reading a big file). Only a hint: harmless if refused.
template <typename T>
void prefer_huge_pages(const std::vector<T>& v) noexcept {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t end = begin + v.capacity() * sizeof(T);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = end & ~(kHuge - 1);
  if (last > first) {
    (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
#else
  (void)v;
#endif
}

}  // namespace

void Recording::reserve(std::size_t n) {
  for (Column c : layout.columns()) {
    if (c == Column::kPose) {
      pose.reserve(n);
      prefer_huge_pages(pose);
    } else {
      column(c).reserve(n);
      prefer_huge_pages(column(c));
    }
  }
}

// ---------------------------------------------------------------------------
// The parser

struct RecordingReader::Impl {
  explicit Impl(InputFile file) : in(std::move(file)), buf(kBlockSize) {
    read_header();
    header_read = true;
  }

  InputFile in;
  std::vector<char> buf;
  std::size_t pos = 0;  // start of the unread bytes in buf
  std::size_t end = 0;  // end of the valid bytes in buf
  bool eof = false;
  std::uint64_t buf_offset = 0;  // stream offset of buf[0]
  long long line_no = 0;

  RecordingLayout layout;
  std::vector<std::string> warnings;
  std::optional<FullScale> full_scale;
  bool full_scale_seen = false;  // a first one, understood or not
  bool header_read = false;
  std::vector<std::uint8_t> slots;  // per header field: a Column index or kIgnore
  bool have_prev_t = false;
  double prev_t = 0.0;

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(in.name(), line_no, problem);
  }

  void refill() {
    const std::size_t rest = end - pos;
    if (pos > 0) {
      std::memmove(buf.data(), buf.data() + pos, rest);
      buf_offset += pos;
      pos = 0;
      end = rest;
    }
    if (end == buf.size()) {
      if (buf.size() >= kMaxBuffer) {
        ++line_no;
        fail("line longer than 64 MiB: this is not a recording CSV");
      }
      buf.resize(buf.size() * 2);
    }
    const std::size_t n = in.read(buf.data() + end, buf.size() - end);
    if (n == 0) eof = true;
    end += n;
  }

  // The next line without its LF / CRLF; false at the end of the input.
  bool next_line(const char*& b, const char*& e) {
    for (;;) {
      if (pos < end) {
        const char* s = buf.data() + pos;
        const void* nl = std::memchr(s, '\n', end - pos);
        if (nl != nullptr) {
          b = s;
          e = static_cast<const char*>(nl);
          pos = static_cast<std::size_t>(e - buf.data()) + 1;
          break;
        }
        if (eof) {  // last line without a line end
          b = s;
          e = buf.data() + end;
          pos = end;
          break;
        }
      } else if (eof) {
        return false;
      }
      refill();
    }
    ++line_no;
    if (e > b && e[-1] == '\r') --e;
    return true;
  }

  void read_header() {
    const char* b = nullptr;
    const char* e = nullptr;
    for (;;) {
      if (!next_line(b, e)) {
        if (line_no == 0) {
          line_no = 1;
          fail("empty file: expected a header line such as t,ax,ay,az");
        }
        fail("no header: the file holds only comments and blank lines");
      }
      if (line_no == 1 && e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;
      if (b < e && *b == '#') {
        read_full_scale(b + 1, e);
        continue;
      }
      if (is_blank(b, e)) continue;
      break;
    }

    const char* p = b;
    std::size_t field = 0;
    std::unordered_map<std::string, std::size_t> seen;  // name -> 1-based column
    for (;;) {
      const char* comma =
          static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
      const char* fb = p;
      const char* fe = comma != nullptr ? comma : e;
      trim(fb, fe);
      ++field;
      double probe = 0.0;
      if (field == 1 && parse_double(fb, fe, probe) == NumberStatus::kOk) {
        fail("no header: the first line " + quote_excerpt(b, static_cast<std::size_t>(e - b)) +
             " is data; expected column names such as t,ax,ay,az");
      }
      if (fb == fe) fail("empty column name (column " + std::to_string(field) + " of the header)");
      std::string name(fb, fe);
      const auto [dup, fresh] = seen.emplace(name, field);
      if (!fresh) {
        fail("duplicate column '" + name + "' (columns " + std::to_string(dup->second) + " and " +
             std::to_string(field) + ")");
      }
      const std::optional<Column> col = column_from_name(name);
      if (col) {
        layout.present[idx(*col)] = true;
        slots.push_back(static_cast<std::uint8_t>(*col));
      } else {
        layout.unknown_columns.push_back(name);
        slots.push_back(kIgnore);
      }
      layout.header.push_back(std::move(name));
      if (comma == nullptr) break;
      p = comma + 1;
    }

    if (!layout.has(Column::kT)) {
      fail("no 't' column (time in seconds); the header has " + join_quoted(layout.header));
    }
    const bool x = layout.has(Column::kAx);
    const bool y = layout.has(Column::kAy);
    const bool z = layout.has(Column::kAz);
    if (!x && !y && !z) fail(std::string("no axis column: ") + kAxisHelp);
    if (x && !y && !z) {
      layout.axes = 1;
    } else if (x && !y && z) {
      layout.axes = 2;
    } else if (x && y && z) {
      layout.axes = 3;
    } else {
      std::vector<std::string> got;
      if (x) got.emplace_back("ax");
      if (y) got.emplace_back("ay");
      if (z) got.emplace_back("az");
      fail("the axis columns " + join_quoted(got) + " fit no model: " + kAxisHelp);
    }
    const int refs = int{layout.has(Column::kRefX)} + int{layout.has(Column::kRefY)} +
                     int{layout.has(Column::kRefZ)};
    if (refs != 0 && refs != 3) {
      std::vector<std::string> missing;
      for (Column c : {Column::kRefX, Column::kRefY, Column::kRefZ}) {
        if (!layout.has(c)) missing.emplace_back(column_name(c));
      }
      fail("ref_x, ref_y and ref_z come all three or none; missing " + join_quoted(missing));
    }
    if (!layout.unknown_columns.empty()) {
      warnings.push_back(in.name() + ":" + std::to_string(line_no) + ": ignoring unknown column" +
                         (layout.unknown_columns.size() > 1 ? "s " : " ") +
                         join_quoted(layout.unknown_columns));
    }
  }

  // "# full-scale: LOW HIGH": where the readings pin. Any other comment is
  // free text; one that starts like this but says something else gets a
  // warning, since its writer meant it and it is not understood.
  void read_full_scale(const char* b, const char* e) {
    static constexpr char kKey[] = "full-scale:";
    constexpr std::size_t kKeyLen = sizeof kKey - 1;
    trim(b, e);
    if (static_cast<std::size_t>(e - b) < kKeyLen || std::memcmp(b, kKey, kKeyLen) != 0) return;
    const std::string where = in.name() + ":" + std::to_string(line_no) + ": ";
    if (header_read) {
      warnings.push_back(where +
                         "a full-scale comment after the header is ignored: it must "
                         "come before the header");
      return;
    }
    if (full_scale_seen) {
      warnings.push_back(where + "a second full-scale comment; the first one counts");
      return;
    }
    full_scale_seen = true;
    const char* p = b + kKeyLen;
    trim(p, e);
    const char* gap = p;
    while (gap < e && *gap != ' ' && *gap != '\t') ++gap;
    FullScale fs;
    if (parse_double(p, gap, fs.low) != NumberStatus::kOk ||
        parse_double(gap, e, fs.high) != NumberStatus::kOk || !(fs.low < fs.high)) {
      warnings.push_back(where +
                         "ignoring a full-scale comment that is not '# full-scale: LOW HIGH' "
                         "with LOW < HIGH in the readings' unit: " +
                         quote_excerpt(b, static_cast<std::size_t>(e - b)));
      return;
    }
    full_scale = fs;
  }

  [[noreturn]] void fail_field_count(const char* b, const char* e) const {
    fail("this row has " + std::to_string(count_fields(b, e)) + " fields, the header has " +
         std::to_string(slots.size()));
  }

  [[noreturn]] void fail_value(NumberStatus st, std::size_t field, const char* fb, const char* fe,
                               const char* b, const char* e) const {
    // A row with the wrong field count is reported as that, whichever field broke first.
    if (count_fields(b, e) != slots.size()) fail_field_count(b, e);
    const std::string col = "column '" + layout.header[field] + "': ";
    trim(fb, fe);
    const std::string text = quote_excerpt(fb, static_cast<std::size_t>(fe - fb));
    const bool is_pose = slots[field] == idx(Column::kPose);
    switch (st) {
      case NumberStatus::kEmpty: fail(col + "empty field, expected a number");
      case NumberStatus::kNotNumber:
        fail(col + text + (is_pose ? " is not an integer pose label" : " is not a number"));
      case NumberStatus::kNotFinite:
        fail(col + text + " is not a finite number (NaN and infinity are refused)");
      case NumberStatus::kOutOfRange:
        fail(col + text +
             (is_pose ? " is out of the range of a pose label (32-bit integer)"
                      : " is out of the range of a double"));
      case NumberStatus::kOk: break;
    }
    fail(col + "internal error");
  }

  bool next(Sample& s) {
    const char* b = nullptr;
    const char* e = nullptr;
    for (;;) {
      if (!next_line(b, e)) return false;
      if (b < e && *b == '#') {
        read_full_scale(b + 1, e);
        continue;
      }
      if (is_blank(b, e)) continue;
      break;
    }
    s = Sample{};
    const std::size_t n = slots.size();
    const char* p = b;
    std::size_t field = 0;
    for (;;) {
      const char* comma =
          static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
      const char* fe = comma != nullptr ? comma : e;
      if (field >= n) fail_field_count(b, e);
      const std::uint8_t slot = slots[field];
      if (slot != kIgnore) {
        NumberStatus st;
        if (slot == idx(Column::kPose)) {
          st = parse_int32(p, fe, s.pose);
        } else {
          st = parse_double(p, fe, s.*kMembers[slot]);
        }
        if (st != NumberStatus::kOk) fail_value(st, field, p, fe, b, e);
      }
      ++field;
      if (comma == nullptr) break;
      p = comma + 1;
    }
    if (field != n) fail_field_count(b, e);
    if (have_prev_t && s.t < prev_t) {
      fail("time goes backwards: t = " + shortest(s.t) + " after t = " + shortest(prev_t) +
           " (t must not decrease)");
    }
    have_prev_t = true;
    prev_t = s.t;
    return true;
  }
};

RecordingReader::RecordingReader(const std::string& path)
    : impl_(std::make_unique<Impl>(InputFile(path))) {}

RecordingReader::RecordingReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RecordingReader RecordingReader::from_string(std::string text, std::string name) {
  return RecordingReader(
      std::make_unique<Impl>(InputFile::from_string(std::move(text), std::move(name))));
}

RecordingReader::RecordingReader(RecordingReader&&) noexcept = default;
RecordingReader& RecordingReader::operator=(RecordingReader&&) noexcept = default;
RecordingReader::~RecordingReader() = default;

const RecordingLayout& RecordingReader::layout() const noexcept {
  return impl_->layout;
}
const std::vector<std::string>& RecordingReader::warnings() const noexcept {
  return impl_->warnings;
}
const std::optional<FullScale>& RecordingReader::full_scale() const noexcept {
  return impl_->full_scale;
}
const std::string& RecordingReader::source() const noexcept {
  return impl_->in.name();
}
bool RecordingReader::next(Sample& out) {
  return impl_->next(out);
}
long long RecordingReader::line() const noexcept {
  return impl_->line_no;
}
std::uint64_t RecordingReader::bytes_consumed() const noexcept {
  return impl_->buf_offset + impl_->pos;
}
std::optional<std::uint64_t> RecordingReader::size_hint() const noexcept {
  return impl_->in.size_hint();
}

std::size_t RecordingReader::next_chunk(Recording& chunk, std::size_t max_rows) {
  if (chunk.source != source()) chunk.source = source();
  chunk.layout = impl_->layout;
  chunk.warnings = impl_->warnings;
  chunk.full_scale = impl_->full_scale;
  // Clear every column (not only this layout's): the chunk may be reused.
  for (auto* v : {&chunk.t, &chunk.ax, &chunk.ay, &chunk.az, &chunk.temp_c, &chunk.angle_deg,
                  &chunk.phi_deg, &chunk.ref_x, &chunk.ref_y, &chunk.ref_z}) {
    v->clear();
  }
  chunk.pose.clear();
  chunk.reserve(std::min<std::size_t>(max_rows, std::size_t{1} << 16));  // max_rows may be huge
  Sample s;
  std::size_t n = 0;
  while (n < max_rows && impl_->next(s)) {
    chunk.push_back(s);
    ++n;
  }
  return n;
}

Recording read_recording(RecordingReader& reader, const ReadProgress& progress) {
  Recording rec;
  rec.source = reader.source();
  rec.layout = reader.layout();
  const std::uint64_t start = reader.bytes_consumed();
  constexpr std::size_t kProbeRows = 4096;
  Sample s;
  constexpr std::size_t kProgressRows = 1 << 16;
  while (reader.next(s)) {
    rec.push_back(s);
    if (progress && rec.size() % kProgressRows == 0) {
      progress(reader.bytes_consumed(), reader.size_hint());
    }
    // Reserve once from the bytes per row seen so far, so the columns do not
    // double their way up (which would briefly need three times the memory).
    if (rec.size() == kProbeRows) {
      if (const auto total = reader.size_hint()) {
        const std::uint64_t used = reader.bytes_consumed() - start;
        if (used > 0 && *total > reader.bytes_consumed()) {
          const double rows = static_cast<double>(kProbeRows) *
                              static_cast<double>(*total - start) / static_cast<double>(used);
          rec.reserve(static_cast<std::size_t>(rows * 1.02) + 64);
        }
      }
    }
  }
  rec.warnings = reader.warnings();
  rec.full_scale = reader.full_scale();
  return rec;
}

Recording read_recording(const std::string& path, const ReadProgress& progress) {
  RecordingReader reader(path);
  return read_recording(reader, progress);
}

Recording parse_recording(std::string text, std::string name) {
  RecordingReader reader = RecordingReader::from_string(std::move(text), std::move(name));
  return read_recording(reader);
}

}  // namespace accelcal::io
