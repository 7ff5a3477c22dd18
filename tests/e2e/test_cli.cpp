// SPDX-License-Identifier: MIT
// Runs the accelcal executable as a user or a script would and checks what
// the contract promises: formats, exit codes, error shapes, safe outputs,
// and calibrations that agree with the simulator's truth within their σ.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "accelcal/crc32.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/recording.hpp"
#include "tool_test.hpp"

namespace fs = std::filesystem;

namespace {

using accelcal_e2e::ok;
using accelcal_e2e::Outcome;
using accelcal_e2e::slurp;

class Cli : public accelcal_e2e::ToolTest {};

TEST_F(Cli, VersionAndHelp) {
  Outcome r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("accelcal 0."), std::string::npos) << r.out;
  r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
  EXPECT_NE(r.out.find("calibrate"), std::string::npos);
  r = run("calibrate --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--gravity"), std::string::npos);
}

TEST_F(Cli, BadUsageIsExit2) {
  Outcome r = run("calibrate --out x.json");  // --input missing
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  r = run("no-such-subcommand");
  EXPECT_EQ(r.code, 2);
  r = run("simulate --out a.csv --preset nope");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("mems-3axis"), std::string::npos) << "lists the presets: " << r.err;
  EXPECT_FALSE(fs::exists(path("a.csv")));
}

// Option values are checked while parsing, before any file is read: each bad
// value is exit 2 with "--NAME: must be ..." naming what was given.
TEST_F(Cli, BadOptionValuesAreNamedBeforeAnythingIsRead) {
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"--method fit", "--method: must be auto, known-orientation or gravity-norm, not 'fit'"},
      {"--temperature warm", "--temperature: must be auto, on or off, not 'warm'"},
      {"--gravity=-9.8", "--gravity: must be a positive number, not '-9.8'"},
      {"--gravity inf", "--gravity: must be a positive number, not 'inf'"},
      {"--target-mg 0", "--target-mg: must be a positive number, not '0'"},
      {"--fixture-error-deg=-1", "--fixture-error-deg: must be auto or a number >= 0, not '-1'"},
      {"--full-scale 2:1", "--full-scale: must be G (readings pin at +-G), LOW:HIGH or none"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const Outcome r = run(std::string("calibrate --input missing.csv --out x.json ") + c.args);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("missing.csv"), std::string::npos) << "read before the check: " << r.err;
  }
  const struct {
    const char* command;
    const char* message;
  } others[] = {
      {"simulate --out a.csv --mode loose", "--mode: must be fixture or free, not 'loose'"},
      {"guide --device sim --out g.json --max-poses 9",
       "--max-poses: must be 12 to 200 (12: 3 more than the 9 parameters"},
      {"guide --device sim --out g.json --target-bias-mg=-1",
       "--target-bias-mg: must be a positive number, not '-1'"},
      {"capture --device sim --out c.csv --seconds 1e9",
       "--seconds: must be positive (at most a week), not '1e9'"},
      {"capture --device sim --out c.csv --range 3", "--range: must be 2, 4, 8 or 16, not '3'"},
      {"guide --device sim --out g.json --read-mode irq",
       "--read-mode: must be auto, edge, poll or fifo, not 'irq'"},
  };
  for (const auto& c : others) {
    SCOPED_TRACE(c.command);
    const Outcome r = run(c.command);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(path("g.json")));
  EXPECT_FALSE(fs::exists(path("c.csv")));
  for (const char* ok : {"--temperature off", "--gravity 9.80665", "--fixture-error-deg 0.5",
                         "--method gravity-norm", "--full-scale none"}) {
    SCOPED_TRACE(ok);
    const Outcome good = run(std::string("calibrate --input missing.csv --out x.json ") + ok);
    EXPECT_NE(good.err.find("missing.csv"), std::string::npos) << "valid, so the file is read";
  }
}

// simulate -> calibrate for each model on a fixture: every parameter within
// 4σ of the truth (a 1-in-15000 chance per parameter if the σ are honest).
class FixtureCalibration : public Cli, public ::testing::WithParamInterface<const char*> {};

