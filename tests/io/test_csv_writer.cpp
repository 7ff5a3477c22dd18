// SPDX-License-Identifier: MIT
// The CSV writer (shortest round-trip numbers, exact format) and the safe
// output rule: a failed write leaves an existing file byte-identical and
// creates none.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/input.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "io_test_util.hpp"

namespace accelcal::io {
namespace {

using test::ok;
using test::slurp;
using test::TempDir;
using test::write_file;

// Random finite doubles over the whole range, subnormals included.
double random_double(std::mt19937_64& rng) {
  for (;;) {
    const std::uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (std::isfinite(d)) return d;
  }
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(io_CsvWriter, FormatDoubleIsShortestAndRoundTrips) {
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(1.0), "1");
  EXPECT_EQ(format_double(-0.0), "-0");
  EXPECT_EQ(format_double(1e-5), "1e-05");
  EXPECT_EQ(format_double(123456789.0), "123456789");
  std::mt19937_64 rng(42);
  std::string text = "t,ax\n";
  std::vector<double> want;
  for (int i = 0; i < 20000; ++i) {
    want.push_back(random_double(rng));
    text += "0," + format_double(want.back()) + "\n";
  }
  for (double d : {std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
                   std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                   -std::numeric_limits<double>::denorm_min(), 0.0, -0.0}) {
    want.push_back(d);
    text += "0," + format_double(d) + "\n";
  }
  const Recording r = ok(parse_recording(text, "m"));
  ASSERT_EQ(r.ax.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_TRUE(same_bits(r.ax[i], want[i])) << i << " " << format_double(want[i]);
  }
}

std::string fixed_text(double v, int decimals) {
  char buf[40];
  return std::string(buf, format_fixed(buf, v, decimals));
}

TEST(io_CsvWriter, FormatFixedRoundsToItsDecimals) {
  EXPECT_EQ(fixed_text(1.5, 3), "1.500");
  EXPECT_EQ(fixed_text(-0.25, 1), "-0.3");  // half away from zero
  EXPECT_EQ(fixed_text(0.0, 2), "0.00");
  EXPECT_EQ(fixed_text(-0.0, 2), "0.00");
  EXPECT_EQ(fixed_text(-1e-9, 7), "-0.0000000");
  EXPECT_EQ(fixed_text(179.999996, 5), "180.00000");
  EXPECT_EQ(fixed_text(42.0, 0), "42");
  EXPECT_EQ(fixed_text(0.05, 9), "0.050000000");
  // Out of its range it is the shortest form.
  EXPECT_EQ(fixed_text(1e20, 7), format_double(1e20));
  EXPECT_EQ(fixed_text(std::numeric_limits<double>::infinity(), 3),
            format_double(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(fixed_text(0.1, -1), "0.1");
  // Property: parsing the text back is within half a unit of the last digit.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mag(-8.0, 6.0);
  std::string text = "t,ax\n";
  std::vector<double> want;
  for (int i = 0; i < 20000; ++i) {
    const double v = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, mag(rng));
    want.push_back(v);
    text += "0," + fixed_text(v, 7) + "\n";
  }
  const Recording r = ok(parse_recording(text, "f"));
  ASSERT_EQ(r.ax.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_LE(std::abs(r.ax[i] - want[i]), 0.5e-7 * (1.0 + 1e-9) + 1e-16 * std::abs(want[i]))
        << fixed_text(want[i], 7);
  }
}

TEST(io_CsvWriter, PerColumnDecimals) {
  TempDir dir;
  const std::string path = dir.file("d.csv");
  {
    AtomicOutput out = ok(AtomicOutput::open(path));
    CsvWriter w(out, {"t", "gx", "alpha_deg"});
    w.set_decimals({-1, 4, 2});
    ok(w.row({0.001, 0.123456, 59.999}));
    ok(out.commit());
  }
  EXPECT_EQ(slurp(path), "t,gx,alpha_deg\n0.001,0.1235,60.00\n");
}

TEST(io_CsvWriter, ExactTextWithComments) {
  TempDir dir;
  const std::string path = dir.file("out.csv");
  {
    AtomicOutput out = ok(AtomicOutput::open(path));
    CsvWriter w(out, {"t", "gx", "alpha_deg"}, {"accelcal apply", "two\nlines"});
    ok(w.row({0.0, 0.5, 60.0}));
    ok(w.row(std::vector<double>{0.001, -1.0, 180.0}));
    EXPECT_EQ(w.rows_written(), 2u);
    ok(out.commit());
  }
  EXPECT_EQ(slurp(path),
            "# accelcal apply\n# two\n# lines\nt,gx,alpha_deg\n0,0.5,60\n0.001,-1,180\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.csv"});
}

TEST(io_CsvWriter, ColumnVectors) {
  TempDir dir;
  const std::string path = dir.file("c.csv");
  const std::vector<double> t = {0, 1}, x = {2.5, 3.5};
  {
    AtomicOutput out = ok(AtomicOutput::open(path));
    CsvWriter w(out, {"t", "gx"});
    ok(w.columns({&t, &x}));
    ok(out.commit());
  }
  EXPECT_EQ(slurp(path), "t,gx\n0,2.5\n1,3.5\n");
}

TEST(io_CsvWriter, RefusesMisuse) {
  TempDir dir;
  AtomicOutput out = ok(AtomicOutput::open(dir.file("x.csv")));
  EXPECT_THROW(CsvWriter(out, {}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(out, {"a,b"}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(out, {"#a"}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(out, {""}), std::invalid_argument);
  CsvWriter w(out, {"t", "gx"});
  EXPECT_THROW((void)w.row({1.0}), std::invalid_argument);
}

TEST(io_CsvWriter, RecordingRoundTripIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("rec.csv");
  Recording rec;
  rec.layout =
      RecordingLayout::make(3, {Column::kTempC, Column::kPose, Column::kAngleDeg, Column::kPhiDeg,
                                Column::kRefX, Column::kRefY, Column::kRefZ});
  std::mt19937_64 rng(7);
  double t = -1e6;
  for (int i = 0; i < 5000; ++i) {
    Sample s;
    t += std::ldexp(static_cast<double>(rng() % 1000), -(static_cast<int>(rng() % 40)));
    s.t = t;
    s.ax = random_double(rng);
    s.ay = random_double(rng);
    s.az = random_double(rng);
    s.temp_c = random_double(rng);
    s.pose = static_cast<std::int32_t>(rng());
    s.angle_deg = random_double(rng);
    s.phi_deg = random_double(rng);
    s.ref_x = random_double(rng);
    s.ref_y = random_double(rng);
    s.ref_z = random_double(rng);
    rec.push_back(s);
  }
  ok(write_recording(path, rec, {"seed 7"}));
  const Recording back = ok(read_recording(path));
  EXPECT_EQ(back.layout.header,
            (std::vector<std::string>{"t", "ax", "ay", "az", "temp_c", "pose", "angle_deg",
                                      "phi_deg", "ref_x", "ref_y", "ref_z"}));
  ASSERT_EQ(back.size(), rec.size());
  for (std::size_t i = 0; i < rec.size(); ++i) {
    for (Column c : rec.layout.columns()) {
      if (c == Column::kPose) {
        ASSERT_EQ(back.pose[i], rec.pose[i]);
      } else {
        ASSERT_TRUE(same_bits(back.column(c)[i], rec.column(c)[i])) << column_name(c) << i;
      }
    }
  }
  EXPECT_EQ(slurp(path).rfind("# seed 7\nt,ax,ay,az,temp_c,pose,", 0), 0u);
}

TEST(io_CsvWriter, StreamingWriterOneAndTwoAxes) {
  TempDir dir;
  const std::string p1 = dir.file("one.csv");
  {
    AtomicOutput out = ok(AtomicOutput::open(p1));
    RecordingWriter w(out, RecordingLayout::make(1, {Column::kAngleDeg}));
    Sample s;
    s.t = 0;
    s.ax = 1.00607;
    s.angle_deg = 0;
    ok(w.write(s));
    EXPECT_EQ(w.rows_written(), 1u);
    ok(out.commit());
  }
  EXPECT_EQ(slurp(p1), "t,ax,angle_deg\n0,1.00607,0\n");
  const std::string p2 = dir.file("two.csv");
  {
    AtomicOutput out = ok(AtomicOutput::open(p2));
    RecordingWriter w(out, RecordingLayout::make(2, {Column::kPose}));
    Sample s;
    s.t = 1;
    s.ax = -0.5;
    s.az = 0.25;
    s.pose = 3;
    ok(w.write(s));
    ok(out.commit());
  }
  EXPECT_EQ(slurp(p2), "t,ax,az,pose\n1,-0.5,0.25,3\n");
  EXPECT_EQ(ok(read_recording(p2)).axes(), 2);
}

// --- AtomicOutput ----------------------------------------------------------

TEST(io_AtomicOutput, CommitCreatesTheFileAndNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("a.txt");
  AtomicOutput out = ok(AtomicOutput::open(path));
  EXPECT_NE(out.working_path(), path);
  EXPECT_EQ(out.working_path().rfind(dir.file(".a.txt.tmp."), 0), 0u);
  ok(out.write("hello "));
  out.stream() << "world " << 42 << "\n";
  EXPECT_FALSE(std::filesystem::exists(path));  // nothing visible before commit
  ok(out.commit());
  EXPECT_TRUE(out.committed());
  EXPECT_EQ(slurp(path), "hello world 42\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.txt"});
  // Permissions follow the umask, not mkstemp's 0600.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
}

TEST(io_AtomicOutput, RelativePathInCurrentFolder) {
  TempDir dir;
  const auto old = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  ok(write_file_atomically("rel.txt", "x"));
  std::filesystem::current_path(old);
  EXPECT_EQ(slurp(dir.file("rel.txt")), "x");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"rel.txt"});
}

TEST(io_AtomicOutput, NotCommittedCreatesNothing) {
  TempDir dir;
  {
    AtomicOutput out = ok(AtomicOutput::open(dir.file("never.csv")));
    ok(out.write(std::string(3 << 20, 'x')));  // past the buffer: bytes reach the temporary
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(io_AtomicOutput, FailureLeavesExistingFileByteIdentical) {
  TempDir dir;
  const std::string path = dir.file("cal.json");
  const std::string before = "{\"old\": true}\n";
  write_file(path, before);
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  try {
    AtomicOutput out = ok(AtomicOutput::open(path));
    CsvWriter w(out, {"t", "ax"});
    for (int i = 0; i < 200000; ++i) ok(w.row({1.0 * i, 2.0}));
    throw std::runtime_error("the command failed half-way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cal.json"});
  // And a successful rewrite keeps the file's permissions.
  ok(write_file_atomically(path, "new\n"));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(slurp(path), "new\n");
}

TEST(io_AtomicOutput, MissingFolderIsUnavailable) {
  TempDir dir;
  const std::string path = dir.file("no/such/folder/out.csv");
  const Expected<AtomicOutput> out = AtomicOutput::open(path);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code(), StatusCode::kUnavailable);
  const std::string& msg = out.error().message();
  EXPECT_EQ(msg.rfind(path + ": cannot create a temporary file in", 0), 0u) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;  // ENOENT
  EXPECT_EQ(msg, path + ": cannot create a temporary file in " + dir.file("no/such/folder") +
                     ": No such file or directory");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(io_AtomicOutput, EmptyNameIsAnInvalidArgument) {
  const Expected<AtomicOutput> out = AtomicOutput::open("");
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(out.error().message(), "\"\": cannot create an output with an empty name");
}

TEST(io_AtomicOutput, PartialThatCannotBeCreatedIsLeftAlone) {
  TempDir dir;
  const std::string path = dir.file("cap.csv");
  std::filesystem::create_directory(path + ".partial");  // in the way, not ours
  const Expected<AtomicOutput> out = AtomicOutput::open(path, AtomicOutput::Mode::kPartial);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(out.error().message(), path + ": cannot create " + path + ".partial: Is a directory");
  EXPECT_TRUE(std::filesystem::is_directory(path + ".partial"));
}

TEST(io_AtomicOutput, DirectoryTargetIsRefused) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("sub"));
  const Expected<AtomicOutput> out = AtomicOutput::open(dir.file("sub"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(out.error().message(), dir.file("sub") + ": cannot write: it is a directory");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"sub"});
}

// A target that cannot be written (here a folder in its place, which fails
// for root too): an Error, the folder and its content untouched, and no
// temporary left beside it.
TEST(io_AtomicOutput, UnwritableTargetIsLeftAlone) {
  TempDir dir;
  const std::string target = dir.file("out.csv");
  std::filesystem::create_directory(target);
  write_file(target + "/inside", "old");
  const Expected<void> done = write_file_atomically(target, "new");
  ASSERT_FALSE(done.ok());
  EXPECT_EQ(done.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(done.error().message(), target + ": cannot write: it is a directory");
  EXPECT_TRUE(std::filesystem::is_directory(target));
  EXPECT_EQ(slurp(target + "/inside"), "old");
  EXPECT_EQ(dir.entries().size(), 1u) << "a temporary was left behind";
}

// A file size limit makes write(2) fail with EFBIG exactly as ENOSPC would,
// on an ordinary folder: the limit is lifted again when this goes.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) : old_handler_(std::signal(SIGXFSZ, SIG_IGN)) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    struct rlimit small = old_;
    small.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &small) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  bool ok() const { return ok_; }

