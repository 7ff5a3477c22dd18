// SPDX-License-Identifier: MIT
// The simulator's true parameters in the calibration file's terms.
#pragma once

#include <string>

#include "accelcal/io/calibration_json.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"

namespace accelcal::tool {

/// The calibration a perfect calibrator would find for `sensor` (sigmas 0,
/// method "truth"). Rows of M are read back into the study's parameters:
/// 2-axis row x = a_x·(cos α, 0, −sin α), row z = a_z·(sin β, 0, cos β).
io::CalibrationFile truth_from_sensor(const simulation::SensorModel& sensor);

/// REC.csv -> REC.truth.json (any other name: NAME.truth.json).
std::string truth_path_beside(const std::string& recording_path);

}  // namespace accelcal::tool
