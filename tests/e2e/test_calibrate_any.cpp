// SPDX-License-Identifier: MIT
// End to end: the tool calibrates recordings as users have them —
// raw unsigned counts with an offset, the study's tables (constant readings),
// six-side sessions.
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "accelcal/io/calibration_json.hpp"
#include "tool_test.hpp"

namespace accelcal_e2e {
namespace {

class CalibrateAny : public ToolTest {};

// `rec.csv` (t,ax,ay,az in g) rewritten as unsigned 16-bit counts, 3300 per g
// around 32768 (rounded, as an ADC gives them), and the same counts back in g
// exactly: two files of one recording.
void to_counts(const fs::path& in, const fs::path& counts, const fs::path& grams) {
  std::istringstream text(slurp(in));
  std::ostringstream c, g;
  std::string line;
  bool header = false;
  while (std::getline(text, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      c << line << "\n";
      g << line << "\n";
      header = true;
      continue;
    }
    double t = 0, x = 0, y = 0, z = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &z), 4) << line;
    char buf[256];
    const double cx = std::round(32768 + 3300 * x), cy = std::round(32768 + 3300 * y),
                 cz = std::round(32768 + 3300 * z);
    std::snprintf(buf, sizeof buf, "%.17g,%.0f,%.0f,%.0f\n", t, cx, cy, cz);
    c << buf;
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g\n", t, (cx - 32768) / 3300,
                  (cy - 32768) / 3300, (cz - 32768) / 3300);
    g << buf;
  }
  std::ofstream(counts) << c.str();
  std::ofstream(grams) << g.str();
}

TEST_F(CalibrateAny, UnsignedCountsCalibrateAsTheSameRecordingInG) {
  ASSERT_EQ(run("simulate --out rec.csv --seed 4 --no-pose-column").code, 0);
  to_counts(path("rec.csv"), path("counts.csv"), path("g.csv"));
  const Outcome a = run("calibrate --input g.csv --out g.json");
  ASSERT_EQ(a.code, 0) << a.err;
  const Outcome b = run("calibrate --input counts.csv --out counts.json --unit counts");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto cg = ok(accelcal::io::read_calibration(path("g.json").string()));
  const auto cc = ok(accelcal::io::read_calibration(path("counts.json").string()));
  EXPECT_EQ(cc.poses, cg.poses);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR((cc.three.bias[i] - 32768) / 3300, cg.three.bias[i], 1e-2 * cg.three.bias_sigma[i]);
    EXPECT_NEAR(cc.three.scale[i] / 3300, cg.three.scale[i], 1e-2 * cg.three.scale_sigma[i]);
    EXPECT_NEAR(cc.three.bias_sigma[i] / 3300, cg.three.bias_sigma[i],
                1e-2 * cg.three.bias_sigma[i]);
  }
}

TEST_F(CalibrateAny, TheProjectsOwnRawCaptureCalibrates) {
  ASSERT_EQ(run("capture --device sim:mpu6050 --rate 100 --seconds 120 --raw --out raw.csv").code,
            0);
  const Outcome r = run("calibrate --input raw.csv --out cal.json --unit counts");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cal.three.scale[i], 16384.0, 0.05 * 16384.0);
}

// The study's Model 1 table, X_1 = a + b and X_−1 = −a + b, as a recording
// of constant readings: the published a and b come back.
TEST_F(CalibrateAny, TheStudysOneAxisTableGivesItsParameters) {
  const double a = 1.00607, b = -0.07524;
  std::ostringstream s;
  s << "t,ax,angle_deg\n";
  char buf[128];
  for (int k = 0; k < 200; ++k) {
    std::snprintf(buf, sizeof buf, "%.2f,%.17g,%d\n", 0.01 * k, k < 100 ? a + b : -a + b,
                  k < 100 ? 0 : 180);
    s << buf;
  }
  write("study1.csv", s.str());
  const Outcome r = run("calibrate --input study1.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cannot be checked by its own data"), std::string::npos) << r.out;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  EXPECT_NEAR(cal.one.a, a, 1e-5);
  EXPECT_NEAR(cal.one.b, b, 1e-5);
}

