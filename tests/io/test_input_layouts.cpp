// SPDX-License-Identifier: MIT
// Recordings as users have them (docs/contract.md, "Recordings in other
// layouts"): time from a rate or an index column, axis aliases, --columns,
// metadata lines before the header, rows out of time order; and the real
// recordings in ../shared/real when that folder is there.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "../support/real_data.hpp"
#include "accelcal/io/recording.hpp"
#include "io_test_util.hpp"

namespace accelcal::io {
namespace {

using test::expect_input_error;
using test::ok;

Recording parse(const std::string& text, const ReadOptions& o = {}) {
  return ok(parse_recording(text, "rec.csv", o));
}

ReadOptions rate(double hz) {
  ReadOptions o;
  o.rate = hz;
  return o;
}

ReadOptions time_column(const std::string& name, std::optional<double> hz = std::nullopt) {
  ReadOptions o;
  o.time_column = name;
  o.rate = hz;
  return o;
}

ReadOptions columns(std::vector<std::string> names) {
  ReadOptions o;
  o.columns = std::move(names);
  return o;
}

void expect_refused(const std::string& text, const ReadOptions& o, long long line,
                    const std::string& needle) {
  const std::string msg = expect_input_error(parse_recording(text, "rec.csv", o), line, needle);
  if (line > 0 && !msg.empty()) {
    EXPECT_EQ(msg.rfind("rec.csv:" + std::to_string(line) + ": ", 0), 0u) << msg;
  }
}

// --- time -------------------------------------------------------------------

TEST(io_InputLayouts, RateGivesTheRowTime) {
  const Recording r = parse("ax,ay,az\n1,2,3\n# c\n\n4,5,6\n7,8,9\n", rate(100));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r.has(Column::kT));
  EXPECT_EQ(r.t, (std::vector<double>{0.0, 1.0 / 100, 2.0 / 100}));
  EXPECT_EQ(r.ay, (std::vector<double>{2, 5, 8}));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "rec.csv:1: t = row index / 100 Hz (first row at 0)");
}

TEST(io_InputLayouts, NoTimeWithoutRateNamesRate) {
  expect_refused("ax,ay,az\n1,2,3\n", {}, 1, "no 't' column");
  expect_refused("acc_x\n1\n", {}, 1, "give --rate HZ");
}

TEST(io_InputLayouts, RateBesideATColumnIsRefused) {
  expect_refused("t,ax\n0,1\n", rate(100), 1, "--rate is for recordings without one");
}

TEST(io_InputLayouts, BadRateIsRefused) {
  expect_refused("ax\n1\n", rate(0), 0, "--rate must be a positive number");
  expect_refused("ax\n1\n", rate(-5), 0, "--rate must be a positive number");
}

TEST(io_InputLayouts, TimeColumnInSeconds) {
  const Recording r = parse("time_s,ax,t\n0.5,1,9\n0.75,2,8\n", time_column("time_s"));
  EXPECT_EQ(r.t, (std::vector<double>{0.5, 0.75}));
  EXPECT_EQ(r.layout.unknown_columns, std::vector<std::string>{"t"});  // not the time now
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "rec.csv:1: t = time_s (seconds)");
}

TEST(io_InputLayouts, TimeColumnAsSampleIndexWithRate) {
  const Recording r = parse("n,acc_x\n10,1\n11,2\n", time_column("n", 4.0));
  EXPECT_EQ(r.t, (std::vector<double>{2.5, 2.75}));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "rec.csv:1: reading acc_x as ax; t = n / 4 Hz");
}

TEST(io_InputLayouts, MissingTimeColumnIsRefused) {
  expect_refused("n,ax\n1,2\n", time_column("samples"), 1,
                 "no column 'samples' (named by --time-column); the header has 'n', 'ax'");
}

// --- axis aliases -----------------------------------------------------------

