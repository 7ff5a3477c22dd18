// SPDX-License-Identifier: MIT
// accelcal calibrate: a recording in, a calibration out, with 1σ for every
// parameter and a plain verdict; exit 3 when the data cannot tell.
// See docs/howto.md, "calibrate".
#include <Eigen/Geometry>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "accelcal/axis1.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/calibration/axis2_ellipse.hpp"
#include "accelcal/calibration/gravity_norm.hpp"
#include "accelcal/calibration/known_orientation.hpp"
#include "accelcal/calibration/reading_frame.hpp"
#include "accelcal/expected.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "calibrate.hpp"
#include "command.hpp"
#include "gravity_norm_output.hpp"
#include "poses.hpp"
#include "recording_input.hpp"
#include "text.hpp"
#include "validators.hpp"

namespace accelcal::tool {
namespace {

constexpr double kDeg = accelcal::impl::pi<double>() / 180.0;

// The summary rows of a 3-axis calibration: bias and scale per axis (both
// methods report the same, and both are independent of the frame).
void add_3axis_rows(const io::Calibration3& c, std::vector<Row>& rows) {
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    rows.push_back({std::string("bias_") + names[i], c.bias[i], c.bias_sigma[i]});
  for (int i = 0; i < 3; ++i)
    rows.push_back({std::string("scale_") + names[i], c.scale[i], c.scale_sigma[i]});
}

calibration::UncertaintyTarget target_of(const CalibrateOptions& o) {
  // One number for every parameter: X mg of bias, X·10⁻³ of scale, X mrad.
  calibration::UncertaintyTarget t;
  t.bias_g = o.target_mg * 1e-3;
  t.scale = o.target_mg * 1e-3;
  t.angle_rad = o.target_mg * 1e-3;
  return t;
}

calibration::KnownOrientationOptions known_options(const CalibrateOptions& o) {
  calibration::KnownOrientationOptions k;
  k.gravity = o.gravity;
  if (o.fixture_error_deg == "auto") {
    k.estimate_orientation_sigma = true;
  } else {
    k.orientation_sigma_deg = *parse_number(o.fixture_error_deg);
  }
  k.temperature = o.temperature;
  k.target = target_of(o);
  return k;
}

// A fitted bias drift: a summary row per axis and the JSON's "temperature".
void add_temperature(const calibration::TemperatureTerms& t, const std::vector<std::string>& axes,
                     Outcome& out) {
  if (!t.fitted) return;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    out.rows.push_back({"k_" + axes[i], t.coefficient[ii], t.coefficient_sigma[ii]});
  }
  out.extra["temperature"] = temperature_json(t);
}

// The common part of the three known-orientation fits in the JSON and the
// summary: covariance scale, dropped poses, per-pose residuals, temperature.
void add_known_fit(const calibration::KnownOrientationFit& f, const std::vector<std::string>& axes,
                   Outcome& out) {
  out.cal.residual_rms = f.residual_rms;
  out.extra["chi2"] = f.chi2;
  out.extra["dof"] = f.dof;
  out.extra["covariance_scale"] = f.covariance_scale;
  out.extra["poses_dropped"] = f.dropped;
  out.extra["pose_residuals"] = f.pose_residuals;
  out.extra["fixture_error_prior_deg"] = f.orientation_sigma_deg;
  out.extra["fixture_error_estimated"] = f.orientation_sigma_estimated;
  out.extra["scatter_orientation_chi2"] = f.chi2_orientation;
  out.extra["scatter_orientation_dof"] = f.dof_orientation;
  out.extra["scatter_other_chi2"] = f.chi2_other;
  out.extra["scatter_other_dof"] = f.dof_other;
  out.extra["scatter_explained_by"] = calibration::scatter_explanation(f);
  if (f.dof <= 0) out.extra["held_out_norm_rms"] = nullptr;  // an exact solve: nothing to check
  if (f.orientation_sigma_deg > 0.0) {
    nlohmann::ordered_json e = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& v : f.orientation_error) e.push_back(v.norm() / kDeg);
    out.extra["fixture_error_deg"] = e;
  }
  add_temperature(f.temperature, axes, out);
  out.suggested = f.diagnostics.suggested_orientations;
  out.poses_to_target = f.diagnostics.poses_to_target;
  out.dropped = f.dropped;
}