// The study's 2-axis table: readings at φ = 0, 90, 180, 270° of its sensor
// (a_x = 0.998446, b_x = −0.130315, α = −3.051616°, β = 7.633132°,
// a_z = 1.005995, b_z = −0.066487), constant within each angle.
TEST_F(CalibrateAny, TheStudysTwoAxisTableGivesItsParameters) {
  const double ax = 0.998446, bx = -0.130315, alpha = -3.051616, az = 1.005995, bz = -0.066487,
               beta = 7.633132, deg = 3.14159265358979323846 / 180.0;
  std::ostringstream s;
  s << "t,ax,az,phi_deg\n";
  char buf[160];
  const int phis[4] = {0, 90, 180, 270};
  for (int k = 0; k < 400; ++k) {
    const int phi = phis[k / 100];
    std::snprintf(buf, sizeof buf, "%.2f,%.17g,%.17g,%d\n", 0.01 * k,
                  -ax * std::sin((phi + alpha) * deg) + bx, az * std::cos((phi + beta) * deg) + bz,
                  phi);
    s << buf;
  }
  write("study2.csv", s.str());
  const Outcome r = run("calibrate --input study2.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  EXPECT_NEAR(cal.two.a_x, ax, 1e-5);
  EXPECT_NEAR(cal.two.b_x, bx, 1e-5);
  EXPECT_NEAR(cal.two.alpha_deg, alpha, 1e-5);
  EXPECT_NEAR(cal.two.a_z, az, 1e-5);
  EXPECT_NEAR(cal.two.b_z, bz, 1e-5);
  EXPECT_NEAR(cal.two.beta_deg, beta, 1e-5);
}

// Six faces by hand: bias and scale calibrated, the skews held and named; with
// --faces, all twelve parameters by known orientations.
TEST_F(CalibrateAny, SixSidesCalibrateAndSayWhatIsHeld) {
  std::ostringstream s;
  s << "t,ax,ay,az\n";
  const double m[3] = {1.02, 0.98, 1.01}, b[3] = {0.03, -0.02, 0.05};
  char buf[160];
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss(0.0, 5e-4);
  const auto noise = [&] { return gauss(rng); };
  double t = 0.0;
  for (int face = 0; face < 6; ++face) {
    double u[3] = {0, 0, 0};
    u[face / 2] = face % 2 == 0 ? 1.0 : -1.0;
    for (int k = 0; k < 300; ++k, t += 0.01) {
      std::snprintf(buf, sizeof buf, "%.2f,%.9f,%.9f,%.9f\n", t, m[0] * u[0] + b[0] + noise(),
                    m[1] * u[1] + b[1] + noise(), m[2] * u[2] + b[2] + noise());
      s << buf;
    }
    for (int k = 0; k < 100; ++k, t += 0.01) {  // turned to the next face
      const double w = 0.3 * std::sin(0.1 * k);
      std::snprintf(buf, sizeof buf, "%.2f,%.9f,%.9f,%.9f\n", t, w + b[0] + noise(),
                    0.7 + b[1] + noise(), -w + b[2] + noise());
      s << buf;
    }
  }
  write("six.csv", s.str());
  Outcome r = run("calibrate --input six.csv --out cal.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held at 0: skew_xy, skew_xz, skew_yz"), std::string::npos) << r.out;
  auto cal = ok(accelcal::io::read_calibration(path("cal.json").string()));
  EXPECT_EQ(cal.poses, 6);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cal.three.bias[i], b[i], 1e-3);
    EXPECT_NEAR(cal.three.scale[i], m[i], 1e-3);
  }
  EXPECT_EQ(cal.extra["fixed"].size(), 3u);
  r = run("calibrate --input six.csv --out faces.json --faces");
  ASSERT_EQ(r.code, 0) << r.err;
  cal = ok(accelcal::io::read_calibration(path("faces.json").string()));
  EXPECT_EQ(cal.method, "known-orientation");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cal.three.bias[i], b[i], 1e-3);
}

// --faces on poses that are not faces is bad input, naming the pose; on a
// recording with ref columns it is refused too.
TEST_F(CalibrateAny, FacesRefusesPosesOffEveryFace) {
  ASSERT_EQ(run("simulate --out rec.csv --seed 4 --no-pose-column").code, 0);
  Outcome r = run("calibrate --input rec.csv --out cal.json --faces");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("deg from the nearest face"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("cal.json")));
  ASSERT_EQ(run("simulate --preset mems-3axis --mode fixture --seed 3 --out fx.csv").code, 0);
  r = run("calibrate --input fx.csv --out cal.json --faces");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--faces is for a 3-axis recording without ref columns"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace accelcal_e2e