TEST_P(FixtureCalibration, RecoversTheTruthWithinItsSigma) {
  const std::string preset = GetParam();
  Outcome r = run("simulate --preset " + preset + " --mode fixture --seed 5 --out rec.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(path("rec.truth.json")));
  r = run("calibrate --input rec.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("+-"), std::string::npos) << r.out;

  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  const auto truth = ok(accelcal::io::read_calibration(path("rec.truth.json").string()));
  EXPECT_EQ(cal.method, "known-orientation");
  EXPECT_GE(cal.poses, 8);
  EXPECT_GT(cal.samples_used, 1000);
  EXPECT_GT(cal.residual_rms, 0.0);
  EXPECT_LT(cal.residual_rms, 0.005);
  auto check = [](const char* name, double v, double s, double t) {
    EXPECT_GT(s, 0.0) << name;
    EXPECT_LT(std::abs(v - t), 4.0 * s) << name << " = " << v << " +- " << s << ", truth " << t;
  };
  if (cal.axes == 1) {
    check("a", cal.one.a, cal.one.a_sigma, truth.one.a);
    check("b", cal.one.b, cal.one.b_sigma, truth.one.b);
  } else if (cal.axes == 2) {
    const auto &c = cal.two, &t = truth.two;
    check("a_x", c.a_x, c.a_x_sigma, t.a_x);
    check("b_x", c.b_x, c.b_x_sigma, t.b_x);
    check("alpha_deg", c.alpha_deg, c.alpha_deg_sigma, t.alpha_deg);
    check("a_z", c.a_z, c.a_z_sigma, t.a_z);
    check("b_z", c.b_z, c.b_z_sigma, t.b_z);
    check("beta_deg", c.beta_deg, c.beta_deg_sigma, t.beta_deg);
  } else {
    for (int i = 0; i < 3; ++i) {
      check("bias", cal.three.bias[i], cal.three.bias_sigma[i], truth.three.bias[i]);
      check("scale", cal.three.scale[i], cal.three.scale_sigma[i], truth.three.scale[i]);
    }
    EXPECT_LT((cal.three.correction - truth.three.correction).cwiseAbs().maxCoeff(), 2e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, FixtureCalibration,
                         ::testing::Values("study-1axis", "study-2axis", "mems-3axis"));

// Held by hand, orientations unknown: the gravity-norm method. Bias and
// scale do not depend on the frame convention, so they compare with the truth.
TEST_F(Cli, FreeCalibrationRecoversBiasAndScale) {
  ASSERT_EQ(run("simulate --preset mems-3axis --mode free --no-pose-column --glitch-rate 0.003 "
                "--seed 12 --out rec.csv")
                .code,
            0);
  const Outcome r = run("calibrate --input rec.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  const auto truth = ok(accelcal::io::read_calibration(path("rec.truth.json").string()));
  EXPECT_EQ(cal.method, "gravity-norm");
  EXPECT_EQ(cal.poses, 20);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(cal.three.bias[i] - truth.three.bias[i]), 4.0 * cal.three.bias_sigma[i]);
    EXPECT_LT(std::abs(cal.three.scale[i] - truth.three.scale[i]), 4.0 * cal.three.scale_sigma[i]);
    // The frame convention: correction is upper triangular.
    for (int j = 0; j < i; ++j) EXPECT_EQ(cal.three.correction(i, j), 0.0);
  }
}

TEST_F(Cli, FixtureWithoutPoseColumnIsSegmentedByItself) {
  ASSERT_EQ(
      run("simulate --preset mems-3axis --mode fixture --no-pose-column --seed 8 --glitch-rate "
          "0.003 --out rec.csv")
          .code,
      0);
  const Outcome r = run("calibrate --input rec.csv --out cal.json --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  const auto truth = ok(accelcal::io::read_calibration(path("rec.truth.json").string()));
  EXPECT_EQ(cal.poses, 14);  // six faces and eight corners, each found once
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(cal.three.bias[i] - truth.three.bias[i]), 4.0 * cal.three.bias_sigma[i]);
    EXPECT_LT(std::abs(cal.three.scale[i] - truth.three.scale[i]), 4.0 * cal.three.scale_sigma[i]);
  }
}

// A 2-axis sensor turned by hand (no phi_deg): the ellipse fit, alpha = 0 by
// convention, so its beta is the truth's beta − alpha.
TEST_F(Cli, TwoAxisWithoutAnglesUsesTheEllipse) {
  ASSERT_EQ(run("simulate --preset study-2axis --out two.csv --seed 4").code, 0);
  const Outcome r = run("calibrate --input two.csv --out two.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("two.json").string()));
  const auto truth = ok(accelcal::io::read_calibration(path("two.truth.json").string()));
  EXPECT_EQ(cal.method, "gravity-norm");
  EXPECT_EQ(cal.two.alpha_deg, 0.0);
  EXPECT_LT(std::abs(cal.two.beta_deg - (truth.two.beta_deg - truth.two.alpha_deg)),
            4.0 * cal.two.beta_deg_sigma);
  EXPECT_LT(std::abs(cal.two.a_x - truth.two.a_x), 4.0 * cal.two.a_x_sigma);
  EXPECT_LT(std::abs(cal.two.b_z - truth.two.b_z), 4.0 * cal.two.b_z_sigma);
  EXPECT_NE(cal.extra.dump().find("alpha = 0 by convention"), std::string::npos);
}

// Temperature terms, the fixture's error, the per-sample residuals and the
// pose guidance, through the tool.
TEST_F(Cli, KnownOrientationFitsDriftAndWritesResiduals) {
  ASSERT_EQ(run("simulate --preset mems-3axis --mode fixture --seed 3 --temp-drift 0.2 "
                "--bias-tc 0.0005 --out tc.csv")
                .code,
            0);
  const Outcome r = run(
      "calibrate --input tc.csv --out tc.json --truth tc.truth.json --residuals res.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"k_x", "k_y", "k_z"}) {
    const auto& p = j["parameters"][k];
    EXPECT_LT(std::abs(p["value"].get<double>() - 0.0005), 4.0 * p["sigma"].get<double>()) << k;
  }
  EXPECT_LT(j["max_error_over_sigma"].get<double>(), 4.0);
  EXPECT_EQ(j["next_orientations"].size(), 3u);
  EXPECT_GE(j["poses_to_target"].get<int>(), 0);
  const auto cal = ok(accelcal::io::read_calibration(path("tc.json").string()));
  EXPECT_TRUE(cal.extra["temperature"].contains("bias_per_c"));
  // The simulator's fixture is off by ~0.05 deg per pose: estimated, not ignored.
  EXPECT_TRUE(cal.extra["fixture_error_estimated"].get<bool>());
  EXPECT_GT(cal.extra["fixture_error_prior_deg"].get<double>(), 0.01);
  EXPECT_LT(cal.extra["fixture_error_prior_deg"].get<double>(), 0.2);
  // ... and what is left along gravity, where no orientation error reaches,
  // is noise: the fixture explains the scatter, and the summary says so.
  EXPECT_EQ(cal.extra["scatter_explained_by"].get<std::string>(), "fixture error");
  EXPECT_GT(cal.extra["scatter_other_dof"].get<double>(), 0.0);
  const Outcome text = run("calibrate --input tc.csv --out tc2.json");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("the fixture, or a tilt left in the pose means, explains it"),
            std::string::npos)
      << text.out;

  // One residual row per sample of the used poses, in g.
  std::ifstream in(path("res.csv"));
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("# ", 0), 0u);
  std::getline(in, line);
  EXPECT_EQ(line, "t,pose,res_x,res_y,res_z");
  long long n = 0;
  double ss = 0.0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (int col = 0; std::getline(ls, cell, ','); ++col) {
      if (col >= 2) ss += std::stod(cell) * std::stod(cell);
    }
    ++n;
  }
  // Every sample of the used poses: those behind the means and the glitches
  // the robust means ignored (their residuals show them).
  EXPECT_EQ(n, cal.samples_used + j["glitches_dropped"].get<long long>());
  const double rms = std::sqrt(ss / (3.0 * static_cast<double>(n)));
  EXPECT_GT(rms, 0.0005);
  EXPECT_LT(rms, 0.05);

  // Options out of domain are bad usage.
  EXPECT_EQ(run("calibrate --input tc.csv --out x.json --fixture-error-deg lots").code, 2);
  EXPECT_EQ(run("calibrate --input tc.csv --out x.json --temperature maybe").code, 2);
  EXPECT_EQ(run("calibrate --input tc.csv --out x.json --target-mg 0").code, 2);
  EXPECT_FALSE(fs::exists(path("x.json")));
}

