// SPDX-License-Identifier: MIT
// `accelcal calibrate`: its options, what a fit hands to the output, and the
// text and JSON summaries (calibrate_summary.cpp; docs/howto.md).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "accelcal/calibration/robust_fit.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "poses.hpp"
#include "recording_input.hpp"

namespace accelcal::tool {

struct CalibrateOptions {
  std::string input;
  std::string out;
  std::string method = "auto";
  double gravity = 1.0;
  std::string unit = "g";
  std::string sensor_id;
  std::string truth;
  bool json = false;
  std::string fixture_error_deg = "auto";
  calibration::TemperatureModel temperature = calibration::TemperatureModel::kAuto;
  double target_mg = 0.5;
  std::string residuals;
  std::string full_scale;
  InputOptions in;
  bool faces = false;
};

/// One line of the summary: a parameter, its 1σ and, when known, the truth.
struct Row {
  std::string name;
  double value;
  double sigma;
  double truth = std::nan("");
};

/// What the method-specific parts hand to the common output: the rows of the
/// summary, method details for the JSON, guidance, and the per-sample residual.
struct Outcome {
  io::CalibrationFile cal;
  std::vector<Row> rows;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
  std::vector<std::string> suggested;
  int poses_to_target = -1;
  std::vector<std::size_t> dropped;
  /// Per-sample residual columns (in g) and how to compute them for one
  /// reading of pose `pose` (an index into the poses).
  std::vector<std::string> residual_columns;
  std::function<std::vector<double>(std::size_t pose, const Eigen::Vector3d& reading,
                                    double temp_c)>
      residual;
};

/// A finished calibration as the summaries show it.
struct CalibrateSummary {
  const CalibrateOptions& options;
  const Outcome& out;  ///< out.cal is the calibration written
  const std::vector<PoseEstimate>& poses;
  std::size_t glitches = 0;  ///< glitch samples dropped over all poses
  bool have_truth = false;   ///< rows carry the truth (--truth)
  double worst_z = 0.0;      ///< the largest |error|/σ against the truth
};

/// The summary `--json` prints.
nlohmann::ordered_json summary_json(const CalibrateSummary& s);
/// The summary a person reads.
std::string summary_text(const CalibrateSummary& s);

}  // namespace accelcal::tool