 private:
  struct rlimit old_ {};
  void (*old_handler_)(int);
  bool ok_ = false;
};

// A full disk, for real: the first failed write is the Error of every later
// row and of commit(), which renames nothing.
TEST(io_AtomicOutput, DiskFullLeavesExistingFileAndNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("rec.csv");
  const std::string before = "t,ax\n0,1\n";
  write_file(path, before);
  std::string message, at_commit;
  StatusCode code = StatusCode::kOk;
  {
    FileSizeLimit limit(64 * 1024);
    ASSERT_TRUE(limit.ok());
    AtomicOutput out = ok(AtomicOutput::open(path));
    CsvWriter w(out, {"t", "ax"});
    for (int i = 0; i < 1000000 && message.empty(); ++i) {
      if (Expected<void> r = w.row({1.0 * i, 0.123456789}); !r.ok()) {
        message = r.error().message();
        code = r.error().code();
      }
    }
    EXPECT_FALSE(w.row({0.0, 0.0}).ok());  // sticky
    const Expected<void> c = out.commit();
    ASSERT_FALSE(c.ok());
    at_commit = c.error().message();
  }
  EXPECT_EQ(message, path + ": cannot write: File too large");
  EXPECT_EQ(code, StatusCode::kResourceExhausted);
  EXPECT_EQ(at_commit, message);
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"rec.csv"});
}