// A calibrator's refusal: exit 2 for bad data, 3 when the poses cannot
// determine the calibration; `context` goes before the Error's message.
[[noreturn]] void refuse(const Error& error, const std::string& context = "") {
  const bool bad_data = error.code() == StatusCode::kInvalidArgument;
  throw ToolError(bad_data ? kExitBadInput : kExitUndetermined, context + error.message());
}

// A refusal of the calibrators without a fixture, which say what the poses
// leave undetermined but not how many there were.
[[noreturn]] void refuse_fixture_free(const Error& error, std::size_t poses) {
  refuse(error, fmt::format("{} poses cannot determine the calibration: ", poses));
}

double temp_delta(const calibration::TemperatureTerms& t, double temp_c) {
  return t.fitted && std::isfinite(temp_c) ? temp_c - t.reference_c : 0.0;
}

void set_2axis(const Axis2Params<double>& v, const Axis2Params<double>& s, Outcome& out) {
  io::CalibrationFile& cal = out.cal;
  cal.two = {v.a_x, v.b_x, v.alpha / kDeg, v.a_z, v.b_z, v.beta / kDeg,
             s.a_x, s.b_x, s.alpha / kDeg, s.a_z, s.b_z, s.beta / kDeg};
  const auto& c = cal.two;
  out.rows = {{"a_x", c.a_x, c.a_x_sigma},
              {"b_x", c.b_x, c.b_x_sigma},
              {"alpha_deg", c.alpha_deg, c.alpha_deg_sigma},
              {"a_z", c.a_z, c.a_z_sigma},
              {"b_z", c.b_z, c.b_z_sigma},
              {"beta_deg", c.beta_deg, c.beta_deg_sigma}};
}

Outcome calibrate_1axis(const std::vector<PoseEstimate>& poses, const CalibrateOptions& o) {
  std::vector<calibration::KnownPose1> in;
  for (const PoseEstimate& p : poses)
    in.push_back({p.known.x() * kDeg, p.mean.x(), p.mean_sigma.x(), p.samples, p.temp_c});
  const auto fit = calibration::calibrate_axis1_known(in, known_options(o));
  if (!fit.ok()) refuse(fit.error());
  Outcome out;
  out.cal.axes = 1;
  out.cal.one = {fit->params.a, fit->params.b, fit->sigma.a, fit->sigma.b};
  out.rows = {{"a", out.cal.one.a, out.cal.one.a_sigma}, {"b", out.cal.one.b, out.cal.one.b_sigma}};
  add_known_fit(*fit, {"x"}, out);
  const auto f = std::make_shared<calibration::Axis1KnownResult>(*fit);
  const double g = std::abs(fit->params.a);  // residuals in g: by the fitted sensitivity
  out.residual_columns = {"res_x"};
  out.residual = [f, in, g](std::size_t i, const Eigen::Vector3d& r, double temp_c) {
    const double alpha = in[i].angle + f->orientation_error[i].x();
    const double model = axis1_reading(f->params, alpha) +
                         f->temperature.coefficient[0] * temp_delta(f->temperature, temp_c);
    return std::vector<double>{(r.x() - model) / g};
  };
  return out;
}

Outcome calibrate_2axis(const std::vector<PoseEstimate>& poses, const CalibrateOptions& o) {
  std::vector<calibration::KnownPose2> in;
  for (const PoseEstimate& p : poses) {
    in.push_back({p.known.x() * kDeg, p.mean.x(), p.mean.z(), p.mean_sigma.x(), p.mean_sigma.z(),
                  p.samples, p.temp_c});
  }
  const auto fit = calibration::calibrate_axis2_known(in, known_options(o));
  if (!fit.ok()) refuse(fit.error());
  Outcome out;
  out.cal.axes = 2;
  set_2axis(fit->params, fit->sigma, out);
  add_known_fit(*fit, {"x", "z"}, out);
  const auto f = std::make_shared<calibration::Axis2KnownResult>(*fit);
  const double g = std::sqrt(std::abs(fit->params.a_x * fit->params.a_z));
  out.residual_columns = {"res_x", "res_z"};
  out.residual = [f, in, g](std::size_t i, const Eigen::Vector3d& r, double temp_c) {
    const double phi = in[i].phi + f->orientation_error[i].x();
    const Axis2Reading<double> m = axis2_reading(f->params, phi);
    const double dt = temp_delta(f->temperature, temp_c);
    const double kx = f->temperature.fitted ? f->temperature.coefficient[0] : 0.0;
    const double kz = f->temperature.fitted ? f->temperature.coefficient[1] : 0.0;
    return std::vector<double>{(r.x() - m.x - kx * dt) / g, (r.z() - m.z - kz * dt) / g};
  };
  return out;
}

