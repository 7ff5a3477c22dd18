// SPDX-License-Identifier: MIT
// The recording CSV reader: what it accepts, what it refuses (with the exact
// FILE:LINE), and that the streaming and whole-file readers agree.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/input.hpp"
#include "accelcal/io/recording.hpp"
#include "io_test_util.hpp"

namespace accelcal::io {
namespace {

using test::expect_input_error;
using test::ok;
using test::TempDir;

Recording parse(const std::string& text) {
  return ok(parse_recording(text, "rec.csv"));
}

void expect_refused(const std::string& text, long long line, const std::string& needle) {
  const std::string msg = expect_input_error(parse_recording(text, "rec.csv"), line, needle);
  if (line > 0 && !msg.empty()) {
    EXPECT_EQ(msg.rfind("rec.csv:" + std::to_string(line) + ": ", 0), 0u) << msg;
  }
}

TEST(io_CsvReader, ThreeAxisBasic) {
  const Recording r = parse("t,ax,ay,az\n0,0.1,0.2,0.98\n0.01,-1e-3,2E+1,1.5\n");
  EXPECT_EQ(r.source, "rec.csv");
  EXPECT_EQ(r.axes(), 3);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r.t[1], 0.01);
  EXPECT_DOUBLE_EQ(r.ax[1], -1e-3);
  EXPECT_DOUBLE_EQ(r.ay[1], 20.0);
  EXPECT_DOUBLE_EQ(r.az[0], 0.98);
  EXPECT_TRUE(r.temp_c.empty());
  EXPECT_TRUE(r.pose.empty());
  EXPECT_FALSE(r.has(Column::kTempC));
  EXPECT_TRUE(r.warnings.empty());
}

TEST(io_CsvReader, AxesPickTheModel) {
  EXPECT_EQ(parse("t,ax\n0,1\n").axes(), 1);
  EXPECT_EQ(parse("t,ax,az\n0,1,2\n").axes(), 2);
  EXPECT_EQ(parse("t,az,ax\n0,1,2\n").axes(), 2);
  EXPECT_EQ(parse("az,ay,t,ax\n0,1,2,3\n").axes(), 3);
  const Recording two = parse("t,ax,az\n0,1,2\n");
  EXPECT_TRUE(two.ay.empty());
  EXPECT_EQ(two.az, std::vector<double>{2.0});
}

TEST(io_CsvReader, RefusedAxisSets) {
  expect_refused("t,ay\n0,1\n", 1, "the axis columns 'ay' fit no model");
  expect_refused("t,az\n0,1\n", 1, "fit no model");
  expect_refused("t,ax,ay\n0,1,2\n", 1, "'ax', 'ay' fit no model");
  expect_refused("t,ay,az\n0,1,2\n", 1, "expected ax (1-axis), ax,az (2-axis) or ax,ay,az");
  expect_refused("t,temp_c\n0,1\n", 1, "no axis column");
}

TEST(io_CsvReader, AllOptionalColumns) {
  const Recording r = parse(
      "ref_z,pose,t,ax,temp_c,angle_deg,phi_deg,ref_x,ref_y,ay,az\n"
      "1,7,0.5,0.1,25.5,30,45,0,0,0.2,0.9\n");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r.pose, std::vector<std::int32_t>{7});
  EXPECT_EQ(r.temp_c, std::vector<double>{25.5});
  EXPECT_EQ(r.angle_deg, std::vector<double>{30.0});
  EXPECT_EQ(r.phi_deg, std::vector<double>{45.0});
  EXPECT_EQ(r.ref_x, std::vector<double>{0.0});
  EXPECT_EQ(r.ref_z, std::vector<double>{1.0});
  EXPECT_EQ(r.t, std::vector<double>{0.5});
  const Sample s = r.sample(0);
  EXPECT_EQ(s.pose, 7);
  EXPECT_EQ(s.ay, 0.2);
}