// stream() never throws: a failed write sets its badbit, and commit()
// returns the Error without creating the output or touching an old one.
TEST(io_AtomicOutput, StreamErrorIsStickyAndReturnedByCommit) {
  TempDir dir;
  const std::string path = dir.file("page.html");
  write_file(path, "old\n");
  const std::string fresh = dir.file("fresh.html");
  FileSizeLimit limit(64 * 1024);
  ASSERT_TRUE(limit.ok());
  for (const std::string& target : {path, fresh}) {
    AtomicOutput out = ok(AtomicOutput::open(target));
    std::ostream& os = out.stream();
    EXPECT_NO_THROW(os << std::string(3 << 20, 'x'));  // a write(2) inside operator<<
    EXPECT_TRUE(os.bad());
    EXPECT_TRUE(out.failed());
    EXPECT_NO_THROW(os << "more");
    EXPECT_FALSE(out.state().ok());
    const Expected<void> c = out.commit();
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().code(), StatusCode::kResourceExhausted);
    EXPECT_EQ(c.error().message(), target + ": cannot write: File too large");
    EXPECT_FALSE(out.committed());
  }
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"page.html"});
}

// stdout on /dev/full: the error shows up at the latest in commit().
TEST(io_AtomicOutput, StdoutToDevFull) {
  const int full = ::open("/dev/full", O_WRONLY);
  ASSERT_GE(full, 0) << "Linux always has /dev/full";
  const int saved = ::dup(STDOUT_FILENO);
  ::dup2(full, STDOUT_FILENO);
  ::close(full);
  Expected<void> small = Expected<void>();
  Expected<void> streamed = Expected<void>();
  {
    AtomicOutput out = ok(AtomicOutput::open("-"));
    small = out.write("t,ax\n0,1\n");
    if (small.ok()) small = out.commit();
  }
  {
    AtomicOutput out = ok(AtomicOutput::open("-"));
    out.stream() << std::string(3 << 20, 'x');  // forces a write(2) inside operator<<
    streamed = out.commit();
  }
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  ASSERT_FALSE(small.ok());
  ASSERT_FALSE(streamed.ok());
  EXPECT_EQ(small.error().message(), "<stdout>: cannot write: No space left on device");
  EXPECT_EQ(streamed.error().message(), "<stdout>: cannot write: No space left on device");
  EXPECT_EQ(small.error().code(), StatusCode::kResourceExhausted);
}