TEST(io_InputLayouts, AliasTable) {
  const std::vector<std::vector<std::string>> names = {
      {"ax", "ay", "az"},
      {"acc_x", "acc_y", "acc_z"},
      {"accel_x", "accel_y", "accel_z"},
      {"accx", "accy", "accz"},
      {"AccX", "AccY", "AccZ"},
      {"ACC_X", "ACC_Y", "ACC_Z"},
      {"a_x", "a_y", "a_z"},
      {"x", "y", "z"},
      {"X", "Y", "Z"},
      {"AcX", "AcY", "AcZ"},
      {"accelerometer_x", "accelerometer_y", "accelerometer_z"},
      {"Acceleration X (m/s^2)", "Acceleration Y (m/s^2)", "Acceleration Z (m/s^2)"},
      {"acc-x [g]", "acc-y [g]", "acc-z [g]"},
      {"Accel.X", "Accel.Y", "Accel.Z"},
  };
  for (const auto& n : names) {
    // z, x, y in the file: the names, not the order, say which axis is which.
    const std::string text = "t," + n[2] + "," + n[0] + "," + n[1] + "\n0,3,1,2\n";
    const Recording r = parse(text);
    ASSERT_EQ(r.axes(), 3) << text;
    EXPECT_EQ(r.ax, std::vector<double>{1}) << text;
    EXPECT_EQ(r.ay, std::vector<double>{2}) << text;
    EXPECT_EQ(r.az, std::vector<double>{3}) << text;
    EXPECT_TRUE(r.warnings.empty()) << text;
  }
}

TEST(io_InputLayouts, GyroscopeAndApplyOutputAreNeverAxes) {
  for (const char* name :
       {"gx",  "gy",    "gz",    "GX",   "g_x",      "gyr_x",       "gyro_x", "gyroscope_x",
        "GyX", "gyrx",  "mag_x", "mx",   "roll_deg", "phi_deg",     "t",      "temp_c",
        "",    "accel", "xx",    "axis", "ax_raw",   "linear_acc_x"}) {
    EXPECT_FALSE(axis_from_alias(name).has_value()) << name;
  }
  EXPECT_EQ(axis_from_alias("acc_y"), Column::kAy);
  EXPECT_EQ(axis_from_alias(" Z "), Column::kAz);
}

TEST(io_InputLayouts, GyroscopeBesideTheAccelerometer) {
  // The MPU-6050 logger's header: gx.. is its gyroscope.
  const Recording r = parse("ax,ay,az,gx,gy,gz\n-12,-812,15032,-447,156,-86\n", rate(100));
  ASSERT_EQ(r.axes(), 3);
  EXPECT_EQ(r.ax, std::vector<double>{-12});
  EXPECT_EQ(r.az, std::vector<double>{15032});
  ASSERT_EQ(r.warnings.size(), 1u);  // one line for all ignored columns
  EXPECT_EQ(r.warnings[0], "rec.csv:1: ignoring unknown columns 'gx', 'gy', 'gz'");
}

TEST(io_InputLayouts, ApplyOutputIsNotARecording) {
  expect_refused("t,gx,gy,gz,roll_deg,pitch_deg,theta_deg,phi_deg\n0,0,0,1,0,0,0,0\n", {}, 1,
                 "no axis column");
}

TEST(io_InputLayouts, AliasesPickTheModelToo) {
  EXPECT_EQ(parse("t,acc_x\n0,1\n").axes(), 1);
  EXPECT_EQ(parse("t,acc_z,acc_x\n0,1,2\n").axes(), 2);
  expect_refused("t,acc_x,acc_y\n0,1,2\n", {}, 1, "the axis columns 'acc_x', 'acc_y' fit no model");
}

TEST(io_InputLayouts, AmbiguousAxisIsRefused) {
  expect_refused("t,ax,acc_x,ay,az\n0,1,2,3,4\n", {}, 1,
                 "the columns 'ax', 'acc_x' both look like the x axis: name the axis columns "
                 "with --columns");
  expect_refused("t,ax,Ax\n0,1,2\n", {}, 1, "'ax', 'Ax' both look like the x axis");
  expect_refused("t,z,acc_z,AccZ,ax\n0,1,2,3,4\n", {}, 1, "'z', 'acc_z', 'AccZ' all look like");
}

TEST(io_InputLayouts, MappingNoteOnlyWhenNamesDiffer) {
  const Recording r = parse("t,acc_x,acc_y,acc_z\n0,1,2,3\n");
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "rec.csv:1: reading acc_x, acc_y, acc_z as ax, ay, az");
  EXPECT_TRUE(parse("t,ax,ay,az,pose\n0,1,2,3,0\n").notes.empty());
}