TEST(io_CsvReader, ColumnOrderPermutations) {
  std::vector<std::string> cols = {"t", "ax", "ay", "az", "pose"};
  const std::vector<std::string> vals = {"1.5", "0.25", "-0.5", "0.75", "3"};
  std::vector<std::size_t> perm = {0, 1, 2, 3, 4};
  int count = 0;
  do {
    std::string text;
    for (std::size_t i = 0; i < perm.size(); ++i) text += (i ? "," : "") + cols[perm[i]];
    text += "\n";
    for (std::size_t i = 0; i < perm.size(); ++i) text += (i ? "," : "") + vals[perm[i]];
    text += "\n";
    const Recording r = parse(text);
    ASSERT_EQ(r.size(), 1u) << text;
    EXPECT_EQ(r.t[0], 1.5) << text;
    EXPECT_EQ(r.ax[0], 0.25) << text;
    EXPECT_EQ(r.ay[0], -0.5) << text;
    EXPECT_EQ(r.az[0], 0.75) << text;
    EXPECT_EQ(r.pose[0], 3) << text;
    ++count;
  } while (std::next_permutation(perm.begin(), perm.end()));
  EXPECT_EQ(count, 120);
}

TEST(io_CsvReader, CommentsBlankLinesAndCrlf) {
  const std::string text =
      "# made by a test\r\n"
      "\r\n"
      "#another\r\n"
      "t,ax\r\n"
      "0,1\r\n"
      "# a comment between samples\r\n"
      "\r\n"
      "   \t\r\n"
      "1,2\r\n"
      "#,,,,,, commas in a comment\n"
      "2,3";  // no line end at the end
  const Recording r = parse(text);
  EXPECT_EQ(r.t, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(r.ax, (std::vector<double>{1, 2, 3}));
}

TEST(io_CsvReader, ByteOrderMarkIsSkipped) {
  const Recording r = parse("\xEF\xBB\xBFt,ax\n0,1\n");
  EXPECT_EQ(r.axes(), 1);
}

TEST(io_CsvReader, SpacesAroundFieldsAndNames) {
  const Recording r = parse(" t ,\tax\t, az\n 0.5 ,\t-1\t,  +2 \n");
  EXPECT_EQ(r.axes(), 2);
  EXPECT_EQ(r.t[0], 0.5);
  EXPECT_EQ(r.ax[0], -1.0);
  EXPECT_EQ(r.az[0], 2.0);
}

TEST(io_CsvReader, NumberForms) {
  const Recording r = parse(
      "t,ax\n"
      "0,1e3\n0,1E-3\n0,+1.5\n0,.5\n0,5.\n0,-0\n0,+0.25e+2\n0,4.9e-324\n"
      "0,1.7976931348623157e308\n0,00012\n0,-.5e1\n");
  const std::vector<double> want = {
      1e3, 1e-3, 1.5, 0.5, 5.0, -0.0, 25.0, 4.9e-324, 1.7976931348623157e308, 12.0, -5.0};
  ASSERT_EQ(r.ax.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(r.ax[i], want[i]) << i;
  EXPECT_TRUE(std::signbit(r.ax[5]));
}

TEST(io_CsvReader, BadNumbers) {
  expect_refused("t,ax\n0,abc\n", 2, "column 'ax': 'abc' is not a number");
  expect_refused("t,ax\n0,1\n0,0x10\n", 3, "'0x10' is not a number");
  expect_refused("t,ax\n0,1e\n", 2, "'1e' is not a number");
  expect_refused("t,ax\n0,++1\n", 2, "is not a number");
  expect_refused("t,ax\n0,+-1\n", 2, "is not a number");
  expect_refused("t,ax\n0,+\n", 2, "is not a number");
  expect_refused("t,ax\n0,1 2\n", 2, "'1 2' is not a number");
  expect_refused("t,ax\n0,1;2\n", 2, "is not a number");
  expect_refused("t,ax\n0,\n", 2, "column 'ax': empty field");
  expect_refused("t,ax\n ,1\n", 2, "column 't': empty field");
  expect_refused("t,ax\n0,1e999\n", 2, "out of the range of a double");
  expect_refused("t,ax\n0,1e-400\n", 2, "out of the range of a double");
  expect_refused("t,ax\nx0,1\n", 2, "column 't'");
}

TEST(io_CsvReader, NanAndInfinityRefused) {
  for (const char* v : {"nan", "NaN", "-nan", "inf", "-inf", "+inf", "Infinity", "nan(1)"}) {
    expect_refused(std::string("t,ax\n0,1\n0,") + v + "\n", 3, "is not a finite number");
  }
  expect_refused("# c\nt,ax\n# c\ninf,1\n", 4, "column 't'");
}

TEST(io_CsvReader, LongFieldIsQuotedShort) {
  const std::string junk(500, 'x');
  const std::string msg = expect_input_error(parse_recording("t,ax\n0," + junk + "\n", "rec.csv"),
                                             2, "...' is not a number");
  EXPECT_LT(msg.size(), 150u);
}

TEST(io_CsvReader, DecimalCommaIsAFieldCountError) {
  expect_refused("t,ax\n0,1,5\n", 2, "this row has 3 fields, the header has 2");
}

TEST(io_CsvReader, WrongFieldCount) {
  expect_refused("t,ax,ay,az\n0,1,2,3\n0,1,2\n", 3, "this row has 3 fields, the header has 4");
  expect_refused("t,ax,ay,az\n0,1,2,3\n\n# x\n0,1,2,3,4\n", 5,
                 "this row has 5 fields, the header has 4");
  expect_refused("t,ax\n0\n", 2, "this row has 1 fields, the header has 2");
  // A short row whose last field is also bad is still reported as short.
  expect_refused("t,ax,az\n0,abc\n", 2, "this row has 2 fields");
  expect_refused("t,ax\n0,1,\n", 2, "this row has 3 fields");
}

TEST(io_CsvReader, TimeGoingBackwards) {
  expect_refused("t,ax\n0,1\n1,1\n1,1\n# c\n0.5,1\n", 6,
                 "time goes backwards: t = 0.5 after t = 1");
  EXPECT_EQ(parse("t,ax\n1,1\n1,1\n").size(), 2u);  // equal times are fine
}

TEST(io_CsvReader, PoseMustBeAnInteger) {
  expect_refused("t,ax,pose\n0,1,1.5\n", 2, "column 'pose': '1.5' is not an integer pose label");
  expect_refused("t,ax,pose\n0,1,1\n0,1,3.0\n", 3, "not an integer pose label");
  expect_refused("t,ax,pose\n0,1,1e2\n", 2, "not an integer");
  expect_refused("t,ax,pose\n0,1,99999999999\n", 2, "out of the range of a pose label");
  const Recording r = parse("t,ax,pose\n0,1,-3\n0,1,+4\n0,1, 2147483647\n");
  EXPECT_EQ(r.pose, (std::vector<std::int32_t>{-3, 4, 2147483647}));
}

TEST(io_CsvReader, HeaderProblems) {
  expect_refused("", 1, "empty file");
  expect_refused("# only\n\n# comments\n", 3, "no header");
  expect_refused("\n\n", 2, "no header");
  expect_refused("0,1,2,3\n", 1, "no header: the first line '0,1,2,3' is data");
  expect_refused("ax,ay,az\n1,2,3\n", 1, "no 't' column");
  expect_refused("time,ax\n0,1\n", 1, "no 't' column");
  expect_refused("T,ax\n0,1\n", 1, "no 't' column");  // names are case-sensitive
  expect_refused("# c\nt,ax,ax\n0,1,2\n", 2, "duplicate column 'ax' (columns 2 and 3)");
  expect_refused("t,ax,foo,foo\n0,1,2,3\n", 1, "duplicate column 'foo'");
  expect_refused("t,,ax\n0,1,2\n", 1, "empty column name (column 2");
  expect_refused("t,ax,\n0,1,2\n", 1, "empty column name (column 3");
  expect_refused("t,ax,ay,az,ref_x,ref_y\n0,1,2,3,4,5\n", 1,
                 "ref_x, ref_y and ref_z come all three or none; missing 'ref_z'");
  expect_refused("t,ax,ref_z\n0,1,2\n", 1, "missing 'ref_x', 'ref_y'");
}

TEST(io_CsvReader, UnknownColumnsGiveOneWarning) {
  const Recording r = parse("# c\nt,ax,foo,bar\n0,1,not a number,x\n1,2,,\n");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], "rec.csv:2: ignoring unknown columns 'foo', 'bar'");
  EXPECT_EQ(r.layout.unknown_columns, (std::vector<std::string>{"foo", "bar"}));
  EXPECT_EQ(r.layout.header, (std::vector<std::string>{"t", "ax", "foo", "bar"}));
  EXPECT_EQ(r.size(), 2u);
  // Only axis names have case-insensitive aliases; the others are exact.
  const Recording one = parse("t,ax,Temp_C\n0,1,2\n");
  ASSERT_EQ(one.warnings.size(), 1u);
  EXPECT_EQ(one.warnings[0], "rec.csv:1: ignoring unknown column 'Temp_C'");
}