TEST(io_AtomicOutput, DeviceTargetIsWrittenNotReplaced) {
  ok(write_file_atomically("/dev/null", "discarded\n"));
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(io_AtomicOutput, PartialModeKeepsAValidPrefix) {
  TempDir dir;
  const std::string path = dir.file("cap.csv");
  {
    AtomicOutput out = ok(AtomicOutput::open(path, AtomicOutput::Mode::kPartial));
    EXPECT_EQ(out.working_path(), path + ".partial");
    RecordingWriter w(out, RecordingLayout::make(3));
    Sample s;
    s.t = 0;
    s.ax = s.ay = 0;
    s.az = 1;
    ok(w.write(s));
    ok(out.flush());
    EXPECT_EQ(slurp(path + ".partial"), "t,ax,ay,az\n0,0,0,1\n");
    out.keep_partial(true);  // a sample arrived: keep it if we stop now
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cap.csv.partial"});
  EXPECT_EQ(ok(read_recording(path + ".partial")).size(), 1u);
  std::filesystem::remove(path + ".partial");
  {
    AtomicOutput out = ok(AtomicOutput::open(path, AtomicOutput::Mode::kPartial));
    ok(out.write("t,ax,ay,az\n"));  // failed before the first sample
  }
  EXPECT_TRUE(dir.entries().empty());
  {
    AtomicOutput out = ok(AtomicOutput::open(path, AtomicOutput::Mode::kPartial));
    ok(out.write("t,ax\n0,1\n"));
    out.keep_partial(true);
    ok(out.commit());
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cap.csv"});
}

TEST(io_AtomicOutput, WriteAfterCommitIsAnError) {
  TempDir dir;
  AtomicOutput out = ok(AtomicOutput::open(dir.file("x")));
  ok(out.commit());
  const Expected<void> late = out.write("late");
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(late.error().message(), dir.file("x") + ": cannot write: the output is already closed");
  ok(out.commit());  // a second commit does nothing
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"x"});
}

// open() returns the output by value: a moved one keeps its temporary and
// stream, and the one moved from removes nothing.
TEST(io_AtomicOutput, MovedOutputKeepsItsTemporary) {
  TempDir dir;
  const std::string path = dir.file("m.txt");
  Expected<AtomicOutput> opened = AtomicOutput::open(path);
  ASSERT_TRUE(opened.ok());
  opened->stream() << "a";
  AtomicOutput out(std::move(opened).value());
  out.stream() << "b";
  ok(out.write("c"));
  ok(out.commit());
  EXPECT_EQ(slurp(path), "abc");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.txt"});
}

// Partial mode after a failed write: what the last flush wrote is kept.
TEST(io_AtomicOutput, PartialKeepsTheLastFlushAfterAFailedWrite) {
  TempDir dir;
  const std::string path = dir.file("cap.csv");
  {
    FileSizeLimit limit(4096);
    ASSERT_TRUE(limit.ok());
    AtomicOutput out = ok(AtomicOutput::open(path, AtomicOutput::Mode::kPartial));
    ok(out.write("t,ax\n0,1\n"));
    ok(out.flush());
    const Expected<void> big = out.write(std::string(3 << 20, 'x'));
    ASSERT_FALSE(big.ok());
    EXPECT_EQ(big.error().code(), StatusCode::kResourceExhausted);
    EXPECT_FALSE(out.flush().ok());  // sticky: nothing more goes
    out.keep_partial(true);
  }
  EXPECT_EQ(slurp(path + ".partial"), "t,ax\n0,1\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cap.csv.partial"});
}

