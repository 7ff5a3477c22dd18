// SPDX-License-Identifier: MIT
// Static poses of a recording: where the device was still, and what it read.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "accelcal/io/recording.hpp"

namespace accelcal::tool {

struct PoseEstimate {
  int label = -1;                   ///< the pose column's value, or the detector's index
  std::size_t first = 0, last = 0;  ///< row range of the samples used (inclusive)
  double t_begin = 0.0, t_end = 0.0;
  std::size_t samples = 0;   ///< samples behind the mean
  std::size_t rejected = 0;  ///< glitch samples dropped
  /// The mean is X_static of a fitted settling swing (the study's Model 2).
  bool transient_fitted = false;
  Eigen::Vector3d mean_sigma = Eigen::Vector3d::Zero();  ///< 1σ of mean
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        ///< per axis (unused axes 0)
  Eigen::Vector3d noise = Eigen::Vector3d::Zero();       ///< per-axis standard deviation
  /// 3-axis: the mean's covariance between the axes (zero otherwise).
  Eigen::Matrix3d mean_cov = Eigen::Matrix3d::Zero();
  /// The fixture's known value, when the recording has it: angle_deg (1-axis),
  /// phi_deg (2-axis) in known.x(), or ref_x/y/z.
  bool has_known = false;
  Eigen::Vector3d known = Eigen::Vector3d::Zero();
  /// Mean temp_c over the pose's rows, °C; NaN when the recording has none.
  double temp_c = std::nan("");
};

/// The poses of `rec`, found by calibration::segment_recording (the core's
/// static detector, glitch removal, settling-swing fit): over the whole
/// recording, or, when it has a pose column, within each labelled run
/// (labels < 0 are motion), taking the run's longest still stretch. Problems that do not stop the
/// calibration (a pose too short, a fixture value that changes inside a
/// pose, a pose read at the recording's full scale, which is left out) are
/// appended to `warnings`.
std::vector<PoseEstimate> find_poses(const io::Recording& rec, std::vector<std::string>& warnings);

}  // namespace accelcal::tool
