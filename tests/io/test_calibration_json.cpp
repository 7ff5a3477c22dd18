// SPDX-License-Identifier: MIT
// The calibration JSON: round trips for each model, extra keys kept, and
// every refusal the contract names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/errors.hpp"
#include "io_test_util.hpp"

namespace accelcal::io {
namespace {

using Json = nlohmann::ordered_json;
using test::expect_input_error;
using test::ok;
using test::TempDir;

CalibrationFile one_axis() {
  CalibrationFile c;
  c.axes = 1;
  c.method = "closed-form";
  c.residual_rms = 0.0012;
  c.poses = 2;
  c.samples_used = 2000;
  c.one = {1.00607, -0.07524, 1.3e-4, 9.1e-5};
  return c;
}

CalibrationFile two_axis() {
  CalibrationFile c;
  c.axes = 2;
  c.method = "known-orientation";
  c.residual_rms = 0.1 + 0.2;  // 0.30000000000000004: must survive exactly
  c.poses = 12;
  c.samples_used = 12000;
  c.two.a_x = 0.998446;
  c.two.b_x = -0.130315;
  c.two.alpha_deg = -3.051616;
  c.two.a_z = 1.005995;
  c.two.b_z = -0.066487;
  c.two.beta_deg = 7.633132;
  c.two.a_x_sigma = 1e-4;
  c.two.b_x_sigma = 2e-4;
  c.two.alpha_deg_sigma = 0.01;
  c.two.a_z_sigma = 3e-4;
  c.two.b_z_sigma = 4e-4;
  c.two.beta_deg_sigma = 0.02;
  return c;
}

CalibrationFile three_axis() {
  CalibrationFile c;
  c.axes = 3;
  c.method = "gravity-norm";
  c.residual_rms = 2.5e-3;
  c.poses = 9;
  c.samples_used = 45000;
  c.three.bias = {0.01, -0.02, 0.03};
  c.three.bias_sigma = {1e-4, 2e-4, 3e-4};
  c.three.scale = {1.01, 0.99, 1.0 / 3.0};
  c.three.scale_sigma = {1e-3, 1e-3, 2e-3};
  c.three.correction << 0.99, 0.01, -0.002, 0.0, 1.01, 0.003, 0.0, 0.0, 3.0;
  c.sensor_id = "adxl345-7";
  c.unit = "g";
  c.gravity = 9.80665;
  c.extra["pose_residuals"] = Json::array({0.001, 0.002});
  c.extra["time"] = "2026-12-13T22:00:00Z";
  return c;
}

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(io_CalibrationJson, OneAxisRoundTrip) {
  TempDir dir;
  const std::string path = dir.file("cal1.json");
  ok(write_calibration(path, one_axis()));
  const CalibrationFile c = ok(read_calibration(path));
  EXPECT_EQ(c.axes, 1);
  EXPECT_EQ(c.method, "closed-form");
  EXPECT_TRUE(same(c.one.a, 1.00607));
  EXPECT_TRUE(same(c.one.b, -0.07524));
  EXPECT_TRUE(same(c.one.a_sigma, 1.3e-4));
  EXPECT_TRUE(same(c.one.b_sigma, 9.1e-5));
  EXPECT_EQ(c.poses, 2);
  EXPECT_EQ(c.samples_used, 2000);
  EXPECT_FALSE(c.sensor_id.has_value());
  EXPECT_TRUE(c.extra.empty());
  const Json j = Json::parse(test::slurp(path));
  EXPECT_EQ(j["format"], "accelcal-calibration");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j.begin().key(), "format");  // contract order, not alphabetical
}

TEST(io_CalibrationJson, TwoAxisRoundTripIsExact) {
  const CalibrationFile in = two_axis();
  const CalibrationFile c = ok(parse_calibration(calibration_to_text(in), "m"));
  EXPECT_EQ(c.axes, 2);
  EXPECT_TRUE(same(c.residual_rms, 0.1 + 0.2));
  EXPECT_TRUE(same(c.two.alpha_deg, -3.051616));
  EXPECT_TRUE(same(c.two.beta_deg, 7.633132));
  EXPECT_TRUE(same(c.two.a_z, 1.005995));
  EXPECT_TRUE(same(c.two.beta_deg_sigma, 0.02));
  EXPECT_EQ(calibration_to_text(c), calibration_to_text(in));
}

TEST(io_CalibrationJson, ThreeAxisRoundTripKeepsExtras) {
  const CalibrationFile in = three_axis();
  const std::string text = calibration_to_text(in);
  const CalibrationFile c = ok(parse_calibration(text, "m"));
  EXPECT_EQ(c.three.bias, in.three.bias);
  EXPECT_EQ(c.three.scale, in.three.scale);
  EXPECT_TRUE(same(c.three.scale[2], 1.0 / 3.0));
  EXPECT_EQ(c.three.correction, in.three.correction);
  EXPECT_EQ(c.sensor_id, "adxl345-7");
  EXPECT_EQ(c.unit, "g");
  EXPECT_EQ(c.gravity, 9.80665);
  EXPECT_EQ(c.extra["time"], "2026-12-13T22:00:00Z");
  EXPECT_EQ(c.extra["pose_residuals"].size(), 2u);
  EXPECT_EQ(calibration_to_text(c), text);  // rewrite loses nothing
  const Json j = Json::parse(text);
  EXPECT_EQ(j["correction"][1][2], 0.003);  // row-major
}

TEST(io_CalibrationJson, UnknownKeysOfTheFileAreKept) {
  Json j = calibration_to_json(one_axis());
  j["temperature_terms"] = {{"a_per_c", 1e-5}};
  j["scale"] = "not ours in a 1-axis file";  // a 3-axis key in a 1-axis file is just extra
  const CalibrationFile c = ok(parse_calibration(j.dump(), "m"));
  EXPECT_EQ(c.extra["temperature_terms"]["a_per_c"], 1e-5);
  EXPECT_EQ(c.extra["scale"], "not ours in a 1-axis file");
  const Json back = calibration_to_json(c);
  EXPECT_EQ(back["temperature_terms"], j["temperature_terms"]);
}

TEST(io_CalibrationJson, StdinAndStdout) {
  EXPECT_EQ(input_display_name("-"), "<stdin>");
  TempDir dir;
  // "-" to stdout is exercised by the tool; here the missing file message.
  expect_input_error(read_calibration(dir.file("none.json")), 0,
                     dir.file("none.json") + ": cannot open: No such file or directory",
                     StatusCode::kUnavailable);
}

// --- refusals ---------------------------------------------------------------

void expect_refused(const Json& j, const std::string& needle) {
  const std::string msg = expect_input_error(parse_calibration(j.dump(2), "cal.json"), 0, needle);
  if (!msg.empty()) {
    EXPECT_EQ(msg.rfind("cal.json: ", 0), 0u) << msg;
  }
}

TEST(io_CalibrationJson, InvalidJsonHasLineAndColumn) {
  const std::string text = "{\n  \"format\": \"accelcal-calibration\",\n  \"version\": 1,,\n}\n";
  const std::string msg =
      expect_input_error(parse_calibration(text, "cal.json"), 3, "invalid JSON at column 16");
  EXPECT_EQ(msg.rfind("cal.json:3: invalid JSON at column 16: syntax error", 0), 0u) << msg;
  expect_input_error(parse_calibration("", "e.json"), 1,
                     "e.json:1: empty file: expected a calibration JSON object");
  expect_input_error(parse_calibration("\n  \n", "e.json"), 1, "empty file");
  expect_input_error(parse_calibration("{\n\"format\": tru\n}", "e.json"), 2,
                     "e.json:2: invalid JSON at column");
  expect_input_error(parse_calibration("{\"a\": NaN}", "e.json"), 1, "invalid JSON");
  expect_input_error(parse_calibration("{} trailing", "e.json"), 1, "invalid JSON");
}

TEST(io_CalibrationJson, WrongFormatOrVersion) {
  expect_refused(Json::array({1, 2}), "the top level must be a JSON object, not array");
  Json j = calibration_to_json(one_axis());
  j["format"] = "something-else";
  expect_refused(j, "'format' is \"something-else\", not \"accelcal-calibration\"");
  j.erase("format");
  expect_refused(j, "missing key 'format'");
  j = calibration_to_json(one_axis());
  j["version"] = 2;
  expect_refused(j, "'version' is 2, newer than this accelcal reads (1)");
  j["version"] = 0;
  expect_refused(j, "'version' is 0: it must be >= 1");
  j["version"] = "1";
  expect_refused(j, "'version' must be an integer, not string");
  j["version"] = 1.5;
  expect_refused(j, "'version' must be an integer, not 1.5");
  j["version"] = 1.0;  // an integral float is an integer
  EXPECT_NO_THROW((void)ok(parse_calibration(j.dump(), "m")));
}

// Nesting is bounded: 100 000 nested arrays in a kept key overflowed the
// stack when copied (tests/fuzz/corpus/fuzz_calibration_json/).
TEST(io_CalibrationJson, DeepNestingIsRefused) {
  Json j = calibration_to_json(one_axis());
  std::string text = j.dump();
  text.pop_back();  // the closing brace
  const auto nested = [&](std::size_t depth) {
    return text + ",\"notes\":" + std::string(depth, '[') + std::string(depth, ']') + "}";
  };
  EXPECT_NO_THROW((void)ok(parse_calibration(nested(60), "cal.json")));
  expect_input_error(parse_calibration(nested(100000), "cal.json"), 0,
                     "cal.json: JSON nested more than 64 levels deep: not a calibration file");
}

TEST(io_CalibrationJson, WrongAxes) {
  Json j = calibration_to_json(one_axis());
  for (int axes : {0, 4, -1}) {
    j["axes"] = axes;
    expect_refused(j, "'axes' is " + std::to_string(axes) + ": it must be 1, 2 or 3");
  }
  j.erase("axes");
  expect_refused(j, "missing key 'axes'");
}

TEST(io_CalibrationJson, MissingOrNonFiniteNumbers) {
  for (const char* key :
       {"a", "b", "a_sigma", "b_sigma", "residual_rms", "poses", "samples_used", "method"}) {
    Json j = calibration_to_json(one_axis());
    j.erase(key);
    expect_refused(j, std::string("missing key '") + key + "'");
  }
  for (const char* key : {"a_x", "b_x", "alpha_deg", "a_z", "b_z", "beta_deg", "beta_deg_sigma"}) {
    Json j = calibration_to_json(two_axis());
    j.erase(key);
    expect_refused(j, std::string("missing key '") + key + "'");
  }
  for (const char* key : {"bias", "bias_sigma", "scale", "scale_sigma", "correction"}) {
    Json j = calibration_to_json(three_axis());
    j.erase(key);
    expect_refused(j, std::string("missing key '") + key + "'");
  }
  // JSON has no NaN, but 1e999 parses to infinity.
  std::string text = calibration_to_text(one_axis());
  const std::string from = "\"b\": -0.07524";
  text.replace(text.find(from), from.size(), "\"b\": 1e999");
  expect_input_error(
      parse_calibration(text, "cal.json"), 0,
      "cal.json: invalid JSON: number overflow parsing '1e999' (not a finite number)");
  Json j = calibration_to_json(one_axis());
  j["a"] = "1.0";
  expect_refused(j, "'a' must be a number, not string");
  j = calibration_to_json(one_axis());
  j["a"] = nullptr;
  expect_refused(j, "'a' must be a number, not null");
  j = calibration_to_json(one_axis());
  j["method"] = 3;
  expect_refused(j, "'method' must be a string, not number");
  j["method"] = "";
  expect_refused(j, "'method' is empty");
  j = calibration_to_json(one_axis());
  j["gravity"] = -9.8;
  expect_refused(j, "'gravity' is -9.8: it must be a finite number > 0");
}

TEST(io_CalibrationJson, WrongArrayShapes) {
  Json j = calibration_to_json(three_axis());
  j["bias"] = Json::array({1, 2});
  expect_refused(j, "'bias' must be an array of 3 numbers, it has 2");
  j["bias"] = 0.5;
  expect_refused(j, "'bias' must be an array of 3 numbers, not number");
  j = calibration_to_json(three_axis());
  j["scale"] = Json::array({1, "x", 1});
  expect_refused(j, "'scale'[1] must be a number, not string");
  j = calibration_to_json(three_axis());
  j["correction"] = Json::array({1, 0, 0, 0, 1, 0, 0, 0, 1});
  expect_refused(j, "'correction' must be 3 rows of 3 numbers");
  j["correction"] =
      Json::array({Json::array({1, 0, 0}), Json::array({0, 1}), Json::array({0, 0, 1})});
  expect_refused(j, "'correction' must be 3 rows of 3 numbers");
  j["correction"] =
      Json::array({Json::array({1, 0, 0}), Json::array({0, 1, 0}), Json::array({0, 0, true})});
  expect_refused(j, "'correction'[2][2] must be a number, not boolean");
}

// The bias drift calibrate writes ("temperature"): read back by slot, and a
// malformed one refused, so apply never corrects with half a drift.
TEST(io_CalibrationJson, TemperatureDrift) {
  CalibrationFile c = two_axis();
  c.extra["temperature"] = {{"reference_c", 30.0}, {"bias_per_c", Json::array({1e-4, -2e-4})}};
  const CalibrationFile back = ok(parse_calibration(calibration_to_json(c).dump(), "t.json"));
  const std::optional<BiasDrift> d = bias_drift(back);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->reference_c, 30.0);
  EXPECT_EQ(d->per_c, Eigen::Vector3d(1e-4, 0.0, -2e-4));  // 2 axes: x and z
  EXPECT_EQ(d->remove(Eigen::Vector3d(1.0, 0.0, 1.0), 40.0), Eigen::Vector3d(0.999, 0.0, 1.002));
  EXPECT_EQ(d->remove(Eigen::Vector3d(1.0, 0.0, 1.0), std::nan("")),
            Eigen::Vector3d(1.0, 0.0, 1.0));
  EXPECT_FALSE(bias_drift(two_axis()).has_value());