TEST(io_Expected, WriteRecordingAndCalibrationReturnErrors) {
  TempDir dir;
  const std::string missing = dir.file("no/r.csv");
  Recording rec;
  rec.layout = RecordingLayout::make(1);
  const Expected<void> w = write_recording(missing, rec);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(w.error().message().rfind(missing + ": cannot create a temporary file in", 0), 0u);
  CalibrationFile cal;
  cal.method = "test";
  const Expected<void> c = write_calibration(missing, cal);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(c.error().message().rfind(missing + ": cannot create a temporary file in", 0), 0u);
  const Expected<void> f = write_file_atomically(missing, "x");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message(), c.error().message());
  const Expected<std::string> r = read_whole_file(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), StatusCode::kUnavailable);
  EXPECT_EQ(r.error().message(), missing + ": cannot open: No such file or directory");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(io_Expected, WriteRecordingToAnOutputReturnsTheWriteError) {
  TempDir dir;
  const std::string path = dir.file("r.csv");
  Recording rec;
  rec.layout = RecordingLayout::make(3);
  Sample s;
  s.ax = 0.1;
  s.ay = 0.2;
  s.az = 0.9;
  for (int i = 0; i < 100000; ++i) {
    s.t = 1.0 * i;
    rec.push_back(s);
  }
  FileSizeLimit limit(64 * 1024);
  ASSERT_TRUE(limit.ok());
  AtomicOutput out = ok(AtomicOutput::open(path));
  const Expected<void> w = write_recording(out, rec);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(w.error().message(), path + ": cannot write: File too large");
  EXPECT_EQ(out.state().error().message(), w.error().message());
  EXPECT_FALSE(out.commit().ok());
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace accelcal::io
