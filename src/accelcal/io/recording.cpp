// SPDX-License-Identifier: MIT
#include <sys/mman.h>

#include <fmt/format.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <unordered_map>
#include <utility>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/failure.hpp"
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

// How many candidate lines the header search looks at after the first.
constexpr int kHeaderSearchLines = 1000;

// The alias table (docs/contract.md, "Recordings in other layouts"): after
// alias_key(), an axis name is one of these prefixes and the axis letter.
// Closed on purpose, so gyroscope and apply output columns (gx, gyr_x,
// gyro_x) and magnetometer ones never pass for an accelerometer axis.
constexpr const char* kAxisPrefixes[] = {
    "", "a", "ac", "acc", "accel", "accelerometer", "acceleration"};

// Lowercase, without separators (' ', '_', '-', '.') and without a trailing
// unit in brackets ("AccX (g)", "acc_x [m/s^2]").
std::string alias_key(const std::string& name) {
  std::string s = name;
  while (!s.empty() && is_space(s.back())) s.pop_back();
  if (!s.empty() && (s.back() == ')' || s.back() == ']')) {
    const std::size_t open = s.rfind(s.back() == ')' ? '(' : '[');
    if (open != std::string::npos && open > 0) s.erase(open);
  }
  std::string key;
  for (const char c : s) {
    if (c == ' ' || c == '\t' || c == '_' || c == '-' || c == '.') continue;
    key += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return key;
}

// A header, parsed against the read options; `problem` empty when usable.
struct Header {
  RecordingLayout layout;
  std::vector<std::uint8_t> slots;  // per field: a Column index or kIgnore
  std::string problem;
  bool names_axes = false;  // axis columns found, whatever else is wrong
  long long line = 0;
};

std::optional<std::size_t> find_field(const Header& h, const std::string& name) {
  const auto& names = h.layout.header;
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

// The names of a header line; false (with the problem) when it is not one.
bool split_header(const char* b, const char* e, Header& h) {
  std::unordered_map<std::string, std::size_t> seen;  // name -> 1-based column
  const char* p = b;
  for (std::size_t field = 1;; ++field) {
    const char* comma =
        static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
    const char* fb = p;
    const char* fe = comma != nullptr ? comma : e;
    trim(fb, fe);
    double probe = 0.0;
    if (field == 1 && parse_double(fb, fe, probe) == NumberStatus::kOk) {
      h.problem = "no header: the first line " + quote_excerpt(b, static_cast<std::size_t>(e - b)) +
                  " is data; expected column names such as t,ax,ay,az";
      return false;
    }
    if (fb == fe) {
      h.problem = fmt::format("empty column name (column {} of the header)", field);
      return false;
    }
    std::string name(fb, fe);
    const auto [dup, fresh] = seen.emplace(name, field);
    if (!fresh) {
      h.problem =
          fmt::format("duplicate column '{}' (columns {} and {})", name, dup->second, field);
      return false;
    }
    h.layout.header.push_back(std::move(name));
    if (comma == nullptr) break;
    p = comma + 1;
  }
  h.slots.assign(h.layout.header.size(), kIgnore);
  return true;
}

void assign(Header& h, std::size_t field, Column c) {
  h.slots[field] = static_cast<std::uint8_t>(c);
  h.layout.present[idx(c)] = true;
}

// The axis columns: named by --columns, or found by the alias table.
std::string assign_axes(Header& h, const ReadOptions& o) {
  static constexpr Column kByCount[3][3] = {{Column::kAx, Column::kAx, Column::kAx},
                                            {Column::kAx, Column::kAz, Column::kAz},
                                            {Column::kAx, Column::kAy, Column::kAz}};
  const std::string time = o.time_column.empty() ? "t" : o.time_column;
  if (!o.columns.empty()) {
    for (std::size_t i = 0; i < o.columns.size(); ++i) {
      const std::optional<std::size_t> f = find_field(h, o.columns[i]);
      if (!f)
        return "no column '" + o.columns[i] + "' (named by --columns); the header has " +
               join_quoted(h.layout.header);
      if (o.columns[i] == time) return "'" + time + "' is the time column, not an axis";
      assign(h, *f, kByCount[o.columns.size() - 1][i]);
    }
    h.names_axes = true;
    return {};
  }
  std::array<std::vector<std::string>, 3> found;  // names per axis x, y, z
  for (std::size_t f = 0; f < h.layout.header.size(); ++f) {
    const std::string& name = h.layout.header[f];
    if (name == time) continue;
    if (const std::optional<Column> c = axis_from_alias(name)) {
      found[idx(*c) - idx(Column::kAx)].push_back(name);
      assign(h, f, *c);
    }
  }
  h.names_axes = !found[0].empty() || !found[1].empty() || !found[2].empty();
  for (std::size_t a = 0; a < 3; ++a) {
    if (found[a].size() < 2) continue;
    return "the columns " + join_quoted(found[a]) + (found[a].size() == 2 ? " both" : " all") +
           " look like the " + std::string(1, "xyz"[a]) +
           " axis: name the axis columns with --columns X,Y,Z (X,Z for 2 axes, X for 1)";
  }
  return {};
}

// The time: the --time-column, else 't', else the row index with --rate.
std::string assign_time(Header& h, const ReadOptions& o) {
  if (!o.time_column.empty()) {
    const std::optional<std::size_t> f = find_field(h, o.time_column);
    if (!f)
      return "no column '" + o.time_column + "' (named by --time-column); the header has " +
             join_quoted(h.layout.header);
    assign(h, *f, Column::kT);
  } else if (const std::optional<std::size_t> f = find_field(h, "t")) {
    if (o.rate)
      return "the recording has a 't' column (time in seconds), and --rate is for recordings "
             "without one; to read 't' as a sample index give --time-column t with --rate";
    assign(h, *f, Column::kT);
  } else if (!o.rate) {
    return "no 't' column (time in seconds); the header has " + join_quoted(h.layout.header) +
           ": give --rate HZ when the rows are evenly spaced in time, or --time-column NAME";
  }
  h.layout.present[idx(Column::kT)] = true;
  return {};
}

// The set of axes picks the model; references come all three or none.
std::string check_model(Header& h) {
  const bool x = h.layout.has(Column::kAx);
  const bool y = h.layout.has(Column::kAy);
  const bool z = h.layout.has(Column::kAz);
  if (!x && !y && !z) {
    return std::string("no axis column: ") + kAxisHelp +
           ", or a common name for them such as acc_x (docs/contract.md); --columns X,Y,Z names "
           "them";
  }
  if (x && !y && !z) {
    h.layout.axes = 1;
  } else if (x && !y && z) {
    h.layout.axes = 2;
  } else if (x && y && z) {
    h.layout.axes = 3;
  } else {
    std::vector<std::string> got;
    for (std::size_t f = 0; f < h.slots.size(); ++f) {
      if (h.slots[f] == idx(Column::kAy) || h.slots[f] == idx(Column::kAz) ||
          h.slots[f] == idx(Column::kAx))
        got.push_back(h.layout.header[f]);
    }
    return "the axis columns " + join_quoted(got) + " fit no model: " + kAxisHelp;
  }
  const int refs = int{h.layout.has(Column::kRefX)} + int{h.layout.has(Column::kRefY)} +
                   int{h.layout.has(Column::kRefZ)};
  if (refs != 0 && refs != 3) {
    std::vector<std::string> missing;
    for (Column c : {Column::kRefX, Column::kRefY, Column::kRefZ}) {
      if (!h.layout.has(c)) missing.emplace_back(column_name(c));
    }
    return "ref_x, ref_y and ref_z come all three or none; missing " + join_quoted(missing);
  }
  return {};
}

Header parse_header(const char* b, const char* e, const ReadOptions& o) {
  Header h;
  if (!split_header(b, e, h)) return h;
  const std::string axes = assign_axes(h, o);
  const std::string time = assign_time(h, o);
  // The other known columns by their contract names; an axis or time name
  // not chosen above (a 't' beside --time-column) is just unknown.
  for (std::size_t f = 0; f < h.slots.size(); ++f) {
    if (h.slots[f] != kIgnore) continue;
    const std::optional<Column> c = column_from_name(h.layout.header[f]);
    if (c && *c != Column::kT && *c != Column::kAx && *c != Column::kAy && *c != Column::kAz) {
      assign(h, f, *c);
    } else {
      h.layout.unknown_columns.push_back(h.layout.header[f]);
    }
  }
  h.problem = !time.empty() ? time : !axes.empty() ? axes : check_model(h);
  return h;
}

// "reading acc_x, acc_y, acc_z as ax, ay, az; t = samples / 204.8 Hz", or
// empty when the header is the contract's own.
std::string layout_note(const Header& h, const ReadOptions& o) {
  std::vector<std::string> from, to;
  bool renamed = false;
  for (Column c : {Column::kAx, Column::kAy, Column::kAz}) {
    for (std::size_t f = 0; f < h.slots.size(); ++f) {
      if (h.slots[f] != idx(c)) continue;
      from.push_back(h.layout.header[f]);
      to.emplace_back(column_name(c));
      renamed = renamed || from.back() != to.back();
    }
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& n : v) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  std::string note = renamed ? "reading " + join(from) + " as " + join(to) : "";
  std::string time;
  const std::string hz = o.rate ? " / " + format_double(*o.rate) + " Hz" : "";
  if (!o.time_column.empty() && o.rate) time = "t = " + o.time_column + hz;
  if (!o.time_column.empty() && !o.rate && o.time_column != "t")
    time = "t = " + o.time_column + " (seconds)";
  if (o.time_column.empty() && o.rate) time = "t = row index" + hz + " (first row at 0)";
  if (!time.empty()) note += (note.empty() ? "" : "; ") + time;
  return note;
}

// A data row for `h`: its field count, and a number in every field read.
bool row_is_numeric(const Header& h, const std::string& row) {
  const char* b = row.data();
  const char* e = b + row.size();
  if (count_fields(b, e) != h.slots.size()) return false;
  const char* p = b;
  for (std::size_t field = 0;; ++field) {
    const char* comma =
        static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
    const char* fe = comma != nullptr ? comma : e;
    double v = 0.0;
    std::int32_t pose = 0;
    const std::uint8_t slot = h.slots[field];
    if (slot == idx(Column::kPose) && parse_int32(p, fe, pose) != NumberStatus::kOk) return false;
    if (slot != kIgnore && slot != idx(Column::kPose) &&
        parse_double(p, fe, v) != NumberStatus::kOk)
      return false;
    if (comma == nullptr) return true;
    p = comma + 1;
  }
}

// Why `o` cannot be used, or "".
std::string options_problem(const ReadOptions& o) {
  if (o.rate && !(std::isfinite(*o.rate) && *o.rate > 0.0))
    return "--rate must be a positive number of samples per second, not " + format_double(*o.rate);
  if (o.columns.size() > 3)
    return fmt::format("--columns names 1, 2 or 3 axis columns (X, X,Z or X,Y,Z), not {}",
                       o.columns.size());
  for (std::size_t i = 0; i < o.columns.size(); ++i) {
    if (o.columns[i].empty()) return "--columns has an empty name";
    for (std::size_t j = 0; j < i; ++j)
      if (o.columns[i] == o.columns[j]) return "--columns names '" + o.columns[i] + "' twice";
  }
  if (o.skip_lines && *o.skip_lines < 0) return "--skip-lines must not be negative";
  return {};
}

void check_options(const ReadOptions& o, const std::string& file) {
  if (std::string problem = options_problem(o); !problem.empty())
    throw impl::Failure(impl::input_error(file, problem));
}

}  // namespace

std::optional<Column> axis_from_alias(const std::string& name) {
  const std::string key = alias_key(name);
  if (key.empty()) return std::nullopt;
  const char axis = key.back();
  if (axis != 'x' && axis != 'y' && axis != 'z') return std::nullopt;
  const std::string prefix = key.substr(0, key.size() - 1);
  for (const char* p : kAxisPrefixes) {
    if (prefix == p) {
      return axis == 'x' ? Column::kAx : axis == 'y' ? Column::kAy : Column::kAz;
    }
  }
  return std::nullopt;
}

const char* column_name(Column c) noexcept {
  return kNames[idx(c)];
}

std::string full_scale_comment(const FullScale& fs) {
  return "full-scale: " + format_double(fs.low) + " " + format_double(fs.high);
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
  Impl(InputFile file, ReadOptions o)
      : in(std::move(file)), buf(kBlockSize), options(std::move(o)) {
    check_options(options, in.name());
    read_header();
    header_read = true;
  }

  InputFile in;
  std::optional<Error> failed;  // the first, returned again by later calls
  std::vector<char> buf;
  std::size_t pos = 0;  // start of the unread bytes in buf
  std::size_t end = 0;  // end of the valid bytes in buf
  bool eof = false;
  std::uint64_t buf_offset = 0;  // stream offset of buf[0]
  long long line_no = 0;

  ReadOptions options;
  RecordingLayout layout;
  std::vector<std::string> warnings;
  std::vector<std::string> notes;
  std::string pending;  // a row read while looking for the header
  bool has_pending = false;
  bool t_from_row = false;   // t = row index / rate
  bool t_is_index = false;   // t = time column / rate
  bool may_go_back = false;  // a --time-column: rows need not be in time order
  bool sorts = false;        // read_recording() sorts them afterwards
  std::uint64_t rows = 0;
  std::optional<TimeReversal> reversal;
  std::optional<FullScale> full_scale;
  bool full_scale_seen = false;  // a first one, understood or not
  bool header_read = false;
  std::vector<std::uint8_t> slots;  // per header field: a Column index or kIgnore
  bool have_prev_t = false;
  double prev_t = 0.0;

  [[noreturn]] void fail(const std::string& problem) const {
    throw impl::Failure(impl::input_error(in.name(), line_no, problem));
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
    const std::size_t n = impl::value_or_throw(in.read(buf.data() + end, buf.size() - end));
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

  // The next line that is neither a comment nor blank, copied (the header
  // search may look past it); false at the end of the input.
  bool read_candidate(std::string& out) {
    const char* b = nullptr;
    const char* e = nullptr;
    for (;;) {
      if (!next_line(b, e)) return false;
      if (line_no == 1 && e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;
      if (b < e && *b == '#') {
        read_full_scale(b + 1, e);
        continue;
      }
      if (!is_blank(b, e)) break;
    }
    out.assign(b, e);
    return true;
  }

  void read_header() {
    if (options.skip_lines) {
      const char* b = nullptr;
      const char* e = nullptr;
      for (long long i = 0; i < *options.skip_lines; ++i) {
        if (!next_line(b, e)) {
          line_no = std::max(line_no, 1LL);
          fail(fmt::format("--skip-lines {} skips the whole file (it has {} lines)",
                           *options.skip_lines, i));
        }
      }
    }
    std::string text;
    if (!read_candidate(text)) {
      if (line_no == 0) {
        line_no = 1;
        fail("empty file: expected a header line such as t,ax,ay,az");
      }
      fail("no header: the file holds only comments and blank lines");
    }
    Header h = parse_header(text.data(), text.data() + text.size(), options);
    h.line = line_no;
    const bool search = !h.problem.empty() && !options.skip_lines;
    if (search) h = search_header(std::move(h));
    if (!h.problem.empty()) throw impl::Failure(impl::input_error(in.name(), h.line, h.problem));
    use_header(std::move(h), search);
  }

  // Metadata lines before the header: the first later line that is a usable
  // header followed by a numeric row (kept as the first sample) or by the
  // end. Failing that, the problem of the first line that named axis
  // columns, or of the very first line.
  Header search_header(Header first) {
    Header best = std::move(first);
    std::string text;
    bool have = read_candidate(text);
    for (int n = 0; have && n < kHeaderSearchLines; ++n) {
      Header h = parse_header(text.data(), text.data() + text.size(), options);
      h.line = line_no;
      if (h.problem.empty()) {
        std::string row;
        if (!read_candidate(row)) return h;
        if (row_is_numeric(h, row)) {
          pending = std::move(row);
          has_pending = true;
          return h;
        }
        h.problem = "the line after this header is not a row of numbers: " +
                    quote_excerpt(row.data(), row.size());
        if (!best.names_axes) best = std::move(h);
        text = std::move(row);  // it may be the header itself
        continue;
      }
      if (h.names_axes && !best.names_axes) best = std::move(h);
      have = read_candidate(text);
    }
    return best;
  }

  void use_header(Header h, bool searched) {
    const std::string where = fmt::format("{}:{}: ", in.name(), h.line);
    if (searched) {
      const std::string n = fmt::format("{}", h.line - 1);
      notes.push_back(where + "skipped " + n + " lines before the header (--skip-lines " + n +
                      " says so explicitly)");
    }
    if (const std::string note = layout_note(h, options); !note.empty())
      notes.push_back(where + note);
    if (!h.layout.unknown_columns.empty()) {
      warnings.push_back(where + "ignoring unknown column" +
                         (h.layout.unknown_columns.size() > 1 ? "s " : " ") +
                         join_quoted(h.layout.unknown_columns));
    }
    t_from_row = std::find(h.slots.begin(), h.slots.end(), idx(Column::kT)) == h.slots.end();
    t_is_index = !t_from_row && options.rate.has_value();
    may_go_back = !options.time_column.empty();
    layout = std::move(h.layout);
    slots = std::move(h.slots);
  }

  // "# full-scale: LOW HIGH": where the readings pin. Any other comment is
  // free text; one that starts like this but says something else gets a
  // warning, since its writer meant it and it is not understood.
  void read_full_scale(const char* b, const char* e) {
    static constexpr char kKey[] = "full-scale:";
    constexpr std::size_t kKeyLen = sizeof kKey - 1;
    trim(b, e);
    if (static_cast<std::size_t>(e - b) < kKeyLen || std::memcmp(b, kKey, kKeyLen) != 0) return;
    const std::string where = fmt::format("{}:{}: ", in.name(), line_no);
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
    fail(
        fmt::format("this row has {} fields, the header has {}", count_fields(b, e), slots.size()));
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
      if (has_pending) {  // line_no is still its line
        has_pending = false;
        b = pending.data();
        e = b + pending.size();
        break;
      }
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
    set_time(s);
    return true;
  }

  // t from the row index or a sample index, and the time-order rule.
  void set_time(Sample& s) {
    if (t_from_row) s.t = static_cast<double>(rows) / *options.rate;
    if (t_is_index) s.t /= *options.rate;
    ++rows;
    if (have_prev_t && s.t < prev_t) {
      if (!may_go_back) {
        fail("time goes backwards: t = " + format_double(s.t) +
             " after t = " + format_double(prev_t) + " (t must not decrease)");
      }
      if (!reversal) {
        reversal = TimeReversal{line_no, s.t, prev_t};
        warnings.push_back(fmt::format("{}:{}", in.name(), line_no) +
                           ": time goes backwards (t = " + format_double(s.t) +
                           " after t = " + format_double(prev_t) + "): " +
                           (sorts ? "sorted the rows by time (rows with equal times keep the "
                                    "file's order)"
                                  : "the rows are not in time order; kept in the file's order"));
      }
    }
    have_prev_t = true;
    prev_t = s.t;
  }
};

RecordingReader::RecordingReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Expected<RecordingReader> RecordingReader::open(const std::string& path,
                                                const ReadOptions& options) {
  ACCELCAL_TRY_ASSIGN(InputFile in, InputFile::open(path));
  return impl::guarded(
      [&] { return RecordingReader(std::make_unique<Impl>(std::move(in), options)); });
}

Expected<RecordingReader> RecordingReader::from_string(std::string text, std::string name,
                                                       const ReadOptions& options) {
  return impl::guarded([&] {
    return RecordingReader(
        std::make_unique<Impl>(InputFile::from_string(std::move(text), std::move(name)), options));
  });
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
const std::vector<std::string>& RecordingReader::notes() const noexcept {
  return impl_->notes;
}
const std::optional<TimeReversal>& RecordingReader::time_reversal() const noexcept {
  return impl_->reversal;
}
const std::optional<FullScale>& RecordingReader::full_scale() const noexcept {
  return impl_->full_scale;
}
const std::string& RecordingReader::source() const noexcept {
  return impl_->in.name();
}
Expected<bool> RecordingReader::next(Sample& out) {
  if (impl_->failed) return *impl_->failed;
  try {
    return impl_->next(out);
  } catch (impl::Failure& e) {
    impl_->failed = e.error();
    return std::move(e.error());
  }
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

Expected<std::size_t> RecordingReader::next_chunk(Recording& chunk, std::size_t max_rows) {
  if (chunk.source != source()) chunk.source = source();
  chunk.layout = impl_->layout;
  chunk.warnings = impl_->warnings;
  chunk.notes = impl_->notes;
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
  while (n < max_rows) {
    ACCELCAL_TRY_ASSIGN(const bool more, next(s));
    if (!more) break;
    chunk.push_back(s);
    ++n;
  }
  return n;
}

namespace {

// Rows in time order, equal times in the file's order (a --time-column
// whose rows are grouped by something else, e.g. by pose).
void sort_by_time(Recording& rec) {
  std::vector<std::size_t> order(rec.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&rec](std::size_t a, std::size_t b) { return rec.t[a] < rec.t[b]; });
  auto permute = [&order](auto& v) {
    std::remove_reference_t<decltype(v)> sorted;
    sorted.reserve(v.size());
    for (const std::size_t i : order) sorted.push_back(v[i]);
    v.swap(sorted);
  };
  for (const Column c : rec.layout.columns()) {
    if (c == Column::kPose) {
      permute(rec.pose);
    } else {
      permute(rec.column(c));
    }
  }
}

}  // namespace

Expected<Recording> read_recording(RecordingReader& reader, const ReadProgress& progress) {
  RecordingReader::Impl& r = *reader.impl_;
  if (r.failed) return *r.failed;
  r.sorts = true;
  Recording rec;
  rec.source = reader.source();
  rec.layout = reader.layout();
  const std::uint64_t start = reader.bytes_consumed();
  constexpr std::size_t kProbeRows = 4096;
  Sample s;
  constexpr std::size_t kProgressRows = 1 << 16;
  // The parser's own next(), inside one try: no Expected per row.
  for (;;) {
    try {
      if (!r.next(s)) break;
    } catch (impl::Failure& e) {
      r.failed = e.error();
      return std::move(e.error());
    }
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
  if (reader.time_reversal()) sort_by_time(rec);
  rec.warnings = reader.warnings();
  rec.notes = reader.notes();
  rec.full_scale = reader.full_scale();
  return rec;
}

Expected<Recording> read_recording(const std::string& path, const ReadProgress& progress) {
  return read_recording(path, ReadOptions{}, progress);
}

Expected<Recording> read_recording(const std::string& path, const ReadOptions& options,
                                   const ReadProgress& progress) {
  ACCELCAL_TRY_ASSIGN(RecordingReader reader, RecordingReader::open(path, options));
  return read_recording(reader, progress);
}

Expected<Recording> parse_recording(std::string text, std::string name,
                                    const ReadOptions& options) {
  ACCELCAL_TRY_ASSIGN(RecordingReader reader,
                      RecordingReader::from_string(std::move(text), std::move(name), options));
  return read_recording(reader);
}

}  // namespace accelcal::io
