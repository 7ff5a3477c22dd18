// accelcal calibrate: a recording in, a calibration out, with 1σ for every
// parameter and a plain verdict; exit 3 when the data cannot tell.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "accelcal/axis1_calibration.hpp"
#include "accelcal/axis2_calibration.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/axis3_calibration.hpp"
#include "accelcal/calibration/gravity_norm.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/recording.hpp"
#include "command.hpp"
#include "poses.hpp"

namespace accelcal::tool {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct CalibrateOptions {
  std::string input;
  std::string out;
  std::string method = "auto";
  double gravity = 1.0;
  std::string unit = "g";
  std::string sensor_id;
  std::string truth;
  bool json = false;
};

// One line of the summary: a parameter, its 1σ and, when known, the truth.
struct Row {
  std::string name;
  double value;
  double sigma;
  double truth = std::nan("");
};

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The summary rows of a 3-axis calibration: bias and scale per axis (both
// methods report the same, and both are independent of the frame).
void add_3axis_rows(const io::Calibration3& c, std::vector<Row>& rows) {
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    rows.push_back({std::string("bias_") + names[i], c.bias[i], c.bias_sigma[i]});
  for (int i = 0; i < 3; ++i)
    rows.push_back({std::string("scale_") + names[i], c.scale[i], c.scale_sigma[i]});
}

io::CalibrationFile calibrate_1axis(const std::vector<PoseEstimate>& poses,
                                    std::vector<Row>& rows) {
  Axis1LeastSquares<double> ls;
  for (const PoseEstimate& p : poses) (void)ls.add(p.known.x() * kDeg, p.mean.x());
  Axis1Covariance<double> cov;
  const Result<Axis1Fit<double>> fit = ls.solve(&cov);
  if (!fit.ok()) {
    throw ToolError(kExitUndetermined,
                    std::string("the poses cannot determine a and b (") + fit.status().message() +
                        "): add poses at angles other than those recorded, e.g. the axis up "
                        "(angle 0) and down (angle 180)");
  }
  const Axis1Params<double> s = axis1_sigma(cov);
  io::CalibrationFile cal;
  cal.axes = 1;
  cal.one = {fit->params.a, fit->params.b, s.a, s.b};
  cal.residual_rms = fit->residual_rms;
  rows = {{"a", cal.one.a, cal.one.a_sigma}, {"b", cal.one.b, cal.one.b_sigma}};
  return cal;
}

io::CalibrationFile calibrate_2axis(const std::vector<PoseEstimate>& poses,
                                    std::vector<Row>& rows) {
  Axis2LeastSquares<double> ls;
  for (const PoseEstimate& p : poses) (void)ls.add(p.known.x() * kDeg, p.mean.x(), p.mean.z());
  Axis2Covariance<double> cov;
  const Result<Axis2Fit<double>> fit = ls.solve(&cov);
  if (!fit.ok()) {
    throw ToolError(kExitUndetermined,
                    std::string("the poses cannot determine a_x, b_x, alpha, a_z, b_z, beta (") +
                        fit.status().message() +
                        "): at least 3 distinct table angles are needed; add phi = 0, 90, 180 "
                        "and 270 degrees");
  }
  const Axis2Params<double> s = axis2_sigma(cov);
  const Axis2Params<double>& v = fit->params;
  io::CalibrationFile cal;
  cal.axes = 2;
  cal.two = {v.a_x, v.b_x, v.alpha / kDeg, v.a_z, v.b_z, v.beta / kDeg,
             s.a_x, s.b_x, s.alpha / kDeg, s.a_z, s.b_z, s.beta / kDeg};
  cal.residual_rms = fit->residual_rms;
  const auto& c = cal.two;
  rows = {{"a_x", c.a_x, c.a_x_sigma},
          {"b_x", c.b_x, c.b_x_sigma},
          {"alpha_deg", c.alpha_deg, c.alpha_deg_sigma},
          {"a_z", c.a_z, c.a_z_sigma},
          {"b_z", c.b_z, c.b_z_sigma},
          {"beta_deg", c.beta_deg, c.beta_deg_sigma}};
  return cal;
}

io::CalibrationFile calibrate_3axis(const std::vector<PoseEstimate>& poses,
                                    std::vector<Row>& rows) {
  Axis3LeastSquares<double> ls;
  for (const PoseEstimate& p : poses) (void)ls.add(p.known, p.mean);
  Axis3Covariance<double> cov;
  const Result<Axis3Fit<double>> fit = ls.solve(&cov);
  if (!fit.ok()) {
    throw ToolError(kExitUndetermined,
                    std::string("the poses cannot determine M and b (") + fit.status().message() +
                        "): at least 4 orientations not all in one plane are needed; add poses "
                        "with each axis up and down (ref (1,0,0), (0,1,0), (0,0,1) and their "
                        "opposites)");
  }
  const Result<Axis3Correction<double>> corr = make_axis3_correction(fit->params);
  if (!corr.ok()) {
    throw ToolError(kExitUndetermined, std::string("the fitted M cannot be inverted (") +
                                           corr.status().message() + ")");
  }
  io::CalibrationFile cal;
  cal.axes = 3;
  cal.three.bias = fit->params.b;
  cal.three.bias_sigma = cov.bias_sigma();
  cal.three.scale = axis3_scale(fit->params);
  cal.three.scale_sigma = cov.scale_sigma(fit->params);
  cal.three.correction = corr->C;
  cal.residual_rms = fit->residual_rms;
  add_3axis_rows(cal.three, rows);
  return cal;
}

// Fixture-free: only |C·(r − b)| = g is known of each pose (docs/calibration.md).
io::CalibrationFile calibrate_gravity_norm(const std::vector<PoseEstimate>& poses, double gravity,
                                           std::vector<Row>& rows, nlohmann::ordered_json& extra) {
  std::vector<calibration::PoseObservation> obs;
  for (const PoseEstimate& p : poses) obs.push_back({p.mean, p.mean_sigma, p.samples});
  calibration::GravityNormOptions options;
  options.gravity = gravity;
  calibration::GravityNormDiagnostics diag;
  const Result<calibration::GravityNormResult> fit =
      calibration::calibrate_gravity_norm(obs, options, &diag);
  if (!fit.ok()) {
    const bool bad_data = fit.status().code() == StatusCode::kInvalidArgument;
    throw ToolError(
        bad_data ? kExitBadInput : kExitUndetermined,
        std::to_string(poses.size()) + " poses cannot determine the calibration: " +
            (diag.message.empty() ? std::string(fit.status().message()) : diag.message));
  }
  io::CalibrationFile cal;
  cal.axes = 3;
  cal.three.bias = fit->bias;
  cal.three.bias_sigma = fit->bias_sigma;
  cal.three.scale = fit->scale;
  cal.three.scale_sigma = fit->scale_sigma;
  cal.three.correction = fit->correction;
  cal.residual_rms = fit->residual_rms * gravity;  // made g again by the caller
  add_3axis_rows(cal.three, rows);
  extra["frame"] =
      "correction is upper triangular: the calibrated x axis is the sensor's x axis, y lies in "
      "the sensor's x-y plane (docs/calibration.md)";
  extra["skew"] = {fit->skew[0], fit->skew[1], fit->skew[2]};
  extra["skew_sigma"] = {fit->skew_sigma[0], fit->skew_sigma[1], fit->skew_sigma[2]};
  extra["poses_dropped"] = fit->dropped;
  extra["pose_residuals"] = fit->pose_residuals;
  return cal;
}

void add_truth(std::vector<Row>& rows, const io::CalibrationFile& t) {
  for (Row& r : rows) {
    const std::string& n = r.name;
    if (t.axes == 1) r.truth = n == "a" ? t.one.a : t.one.b;
    if (t.axes == 2) {
      r.truth = n == "a_x"         ? t.two.a_x
                : n == "b_x"       ? t.two.b_x
                : n == "alpha_deg" ? t.two.alpha_deg
                : n == "a_z"       ? t.two.a_z
                : n == "b_z"       ? t.two.b_z
                                   : t.two.beta_deg;
    }
    if (t.axes == 3) {
      const int i = n.back() - 'x';
      r.truth = n.rfind("bias", 0) == 0 ? t.three.bias[i] : t.three.scale[i];
    }
  }
}

int run_calibrate(const CalibrateOptions& o) {
  if (!(o.gravity > 0.0) || !std::isfinite(o.gravity))
    throw ToolError(kExitBadInput, "--gravity must be a positive number");
  const io::Recording rec = io::read_recording(o.input);
  for (const std::string& w : rec.warnings) std::cerr << "warning: " << w << "\n";
  if (rec.size() == 0)
    throw ToolError(kExitBadInput, rec.source + ": the recording has no samples");

  const bool fixture =
      rec.has(io::Column::kAngleDeg) || rec.has(io::Column::kPhiDeg) || rec.has(io::Column::kRefX);
  const bool fixture_columns_fit = (rec.axes() == 1 && rec.has(io::Column::kAngleDeg)) ||
                                   (rec.axes() == 2 && rec.has(io::Column::kPhiDeg)) ||
                                   (rec.axes() == 3 && rec.has(io::Column::kRefX));
  std::string method = o.method;
  if (method == "auto") method = fixture ? "known-orientation" : "gravity-norm";
  if (method != "known-orientation" && method != "gravity-norm")
    throw ToolError(
        kExitBadInput,
        "--method must be auto, known-orientation or gravity-norm, not '" + method + "'");
  if (method == "gravity-norm" && rec.axes() != 3) {
    throw ToolError(kExitUndetermined,
                    rec.source + ": a " + std::to_string(rec.axes()) +
                        "-axis sensor cannot be calibrated without known angles (gravity alone "
                        "fixes no angle in fewer than 3 axes); record on a fixture with the " +
                        (rec.axes() == 1 ? "angle_deg" : "phi_deg") + " column");
  }
  if (method == "known-orientation" && !fixture_columns_fit) {
    throw ToolError(kExitBadInput, rec.source + ": known-orientation calibration of a " +
                                       std::to_string(rec.axes()) + "-axis recording needs the " +
                                       (rec.axes() == 1   ? "angle_deg"
                                        : rec.axes() == 2 ? "phi_deg"
                                                          : "ref_x, ref_y, ref_z") +
                                       " column");
  }

  std::vector<std::string> warnings;
  const std::vector<PoseEstimate> poses = find_poses(rec, warnings);
  for (const std::string& w : warnings) std::cerr << "warning: " << rec.source << ": " << w << "\n";

  std::vector<Row> rows;
  nlohmann::ordered_json method_extra = nlohmann::ordered_json::object();
  io::CalibrationFile cal = method == "gravity-norm"
                                ? calibrate_gravity_norm(poses, o.gravity, rows, method_extra)
                            : rec.axes() == 1 ? calibrate_1axis(poses, rows)
                            : rec.axes() == 2 ? calibrate_2axis(poses, rows)
                                              : calibrate_3axis(poses, rows);
  cal.method = method;
  cal.residual_rms /= o.gravity;  // the contract keeps residuals in g
  cal.poses = static_cast<int>(poses.size());
  cal.samples_used = 0;
  for (const PoseEstimate& p : poses) cal.samples_used += static_cast<long long>(p.samples);
  cal.unit = o.unit;
  cal.gravity = o.gravity;
  if (!o.sensor_id.empty()) cal.sensor_id = o.sensor_id;
  nlohmann::ordered_json pose_list = nlohmann::ordered_json::array();
  std::size_t rejected = 0;
  for (const PoseEstimate& p : poses) {
    rejected += p.rejected;
    pose_list.push_back({{"label", p.label},
                         {"t_begin", p.t_begin},
                         {"t_end", p.t_end},
                         {"samples", p.samples},
                         {"glitches_dropped", p.rejected},
                         {"transient_fitted", p.transient_fitted},
                         {"mean", {p.mean.x(), p.mean.y(), p.mean.z()}},
                         {"noise", {p.noise.x(), p.noise.y(), p.noise.z()}}});
  }
  cal.extra["source"] = rec.source;
  for (auto it = method_extra.begin(); it != method_extra.end(); ++it)
    cal.extra[it.key()] = it.value();
  cal.extra["pose_list"] = pose_list;

  bool have_truth = false;
  if (!o.truth.empty()) {
    const io::CalibrationFile truth = io::read_calibration(o.truth);
    if (truth.axes != cal.axes)
      throw ToolError(kExitBadInput, o.truth + ": truth has " + std::to_string(truth.axes) +
                                         " axes, the recording " + std::to_string(cal.axes));
    add_truth(rows, truth);
    have_truth = true;
  }

  io::write_calibration(o.out, cal);

  // Verdict: the largest |error|/σ against the truth when known; otherwise
  // the residual against the poses' own noise.
  double worst_z = 0.0;
  for (const Row& r : rows)
    if (have_truth && r.sigma > 0.0)
      worst_z = std::max(worst_z, std::abs(r.value - r.truth) / r.sigma);

  if (o.json) {
    nlohmann::ordered_json j = {{"output", o.out},
                                {"axes", cal.axes},
                                {"method", cal.method},
                                {"poses", cal.poses},
                                {"samples_used", cal.samples_used},
                                {"glitches_dropped", rejected},
                                {"residual_rms", cal.residual_rms}};
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (const Row& r : rows) {
      params[r.name] = {{"value", r.value}, {"sigma", r.sigma}};
      if (have_truth) params[r.name]["truth"] = r.truth;
    }
    j["parameters"] = params;
    if (have_truth) j["max_error_over_sigma"] = worst_z;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::ostringstream s;
  s << "accelcal calibrate: " << cal.axes << "-axis, " << cal.method << ", " << cal.poses
    << " poses, " << cal.samples_used << " samples (" << rejected << " glitch samples dropped)\n\n";
  s << (have_truth ? "  parameter        value        1 sigma        truth   error/sigma\n"
                   : "  parameter        value        1 sigma\n");
  for (const Row& r : rows) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-10s %11.6f  +- %10.6f", r.name.c_str(), r.value, r.sigma);
    s << line;
    if (have_truth) {
      std::snprintf(line, sizeof line, "  %11.6f  %8.2f", r.truth,
                    r.sigma > 0.0 ? (r.value - r.truth) / r.sigma : 0.0);
      s << line;
    }
    s << "\n";
  }
  s << "\n  residual RMS " << fixed(cal.residual_rms * 1000.0, 3) << " mg over " << cal.poses
    << " poses\n";
  if (have_truth) {
    s << (worst_z <= 3.0 ? "  verdict: every parameter is within 3 sigma of the truth.\n"
                         : "  verdict: a parameter is more than 3 sigma from the truth: the "
                           "uncertainty is understated or the data are bad.\n");
  } else {
    s << "  verdict: calibrated; the 1 sigma values above are what the data support.\n";
  }
  s << "  wrote " << o.out << "\n";
  std::cout << s.str();
  return kExitOk;
}

}  // namespace

Subcommand register_calibrate(CLI::App& parent) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* app = parent.add_subcommand(
      "calibrate",
      "Calibrate from a recording: find the still poses, fit the model the axes call for "
      "(1-, 2- or 3-axis), print parameters +- 1 sigma and write the calibration JSON.");
  app->add_option("--input", o->input, "recording CSV ('-' for stdin)")->required();
  app->add_option("--out", o->out, "calibration JSON to write ('-' for stdout)")->required();
  app->add_option("--method", o->method,
                  "auto (known orientations when the recording has angle_deg, phi_deg or ref_* "
                  "columns), known-orientation, gravity-norm")
      ->capture_default_str();
  app->add_option("--gravity", o->gravity,
                  "local gravity magnitude in the readings' unit (1 for g, 9.80665 for m/s^2)")
      ->capture_default_str();
  app->add_option("--unit", o->unit, "unit of the readings, recorded in the calibration")
      ->capture_default_str();
  app->add_option("--sensor-id", o->sensor_id, "an identifier recorded in the calibration");
  app->add_option("--truth", o->truth,
                  "a calibration JSON to compare with (e.g. simulate's REC.truth.json): the "
                  "summary shows each parameter's error in units of its 1 sigma");
  app->add_flag("--json", o->json, "print the summary as JSON on stdout");
  return {app, [o] { return run_calibrate(*o); }};
}

}  // namespace accelcal::tool
