// SPDX-License-Identifier: MIT
// accelcal on recordings as users have them (docs/contract.md, "Recordings
// in other layouts"): a simulated recording rewritten with other column
// names, metadata lines, no t column, a sample index, rows grouped out of
// time order, must calibrate exactly as its contract-layout twin does; and
// the real recordings in ../shared/real load through the tool.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../support/real_data.hpp"
#include "accelcal/io/recording.hpp"
#include "tool_test.hpp"

namespace {

using accelcal_e2e::ok;
using accelcal_e2e::Outcome;
using accelcal_e2e::slurp;
namespace io = accelcal::io;

constexpr double kRate = 100.0;  // simulate's default

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// Two calibration JSONs alike but for "source" (the input's name).
::testing::AssertionResult same_calibration(const std::string& got, const std::string& want) {
  nlohmann::json a = nlohmann::json::parse(got, nullptr, false);
  nlohmann::json b = nlohmann::json::parse(want, nullptr, false);
  if (!a.is_object() || !b.is_object()) return ::testing::AssertionFailure() << "not JSON objects";
  a.erase("source");
  b.erase("source");
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key) || a[key] != value)
      return ::testing::AssertionFailure()
             << "'" << key << "': " << (a.contains(key) ? a[key].dump() : "missing")
             << " instead of " << value.dump();
  }
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "extra keys: " << a.dump();
  return ::testing::AssertionSuccess();
}

class InputLayouts : public accelcal_e2e::ToolTest {
 protected:
  // A simulated recording (preset), and its contract-layout twin
  // "contract.csv": t = row / rate exactly, the axes only, so that the pose
  // finding and the fit see the same numbers as in every rewritten layout.
  void simulate(const std::string& preset) {
    const Outcome s = run("simulate --preset " + preset + " --seed 5 --out sim.csv");
    ASSERT_EQ(s.code, 0) << s.err;
    rec_ = ok(io::read_recording(path("sim.csv").string()));
    ASSERT_GT(rec_.size(), 1000u);
    write_layout("contract.csv", "", axis_names(), "t",
                 [](std::size_t i) { return num(static_cast<double>(i) / kRate); });
    reference_ = calibrate("contract.csv", "");
  }

  std::vector<std::string> axis_names() const {
    if (rec_.axes() == 3) return {"ax", "ay", "az"};
    if (rec_.axes() == 2) return {"ax", "az"};
    return {"ax"};
  }

  // Writes `name`: `preamble`, then a header with `time` (if not empty) and
  // the axes as `axes` (x[, y], z order), every row's time from `time_of`.
  // `extra` columns (constant values) go after, `order` permutes the rows.
  void write_layout(const std::string& name, const std::string& preamble,
                    const std::vector<std::string>& axes, const std::string& time,
                    const std::function<std::string(std::size_t)>& time_of,
                    const std::vector<std::string>& extra = {},
                    const std::vector<std::size_t>& order = {}) const {
    std::string text = preamble;
    std::string header = time;
    for (const std::string& a : axes) header += (header.empty() ? "" : ",") + a;
    for (const std::string& e : extra) header += "," + e;
    text += header + "\n";
    for (std::size_t k = 0; k < rec_.size(); ++k) {
      const std::size_t i = order.empty() ? k : order[k];
      std::string row = time.empty() ? "" : time_of(i) + ",";
      row += num(rec_.ax[i]);
      if (rec_.axes() == 3) row += "," + num(rec_.ay[i]);
      if (rec_.axes() >= 2) row += "," + num(rec_.az[i]);
      for (std::size_t e = 0; e < extra.size(); ++e) row += extra[e] == "part" ? ",p" : ",0.5";
      text += row + "\n";
    }
    write(name, text);
  }

  // The calibration JSON `calibrate` writes for `input` with `options`.
  std::string calibrate(const std::string& input, const std::string& options) {
    const Outcome r = run("calibrate --input " + input + " " + options + " --out cal.json");
    last_err_ = r.err;
    EXPECT_EQ(r.code, 0) << input << " " << options << "\n" << r.err;
    return slurp(path("cal.json"));
  }