Outcome calibrate_3axis(const std::vector<PoseEstimate>& poses, const CalibrateOptions& o) {
  std::vector<calibration::KnownPose3> in;
  for (const PoseEstimate& p : poses)
    in.push_back({p.known, p.mean, p.mean_sigma, p.samples, p.temp_c});
  const auto fit = calibration::calibrate_axis3_known(in, known_options(o));
  if (!fit.ok()) refuse(fit.error());
  Outcome out;
  out.cal.axes = 3;
  out.cal.three.bias = fit->params.b;
  out.cal.three.bias_sigma = fit->bias_sigma;
  out.cal.three.scale = fit->scale;
  out.cal.three.scale_sigma = fit->scale_sigma;
  out.cal.three.correction = fit->correction;
  add_3axis_rows(out.cal.three, out.rows);
  add_known_fit(*fit, {"x", "y", "z"}, out);
  nlohmann::ordered_json m = nlohmann::ordered_json::array(), ms = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i) {
    m.push_back({fit->params.M(i, 0), fit->params.M(i, 1), fit->params.M(i, 2)});
    ms.push_back({fit->M_sigma(i, 0), fit->M_sigma(i, 1), fit->M_sigma(i, 2)});
  }
  out.extra["M"] = m;
  out.extra["M_sigma"] = ms;
  const auto f = std::make_shared<calibration::Axis3KnownResult>(*fit);
  const double g = fit->scale.mean();
  out.residual_columns = {"res_x", "res_y", "res_z"};
  out.residual = [f, in, g](std::size_t i, const Eigen::Vector3d& r, double temp_c) {
    const Eigen::Vector3d rv = f->orientation_error[i];
    const Eigen::Vector3d u0 = in[i].ref.normalized();
    const Eigen::Vector3d u =
        rv.norm() > 0.0 ? Eigen::Vector3d(Eigen::AngleAxisd(rv.norm(), rv.normalized()) * u0) : u0;
    Eigen::Vector3d model = axis3_reading(f->params, u);
    if (f->temperature.fitted)
      model += f->temperature.coefficient * temp_delta(f->temperature, temp_c);
    const Eigen::Vector3d e = (r - model) / g;
    return std::vector<double>{e.x(), e.y(), e.z()};
  };
  return out;
}

// 2-axis without table angles: the ellipse fit (alpha = 0 by convention).
Outcome calibrate_2axis_ellipse(const std::vector<PoseEstimate>& poses, const CalibrateOptions&) {
  std::vector<calibration::Axis2PoseObservation> in;
  for (const PoseEstimate& p : poses)
    in.push_back({p.mean.x(), p.mean.z(), p.mean_sigma.x(), p.mean_sigma.z(), p.samples});
  calibration::Axis2EllipseOptions options;
  const auto fit = calibration::calibrate_axis2_ellipse(in, options);
  if (!fit.ok()) refuse_fixture_free(fit.error(), poses.size());
  Outcome out;
  out.cal.axes = 2;
  set_2axis(fit->params, fit->sigma, out);
  out.cal.residual_rms = fit->residual_rms / std::sqrt(std::abs(fit->params.a_x * fit->params.a_z));
  out.extra["frame"] =
      "alpha = 0 by convention: without table angles only beta - alpha is determined, and phi "
      "is measured from the sensor's x axis (docs/calibration.md)";
  out.extra["chi2"] = fit->chi2;
  out.extra["dof"] = fit->dof;
  out.extra["covariance_scale"] = fit->covariance_scale;
  out.extra["poses_dropped"] = fit->dropped;
  out.extra["pose_residuals"] = fit->pose_residuals;
  if (fit->dof <= 0) out.extra["held_out_norm_rms"] = nullptr;
  std::vector<double> phi_deg;
  for (double ph : fit->phi) phi_deg.push_back(ph / kDeg);
  out.extra["pose_phi_deg"] = phi_deg;
  out.dropped = fit->dropped;
  const auto f = std::make_shared<calibration::Axis2EllipseResult>(*fit);
  const double g = std::sqrt(std::abs(fit->params.a_x * fit->params.a_z));
  out.residual_columns = {"res_x", "res_z"};
  out.residual = [f, g](std::size_t i, const Eigen::Vector3d& r, double) {
    const Axis2Reading<double> m = axis2_reading(f->params, f->phi[i]);
    return std::vector<double>{(r.x() - m.x) / g, (r.z() - m.z) / g};
  };
  return out;
}

