// SPDX-License-Identifier: MIT
// accelcal capture, end to end: the real drivers against the simulated
// chips through the built tool; the recording calibrates to the simulated
// sensor's truth; faults give exit 4 and a valid OUT.partial; a capture that
// fails before its first sample leaves nothing; an existing OUT is never
// touched by a failure.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "../support/effort.hpp"
#include "accelcal/io/recording.hpp"
#include "tool_test.hpp"

namespace {

using accelcal_e2e::ok;
using accelcal_e2e::Outcome;
using accelcal_e2e::slurp;

class Capture : public accelcal_e2e::ToolTest {};

// Every chip and every way of reading it: the capture calibrates, and the
// calibration agrees with the truth the simulated device was built from.
TEST_F(Capture, EveryChipAndReadModeCalibratesToTheTruth) {
  // Every capture is checked; where the effort is reduced (emulated and
  // sanitized runs) only one read mode per chip is also calibrated, each
  // calibration costing a hundred captures.
  const bool calibrate_all = accelcal::test::test_effort() >= 1.0;
  int combination = 0;
  for (const char* chip : {"adxl345", "mpu6050", "lis3dh"}) {
    for (const char* mode : {"edge", "poll", "fifo"}) {
      SCOPED_TRACE(std::string(chip) + " " + mode);
      const bool calibrate = calibrate_all || combination % 4 == 0;  // the diagonal
      ++combination;
      const Outcome c = run(std::string("capture --device sim:") + chip +
                            " --rate 100 --seconds 130 --out rec.csv --truth truth.json "
                            "--read-mode " +
                            mode);
      ASSERT_EQ(c.code, 0) << c.err;
      EXPECT_NE(c.err.find("13000 samples"), std::string::npos) << c.err;
      const auto rec = ok(accelcal::io::read_recording(path("rec.csv").string()));
      ASSERT_EQ(rec.size(), 13000u);
      // The chip's own clock: 10 ms apart (FIFO times follow from it too).
      EXPECT_NEAR(rec.t[1000] - rec.t[999], 0.01, 1e-3);
      EXPECT_EQ(rec.has(accelcal::io::Column::kTempC), std::string(chip) == "mpu6050");
      if (!calibrate) continue;
      const Outcome cal = run("calibrate --input rec.csv --out cal.json --truth truth.json --json");
      ASSERT_EQ(cal.code, 0) << cal.err;
      const auto j = nlohmann::json::parse(cal.out);
      EXPECT_GE(j["poses"].get<int>(), 15);
      EXPECT_LT(j["max_error_over_sigma"].get<double>(), 4.0) << cal.out;
    }
  }
}

TEST_F(Capture, RawWritesCounts) {
  ASSERT_EQ(run("capture --device sim --rate 50 --seconds 2 --raw --out raw.csv").code, 0);
  const auto rec = ok(accelcal::io::read_recording(path("raw.csv").string()));
  ASSERT_EQ(rec.size(), 100u);
  for (std::size_t i = 0; i < rec.size(); ++i) {
    EXPECT_EQ(rec.az[i], std::round(rec.az[i]));
  }
  // At rest z up: about 256 counts per g at full resolution.
  EXPECT_NEAR(rec.az[50], 256.0, 20.0);
  EXPECT_NE(slurp(path("raw.csv")).find("# unit: counts"), std::string::npos);
}

// A write error (a full disk; here a file size limit): exit 4, OUT not
// created, OUT.partial a valid recording of the samples the message says
// it kept, cut at a row.
TEST_F(Capture, WriteErrorKeepsAValidPartial) {
  const Outcome c =
      run_with_file_limit("capture --device sim --rate 100 --seconds 60 --out rec.csv", 50);
  EXPECT_EQ(c.code, 4) << c.err;
  EXPECT_NE(c.err.find("rec.csv"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("File too large"), std::string::npos) << c.err;
  EXPECT_FALSE(std::filesystem::exists(path("rec.csv")));
  const std::size_t at = c.err.find("kept ");
  ASSERT_NE(at, std::string::npos) << c.err;
  const unsigned long kept = std::stoul(c.err.substr(at + 5));
  EXPECT_GT(kept, 100u);
  EXPECT_LT(kept, 6000u);
  const auto rec = ok(accelcal::io::read_recording(path("rec.csv.partial").string()));
  EXPECT_EQ(rec.size(), kept);
  EXPECT_LE(std::filesystem::file_size(path("rec.csv.partial")), 50u * 512u);
}

// A fault after samples have arrived: exit 4 naming the device, OUT left as
// it was, OUT.partial a valid recording of what came before the fault.
TEST_F(Capture, FaultsStopWithExit4AndKeepAValidPartial) {
  for (const char* fault : {"hang:5", "reset:5", "drdy-dead:5", "nack:800", "nack-burst:800"}) {
    SCOPED_TRACE(fault);
    write("out.csv", "keep me");
    const Outcome r = run(std::string("capture --device sim --rate 100 --seconds 20 --out out.csv "
                                      "--sim-faults ") +
                          fault);
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("sim:adxl345"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("out.csv.partial"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(path("out.csv")), "keep me");
    ASSERT_TRUE(std::filesystem::exists(path("out.csv.partial")));
    const auto rec = ok(accelcal::io::read_recording(path("out.csv.partial").string()));
    EXPECT_GT(rec.size(), 100u);
    EXPECT_LT(rec.size(), 2000u);
    std::filesystem::remove(path("out.csv.partial"));
  }
  const Outcome reset =
      run("capture --device sim --rate 100 --seconds 20 --out out.csv "
          "--sim-faults reset:5");
  EXPECT_NE(reset.err.find("lost its configuration"), std::string::npos) << reset.err;
}

// The recording says where the chip's readings pin, and calibrate leaves
// out the poses that reached it: here the x axis sticks at its full scale
// from 100 s on (stiction), and the poses before still calibrate to the
// truth; told to ignore the full scale, calibrate uses them all.
TEST_F(Capture, PosesAtTheFullScaleAreNotCalibrated) {
  for (const char* chip : {"adxl345", "mpu6050", "lis3dh"}) {
    SCOPED_TRACE(chip);
    const Outcome c = run(std::string("capture --device sim:") + chip +
                          " --rate 100 --seconds 130 --out rec.csv --truth truth.json "
                          "--sim-faults stuck:100");
    ASSERT_EQ(c.code, 0) << c.err;
    const auto rec = ok(accelcal::io::read_recording(path("rec.csv").string()));
    ASSERT_TRUE(rec.full_scale.has_value());
    EXPECT_NEAR(rec.full_scale->high, 2.0, 0.005);
    EXPECT_NEAR(rec.full_scale->low, -2.0, 0.005);
    EXPECT_EQ(rec.ax.back(), rec.full_scale->high);
    EXPECT_LT(rec.ax[5000], rec.full_scale->high);
    const Outcome cal = run("calibrate --input rec.csv --out cal.json --truth truth.json --json");
    ASSERT_EQ(cal.code, 0) << cal.err;
    EXPECT_NE(cal.err.find("ax at its full scale (+"), std::string::npos) << cal.err;
    EXPECT_NE(cal.err.find("a larger range would measure it"), std::string::npos) << cal.err;
    EXPECT_NE(cal.err.find("poses read at the full scale ("), std::string::npos) << cal.err;
    const auto j = nlohmann::json::parse(cal.out);
    EXPECT_LT(j["max_error_over_sigma"].get<double>(), 4.0) << cal.out;
    const auto file = nlohmann::json::parse(slurp(path("cal.json")));
    for (const auto& p : file["pose_list"]) EXPECT_LT(p["t_end"].get<double>(), 100.0) << p;
    EXPECT_EQ(file["full_scale"][1].get<double>(), rec.full_scale->high);
    const Outcome blind = run("calibrate --input rec.csv --out all.json --full-scale none --json");
    // Blind to the full scale, the pinned poses go in: the fit takes them
    // (more poses) or finds them inconsistent (exit 3, said in its own words,
    // without the solver's log).
    EXPECT_TRUE(blind.code == 0 || blind.code == 3) << blind.err;
    EXPECT_EQ(blind.err.find("full scale"), std::string::npos) << blind.err;
    EXPECT_EQ(blind.err.find("InitGoogleLogging"), std::string::npos) << blind.err;
    EXPECT_EQ(blind.err.find("covariance_impl"), std::string::npos) << blind.err;
    if (blind.code == 0) {
      const auto all = nlohmann::json::parse(slurp(path("all.json")));
      EXPECT_GT(all["pose_list"].size(), file["pose_list"].size());
    } else {
      EXPECT_NE(blind.err.find("error: "), std::string::npos) << blind.err;
    }
  }
}

// Nothing arrived: no output at all, and the message says why.
TEST_F(Capture, FailureBeforeTheFirstSampleLeavesNothing) {
  Outcome r =
      run("capture --device sim --rate 100 --seconds 5 --out out.csv "
          "--sim-faults identity:0x12");
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.err.find("identity register reads 0x12, not the adxl345's 0xE5"), std::string::npos)
      << r.err;
  r = run("capture --device sim:lis3dh --rate 100 --seconds 5 --out out.csv --sim-faults hang:0");
  EXPECT_EQ(r.code, 4) << r.err;
  r = run("capture --device sim --rate 100 --seconds 5 --out out.csv --sim-faults drdy-dead:0");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("no sample arrived"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("out.csv")));
  EXPECT_FALSE(std::filesystem::exists(path("out.csv.partial")));
}

// Hardware that is not there: exit 4 naming the device path; bad specs and
// options: exit 2.
TEST_F(Capture, MissingHardwareAndBadSpecs) {
  Outcome r = run("capture --device adxl345:i2c:/dev/i2c-97 --rate 100 --seconds 1 --out o.csv");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("/dev/i2c-97"), std::string::npos) << r.err;
  r = run("capture --device lis3dh:spi:/dev/spidev7.3 --rate 100 --seconds 1 --out o.csv");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("/dev/spidev7.3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("o.csv")));
  for (const char* bad : {"--device bmi160:i2c:/dev/i2c-1", "--device mpu6050:spi:/dev/spidev0.0",
                          "--device adxl345:i2c:/dev/i2c-1:0x99", "--device sim:nothing",
                          "--device sim --drdy /dev/gpiochip0:17", "--device sim --range 3",
                          "--device sim --sim-faults melt:3", "--device sim --rate 100000"}) {
    SCOPED_TRACE(bad);
    const std::string args =
        std::string("capture ") + bad +
        (std::string(bad).find("--rate") == std::string::npos ? " --rate 100" : "") +
        " --seconds 1 --out o.csv";
    r = run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(path("o.csv")));
}

// Ctrl-C: the capture stops, says what it kept, and OUT.partial is valid.
TEST_F(Capture, InterruptKeepsThePartial) {
  EXPECT_EQ(run_and_interrupt("capture --device sim --rate 100 --seconds 600 --realtime --out "
                              "live.csv",
                              1500),
            130);
  const std::string err = slurp(path("err.txt"));
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("live.csv.partial"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(path("live.csv")));
  const auto rec = ok(accelcal::io::read_recording(path("live.csv.partial").string()));
  EXPECT_GT(rec.size(), 50u);  // about 1.5 s at 100 Hz, paced by the wall clock
  EXPECT_LT(rec.size(), 1000u);
}

}  // namespace
