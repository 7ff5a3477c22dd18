// SPDX-License-Identifier: MIT
// Recordings that real sensors made (../shared/real/, other
// projects' data under their MIT licences; never copied here), calibrated
// through the tool's own options as a user would. Skipped with a message
// when the folder is absent (a user's clone), a failure when CI=true.
#include <cmath>
#include <cstdlib>
#include <string>

#include "../support/real_data.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "tool_test.hpp"

namespace accelcal_e2e {
namespace {

class RealRecordings : public ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    ACCELCAL_NEED_REAL_DATA();
  }
  // `calibrate` on the real file `name` with `options`: its outcome in `r`,
  // and the calibration it wrote (a default one when it wrote none).
  accelcal::io::CalibrationFile calibrate(const std::string& name, const std::string& options,
                                          Outcome* r) const {
    const std::string input = "'" + (accelcal::test::real_dir() / name).string() + "'";
    *r = run("calibrate --input " + input + " " + options + " --out cal.json");
    if (r->code != 0) return {};
    return ok(accelcal::io::read_calibration(path("cal.json").string()));
  }
};

// An IMU's six-side session in raw counts (about 2040 per g), rows grouped by
// part: the six faces and the rests in its rotations; bias and scale, the
// skews held. imucal's Ferraris calibration
// of the same session (imucal_example_cal.json) has b_a = (−6.0, −48.3, −29.0)
// counts and K_a = (208.5, 208.0, 214.8) counts per m/s².
TEST_F(RealRecordings, ImucalSixSideSessionInRawCounts) {
  Outcome r;
  const auto cal = calibrate("imucal_annotated_session.csv",
                             "--time-column samples --rate 204.8 --unit counts", &r);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held at 0: skew_xy, skew_xz, skew_yz"), std::string::npos) << r.out;
  // The six faces, and the still stretches at the ends of the rotations.
  EXPECT_GE(cal.poses, 6);
  const double b[3] = {-6.0, -48.3, -29.0}, k[3] = {208.5, 208.0, 214.8};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cal.three.bias[i], b[i], 10.0) << i;
    EXPECT_NEAR(cal.three.scale[i] / 9.80665, k[i], 0.01 * k[i]) << i;
  }
}

TEST_F(RealRecordings, ImucalFerrarisSessionInMetresPerSecondSquared) {
  Outcome r;
  const auto cal = calibrate("imucal_ferraris_session.csv",
                             "--time-column n_samples --rate 102.4 --unit m/s^2", &r);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(cal.poses, 6);
  // In m/s² by a nominal factor: its z axis reads 2-3 % high, like the raw
  // session's (2107 counts per g against 2046 and 2040).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cal.three.scale[i], 9.81, 0.35) << i;
}

// An MPU-6050 at ±2 g in counts, four metadata lines before the header, no
// time column; its tilted poses never combine x and y. Its project's own fit
// (Tedaldi's model) has biases (711.5, −358.5, −1840.1) counts and about
// 16300–16700 counts per g.
TEST_F(RealRecordings, Mpu6050SessionWithMetadataAndNoTime) {
  Outcome r;
  const auto cal = calibrate("mpu6050_tomisuarez2_calibration.csv", "--rate 100 --unit counts", &r);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held at 0: skew_xy"), std::string::npos) << r.out;
  const double b[3] = {711.5, -358.5, -1840.1};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cal.three.bias[i], b[i], 150.0) << i;
    EXPECT_NEAR(cal.three.scale[i], 16500.0, 400.0) << i;
  }
}

}  // namespace
}  // namespace accelcal_e2e