// Fixture-free: only |C·(r − b)| = g is known of each pose (docs/calibration.md).
Outcome calibrate_gravity_norm(const std::vector<PoseEstimate>& poses, const CalibrateOptions& o) {
  std::vector<calibration::PoseObservation> obs;
  for (const PoseEstimate& p : poses)
    obs.push_back({p.mean, p.mean_sigma, p.samples, p.temp_c, p.mean_cov});
  calibration::GravityNormOptions options;
  options.gravity = o.gravity;
  options.target = target_of(o);
  options.temperature = o.temperature;
  const Expected<calibration::GravityNormResult> fit =
      calibration::calibrate_gravity_norm(obs, options);
  if (!fit.ok()) refuse_fixture_free(fit.error(), poses.size());
  Outcome out;
  set_gravity_norm(*fit, out.cal, out.extra);  // poses and samples: run_calibrate counts them
  add_3axis_rows(out.cal.three, out.rows);
  add_temperature(fit->temperature, {"x", "y", "z"}, out);
  out.suggested = fit->diagnostics.suggested_orientations;
  out.poses_to_target = fit->diagnostics.poses_to_target;
  out.dropped = fit->dropped;
  const auto f = std::make_shared<calibration::GravityNormResult>(*fit);
  out.residual_columns = {"res_norm"};
  out.residual = [f](std::size_t, const Eigen::Vector3d& r, double temp_c) {
    Eigen::Vector3d b = f->bias;
    if (f->temperature.fitted)
      b += Eigen::Vector3d(f->temperature.coefficient) * temp_delta(f->temperature, temp_c);
    return std::vector<double>{(f->correction * (r - b)).norm() - 1.0};
  };
  return out;
}

// The truth of each summary row. The simulator's truth is in its own frame
// and at its own reference temperature; two conventions of a fit are
// applied to it so the comparison is like with like: the 2-axis ellipse's
// alpha = 0 (it reports beta − alpha), and a fitted bias drift's reference
// temperature (the bias moves by k·ΔT).
void add_truth(std::vector<Row>& rows, const io::CalibrationFile& t, const Outcome& out,
               bool ellipse) {
  Eigen::Vector3d k = Eigen::Vector3d::Zero();  // truth's drift, per slot x, y, z
  double ref = 0.0;
  if (t.extra.contains("temperature")) {
    const auto& tt = t.extra["temperature"];
    ref = tt.value("reference_c", 0.0);
    if (tt.contains("bias_per_c") && tt["bias_per_c"].size() == 3)
      for (int i = 0; i < 3; ++i) k[i] = tt["bias_per_c"][static_cast<std::size_t>(i)];
  }
  double shift_t = 0.0;  // fit's reference − truth's
  if (out.extra.contains("temperature"))
    shift_t = out.extra["temperature"].value("reference_c", ref) - ref;
  const auto slot = [](const std::string& n) { return n.back() - 'x'; };
  for (Row& r : rows) {
    const std::string& n = r.name;
    if (n.rfind("k_", 0) == 0) {
      r.truth = k[slot(n)];
      continue;
    }
    if (t.axes == 1) r.truth = n == "a" ? t.one.a : t.one.b + k.x() * shift_t;
    if (t.axes == 2) {
      const double alpha = ellipse ? 0.0 : t.two.alpha_deg;
      r.truth = n == "a_x"         ? t.two.a_x
                : n == "b_x"       ? t.two.b_x + k.x() * shift_t
                : n == "alpha_deg" ? alpha
                : n == "a_z"       ? t.two.a_z
                : n == "b_z"       ? t.two.b_z + k.z() * shift_t
                                   : t.two.beta_deg - (t.two.alpha_deg - alpha);
    }
    if (t.axes == 3) {
      const int i = slot(n);
      r.truth = n.rfind("bias", 0) == 0 ? t.three.bias[i] + k[i] * shift_t : t.three.scale[i];
    }
  }
}

