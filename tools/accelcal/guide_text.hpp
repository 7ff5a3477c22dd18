// SPDX-License-Identifier: MIT
// What `accelcal guide` says to a person: how to place the board for an
// orientation, in the sensor's axes, with a small drawing a terminal shows.
#pragma once

#include <Eigen/Core>

#include <string>

#include "accelcal/calibration/pose_guidance.hpp"

namespace accelcal::tool {

/// The instruction for pose `number` (1-based): a sentence and, below it,
/// bars showing how much each sensor axis should point up. Ends with a
/// newline.
std::string placement_instruction(int number, const calibration::OrientationCandidate& c);

/// One line of live feedback: the current reading against the target
/// direction, e.g. "now x +0.98 y -0.02 z +0.10 g, 4 deg off".
std::string live_reading(const Eigen::Vector3d& reading, const Eigen::Vector3d& target);

}  // namespace accelcal::tool