  Json j = calibration_to_json(c);
  j["temperature"]["bias_per_c"] = Json::array({1e-4});
  expect_refused(j, "'temperature.bias_per_c' must be an array of 2 numbers (one per axis)");
  j["temperature"]["bias_per_c"] = Json::array({1e-4, "x"});
  expect_refused(j, "'temperature.bias_per_c' holds \"x\": not a finite number");
  j["temperature"] = {{"bias_per_c", Json::array({1e-4, 0.0})}};
  expect_refused(j, "'temperature.reference_c' must be a finite number");
  j["temperature"] = 3;
  expect_refused(j, "'temperature' must be an object, not number");
}

TEST(io_CalibrationJson, NegativeSigmas) {
  Json j = calibration_to_json(one_axis());
  j["b_sigma"] = -1e-3;
  expect_refused(j, "'b_sigma' is negative (-0.001): a standard uncertainty is >= 0");
  j = calibration_to_json(two_axis());
  j["alpha_deg_sigma"] = -0.5;
  expect_refused(j, "'alpha_deg_sigma' is negative");
  j = calibration_to_json(three_axis());
  j["scale_sigma"][2] = -1;
  expect_refused(j, "'scale_sigma[2]' is negative");
  j = calibration_to_json(one_axis());
  j["residual_rms"] = -1;
  expect_refused(j, "'residual_rms' is negative");
  j = calibration_to_json(one_axis());
  j["poses"] = -2;
  expect_refused(j, "'poses' is -2");
  j = calibration_to_json(one_axis());
  j["samples_used"] = -2;
  expect_refused(j, "'samples_used' is negative");
}