TEST(io_CsvReader, FullScaleComment) {
  // What a recorder writes reads back exactly (the shortest round-trip form).
  const FullScale written{-2.0, 511.0 / 256.0};
  EXPECT_EQ(full_scale_comment(written), "full-scale: -2 1.99609375");
  const Recording r =
      parse("# accelcal capture\n#  " + full_scale_comment(written) + "  \r\nt,ax\n0,1\n");
  ASSERT_TRUE(r.full_scale.has_value());
  EXPECT_EQ(r.full_scale->low, -2.0);
  EXPECT_EQ(r.full_scale->high, 511.0 / 256.0);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_TRUE(r.full_scale->saturated(1.99609375));
  EXPECT_TRUE(r.full_scale->saturated(-2.5));
  EXPECT_FALSE(r.full_scale->saturated(1.99));
  // Tabs and a '+' are numbers as in the data; counts as well as g.
  EXPECT_EQ(parse("#full-scale:\t-32768\t+32767\nt,ax\n0,1\n").full_scale->high, 32767.0);
  // Without one: none; "full scale" in other words is free text.
  const Recording free_text = parse("# full scale +-2 g\nt,ax\n0,1\n");
  EXPECT_FALSE(free_text.full_scale.has_value());
  EXPECT_TRUE(free_text.warnings.empty());
  // One after the header comes too late for the samples before it: ignored,
  // with a warning.
  const Recording late = parse("t,ax\n0,1\n# full-scale: -2 2\n0,1\n");
  EXPECT_FALSE(late.full_scale.has_value());
  EXPECT_EQ(late.size(), 2u);
  ASSERT_EQ(late.warnings.size(), 1u);
  EXPECT_EQ(late.warnings[0],
            "rec.csv:3: a full-scale comment after the header is ignored: it must come before "
            "the header");
  // One that means it but is not understood: a warning naming the line, and
  // nothing assumed; the recording itself is fine.
  for (const char* bad : {"# full-scale: 2 -2", "# full-scale: +-2 g", "# full-scale: -2",
                          "# full-scale: -2 2 g", "# full-scale: nan 2", "# full-scale:"}) {
    SCOPED_TRACE(bad);
    const Recording b = parse(std::string("# c\n") + bad + "\nt,ax\n0,1\n");
    EXPECT_FALSE(b.full_scale.has_value());
    ASSERT_EQ(b.warnings.size(), 1u);
    EXPECT_EQ(b.warnings[0].rfind("rec.csv:2: ignoring a full-scale comment", 0), 0u)
        << b.warnings[0];
    EXPECT_EQ(b.size(), 1u);
  }
  // A second one: the first counts.
  const Recording two = parse("# full-scale: -2 2\n# full-scale: -4 4\nt,ax\n0,1\n");
  EXPECT_EQ(two.full_scale->high, 2.0);
  ASSERT_EQ(two.warnings.size(), 1u);
  EXPECT_EQ(two.warnings[0], "rec.csv:2: a second full-scale comment; the first one counts");
  // Also when the first was not understood: nothing is assumed.
  const Recording bad_first = parse("# full-scale: 2 -2\n# full-scale: -4 4\nt,ax\n0,1\n");
  EXPECT_FALSE(bad_first.full_scale.has_value());
  ASSERT_EQ(bad_first.warnings.size(), 2u);
  EXPECT_EQ(bad_first.warnings[1], "rec.csv:2: a second full-scale comment; the first one counts");
  // The streaming reader knows it after the header, before any sample.
  RecordingReader reader = ok(RecordingReader::from_string("# full-scale: -8 8\nt,ax\n0,1\n", "s"));
  ASSERT_TRUE(reader.full_scale().has_value());
  EXPECT_EQ(reader.full_scale()->low, -8.0);
}