TEST(io_InputLayouts, TextColumnsAreIgnored) {
  const Recording r = parse("label,t,acc_x,comment\nstill,0,1,hello world\nmoving,1,2,\n");
  EXPECT_EQ(r.ax, (std::vector<double>{1, 2}));
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], "rec.csv:1: ignoring unknown columns 'label', 'comment'");
}

// --- --columns --------------------------------------------------------------

TEST(io_InputLayouts, ColumnsNameTheAxes) {
  const Recording three = parse("t,c,b,a,acc_x\n0,3,2,1,9\n", columns({"a", "b", "c"}));
  ASSERT_EQ(three.axes(), 3);
  EXPECT_EQ(three.ax, std::vector<double>{1});
  EXPECT_EQ(three.ay, std::vector<double>{2});
  EXPECT_EQ(three.az, std::vector<double>{3});
  EXPECT_EQ(three.layout.unknown_columns, std::vector<std::string>{"acc_x"});  // overridden
  ASSERT_EQ(three.notes.size(), 1u);
  EXPECT_EQ(three.notes[0], "rec.csv:1: reading a, b, c as ax, ay, az");

  const Recording two = parse("t,ax,ay,az\n0,1,2,3\n", columns({"ax", "az"}));
  ASSERT_EQ(two.axes(), 2);
  EXPECT_EQ(two.az, std::vector<double>{3});
  EXPECT_EQ(two.layout.unknown_columns, std::vector<std::string>{"ay"});
  EXPECT_TRUE(two.notes.empty());  // the contract's own names

  const Recording one = parse("t,volts\n0,1.5\n", columns({"volts"}));
  ASSERT_EQ(one.axes(), 1);
  EXPECT_EQ(one.ax, std::vector<double>{1.5});
}

TEST(io_InputLayouts, ColumnsResolveAnAmbiguity) {
  const Recording r = parse("t,ax,acc_x\n0,1,2\n", columns({"acc_x"}));
  EXPECT_EQ(r.ax, std::vector<double>{2});
}

TEST(io_InputLayouts, ColumnsMayNameWhatAliasesNeverTake) {
  // An explicit choice: e.g. re-checking apply's calibrated output.
  const Recording r = parse("t,gx,gy,gz\n0,0,0,1\n", columns({"gx", "gy", "gz"}));
  EXPECT_EQ(r.axes(), 3);
}

TEST(io_InputLayouts, BadColumnsAreRefused) {
  expect_refused("t,a,b\n0,1,2\n", columns({"a", "q"}), 1,
                 "no column 'q' (named by --columns); the header has 't', 'a', 'b'");
  expect_refused("t,a,b\n0,1,2\n", columns({"t", "a"}), 1, "'t' is the time column, not an axis");
  expect_refused("t,a\n0,1\n", columns({"a", "a"}), 0, "--columns names 'a' twice");
  expect_refused("t,a\n0,1\n", columns({"a", "b", "c", "d"}), 0, "1, 2 or 3 axis columns");
}

// --- header after metadata --------------------------------------------------

const char* const kMetadata =
    "Fs,100\nLogging Type,0\nInitialization time,36.5\nWaiting time,3\n"
    "ax,ay,az,gx,gy,gz\n-12,-812,15032,-447,156,-86\n-208,-828,14796,-398,132,-63\n";

TEST(io_InputLayouts, HeaderFoundAfterMetadata) {
  const Recording r = parse(kMetadata, rate(100));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.ax, (std::vector<double>{-12, -208}));
  EXPECT_EQ(r.t, (std::vector<double>{0.0, 0.01}));
  ASSERT_EQ(r.notes.size(), 2u);
  EXPECT_EQ(r.notes[0],
            "rec.csv:5: skipped 4 lines before the header (--skip-lines 4 says so explicitly)");
  EXPECT_EQ(r.warnings, std::vector<std::string>{"rec.csv:5: ignoring unknown columns 'gx', 'gy', "
                                                 "'gz'"});
}