// Held by hand while warming up: the fixture-free fit takes the drift too.
TEST_F(Cli, GravityNormFitsTheDrift) {
  ASSERT_EQ(run("simulate --preset mems-3axis --seed 5 --poses 24 --temp-drift 0.15 --bias-tc "
                "0.0005 --out warm.csv")
                .code,
            0);
  const Outcome r =
      run("calibrate --input warm.csv --out warm.json --truth warm.truth.json --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "gravity-norm");
  ASSERT_TRUE(j["parameters"].contains("k_x")) << r.out;
  EXPECT_LT(j["max_error_over_sigma"].get<double>(), 4.0) << r.out;
  const Outcome off = run("calibrate --input warm.csv --out warm2.json --temperature off --json");
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_FALSE(nlohmann::json::parse(off.out)["parameters"].contains("k_x"));

  // apply removes the drift at each row's temp_c: the settled poses' |g|
  // stays at 1 g over the warm-up, where the bias of one temperature leaves
  // the drift (0.5 mg/C over about 20 C) in the norm.
  // RMS over the poses of the settled samples' mean |g| - 1 (the noise
  // averages out; what is left is the calibration's error).
  auto norm_rms = [&](const std::string& cal, const std::string& rec) {
    const Outcome a = run("apply --cal " + cal + " --input " + rec + " --out applied.csv");
    EXPECT_EQ(a.code, 0) << a.err;
    const auto in = ok(accelcal::io::read_recording(path(rec).string()));
    std::istringstream lines(slurp(path("applied.csv")));
    std::string line;
    do std::getline(lines, line);
    while (!line.empty() && line[0] == '#');
    std::map<int, std::pair<double, int>> poses;
    std::size_t row = 0;
    while (std::getline(lines, line)) {
      std::istringstream f(line);
      std::string field;
      std::vector<double> v;
      while (std::getline(f, field, ',')) v.push_back(std::stod(field));
      // From 1.5 s into each 4 s pose (100 Hz) to just before its end.
      const bool settled = row >= 150 && row + 20 < in.size() && in.pose[row] >= 0 &&
                           in.pose[row - 150] == in.pose[row] && in.pose[row + 20] == in.pose[row];
      if (settled) {
        auto& p = poses[static_cast<int>(in.pose[row])];
        p.first += std::sqrt(v[1] * v[1] + v[2] * v[2] + v[3] * v[3]) - 1.0;
        ++p.second;
      }
      ++row;
    }
    double sum = 0.0;
    for (const auto& [pose, acc] : poses) sum += std::pow(acc.first / acc.second, 2.0);
    EXPECT_GE(poses.size(), 20u);
    return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(poses.size(), 1)));
  };
  const double with_drift = norm_rms("warm.json", "warm.csv");
  EXPECT_LT(with_drift, 0.3e-3);  // the 0.13 mg noise floor of 230 samples a pose
  // The same recording without temp_c: the drift cannot be applied (the
  // bias of the reference temperature leaves up to 0.5 mg/C x 20 C in the
  // norm), and apply says so.
  const auto in = ok(accelcal::io::read_recording(path("warm.csv").string()));
  std::string csv = "t,ax,ay,az,pose\n";
  for (std::size_t i = 0; i < in.size(); ++i) {
    csv += std::to_string(in.t[i]) + "," + std::to_string(in.ax[i]) + "," +
           std::to_string(in.ay[i]) + "," + std::to_string(in.az[i]) + "," +
           std::to_string(static_cast<int>(in.pose[i])) + "\n";
  }
  write("cold.csv", csv);
  const Outcome cold = run("apply --cal warm.json --input cold.csv --out cold_out.csv");
  EXPECT_EQ(cold.code, 0) << cold.err;
  EXPECT_NE(cold.err.find("have no temp_c"), std::string::npos) << cold.err;
  EXPECT_GT(norm_rms("warm.json", "cold.csv"), 5.0 * with_drift);
}