TEST(io_CsvReader, HeaderOnlyIsAnEmptyRecording) {
  const Recording r = parse("# c\nt,ax,ay,az\n# nothing yet\n");
  EXPECT_EQ(r.axes(), 3);
  EXPECT_EQ(r.size(), 0u);
}

TEST(io_CsvReader, MissingAndUnreadableFiles) {
  TempDir dir;
  const std::string missing = dir.file("nope.csv");
  const std::string msg = expect_input_error(read_recording(missing), 0,
                                             missing + ": cannot open: No such file or directory",
                                             StatusCode::kUnavailable);
  EXPECT_EQ(msg, missing + ": cannot open: No such file or directory");
  expect_input_error(read_recording(dir.path().string()), 0,
                     dir.path().string() + ": cannot read: is a directory",
                     StatusCode::kUnavailable);
  if (::geteuid() != 0) {  // root reads anything
    const std::string locked = dir.file("locked.csv");
    test::write_file(locked, "t,ax\n0,1\n");
    ASSERT_EQ(::chmod(locked.c_str(), 0), 0);
    expect_input_error(read_recording(locked), 0, locked + ": cannot open: Permission denied",
                       StatusCode::kUnavailable);
  }
}

TEST(io_CsvReader, ErrorNamesTheFileOnDisk) {
  TempDir dir;
  const std::string path = dir.file("bad.csv");
  test::write_file(path, "t,ax\n0,1\n0,x\n");
  const std::string msg = expect_input_error(read_recording(path), 3, "not a number");
  EXPECT_EQ(msg, path + ":3: column 'ax': 'x' is not a number");
}