// --faces: every pose lies on one of the board's six faces (each axis up and
// down, as PX4 and ArduPilot ask for); its known orientation is the face
// nearest its mean in the poses' own frame (reading_frame: any unit, offset).
void set_faces(std::vector<PoseEstimate>& poses) {
  std::vector<Eigen::Vector3d> means;
  for (const PoseEstimate& p : poses) means.push_back(p.mean);
  const calibration::ReadingFrame frame = calibration::reading_frame(means, 3);
  constexpr double kMaxOffFaceDeg = 25.0;
  for (PoseEstimate& p : poses) {
    const Eigen::Vector3d u = frame.to_normalised(p.mean).normalized();
    Eigen::Index axis = 0;
    u.cwiseAbs().maxCoeff(&axis);
    const double off = std::acos(std::min(1.0, std::abs(u[axis]))) / kDeg;
    if (!(off <= kMaxOffFaceDeg))
      throw ToolError(kExitBadInput,
                      fmt::format("--faces: pose {} (t = {:.2f} s) is {:.1f} deg from the nearest "
                                  "face (at most {:.0f}); --faces needs each pose on a face of "
                                  "the board",
                                  p.label, p.t_begin, off, kMaxOffFaceDeg));
    p.known = Eigen::Vector3d::Zero();
    p.known[axis] = u[axis] > 0.0 ? 1.0 : -1.0;
    p.has_known = true;
  }
}

// The per-sample residuals of the used poses: one row per sample.
void write_residuals(const std::string& path, const io::Recording& rec,
                     const std::vector<PoseEstimate>& poses, const Outcome& out) {
  io::AtomicOutput file = checked_output(io::AtomicOutput::open(path));
  std::vector<std::string> cols = {"t", "pose"};
  cols.insert(cols.end(), out.residual_columns.begin(), out.residual_columns.end());
  io::CsvWriter w(file, cols,
                  {"accelcal calibrate: per-sample residuals (reading - model) in g, of the "
                   "poses used; " +
                   rec.source});
  std::vector<double> row;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (std::find(out.dropped.begin(), out.dropped.end(), i) != out.dropped.end()) continue;
    const PoseEstimate& p = poses[i];
    for (std::size_t k = p.first; k <= p.last; ++k) {
      Eigen::Vector3d r = Eigen::Vector3d::Zero();
      r.x() = rec.ax[k];
      if (rec.axes() == 3) r.y() = rec.ay[k];
      if (rec.axes() >= 2) r.z() = rec.az[k];
      if (!r.allFinite()) continue;
      const double temp = rec.has(io::Column::kTempC) ? rec.temp_c[k] : std::nan("");
      row = {rec.t[k], static_cast<double>(p.label)};
      for (double v : out.residual(i, r, temp)) row.push_back(v);
      checked_output(w.row(row));
    }
  }
  checked_output(file.commit());
}

// The method the recording and the options call for, or why none fits.
std::string choose_method(const io::Recording& rec, const CalibrateOptions& o) {
  const bool fixture =
      rec.has(io::Column::kAngleDeg) || rec.has(io::Column::kPhiDeg) || rec.has(io::Column::kRefX);
  const bool fixture_columns_fit = (rec.axes() == 1 && rec.has(io::Column::kAngleDeg)) ||
                                   (rec.axes() == 2 && rec.has(io::Column::kPhiDeg)) ||
                                   (rec.axes() == 3 && rec.has(io::Column::kRefX));
  if (o.faces) {
    if (rec.axes() != 3 || fixture || (o.method != "auto" && o.method != "known-orientation"))
      throw ToolError(kExitBadInput, rec.source +
                                         ": --faces is for a 3-axis recording without ref columns, "
                                         "calibrated by known orientations");
    return "known-orientation";
  }
  const std::string method =
      o.method != "auto" ? o.method : (fixture ? "known-orientation" : "gravity-norm");
  if (method == "gravity-norm" && rec.axes() == 1) {
    throw ToolError(kExitUndetermined,
                    rec.source +
                        ": a 1-axis sensor cannot be calibrated without known angles (gravity "
                        "alone fixes neither a nor b from one axis); record on a fixture with the "
                        "angle_deg column");
  }
  if (method == "known-orientation" && !fixture_columns_fit) {
    throw ToolError(kExitBadInput,
                    fmt::format("{}: known-orientation calibration of a {}-axis recording needs "
                                "the {} column",
                                rec.source, rec.axes(),
                                rec.axes() == 1   ? "angle_deg"
                                : rec.axes() == 2 ? "phi_deg"
                                                  : "ref_x, ref_y, ref_z"));
  }
  return method;
}