// A progress bar on stderr when it is a terminal (run under script(1), which
// gives the command a pseudo-terminal), and nothing of the sort otherwise.
TEST_F(Cli, ProgressBarOnlyOnATerminal) {
  ASSERT_EQ(
      run("simulate --preset mems-3axis --mode fixture --rate 1000 --seed 2 --out big.csv").code,
      0);
  const Outcome cal = run("calibrate --input big.csv --out big.json");
  ASSERT_EQ(cal.code, 0) << cal.err;
  EXPECT_EQ(cal.err.find('\r'), std::string::npos) << cal.err;
  const Outcome plain = run("apply --cal big.json --input big.csv --out out.csv");
  ASSERT_EQ(plain.code, 0);
  EXPECT_EQ(plain.err.find('\r'), std::string::npos);
  const std::string tty = "script -q -e -c \"" + std::string(ACCELCAL_TOOL_COMMAND) +
                          " apply --cal big.json --input big.csv --out out2.csv\" typescript";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + tty + " >/dev/null").c_str()), 0);
  const std::string seen = slurp(path("typescript"));
  // Each draw erases the line first (ESC [ K), and the bar is erased at the end.
  EXPECT_NE(seen.find("\r\033[Kapply ["), std::string::npos) << seen;
  EXPECT_NE(seen.find("%"), std::string::npos) << seen;
  EXPECT_NE(seen.find("%\r\033[K"), std::string::npos) << seen;
  EXPECT_EQ(slurp(path("out.csv")), slurp(path("out2.csv")));  // the bar is not in the data
}