TEST(io_CsvReader, ReadsStdinForDash) {
  TempDir dir;
  const std::string path = dir.file("in.csv");
  test::write_file(path, "t,ax,az\n0,1,2\n1,3,4\n");
  const int saved = ::dup(STDIN_FILENO);
  const int fd = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::dup2(fd, STDIN_FILENO), STDIN_FILENO);
  ::close(fd);
  Recording r;
  try {
    r = ok(read_recording("-"));
  } catch (...) {
    ::dup2(saved, STDIN_FILENO);
    throw;
  }
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_EQ(r.source, "<stdin>");
  EXPECT_EQ(r.az, (std::vector<double>{2, 4}));
}

TEST(io_CsvReader, StdinErrorsSayStdin) {
  const int saved = ::dup(STDIN_FILENO);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const char text[] = "t,ax\n0,1\nq,1\n";
  ASSERT_EQ(::write(fds[1], text, sizeof text - 1), static_cast<ssize_t>(sizeof text - 1));
  ::close(fds[1]);
  ::dup2(fds[0], STDIN_FILENO);
  ::close(fds[0]);
  const std::string msg = expect_input_error(read_recording("-"), 3, "column 't'");
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_EQ(msg.rfind("<stdin>:3: ", 0), 0u) << msg;
}

// A big file exercises lines split across the reader's 1 MiB blocks.
std::string big_recording(std::size_t rows, unsigned seed, bool crlf) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::string text = "# big\nt,ax,ay,az,pose\n";
  const char* eol = crlf ? "\r\n" : "\n";
  for (std::size_t i = 0; i < rows; ++i) {
    text += format_double(static_cast<double>(i) * 1e-3) + "," + format_double(n(rng)) + "," +
            format_double(n(rng)) + "," + format_double(n(rng)) + "," + std::to_string(i / 1000) +
            eol;
    if (i % 10007 == 0) text += std::string("# comment ") + eol;
  }
  return text;
}

