// SPDX-License-Identifier: MIT
// A gravity-norm calibration as the calibration JSON has it: what calibrate
// and guide both write.
#pragma once

#include <nlohmann/json.hpp>

#include "accelcal/calibration/gravity_norm.hpp"
#include "accelcal/calibration/robust_fit.hpp"
#include "accelcal/io/calibration_json.hpp"

namespace accelcal::tool {

/// The JSON's "temperature" object of a fitted drift (null when not fitted).
nlohmann::ordered_json temperature_json(const calibration::TemperatureTerms& t);

/// Sets the 3-axis parameters, residual_rms, poses and samples_used of
/// `cal`, and puts the fit's details (frame, skew, chi2, dof, covariance
/// scale, dropped poses, per-pose residuals, temperature) into `extra`.
void set_gravity_norm(const calibration::GravityNormResult& fit, io::CalibrationFile& cal,
                      nlohmann::ordered_json& extra);

}  // namespace accelcal::tool
