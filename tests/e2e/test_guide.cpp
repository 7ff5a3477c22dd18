// SPDX-License-Identifier: MIT
// accelcal guide, end to end on the simulated device: an unattended session
// reaches the target and agrees with the truth; a device that never keeps
// still, a device that fails and Ctrl-C each stop without a calibration;
// the prompts a person reads are pinned by a snapshot.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "accelcal/calibration/pose_guidance.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/recording.hpp"
#include "guide_text.hpp"
#include "tool_test.hpp"

namespace {

using accelcal_e2e::ok;
using accelcal_e2e::Outcome;
using accelcal_e2e::slurp;

class Guide : public accelcal_e2e::ToolTest {};

// The error/sigma column of the summary's parameter rows.
std::vector<double> error_over_sigma(const std::string& out) {
  std::vector<double> z;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("  bias_", 0) != 0 && line.rfind("  scale_", 0) != 0) continue;
    z.push_back(std::stod(line.substr(line.find_last_of(' ') + 1)));
  }
  return z;
}

TEST_F(Guide, UnattendedSessionReachesTheTarget) {
  for (const char* device : {"sim", "sim:mpu6050", "sim:lis3dh"}) {
    SCOPED_TRACE(device);
    std::filesystem::remove(path("cal.json"));
    const Outcome r = run(std::string("guide --device ") + device + " --yes --out cal.json");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("target reached"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Pose 1: "), std::string::npos);
    const auto z = error_over_sigma(r.out);
    ASSERT_EQ(z.size(), 6u) << r.out;
    for (double v : z) EXPECT_LT(std::abs(v), 4.0) << r.out;
    const accelcal::io::CalibrationFile cal =
        ok(accelcal::io::read_calibration(path("cal.json").string()));
    EXPECT_EQ(cal.method, "gravity-norm");
    EXPECT_GE(cal.poses, 12);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(cal.three.bias_sigma[i], 1e-3);
      EXPECT_LE(cal.three.scale_sigma[i], 1e-3 * cal.three.scale[i]);
    }
    ASSERT_TRUE(cal.extra.contains("session"));
    const double seconds = cal.extra["session"]["device_seconds"].get<double>();
    EXPECT_GT(seconds, 10.0);
    EXPECT_LT(seconds, 90.0);
    EXPECT_NE(r.out.find("s of device time"), std::string::npos);
  }
}

TEST_F(Guide, RecordKeepsTheRawRecording) {
  const Outcome r = run("guide --device sim --yes --out cal.json --record rec.csv --seed 4");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rec = ok(accelcal::io::read_recording(path("rec.csv").string()));
  EXPECT_GT(rec.size(), 2000u);
  EXPECT_EQ(rec.axes(), 3);
  EXPECT_NEAR(rec.t[1] - rec.t[0], 0.01, 1e-9);  // the chip's 100 Hz
  EXPECT_NE(slurp(path("rec.csv")).find("# accelcal guide --device sim"), std::string::npos);
}

TEST_F(Guide, ADeviceThatNeverKeepsStill) {
  write("cal.json", "keep me");
  const Outcome r = run("guide --device sim --sim-restless --yes --out cal.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("did not keep still"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no calibration written"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(path("cal.json")), "keep me");
}

TEST_F(Guide, ADeviceThatFailsMidSession) {
  const Outcome r =
      run("guide --device sim --sim-faults hang:12 --yes --out cal.json --record rec.csv");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("sim:adxl345"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no calibration written"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("cal.json")));
  EXPECT_FALSE(std::filesystem::exists(path("rec.csv")));
  const auto rec = ok(accelcal::io::read_recording(path("rec.csv.partial").string()));
  EXPECT_GT(rec.size(), 1000u);
}

// The recording's disk fills up: exit 4, no calibration, the recording so
// far a valid one.
TEST_F(Guide, AFullDiskStopsWithAValidRecord) {
  const Outcome r =
      run_with_file_limit("guide --device sim --yes --out cal.json --record rec.csv", 50);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no calibration written"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("cal.json")));
  EXPECT_FALSE(std::filesystem::exists(path("rec.csv")));
  const auto rec = ok(accelcal::io::read_recording(path("rec.csv.partial").string()));
  EXPECT_GT(rec.size(), 100u);
}

// An axis stuck at its full scale (stiction) from the start: every pose
// reads it, none is kept, and after three the session stops with exit 3 and
// says why; the recording says where the readings pin.
TEST_F(Guide, AnAxisAtItsFullScaleIsNeverUsed) {
  write("cal.json", "keep me");
  const Outcome r =
      run("guide --device sim --sim-faults stuck:0 --yes --out cal.json --record rec.csv");
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("not used: x at its full scale (+1.99609) in "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("3 poses read at the full scale of +-2 g"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--range"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no calibration written"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("measured (pose"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(path("cal.json")), "keep me");
  const auto rec = ok(accelcal::io::read_recording(path("rec.csv.partial").string()));
  ASSERT_TRUE(rec.full_scale.has_value());
  EXPECT_EQ(rec.full_scale->low, -2.0);
  EXPECT_EQ(rec.full_scale->high, 511.0 / 256.0);  // ADXL345 full resolution, 10 bits
  EXPECT_EQ(rec.ax.back(), 511.0 / 256.0);
}

TEST_F(Guide, InterruptWritesNoCalibration) {
  EXPECT_EQ(run_and_interrupt("guide --device sim --realtime --yes --out cal.json", 2500), 130);
  const std::string err = slurp(path("err.txt"));
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("no calibration written"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(path("cal.json")));
}

// The instructions for all 26 orientations, as a person reads them. A change
// of wording shows here; rewrite the snapshot with ACCELCAL_UPDATE_SNAPSHOTS=1.
TEST(GuideText, PromptsSnapshot) {
  std::string all;
  int n = 0;
  for (const auto& c : accelcal::calibration::cube_orientations()) {
    all += accelcal::tool::placement_instruction(++n, c) + "\n";
  }
  all +=
      accelcal::tool::live_reading(Eigen::Vector3d(0.02, -0.01, 0.99), Eigen::Vector3d::UnitZ()) +
      "\n";
  const std::string file =
      std::string(ACCELCAL_SOURCE_DIR) + "/tests/e2e/snapshots/guide_prompts.txt";
  if (std::getenv("ACCELCAL_UPDATE_SNAPSHOTS") != nullptr) {
    std::ofstream(file, std::ios::binary) << all;
  }
  EXPECT_EQ(slurp(file), all) << "the prompts changed: check them, then rerun with "
                                 "ACCELCAL_UPDATE_SNAPSHOTS=1 to accept";
}

}  // namespace