bool is_used(const Outcome& out, std::size_t pose) {
  return std::find(out.dropped.begin(), out.dropped.end(), pose) == out.dropped.end();
}

// The calibration JSON's "pose_list": every pose found, used or not.
nlohmann::ordered_json pose_list_json(const std::vector<PoseEstimate>& poses, const Outcome& out) {
  nlohmann::ordered_json pose_list = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const PoseEstimate& p = poses[i];
    nlohmann::ordered_json j = {
        {"label", p.label},
        {"t_begin", p.t_begin},
        {"t_end", p.t_end},
        {"samples", p.samples},
        {"glitches_dropped", p.rejected},
        {"transient_fitted", p.transient_fitted},
        {"mean", {p.mean.x(), p.mean.y(), p.mean.z()}},
        {"mean_sigma", {p.mean_sigma.x(), p.mean_sigma.y(), p.mean_sigma.z()}},
        {"noise", {p.noise.x(), p.noise.y(), p.noise.z()}}};
    if (!p.mean_cov.isZero(0.0)) {
      j["mean_cov"] = nlohmann::ordered_json::array();
      for (int r = 0; r < 3; ++r)
        j["mean_cov"].push_back({p.mean_cov(r, 0), p.mean_cov(r, 1), p.mean_cov(r, 2)});
    }
    if (std::isfinite(p.temp_c)) j["temp_c"] = p.temp_c;
    j["used"] = is_used(out, i);
    pose_list.push_back(j);
  }
  return pose_list;
}

// What every method's calibration file records beside its parameters.
void fill_calibration(const io::Recording& rec, const std::vector<PoseEstimate>& poses,
                      const std::string& method, const CalibrateOptions& o, Outcome& out) {
  io::CalibrationFile& cal = out.cal;
  cal.method = method;
  cal.poses = static_cast<int>(poses.size() - out.dropped.size());
  cal.samples_used = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (is_used(out, i)) cal.samples_used += static_cast<long long>(poses[i].samples);
  }
  cal.unit = o.unit;
  cal.gravity = o.gravity;
  if (!o.sensor_id.empty()) cal.sensor_id = o.sensor_id;
  cal.extra["source"] = rec.source;
  if (rec.full_scale) cal.extra["full_scale"] = {rec.full_scale->low, rec.full_scale->high};
  for (auto it = out.extra.begin(); it != out.extra.end(); ++it) cal.extra[it.key()] = it.value();
  cal.extra["pose_list"] = pose_list_json(poses, out);
  if (!out.suggested.empty()) {
    cal.extra["next_orientations"] = out.suggested;
    cal.extra["poses_to_target"] = out.poses_to_target;
    cal.extra["target_mg"] = o.target_mg;
  }
}

// --truth: each row's truth; the largest |error|/σ.
double compare_with_truth(const CalibrateOptions& o, bool ellipse, Outcome& out) {
  const io::CalibrationFile truth = checked_input(io::read_calibration(o.truth));
  if (truth.axes != out.cal.axes)
    throw ToolError(kExitBadInput, fmt::format("{}: truth has {} axes, the recording {}", o.truth,
                                               truth.axes, out.cal.axes));
  add_truth(out.rows, truth, out, ellipse);
  double worst_z = 0.0;
  for (const Row& r : out.rows)
    if (r.sigma > 0.0 && std::isfinite(r.truth))
      worst_z = std::max(worst_z, std::abs(r.value - r.truth) / r.sigma);
  return worst_z;
}

Outcome calibrate_poses(const std::vector<PoseEstimate>& poses, int axes, const std::string& method,
                        const CalibrateOptions& o) {
  if (method == "gravity-norm")
    return axes == 2 ? calibrate_2axis_ellipse(poses, o) : calibrate_gravity_norm(poses, o);
  return axes == 1   ? calibrate_1axis(poses, o)
         : axes == 2 ? calibrate_2axis(poses, o)
                     : calibrate_3axis(poses, o);
}