  io::Recording rec_;
  std::string reference_;
  std::string last_err_;
};

TEST_F(InputLayouts, RateAliasesGyroscopeAndMetadata) {
  simulate("mems-3axis");
  write_layout("logger.csv", "Fs,100\nLogging Type,0\nWaiting time,3\n",
               {"acc_x", "acc_y", "acc_z"}, "", nullptr, {"gx", "gy", "gz"});
  EXPECT_TRUE(same_calibration(calibrate("logger.csv", "--rate 100"), reference_));
  EXPECT_TRUE(contains(last_err_, "note: logger.csv:4: skipped 3 lines before the header"))
      << last_err_;
  EXPECT_TRUE(contains(last_err_, "note: logger.csv:4: reading acc_x, acc_y, acc_z as ax, ay, az"))
      << last_err_;
  EXPECT_TRUE(contains(last_err_, "ignoring unknown columns 'gx', 'gy', 'gz'")) << last_err_;
  EXPECT_TRUE(same_calibration(calibrate("logger.csv", "--rate 100 --skip-lines 3"), reference_));
}

TEST_F(InputLayouts, SampleIndexWithRowsGroupedOutOfOrder) {
  simulate("mems-3axis");
  // The last third first (as in a file grouped by part).
  const std::size_t n = rec_.size();
  std::vector<std::size_t> order;
  for (std::size_t i = 2 * n / 3; i < n; ++i) order.push_back(i);
  for (std::size_t i = 0; i < 2 * n / 3; ++i) order.push_back(i);
  write_layout(
      "grouped.csv", "", {"AccX", "AccY", "AccZ"}, "samples",
      [](std::size_t i) { return std::to_string(i); }, {"part", "gyr_x"}, order);
  EXPECT_TRUE(
      same_calibration(calibrate("grouped.csv", "--time-column samples --rate 100"), reference_));
  EXPECT_TRUE(contains(last_err_, "time goes backwards")) << last_err_;
  EXPECT_TRUE(contains(last_err_, "sorted the rows by time")) << last_err_;
}

TEST_F(InputLayouts, ColumnsTimeInSecondsAndSkipLines) {
  simulate("mems-3axis");
  write_layout("named.csv", "logger v1.2\nboard 7, rev B\n", {"A", "B", "C"}, "time_s",
               [](std::size_t i) { return num(static_cast<double>(i) / kRate); });
  EXPECT_TRUE(same_calibration(
      calibrate("named.csv", "--time-column time_s --columns A,B,C --skip-lines 2"), reference_));
}

TEST_F(InputLayouts, TwoAxesByColumnsAndByAlias) {
  simulate("study-2axis");
  write_layout("two.csv", "", {"X_raw", "Z_raw"}, "", nullptr);  // no time column
  EXPECT_TRUE(
      same_calibration(calibrate("two.csv", "--rate 100 --columns X_raw,Z_raw"), reference_));
  write_layout("two_alias.csv", "", {"accel_x", "accel_z"}, "n",
               [](std::size_t i) { return std::to_string(i); });
  EXPECT_TRUE(
      same_calibration(calibrate("two_alias.csv", "--time-column n --rate 100"), reference_));
}