TEST(io_InputLayouts, LinesStillCountAfterMetadata) {
  expect_refused(std::string(kMetadata) + "1,2,oops,4,5,6\n", rate(100), 8,
                 "column 'az': 'oops' is not a number");
  // A header after metadata must be followed by a row that fits it.
  expect_refused("meta,1\nt,ax\n0,1,2\n", {}, 2,
                 "the line after this header is not a row of numbers: '0,1,2'");
}

TEST(io_InputLayouts, MetadataThatLooksLikeAHeader) {
  // "name,x" names an axis (x) but no time; "t,ax" then has numbers after it.
  const Recording r = parse("name,x\nunit,g\nt,ax\n0,1\n");
  EXPECT_EQ(r.ax, std::vector<double>{1});
  ASSERT_FALSE(r.notes.empty());
  EXPECT_EQ(r.notes[0].rfind("rec.csv:3: skipped 2 lines", 0), 0u) << r.notes[0];
  // After metadata, a header followed by a line of text is not the one.
  const Recording later = parse("device,v2\nt,ax\nsensor,abc\nt,ax\n0,1\n");
  EXPECT_EQ(later.ax, std::vector<double>{1});
  EXPECT_EQ(later.notes[0].rfind("rec.csv:4: skipped 3 lines", 0), 0u) << later.notes[0];
  // A usable first line is the header, as the contract says: no search.
  expect_refused("t,ax\nsensor,abc\nt,ax\n0,1\n", {}, 2, "column 't': 'sensor' is not a number");
}

TEST(io_InputLayouts, NoHeaderAnywhereKeepsTheFirstProblem) {
  expect_refused("0,1,2\n1,2,3\n", {}, 1, "no header: the first line '0,1,2' is data");
  // Without --rate, the line that named axes says what is missing.
  expect_refused(kMetadata, {}, 5, "no 't' column (time in seconds); the header has 'ax', 'ay'");
}

TEST(io_InputLayouts, SkipLines) {
  ReadOptions o = rate(100);
  o.skip_lines = 4;
  const Recording r = parse(kMetadata, o);
  EXPECT_EQ(r.size(), 2u);
  EXPECT_EQ(r.az, (std::vector<double>{15032, 14796}));
  ASSERT_EQ(r.notes.size(), 1u);  // no note about skipping: it was asked for
  o.skip_lines = 0;               // no search: the first line must be the header
  expect_refused(kMetadata, o, 1, "no axis column");
  o.skip_lines = 3;
  expect_refused(kMetadata, o, 4, "no axis column");
  o.skip_lines = 20;
  expect_refused(kMetadata, o, 7, "--skip-lines 20 skips the whole file (it has 7 lines)");
  o.skip_lines = -1;
  expect_refused(kMetadata, o, 0, "--skip-lines must not be negative");
}

// --- time order -------------------------------------------------------------

// Rows grouped by a text column, the sample index giving the time order.
const char* const kGrouped =
    "part,samples,acc_x\n"
    "z,3,30\n"
    "z,4,40\n"
    "x,1,10\n"
    "x,2,20\n"
    "x,3,31\n";

TEST(io_InputLayouts, RowsAreSortedByTheTimeColumn) {
  const Recording r = parse(kGrouped, time_column("samples", 2.0));
  EXPECT_EQ(r.t, (std::vector<double>{0.5, 1.0, 1.5, 1.5, 2.0}));
  EXPECT_EQ(r.ax, (std::vector<double>{10, 20, 30, 31, 40}));  // stable: 30 before 31
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_EQ(r.warnings[0], "rec.csv:1: ignoring unknown column 'part'");
  EXPECT_EQ(r.warnings[1],
            "rec.csv:4: time goes backwards (t = 0.5 after t = 2): sorted the rows by time (rows "
            "with equal times keep the file's order)");
}

TEST(io_InputLayouts, StreamingKeepsTheFileOrder) {
  RecordingReader reader =
      ok(RecordingReader::from_string(kGrouped, "rec.csv", time_column("samples", 2.0)));
  std::vector<double> ax;
  Sample s;
  while (ok(reader.next(s))) ax.push_back(s.ax);
  EXPECT_EQ(ax, (std::vector<double>{30, 40, 10, 20, 31}));
  ASSERT_TRUE(reader.time_reversal().has_value());
  EXPECT_EQ(reader.time_reversal()->line, 4);
  EXPECT_EQ(reader.time_reversal()->t, 0.5);
  EXPECT_EQ(reader.time_reversal()->previous, 2.0);
  ASSERT_EQ(reader.warnings().size(), 2u);
  EXPECT_NE(reader.warnings()[1].find("kept in the file's order"), std::string::npos);
}