int run_calibrate(const CalibrateOptions& o) {
  std::optional<io::FullScale> full_scale;  // --full-scale, validated while parsing
  const bool given = !o.full_scale.empty() && parse_full_scale(o.full_scale, &full_scale);
  io::Recording rec = read_input_recording(o.input, "calibrate", o.in);
  if (given) rec.full_scale = full_scale;
  const std::string method = choose_method(rec, o);

  std::vector<std::string> warnings;
  std::vector<PoseEstimate> poses = find_poses(rec, warnings);
  for (const std::string& w : warnings) std::cerr << "warning: " << rec.source << ": " << w << "\n";
  if (o.faces) set_faces(poses);

  Outcome out = calibrate_poses(poses, rec.axes(), method, o);
  fill_calibration(rec, poses, method, o, out);
  CalibrateSummary summary{o, out, poses};
  for (const PoseEstimate& p : poses) summary.glitches += p.rejected;
  if (!o.truth.empty()) {
    summary.worst_z = compare_with_truth(o, method == "gravity-norm" && rec.axes() == 2, out);
    summary.have_truth = true;
  }

  checked_output(io::write_calibration(o.out, out.cal));
  if (!o.residuals.empty()) write_residuals(o.residuals, rec, poses, out);
  if (o.json)
    std::cout << summary_json(summary).dump(2) << "\n";
  else
    std::cout << summary_text(summary);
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
  add_input_options(app, o->in);
  app->add_option("--method", o->method,
                  "auto (known orientations when the recording has angle_deg, phi_deg or ref_* "
                  "columns), known-orientation, gravity-norm")
      ->check(one_of({"auto", "known-orientation", "gravity-norm"}))
      ->capture_default_str();
  app->add_option("--gravity", o->gravity,
                  "local gravity magnitude in the readings' unit (1 for g, 9.80665 for m/s^2), "
                  "recorded in the calibration; no result depends on it: every fit solves in "
                  "the poses' own frame, so raw counts with any offset need no conversion")
      ->check(positive_number())
      ->capture_default_str();
  app->add_option("--unit", o->unit, "unit of the readings, recorded in the calibration")
      ->capture_default_str();
  app->add_option("--sensor-id", o->sensor_id, "an identifier recorded in the calibration");
  app->add_option("--truth", o->truth,
                  "a calibration JSON to compare with (e.g. simulate's REC.truth.json): the "
                  "summary shows each parameter's error in units of its 1 sigma");
  app->add_flag("--json", o->json, "print the summary as JSON on stdout");
  app->add_option("--fixture-error-deg", o->fixture_error_deg,
                  "known-orientation: 1 sigma of each pose's orientation error (an imprecise "
                  "fixture), fitted per pose under that prior; 0 = exact fixture; auto = exact "
                  "unless the poses scatter beyond their noise, then estimated from the data")
      ->check(word_or_non_negative("auto"))
      ->capture_default_str();
  app->add_option("--temperature", o->temperature,
                  "bias temperature coefficients: auto (when temp_c spans >= 10 C), on, off")
      ->transform(
          to_enum<calibration::TemperatureModel>({{"auto", calibration::TemperatureModel::kAuto},
                                                  {"on", calibration::TemperatureModel::kOn},
                                                  {"off", calibration::TemperatureModel::kOff}}))
      ->default_str("auto");
  app->add_option("--target-mg", o->target_mg,
                  "the 1 sigma aimed at (mg of bias, 1e-3 of scale, mrad of angle), for the "
                  "estimate of how many more poses are needed")
      ->check(positive_number())
      ->capture_default_str();
  app->add_option("--full-scale", o->full_scale,
                  "where the readings pin (G for +-G, LOW:HIGH, or none), in their unit; poses "
                  "at it are not used. Default: the recording's '# full-scale:' comment")
      ->check(full_scale_text());
  app->add_flag("--faces", o->faces,
                "3-axis: the poses are the board's faces (each axis up and down, as PX4 and "
                "ArduPilot ask for): calibrate all twelve parameters by known orientations, "
                "each pose's face taken as the one nearest its reading");
  app->add_option("--residuals", o->residuals,
                  "also write the per-sample residuals (reading - model, in g) of every sample "
                  "of the used poses, glitches included, to this CSV");
  return {app, [o] { return run_calibrate(*o); }};
}

}  // namespace accelcal::tool