TEST_F(InputLayouts, ApplyAndReportTakeTheSameOptions) {
  simulate("mems-3axis");
  ASSERT_EQ(run("calibrate --input contract.csv --out cal.json").code, 0);
  write_layout("logger.csv", "Fs,100\n", {"acc_x", "acc_y", "acc_z"}, "", nullptr, {"gx"});
  Outcome a = run("apply --cal cal.json --input contract.csv --out want.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  a = run("apply --cal cal.json --input logger.csv --rate 100 --out got.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(slurp(path("got.csv")), slurp(path("want.csv")));  // t as computed
  EXPECT_TRUE(contains(a.err, "note: logger.csv:2: skipped 1 lines")) << a.err;
  const Outcome r = run("report --cal cal.json --input logger.csv --rate 100 --out r.html");
  EXPECT_EQ(r.code, 0) << r.err;
  const Outcome f = run("fit-transient --input logger.csv --rate 100 --from 0 --to 2 --out f.json");
  EXPECT_NE(f.code, 2) << f.err;  // the input is read; whether it swings is the fit's matter
}

TEST_F(InputLayouts, RefusalsNameTheWayOut) {
  write("no_time.csv", "acc_x,acc_y,acc_z\n0,0,1\n");
  Outcome r = run("calibrate --input no_time.csv --out cal.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "error: no_time.csv:1: no 't' column")) << r.err;
  EXPECT_TRUE(contains(r.err, "--rate")) << r.err;
  write("both.csv", "t,ax,acc_x,ay,az\n0,0,0,0,1\n");
  r = run("calibrate --input both.csv --out cal.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "'ax', 'acc_x' both look like the x axis")) << r.err;
  EXPECT_TRUE(contains(r.err, "--columns")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("cal.json")));
  r = run("calibrate --input no_time.csv --rate 0 --out cal.json");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run("calibrate --input no_time.csv --rate 1 --columns a,b,c,d --out cal.json");
  EXPECT_EQ(r.code, 2) << r.err;
}

// --- the real recordings, through the tool ------------------------------

using accelcal::test::real_dir;

// A 3-axis calibration that changes nothing: apply then shows what was read.
const char* const kIdentity =
    R"({"format": "accelcal-calibration", "version": 1, "axes": 3, "method": "gravity-norm",
"residual_rms": 0, "poses": 9, "samples_used": 9, "bias": [0, 0, 0],
"bias_sigma": [0, 0, 0], "scale": [1, 1, 1], "scale_sigma": [0, 0, 0],
"correction": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]})";

class RealRecordings : public accelcal_e2e::ToolTest {
 protected:
  // `accelcal apply` on a real file: exit 0 and one output row per sample.
  void expect_reads(const std::string& file, const std::string& options, std::size_t rows,
                    const std::string& first_row) {
    write("identity.json", kIdentity);
    const Outcome r = run("apply --cal identity.json --input '" + (real_dir() / file).string() +
                          "' " + options + " --out out.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string out = slurp(path("out.csv"));
    EXPECT_EQ(static_cast<std::size_t>(std::count(out.begin(), out.end(), '\n')), rows + 2)
        << "a comment, the header and the rows";
    EXPECT_TRUE(contains(out, "\n" + first_row)) << out.substr(0, 300);
  }
};

TEST_F(RealRecordings, Mpu6050) {
  ACCELCAL_NEED_REAL_DATA();
  expect_reads("mpu6050_tomisuarez2_calibration.csv", "--rate 100", 10245,
               "t,gx,gy,gz,roll_deg,pitch_deg,theta_deg,phi_deg\n0,-12.0000000,-812.0000000,"
               "15032.0000000,");
  expect_reads("mpu6050_tomisuarez2_calibration.csv", "--rate 100 --skip-lines 4", 10245,
               "0.01,-208.0000000,-828.0000000,14796.0000000,");
}

TEST_F(RealRecordings, ImucalAnnotatedSession) {
  ACCELCAL_NEED_REAL_DATA();
  // apply streams: the file's order, with t = samples / 204.8.
  expect_reads("imucal_annotated_session.csv", "--time-column samples --rate 204.8", 9414,
               "5.01953125,-2052.0000000,-28.0000000,-73.0000000,");
}

TEST_F(RealRecordings, ImucalFerrarisSession) {
  ACCELCAL_NEED_REAL_DATA();
  expect_reads("imucal_ferraris_session.csv", "--time-column n_samples --rate 102.4", 10376,
               "0,10.3321143,-0.5795947,0.5173242,");
}

}  // namespace
