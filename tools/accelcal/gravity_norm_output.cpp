// SPDX-License-Identifier: MIT
#include "gravity_norm_output.hpp"

#include <cmath>
#include <vector>

namespace accelcal::tool {

nlohmann::ordered_json temperature_json(const calibration::TemperatureTerms& t) {
  if (!t.fitted) return nullptr;
  std::vector<double> k(t.coefficient.data(), t.coefficient.data() + t.coefficient.size());
  std::vector<double> ks(t.coefficient_sigma.data(),
                         t.coefficient_sigma.data() + t.coefficient_sigma.size());
  return {{"reference_c", t.reference_c}, {"bias_per_c", k}, {"bias_per_c_sigma", ks}};
}

void set_gravity_norm(const calibration::GravityNormResult& fit, io::CalibrationFile& cal,
                      nlohmann::ordered_json& extra) {
  cal.axes = 3;
  cal.method = "gravity-norm";
  cal.three.bias = fit.bias;
  cal.three.bias_sigma = fit.bias_sigma;
  cal.three.scale = fit.scale;
  cal.three.scale_sigma = fit.scale_sigma;
  cal.three.correction = fit.correction;
  cal.residual_rms = fit.residual_rms;
  cal.poses = static_cast<int>(fit.poses_used);
  cal.samples_used = static_cast<long long>(fit.samples_used);
  if (fit.temperature.fitted) extra["temperature"] = temperature_json(fit.temperature);
  extra["frame"] =
      "correction is upper triangular: the calibrated x axis is the sensor's x axis, y lies in "
      "the sensor's x-y plane (docs/calibration.md)";
  extra["skew"] = {fit.skew[0], fit.skew[1], fit.skew[2]};
  extra["skew_sigma"] = {fit.skew_sigma[0], fit.skew_sigma[1], fit.skew_sigma[2]};
  extra["chi2"] = fit.chi2;
  extra["dof"] = fit.dof;
  extra["covariance_scale"] = fit.covariance_scale;
  extra["poses_dropped"] = fit.dropped;
  extra["pose_residuals"] = fit.pose_residuals;
  extra["fixed"] = fit.fixed;
  extra["model_misfit"] = fit.misfit;
  if (std::isfinite(fit.held_out_norm_rms))
    extra["held_out_norm_rms"] = fit.held_out_norm_rms;
  else
    extra["held_out_norm_rms"] = nullptr;
  extra["held_out_poses"] = fit.held_out_poses;
}

}  // namespace accelcal::tool