TEST(io_InputLayouts, ContractTimeStillMustNotDecrease) {
  expect_refused("t,ax\n1,1\n0,1\n", {}, 3, "time goes backwards: t = 0 after t = 1");
  // Named explicitly, even 't' may be out of order.
  EXPECT_EQ(parse("t,ax\n1,1\n0,2\n", time_column("t")).ax, (std::vector<double>{2, 1}));
}

// --- the real recordings ----------------------------------------------------

// ../shared/real beside the source tree: present for CI and the team, not
// in a user's clone. Missing, the tests skip; in CI (CI=true) they fail.
using accelcal::test::real_dir;

TEST(io_InputLayouts, RealMpu6050WithMetadataAndGyroscope) {
  ACCELCAL_NEED_REAL_DATA();
  const std::string path = (real_dir() / "mpu6050_tomisuarez2_calibration.csv").string();
  for (const bool skip : {false, true}) {
    ReadOptions o = rate(100);
    if (skip) o.skip_lines = 4;
    const Recording r = ok(read_recording(path, o));
    ASSERT_EQ(r.axes(), 3);
    EXPECT_EQ(r.size(), 10245u);  // 10250 lines: 4 of metadata, the header
    EXPECT_EQ(r.t[0], 0.0);
    EXPECT_EQ(r.t[1], 0.01);
    EXPECT_EQ(r.ax[0], -12);
    EXPECT_EQ(r.ay[0], -812);
    EXPECT_EQ(r.az[0], 15032);
    EXPECT_EQ(r.ax.back(), 8636);
    EXPECT_EQ(r.layout.unknown_columns, (std::vector<std::string>{"gx", "gy", "gz"}));
  }
}

TEST(io_InputLayouts, RealImucalAnnotatedSessionGroupedByPart) {
  ACCELCAL_NEED_REAL_DATA();
  const std::string path = (real_dir() / "imucal_annotated_session.csv").string();
  const ReadOptions o = time_column("samples", 204.8);
  // In the file's order: the first row is x_a's sample 1028.
  RecordingReader reader = ok(RecordingReader::open(path, o));
  Sample first;
  ASSERT_TRUE(ok(reader.next(first)));
  EXPECT_EQ(first.t, 1028 / 204.8);
  EXPECT_EQ(first.ax, -2052.0);
  EXPECT_EQ(first.ay, -28.0);
  EXPECT_EQ(first.az, -73.0);
  const Recording r = ok(read_recording(path, o));
  EXPECT_EQ(r.size(), 9414u);
  for (std::size_t i = 1; i < r.size(); ++i) ASSERT_LE(r.t[i - 1], r.t[i]) << i;
  EXPECT_EQ(r.t.front(), 0.0);
  EXPECT_EQ(r.t.back(), 9413 / 204.8);
  EXPECT_EQ(r.layout.unknown_columns,
            (std::vector<std::string>{"part", "gyr_x", "gyr_y", "gyr_z"}));
}

TEST(io_InputLayouts, RealImucalFerrarisSession) {
  ACCELCAL_NEED_REAL_DATA();
  const std::string path = (real_dir() / "imucal_ferraris_session.csv").string();
  const Recording r = ok(read_recording(path, time_column("n_samples", 102.4)));
  ASSERT_EQ(r.axes(), 3);
  EXPECT_EQ(r.size(), 10376u);
  EXPECT_EQ(r.t[0], 0.0);
  EXPECT_EQ(r.t[1], 1 / 102.4);
  EXPECT_EQ(r.ax[0], 10.332114257812501);  // acc_x, after the gyroscope columns
  EXPECT_EQ(r.ay[0], -0.5795947265625);
  EXPECT_EQ(r.az[0], 0.51732421875);
  EXPECT_TRUE(r.warnings.size() == 1u) << "only the ignored gyroscope columns";
}

}  // namespace
}  // namespace accelcal::io