TEST(io_CsvReader, StreamingMatchesWholeFile) {
  TempDir dir;
  const std::string path = dir.file("big.csv");
  test::write_file(path, big_recording(120000, 1, false));
  const Recording whole = ok(read_recording(path));
  ASSERT_EQ(whole.size(), 120000u);

  RecordingReader reader = ok(RecordingReader::open(path));
  EXPECT_EQ(reader.layout().axes, 3);
  Sample s;
  std::size_t i = 0;
  while (ok(reader.next(s))) {
    ASSERT_LT(i, whole.size());
    ASSERT_EQ(s.t, whole.t[i]);
    ASSERT_EQ(s.ax, whole.ax[i]);
    ASSERT_EQ(s.ay, whole.ay[i]);
    ASSERT_EQ(s.az, whole.az[i]);
    ASSERT_EQ(s.pose, whole.pose[i]);
    ASSERT_TRUE(std::isnan(s.temp_c));
    ++i;
  }
  EXPECT_EQ(i, whole.size());
  EXPECT_FALSE(ok(reader.next(s)));  // stays at the end

  RecordingReader chunked = ok(RecordingReader::open(path));
  Recording chunk;
  std::size_t total = 0;
  while (const std::size_t n = ok(chunked.next_chunk(chunk, 7777))) {
    ASSERT_EQ(chunk.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(chunk.ax[k], whole.ax[total + k]);
      ASSERT_EQ(chunk.pose[k], whole.pose[total + k]);
    }
    total += n;
  }
  EXPECT_EQ(total, whole.size());
}

// Memory: the whole-file reader reserves its columns once from the bytes per
// row it has seen, instead of doubling (32 bytes a 3-axis sample + pose).
TEST(io_CsvReader, ColumnsAreReservedTightly) {
  TempDir dir;
  const std::string path = dir.file("big.csv");
  test::write_file(path, big_recording(200000, 4, false));
  const Recording r = ok(read_recording(path));
  ASSERT_EQ(r.size(), 200000u);
  for (const auto* v : {&r.t, &r.ax, &r.ay, &r.az}) {
    EXPECT_LE(v->capacity(), r.size() * 11 / 10) << v->capacity();
  }
  EXPECT_LE(r.pose.capacity(), r.size() * 11 / 10);
  EXPECT_EQ(r.temp_c.capacity(), 0u);
}

// A pipe hands the reader small, odd-sized pieces; the result must not change.
TEST(io_CsvReader, StdinPipeInPiecesMatchesMemory) {
  const std::string text = big_recording(30000, 5, true);
  const Recording want = parse(text);
  std::signal(SIGPIPE, SIG_IGN);  // if the reader fails early, the writer just stops
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::thread writer([&] {
    std::size_t off = 0, step = 1;
    while (off < text.size()) {
      const std::size_t n = std::min(step, text.size() - off);
      const ssize_t w = ::write(fds[1], text.data() + off, n);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
      step = step * 7 % 4099 + 1;  // 1..4099 bytes, never aligned to lines
    }
    ::close(fds[1]);
  });
  const int saved = ::dup(STDIN_FILENO);
  ::dup2(fds[0], STDIN_FILENO);
  ::close(fds[0]);
  Recording got;
  try {
    got = ok(read_recording("-"));
  } catch (...) {
    ::dup2(saved, STDIN_FILENO);
    writer.join();
    throw;
  }
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  writer.join();
  EXPECT_EQ(got.t, want.t);
  EXPECT_EQ(got.az, want.az);
  EXPECT_EQ(got.pose, want.pose);
}

TEST(io_CsvReader, CrlfBigFileMatchesLf) {
  const Recording lf = parse(big_recording(50000, 2, false));
  const Recording crlf = parse(big_recording(50000, 2, true));
  EXPECT_EQ(lf.ax, crlf.ax);
  EXPECT_EQ(lf.t, crlf.t);
}

