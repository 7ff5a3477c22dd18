// SPDX-License-Identifier: MIT
#include "truth.hpp"

#include <cmath>

#include "accelcal/impl/math.hpp"

namespace accelcal::tool {

io::CalibrationFile truth_from_sensor(const simulation::SensorModel& sensor) {
  constexpr double kRadToDeg = 180.0 / accelcal::impl::pi<double>();
  io::CalibrationFile cal;
  cal.axes = sensor.axes;
  cal.method = "truth";
  cal.unit = "g";
  cal.gravity = 1.0;
  const Eigen::Matrix3d& M = sensor.M;
  if (sensor.axes == 1) {
    cal.one.a = M.row(0).norm();
    cal.one.b = sensor.bias.x();
  } else if (sensor.axes == 2) {
    cal.two.a_x = M.row(0).norm();
    cal.two.alpha_deg = std::atan2(-M(0, 2), M(0, 0)) * kRadToDeg;
    cal.two.b_x = sensor.bias.x();
    cal.two.a_z = M.row(2).norm();
    cal.two.beta_deg = std::atan2(M(2, 0), M(2, 2)) * kRadToDeg;
    cal.two.b_z = sensor.bias.z();
  } else {
    cal.three.bias = sensor.bias;
    cal.three.scale = M.rowwise().norm();
    cal.three.correction = M.inverse();
  }
  // The simulator's bias drifts with temperature about temp_ref_c; a
  // calibration that fits the drift can be compared at its own reference.
  if (sensor.bias_per_c.cwiseAbs().maxCoeff() > 0.0) {
    cal.extra["temperature"] = {
        {"reference_c", sensor.temp_ref_c},
        {"bias_per_c", {sensor.bias_per_c.x(), sensor.bias_per_c.y(), sensor.bias_per_c.z()}}};
  }
  return cal;
}

std::string truth_path_beside(const std::string& recording_path) {
  const std::string suffix = ".csv";
  std::string stem = recording_path;
  if (stem.size() > suffix.size() &&
      stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  return stem + ".truth.json";
}

}  // namespace accelcal::tool
