// SPDX-License-Identifier: MIT
// Fuzz harness: the calibration JSON reader (src/accelcal/io/calibration_json.hpp)
// and what apply and report do with what it accepts.
//
// Any bytes: parse_calibration either refuses them with an Error naming the
// file (kInvalidArgument), or returns a calibration the contract allows (finite values,
// sigmas >= 0, no zero scale, an invertible correction, a complete drift).
// What it accepts the writer writes, and that text reads back to the same
// doubles and the same extra keys. The drift and the models apply builds
// from the file take finite readings to finite results without failing.
#include <Eigen/Core>
#include <Eigen/SVD>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <utility>

#include "accelcal/axis1.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "fuzz_check.hpp"

namespace io = accelcal::io;

namespace {

constexpr double kDeg = accelcal::impl::pi<double>() / 180.0;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!same_bits(a.data()[i], b.data()[i])) return false;
  }
  return true;
}

void check_scale(double a) {
  FUZZ_CHECK(std::isfinite(a) && a != 0.0);
}
void check_sigma(double s) {
  FUZZ_CHECK(std::isfinite(s) && s >= 0.0);
}

void check_allowed(const io::CalibrationFile& cal) {
  FUZZ_CHECK(cal.axes >= 1 && cal.axes <= 3);
  FUZZ_CHECK(!cal.method.empty());
  check_sigma(cal.residual_rms);
  FUZZ_CHECK(cal.poses >= 0 && cal.samples_used >= 0);
  if (cal.gravity) FUZZ_CHECK(std::isfinite(*cal.gravity) && *cal.gravity > 0.0);
  if (cal.axes == 1) {
    const io::Calibration1& c = cal.one;
    check_scale(c.a);
    FUZZ_CHECK(std::isfinite(c.b));
    check_sigma(c.a_sigma);
    check_sigma(c.b_sigma);
  } else if (cal.axes == 2) {
    const io::Calibration2& c = cal.two;
    check_scale(c.a_x);
    check_scale(c.a_z);
    FUZZ_CHECK(std::isfinite(c.b_x) && std::isfinite(c.b_z));
    FUZZ_CHECK(std::isfinite(c.alpha_deg) && std::isfinite(c.beta_deg));
    for (double s : {c.a_x_sigma, c.b_x_sigma, c.alpha_deg_sigma, c.a_z_sigma, c.b_z_sigma,
                     c.beta_deg_sigma}) {
      check_sigma(s);
    }
  } else {
    const io::Calibration3& c = cal.three;
    FUZZ_CHECK(c.bias.allFinite() && c.correction.allFinite());
    for (Eigen::Index i = 0; i < 3; ++i) {
      FUZZ_CHECK(std::isfinite(c.scale[i]) && c.scale[i] > 0.0);
      check_sigma(c.bias_sigma[i]);
      check_sigma(c.scale_sigma[i]);
    }
    const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(c.correction).singularValues();
    FUZZ_CHECK(s[2] > 0.0 && s[0] / s[2] <= 1e10);
  }
  // Keys the reader interprets are never left in extra (they would be
  // written twice, or shadow the parsed values).
  for (const char* k : {"format", "version", "axes", "method", "residual_rms", "poses",
                        "samples_used", "sensor_id", "unit", "gravity"}) {
    FUZZ_CHECK(!cal.extra.contains(k));
  }
}

void check_same(const io::CalibrationFile& a, const io::CalibrationFile& b) {
  FUZZ_CHECK(a.axes == b.axes && a.method == b.method);
  FUZZ_CHECK(same_bits(a.residual_rms, b.residual_rms));
  FUZZ_CHECK(a.poses == b.poses && a.samples_used == b.samples_used);
  FUZZ_CHECK(a.sensor_id == b.sensor_id && a.unit == b.unit);
  FUZZ_CHECK(a.gravity.has_value() == b.gravity.has_value());
  if (a.gravity) FUZZ_CHECK(same_bits(*a.gravity, *b.gravity));
  if (a.axes == 1) {
    const io::Calibration1 &x = a.one, &y = b.one;
    FUZZ_CHECK(same_bits(x.a, y.a) && same_bits(x.b, y.b));
    FUZZ_CHECK(same_bits(x.a_sigma, y.a_sigma) && same_bits(x.b_sigma, y.b_sigma));
  } else if (a.axes == 2) {
    const io::Calibration2 &x = a.two, &y = b.two;
    FUZZ_CHECK(same_bits(x.a_x, y.a_x) && same_bits(x.b_x, y.b_x));
    FUZZ_CHECK(same_bits(x.alpha_deg, y.alpha_deg) && same_bits(x.a_z, y.a_z));
    FUZZ_CHECK(same_bits(x.b_z, y.b_z) && same_bits(x.beta_deg, y.beta_deg));
    FUZZ_CHECK(same_bits(x.a_x_sigma, y.a_x_sigma) && same_bits(x.b_x_sigma, y.b_x_sigma));
    FUZZ_CHECK(same_bits(x.alpha_deg_sigma, y.alpha_deg_sigma));
    FUZZ_CHECK(same_bits(x.a_z_sigma, y.a_z_sigma) && same_bits(x.b_z_sigma, y.b_z_sigma));
    FUZZ_CHECK(same_bits(x.beta_deg_sigma, y.beta_deg_sigma));
  } else {
    const io::Calibration3 &x = a.three, &y = b.three;
    FUZZ_CHECK(same_bits(x.bias, y.bias) && same_bits(x.bias_sigma, y.bias_sigma));
    FUZZ_CHECK(same_bits(x.scale, y.scale) && same_bits(x.scale_sigma, y.scale_sigma));
    FUZZ_CHECK(same_bits(x.correction, y.correction));
  }
  FUZZ_CHECK(a.extra == b.extra);
}