TEST(io_CalibrationJson, ZeroScale) {
  Json j = calibration_to_json(one_axis());
  j["a"] = 0.0;
  expect_refused(j, "'a' is zero: a sensor with zero sensitivity cannot be calibrated");
  j = calibration_to_json(two_axis());
  j["a_z"] = 0;
  expect_refused(j, "'a_z' is zero");
  j = calibration_to_json(three_axis());
  j["scale"][0] = 0.0;
  expect_refused(j, "'scale[0]' is 0: a scale (the norm of a row of M) must be > 0");
  j["scale"][0] = -1.0;
  expect_refused(j, "'scale[0]' is -1");
  j = calibration_to_json(one_axis());
  j["a"] = -1.0;  // an inverted axis is a valid sensor
  EXPECT_NO_THROW((void)ok(parse_calibration(j.dump(), "m")));
}

TEST(io_CalibrationJson, SingularCorrection) {
  Json j = calibration_to_json(three_axis());
  j["correction"] =
      Json::array({Json::array({1, 2, 3}), Json::array({2, 4, 6}), Json::array({0, 0, 1})});
  expect_refused(j, "'correction' is singular (determinant 0, condition number infinite)");
  j["correction"] =
      Json::array({Json::array({1, 0, 0}), Json::array({0, 1, 0}), Json::array({0, 0, 1e-12})});
  expect_refused(j, "'correction' is singular (determinant 1e-12, condition number 1e+12)");
  j["correction"] =
      Json::array({Json::array({0, 0, 0}), Json::array({0, 0, 0}), Json::array({0, 0, 0})});
  expect_refused(j, "'correction' is singular");
  // A uniformly tiny matrix is well conditioned: raw counts may need it.
  j["correction"] = Json::array(
      {Json::array({1e-3, 0, 0}), Json::array({0, 1e-3, 0}), Json::array({0, 0, 1e-3})});
  EXPECT_NO_THROW((void)ok(parse_calibration(j.dump(), "m")));
}

TEST(io_CalibrationJson, WriterRefusesWhatTheReaderWould) {
  CalibrationFile c = one_axis();
  c.one.a = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)calibration_to_json(c), std::invalid_argument);
  EXPECT_EQ(calibration_problem(c), "'a' is not a finite number");
  EXPECT_EQ(calibration_problem(three_axis()), "");
  TempDir dir;
  EXPECT_THROW((void)write_calibration(dir.file("bad.json"), c), std::invalid_argument);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(io_CalibrationJson, RewriteOverExistingIsAtomic) {
  TempDir dir;
  const std::string path = dir.file("cal.json");
  ok(write_calibration(path, one_axis()));
  const std::string before = test::slurp(path);
  CalibrationFile bad = one_axis();
  bad.one.a = 0.0;
  EXPECT_THROW((void)write_calibration(path, bad), std::invalid_argument);
  EXPECT_EQ(test::slurp(path), before);
  ok(write_calibration(path, three_axis()));
  EXPECT_EQ(ok(read_calibration(path)).axes, 3);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"cal.json"});
}

}  // namespace
}  // namespace accelcal::io