TEST(io_CsvReader, LineNumbersAcrossBlocks) {
  std::string text = big_recording(60000, 3, false);
  // Count the lines, then break the very last one.
  const long long lines = static_cast<long long>(std::count(text.begin(), text.end(), '\n'));
  text += "9999,1,2,x,5\n";
  expect_refused(text, lines + 1, "column 'az': 'x' is not a number");
}

TEST(io_CsvReader, VeryLongLine) {
  // A header longer than the 1 MiB block: the buffer grows.
  std::string header = "t,ax";
  std::string row = "0,1";
  for (int i = 0; i < 200000; ++i) {
    header += ",unknown_column_" + std::to_string(i);
    row += ",0";
  }
  const Recording r = parse(header + "\n" + row + "\n");
  EXPECT_EQ(r.size(), 1u);
  EXPECT_EQ(r.layout.unknown_columns.size(), 200000u);
  EXPECT_EQ(r.warnings.size(), 1u);
}

TEST(io_CsvReader, StreamingReportsLineOfSample) {
  RecordingReader reader = ok(RecordingReader::from_string("# c\nt,ax\n\n0,1\n# c\n1,2\n", "m"));
  EXPECT_EQ(reader.line(), 2);
  Sample s;
  ASSERT_TRUE(ok(reader.next(s)));
  EXPECT_EQ(reader.line(), 4);
  ASSERT_TRUE(ok(reader.next(s)));
  EXPECT_EQ(reader.line(), 6);
  EXPECT_EQ(s.ax, 2.0);
  EXPECT_FALSE(ok(reader.next(s)));
}

TEST(io_CsvReader, ColumnNames) {
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    const auto c = static_cast<Column>(i);
    EXPECT_EQ(column_from_name(column_name(c)), c);
  }
  EXPECT_FALSE(column_from_name("AX").has_value());
}

// Every entry point returns its refusal as an Error: the same code and
// text whichever way the recording is read.
TEST(io_CsvReader, EveryEntryPointReturnsTheError) {
  const std::string bad = "t,ax\n0,1\n1,x\n2,3\n";
  const std::string want = "rec.csv:3: column 'ax': 'x' is not a number";
  expect_input_error(parse_recording(bad, "rec.csv"), 3, want);

  Expected<RecordingReader> reader = RecordingReader::from_string(bad, "rec.csv");
  ASSERT_TRUE(reader.ok());
  Sample s;
  EXPECT_TRUE(ok(reader->next(s)));
  expect_input_error(reader->next(s), 3, want);
  // Sticky: the reading ended there, later calls say so again.
  expect_input_error(reader->next(s), 3, want);
  Recording chunk;
  expect_input_error(reader->next_chunk(chunk, 10), 3, want);
  expect_input_error(read_recording(*reader), 3, want);

  Expected<RecordingReader> chunked = RecordingReader::from_string(bad, "rec.csv");
  ASSERT_TRUE(chunked.ok());
  expect_input_error(chunked->next_chunk(chunk, 10), 3, want);

  // A bad header or bad options fail the opening itself.
  expect_input_error(RecordingReader::from_string("", "rec.csv"), 1, "rec.csv:1: empty file");
  ReadOptions o;
  o.rate = -1.0;
  expect_input_error(RecordingReader::from_string("ax\n1\n", "rec.csv", o), 0,
                     "rec.csv: --rate must be a positive number");

  TempDir dir;
  const std::string missing = dir.file("none.csv");
  const std::string cannot = missing + ": cannot open: No such file or directory";
  expect_input_error(RecordingReader::open(missing), 0, cannot, StatusCode::kUnavailable);
  expect_input_error(read_recording(missing, ReadOptions{}), 0, cannot, StatusCode::kUnavailable);
  expect_input_error(read_whole_file(missing), 0, cannot, StatusCode::kUnavailable);
  expect_input_error(InputFile::open(missing), 0, cannot, StatusCode::kUnavailable);
  expect_input_error(InputFile::open(dir.path().string()), 0,
                     dir.path().string() + ": cannot read: is a directory",
                     StatusCode::kUnavailable);
}

}  // namespace
}  // namespace accelcal::io