// The drift apply and report use: there exactly when the file has one
// (a file with a drift the reader cannot use was refused), all finite.
void check_drift(const io::CalibrationFile& cal, const std::optional<io::BiasDrift>& drift) {
  const auto t = cal.extra.find("temperature");
  const bool in_file = t != cal.extra.end() && t->is_object() && t->contains("bias_per_c");
  FUZZ_CHECK(drift.has_value() == in_file);
  if (!drift) return;
  FUZZ_CHECK(std::isfinite(drift->reference_c) && drift->per_c.allFinite());
  // Unused slots stay 0: a 1-axis drift must not move y or z.
  if (cal.axes == 1) FUZZ_CHECK(drift->per_c[1] == 0.0 && drift->per_c[2] == 0.0);
  if (cal.axes == 2) FUZZ_CHECK(drift->per_c[1] == 0.0);
  // Without a temperature nothing changes.
  const Eigen::Vector3d r(0.5, -0.25, 1.0);
  FUZZ_CHECK(drift->remove(r, std::nan("")) == r);
}

// What apply builds from the calibration before its first row, and one row.
void check_apply(const io::CalibrationFile& cal) {
  const double x = 0.25, y = -0.5, z = 0.75;
  if (cal.axes == 1) {
    const accelcal::Axis1Params<double> p{cal.one.a, cal.one.b};
    // apply refuses (exit 2) a negative a before writing; otherwise every
    // finite reading must invert.
    if (accelcal::validate(p).ok()) FUZZ_CHECK(accelcal::invert_axis1(p, x).ok());
  } else if (cal.axes == 2) {
    const io::Calibration2& c = cal.two;
    const auto inv = accelcal::Axis2Inverse<double>::create(
        {c.a_x, c.b_x, c.alpha_deg * kDeg, c.a_z, c.b_z, c.beta_deg * kDeg});
    if (inv.ok()) FUZZ_CHECK(inv->invert(x, z).ok());
  } else {
    const accelcal::Axis3Correction<double> c3{cal.three.correction, cal.three.bias};
    FUZZ_CHECK(accelcal::correct_axis3(c3, accelcal::Vector3<double>(x, y, z)).ok());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  accelcal::Expected<io::CalibrationFile> parsed = io::parse_calibration(text, "fuzz.json");
  if (!parsed.ok()) {
    const std::string& message = parsed.error().message();
    FUZZ_CHECK(parsed.error().code() == accelcal::StatusCode::kInvalidArgument);
    FUZZ_CHECK(message.rfind("fuzz.json", 0) == 0);
    // "fuzz.json: problem" or "fuzz.json:LINE: problem", the problem not empty.
    const std::size_t gap = message.find(": ");
    FUZZ_CHECK(gap != std::string::npos && gap + 2 < message.size());
    return 0;
  }
  const io::CalibrationFile cal = std::move(parsed).value();
  check_allowed(cal);
  FUZZ_CHECK(io::calibration_problem(cal).empty());
  const std::optional<io::BiasDrift> drift = io::bias_drift(cal);
  check_drift(cal, drift);
  check_apply(cal);

  // accelcal writes what it read, and reads it back unchanged (any throw
  // here escapes and is reported as a crash).
  const std::string again = io::calibration_to_text(cal);
  const accelcal::Expected<io::CalibrationFile> back = io::parse_calibration(again, "again.json");
  FUZZ_CHECK(back.ok());
  check_same(cal, *back);
  return 0;
}