// apply: one row per input row, the contract's columns, and calibrated
// readings that match the fixture's known orientation in the still poses.
TEST_F(Cli, ApplyWritesTheContractColumnsForEachModel) {
  struct Case {
    const char* preset;
    const char* header;
  } cases[] = {{"study-1axis", "t,gx,alpha_deg"},
               {"study-2axis", "t,gx,gz,phi_deg"},
               {"mems-3axis", "t,gx,gy,gz,roll_deg,pitch_deg,theta_deg,phi_deg"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.preset);
    ASSERT_EQ(
        run(std::string("simulate --preset ") + c.preset + " --mode fixture --seed 3 --out rec.csv")
            .code,
        0);
    ASSERT_EQ(run("calibrate --input rec.csv --out cal.json").code, 0);
    const Outcome r = run("apply --cal cal.json --input rec.csv --out out.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    std::istringstream lines(slurp(path("out.csv")));
    std::string line;
    do std::getline(lines, line);
    while (!line.empty() && line[0] == '#');
    EXPECT_EQ(line, c.header);
    const auto in = ok(accelcal::io::read_recording(path("rec.csv").string()));
    std::size_t rows = 0;
    double worst = 0.0;
    while (std::getline(lines, line)) {
      ASSERT_LT(rows, in.size());
      // The last second of each pose is settled: calibrated = known ideal.
      const bool settled = in.pose[rows] >= 0 && rows + 100 < in.size() &&
                           in.pose[rows + 100] == in.pose[rows] && rows >= 300 &&
                           in.pose[rows - 300] == in.pose[rows];
      std::istringstream f(line);
      std::string field;
      std::vector<double> v;
      while (std::getline(f, field, ',')) v.push_back(std::stod(field));
      EXPECT_EQ(v[0], in.t[rows]);
      if (settled) {
        if (in.axes() == 1)
          worst = std::max(worst,
                           std::abs(v[1] - std::cos(in.angle_deg[rows] * 3.14159265358979 / 180)));
        if (in.axes() == 2)
          worst =
              std::max(worst, std::abs(v[2] - std::cos(in.phi_deg[rows] * 3.14159265358979 / 180)));
        if (in.axes() == 3)
          worst = std::max({worst, std::abs(v[1] - in.ref_x[rows]), std::abs(v[2] - in.ref_y[rows]),
                            std::abs(v[3] - in.ref_z[rows])});
      }
      ++rows;
    }
    EXPECT_EQ(rows, in.size());
    // 2 mg noise per sample: 6σ plus the fixture's 0.05° placement error.
    EXPECT_LT(worst, 0.015);
  }
}

TEST_F(Cli, ApplyRefusesABadCalibrationAndWritesNothing) {
  ASSERT_EQ(run("simulate --preset mems-3axis --mode fixture --out rec.csv").code, 0);
  ASSERT_EQ(run("calibrate --input rec.csv --out cal.json").code, 0);
  std::string json = slurp(path("cal.json"));
  const std::string key = "\"version\": 1";
  ASSERT_NE(json.find(key), std::string::npos);
  write("newer.json", std::string(json).replace(json.find(key), key.size(), "\"version\": 2"));
  write("out.csv", "keep me");
  Outcome r = run("apply --cal newer.json --input rec.csv --out out.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: newer.json", 0), 0u) << r.err;
  EXPECT_EQ(slurp(path("out.csv")), "keep me");
  write("truncated.json", json.substr(0, json.size() / 2));
  r = run("apply --cal truncated.json --input rec.csv --out new.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(path("new.csv")));
  // A 1-axis calibration on a 3-axis recording.
  ASSERT_EQ(run("simulate --preset study-1axis --mode fixture --out one.csv").code, 0);
  ASSERT_EQ(run("calibrate --input one.csv --out one.json").code, 0);
  r = run("apply --cal one.json --input rec.csv --out new.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(path("new.csv")));
}

// A blob with a correct CRC whose parameters are no calibration (a = 0,
// a < 0), and rows a calibration cannot turn into a finite reading: exit 2
// naming the file (and the line), and nothing written.
TEST_F(Cli, ApplyRefusesWhatDoesNotCalibrate) {
  for (float a : {0.0f, -1.0f}) {
    std::uint8_t blob[20] = {0x41, 0x43, 0x41, 0x4C, 20, 0, 1, 1};  // "ACAL", 20 bytes, v1, 1 axis
    const float params[2] = {a, 0.01f};
    std::memcpy(blob + 8, params, sizeof params);  // little-endian host
    const std::uint32_t crc = accelcal::crc32(blob, 16);
    for (int i = 0; i < 4; ++i) blob[16 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    write("zero.bin", std::string(reinterpret_cast<const char*>(blob), sizeof blob));
    const Outcome r = run("apply --blob zero.bin --out zero.json");
    EXPECT_EQ(r.code, 2) << a << ": " << r.err;
    EXPECT_NE(r.err.find("zero.bin: the blob holds no usable calibration"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("zero.json")));
  }
  // A drift so large that a row's temperature sends the reading to infinity.
  ASSERT_EQ(run("simulate --preset study-1axis --mode fixture --out one.csv").code, 0);
  ASSERT_EQ(run("calibrate --input one.csv --out one.json").code, 0);
  nlohmann::json j = nlohmann::json::parse(slurp(path("one.json")));
  j["temperature"] = {{"reference_c", 25.0}, {"bias_per_c", {1e300}}};
  write("one.json", j.dump());
  write("hot.csv", "t,ax,temp_c\n0,0.5,25\n0.01,0.5,1e10\n");
  const Outcome r = run("apply --cal one.json --input hot.csv --out hot_out.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("hot.csv:3: this reading does not calibrate to a finite value"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(path("hot_out.csv")));
}

TEST_F(Cli, BlobRoundTripAndCorruptBlobRefused) {
  ASSERT_EQ(run("simulate --preset mems-3axis --mode fixture --out rec.csv").code, 0);
  ASSERT_EQ(run("calibrate --input rec.csv --out cal.json").code, 0);
  Outcome r = run("apply --cal cal.json --blob cal.bin");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(fs::file_size(path("cal.bin")), 60u);
  r = run("apply --blob cal.bin --out back.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = ok(accelcal::io::read_calibration(path("cal.json").string()));
  const auto b = ok(accelcal::io::read_calibration(path("back.json").string()));
  EXPECT_EQ(b.method, "from-blob");
  // Stored as IEEE-754 binary32: equal to float precision.
  EXPECT_LT((a.three.correction - b.three.correction).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((a.three.bias - b.three.bias).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((a.three.scale - b.three.scale).cwiseAbs().maxCoeff(), 1e-6);

  std::string bytes = slurp(path("cal.bin"));
  bytes[20] = static_cast<char>(bytes[20] ^ 0x10);
  write("bad.bin", bytes);
  r = run("apply --blob bad.bin --out bad.json");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("bad.json")));
}

// fit-transient on the study's one-axis swing f1 = -0.22·e^(-0.2t)·sin(1.2t)
// around X_static = 0.93083 (its X1), with 2 mg noise: the contract's keys,
// amplitude > 0 (so phase = π for the study's negative amplitude).
TEST_F(Cli, FitTransientRecoversTheStudysSwing) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::string csv = "t,ax\n";
  for (int i = 0; i < 3000; ++i) {
    const double t = 0.01 * i;
    const double f1 = -0.22 * std::exp(-0.2 * t) * std::sin(1.2 * t);
    csv += std::to_string(t) + "," + std::to_string(0.93083 - f1 + noise(rng)) + "\n";
  }
  write("swing.csv", csv);
  Outcome r = run("fit-transient --input swing.csv --out fit.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(path("fit.json")));
  for (const char* key : {"amplitude", "damping", "omega", "phase", "offset"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    ASSERT_TRUE(j.contains(std::string(key) + "_sigma")) << key;
  }
  ASSERT_TRUE(j.contains("residual_rms"));
  EXPECT_NEAR(j["amplitude"].get<double>(), 0.22, 0.02 * 0.22);
  EXPECT_NEAR(j["damping"].get<double>(), 0.2, 0.02 * 0.2);
  EXPECT_NEAR(j["omega"].get<double>(), 1.2, 0.02 * 1.2);
  EXPECT_NEAR(std::abs(j["phase"].get<double>()), 3.14159265358979, 0.05);
  EXPECT_LE(j["phase"].get<double>(), 3.14159265358979);
  EXPECT_GT(j["phase"].get<double>(), -3.14159265358979);
  EXPECT_LT(std::abs(j["offset"].get<double>() - 0.93083), 3.0 * j["offset_sigma"].get<double>());

  // A still segment has no swing: exit 3, and no output.
  r = run("fit-transient --input swing.csv --from 29 --to 29.99 --out still.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(fs::exists(path("still.json")));
  r = run("fit-transient --input swing.csv --from 5 --to 1 --out x.json");
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cli, SimulateIsReproducibleAndFollowsTheRecordingFormat) {
  ASSERT_EQ(run("simulate --preset study-2axis --mode fixture --seed 9 --out a.csv").code, 0);
  ASSERT_EQ(run("simulate --preset study-2axis --mode fixture --seed 9 --out b.csv").code, 0);
  ASSERT_EQ(run("simulate --preset study-2axis --mode fixture --seed 10 --out c.csv").code, 0);
  // The data, not the comments (which name each run's truth file).
  auto data = [&](const char* name) {
    std::istringstream in(slurp(path(name)));
    std::string line, out;
    while (std::getline(in, line))
      if (line.empty() || line[0] != '#') out += line + "\n";
    return out;
  };
  EXPECT_TRUE(data("a.csv") == data("b.csv")) << "same seed, different recordings";
  EXPECT_FALSE(data("a.csv") == data("c.csv")) << "different seeds, same recording";
  const auto rec = ok(accelcal::io::read_recording(path("a.csv").string()));
  EXPECT_EQ(rec.axes(), 2);
  EXPECT_TRUE(rec.has(accelcal::io::Column::kPhiDeg));
  EXPECT_FALSE(rec.has(accelcal::io::Column::kAy));
  EXPECT_TRUE(rec.warnings.empty());
}

TEST_F(Cli, SimulateToStdoutNeedsATruthPath) {
  Outcome r = run("simulate --preset study-1axis --out -");
  EXPECT_EQ(r.code, 2);
  r = run("simulate --preset study-1axis --out - --truth t.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("# accelcal simulate", 0), 0u);
  EXPECT_TRUE(fs::exists(path("t.json")));
}

TEST_F(Cli, CalibrateReadsStdinAndWritesStdout) {
  ASSERT_EQ(run("simulate --preset study-1axis --mode fixture --out rec.csv").code, 0);
  const Outcome r = run("calibrate --input - --out - --json", slurp(path("rec.csv")));
  ASSERT_EQ(r.code, 0) << r.err;
  // stdout holds the calibration JSON followed by the JSON summary.
  EXPECT_NE(r.out.find("\"format\": \"accelcal-calibration\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"parameters\""), std::string::npos) << r.out;
}

TEST_F(Cli, UndeterminedIsExit3AndWritesNothing) {
  // Six hand-held poses: the gravity-norm fit has 9 unknowns.
  ASSERT_EQ(run("simulate --out few.csv --poses 6 --seed 4").code, 0);
  write("cal.json", "keep me");
  Outcome r = run("calibrate --input few.csv --out cal.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u);
  EXPECT_NE(r.err.find("add poses with"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(path("cal.json")), "keep me");

  // A 1-axis sensor without known angles: gravity alone fixes nothing.
  ASSERT_EQ(run("simulate --preset study-1axis --out one.csv --seed 4").code, 0);
  r = run("calibrate --input one.csv --out one.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("angle_deg"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("one.json")));

  // A 3-axis fixture turned about one axis only: the x column of M is unseen.
  std::string rows = "t,ax,ay,az,pose,ref_x,ref_y,ref_z\n";
  for (int p = 0; p < 8; ++p) {
    const double a = p * 3.14159265358979 / 4.0;
    for (int k = 0; k < 300; ++k) {
      const double t = p * 4.0 + k * 0.01, n = ((k * 7) % 5 - 2) * 1e-4;
      rows += std::to_string(t) + ",0.01," + std::to_string(std::sin(a) + n) + "," +
              std::to_string(std::cos(a) - n) + "," + std::to_string(p) + ",0," +
              std::to_string(std::sin(a)) + "," + std::to_string(std::cos(a)) + "\n";
    }
  }
  write("circle.csv", rows);
  r = run("calibrate --input circle.csv --out circle.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("8 poses leave"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("M_xx"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("x up"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("circle.json")));

  // Three 3-axis poses (fewer than the 4 the 12 parameters need).
  write("three.csv",
        "t,ax,ay,az,pose,ref_x,ref_y,ref_z\n"
        "0,0,0,1,0,0,0,1\n0.1,0,0,1,0,0,0,1\n0.2,0,0,1,0,0,0,1\n0.3,0,0,1,0,0,0,1\n"
        "0.4,0,0,1,0,0,0,1\n0.5,0,0,1,0,0,0,1\n0.6,0,0,1,0,0,0,1\n0.7,0,0,1,0,0,0,1\n"
        "1.0,1,0,0,1,1,0,0\n1.1,1,0,0,1,1,0,0\n1.2,1,0,0,1,1,0,0\n1.3,1,0,0,1,1,0,0\n"
        "1.4,1,0,0,1,1,0,0\n1.5,1,0,0,1,1,0,0\n1.6,1,0,0,1,1,0,0\n1.7,1,0,0,1,1,0,0\n"
        "2.0,0,1,0,2,0,1,0\n2.1,0,1,0,2,0,1,0\n2.2,0,1,0,2,0,1,0\n2.3,0,1,0,2,0,1,0\n"
        "2.4,0,1,0,2,0,1,0\n2.5,0,1,0,2,0,1,0\n2.6,0,1,0,2,0,1,0\n2.7,0,1,0,2,0,1,0\n");
  r = run("calibrate --input three.csv --out new.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("add poses"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("new.json")));
}

// The study's 1-axis sensor reads X = 1.00607·cos α − 0.07524: with the
// output pinned at ±1, the poses beyond α ≈ 157° read −1 instead of down to
// −1.081. simulate says where its readings pin; calibrate leaves those poses
// out and still recovers the truth, and would not without that.
TEST_F(Cli, PosesAtTheFullScaleAreLeftOut) {
  ASSERT_EQ(run("simulate --preset study-1axis --mode fixture --seed 5 --full-scale 1 --out "
                "rec.csv")
                .code,
            0);
  EXPECT_NE(slurp(path("rec.csv")).find("\n# full-scale: -1 1\n"), std::string::npos);
  Outcome r = run("calibrate --input rec.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("ax at its full scale (-1 in "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("poses read at the full scale (-1 .. 1) and were not used"),
            std::string::npos)
      << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  const auto truth = ok(accelcal::io::read_calibration(path("rec.truth.json").string()));
  EXPECT_LT(cal.poses, truth.poses);
  EXPECT_GE(cal.poses, 8);
  // 5σ, not 4: the swing's tail left in a plain mean pulls it towards zero
  // by a·δ²/2 on every pose alike, which no per-pose σ holds (a reads 0.44 mg
  // low here, 4.4σ); a 1-axis swing's pull is not modelled (docs/calibration.md,
  // "Limits").
  EXPECT_LT(std::abs(cal.one.a - truth.one.a), 5.0 * cal.one.a_sigma);
  EXPECT_LT(std::abs(cal.one.b - truth.one.b), 5.0 * cal.one.b_sigma);
  // apply calibrates every row, and says how many were pinned.
  r = run("apply --cal cal.json --input rec.csv --out out.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(" rows read at the recording's full scale (-1 .. 1): what they calibrate "
                       "to is a bound"),
            std::string::npos)
      << r.err;

  // Ignoring the full scale, the pinned poses are used as measured.
  r = run("calibrate --input rec.csv --out blind.json --full-scale none");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("full scale"), std::string::npos) << r.err;
  const auto blind = nlohmann::json::parse(slurp(path("blind.json")));
  EXPECT_GT(blind["pose_list"].size(), static_cast<std::size_t>(cal.poses));
  // Each pose says the 1 sigma of its mean, which the fit weighs it by.
  for (const auto& p : blind["pose_list"]) {
    ASSERT_EQ(p.at("mean_sigma").size(), 3u) << p;
    EXPECT_GT(p["mean_sigma"][0].get<double>(), 0.0) << p;
    // (A pinned pose's noise is 0; its σ is the floor.)
    if (p["noise"][0].get<double>() > 0.0) {
      EXPECT_LT(p["mean_sigma"][0].get<double>(), p["noise"][0].get<double>()) << p;
    }
  }

  // --full-scale given: it replaces the recording's; every pose pinned is
  // too few poses (exit 3), and nonsense is exit 2.
  ASSERT_EQ(run("simulate --preset mems-3axis --mode free --seed 3 --out free.csv").code, 0);
  r = run("calibrate --input free.csv --out free.json --full-scale 0.05");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("poses read at the full scale (-0.05 .. 0.05)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("free.json")));
  // Limits need not be symmetric: a pose is named with the one it sits at.
  r = run("calibrate --input free.csv --out free.json --full-scale=-0.9:1.5");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("poses read at the full scale (-0.9 .. 1.5)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" at its full scale (-0.9 in "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(" at its full scale (+1.5 in "), std::string::npos) << r.err;
  for (const char* bad : {"2:1", "abc", "1:", "nan", "0"}) {
    SCOPED_TRACE(bad);
    r = run(std::string("calibrate --input free.csv --out bad.json --full-scale ") + bad);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--full-scale: must be"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("bad.json")));
  }
}

TEST_F(Cli, BadInputIsExit2WithFileAndLine) {
  struct Case {
    const char* text;
    int line;
  } cases[] = {
      {"", 0},                           // empty file
      {"# only a comment\n", 0},         // no header
      {"ax,ay,az\n1,2,3\n", 1},          // no t
      {"t,temp_c\n0,25\n", 1},           // no axis column
      {"t,ax,ay\n0,1,2\n", 1},           // axes that pick no model
      {"t,ax\n0,1\n# c\n0.1,abc\n", 4},  // not a number
      {"t,ax\n0,1\n0.1,nan\n", 3},       // NaN
      {"t,ax\n0,1\n0.1,inf\n", 3},       // Inf
      {"t,ax\n0,1\n0.1,1,2\n", 3},       // wrong field count
      {"t,ax\n0,1\n0.2,1\n0.1,1\n", 4},  // time going backwards
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string name = "bad" + std::to_string(k++) + ".csv";
    write(name, c.text);
    const Outcome r = run("calibrate --input " + name + " --out out.json");
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    const std::string prefix =
        "error: " + name + (c.line > 0 ? ":" + std::to_string(c.line) + ": " : ":");
    EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << "expected '" << prefix << "...', got: " << r.err;
    EXPECT_FALSE(fs::exists(path("out.json"))) << name;
  }
  const Outcome r = run("calibrate --input missing.csv --out out.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos);
}

TEST_F(Cli, UnwritableOutputIsExit4AndNamesThePath) {
  ASSERT_EQ(run("simulate --preset study-1axis --mode fixture --out rec.csv").code, 0);
  const Outcome r = run("calibrate --input rec.csv --out no/such/dir/cal.json");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("no/such/dir/cal.json"), std::string::npos) << r.err;
}

TEST_F(Cli, TruthComparisonIsPrinted) {
  ASSERT_EQ(run("simulate --preset mems-3axis --mode fixture --seed 2 --out rec.csv").code, 0);
  const Outcome r = run("calibrate --input rec.csv --out cal.json --truth rec.truth.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("error/sigma"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict"), std::string::npos) << r.out;
}

}  // namespace
