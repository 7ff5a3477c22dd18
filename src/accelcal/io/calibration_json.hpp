// SPDX-License-Identifier: MIT
// accelcal::io: the calibration JSON as a host struct, read with every check
// the contract requires and written so that it reads back the same, unknown
// keys kept. See docs/contract.md, "Calibration JSON".
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <optional>
#include <string>

#include "accelcal/expected.hpp"

namespace accelcal::io {

inline constexpr const char* kCalibrationFormat = "accelcal-calibration";
inline constexpr int kCalibrationVersion = 1;

/// 1-axis: X = a·cos α + b.
struct Calibration1 {
  double a = 1.0, b = 0.0;
  double a_sigma = 0.0, b_sigma = 0.0;
};

/// 2-axis: X = −a_x·sin(φ + α) + b_x, Z = a_z·cos(φ + β) + b_z.
struct Calibration2 {
  double a_x = 1.0, b_x = 0.0, alpha_deg = 0.0;
  double a_z = 1.0, b_z = 0.0, beta_deg = 0.0;
  double a_x_sigma = 0.0, b_x_sigma = 0.0, alpha_deg_sigma = 0.0;
  double a_z_sigma = 0.0, b_z_sigma = 0.0, beta_deg_sigma = 0.0;
};

/// 3-axis: r = M·u + b, u = correction·(r − bias), correction = M⁻¹,
/// scale[i] = ‖row i of M‖.
struct Calibration3 {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d scale_sigma = Eigen::Vector3d::Zero();
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
};

struct CalibrationFile {
  int axes = 3;  ///< 1, 2 or 3: which of one/two/three holds the parameters
  std::string method;
  double residual_rms = 0.0;  ///< g
  int poses = 0;
  long long samples_used = 0;

  Calibration1 one;
  Calibration2 two;
  Calibration3 three;

  // Optional keys accelcal itself writes when known.
  std::optional<std::string> sensor_id;
  std::optional<std::string> unit;  ///< unit of the raw readings, e.g. "g", "m/s^2", "counts"
  std::optional<double> gravity;    ///< local gravity magnitude used, in `unit`

  /// Every other key of the file (per-pose residuals, time, temperature
  /// terms, and parameters of other models), in file order, written back as is.
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

/// A fitted bias drift with temperature (the file's "temperature" object:
/// `reference_c` and `bias_per_c`, one per axis), which calibrate writes
/// when it fitted one: the bias at T is bias + per_c·(T − reference_c).
struct BiasDrift {
  double reference_c = 25.0;
  /// By slot x, y, z (1 axis: x; 2 axes: x and z); unused slots 0.
  Eigen::Vector3d per_c = Eigen::Vector3d::Zero();
  /// The raw reading with the drift at `temp_c` removed (unchanged when
  /// temp_c is not finite).
  Eigen::Vector3d remove(Eigen::Vector3d r, double temp_c) const {
    if (std::isfinite(temp_c)) r -= per_c * (temp_c - reference_c);
    return r;
  }
};
/// The drift of `cal`, or nothing when it has none. parse_calibration has
/// already refused a malformed one.
std::optional<BiasDrift> bias_drift(const CalibrationFile& cal);

/// The first problem that would make a reader refuse `cal` (same wording as
/// read_calibration's messages), or "" when it is fine.
std::string calibration_problem(const CalibrationFile& cal);

/// Parses and checks; `name` is the file name used in messages.
/// kInvalidArgument "NAME:LINE: invalid JSON ..." or "NAME: <problem>".
Expected<CalibrationFile> parse_calibration(const std::string& text, const std::string& name);
/// Reads `path` ("-" = stdin) and parses it; kUnavailable when it cannot be
/// read.
Expected<CalibrationFile> read_calibration(const std::string& path);

/// The JSON object (known keys first, in contract order, then `extra`).
/// Throws std::invalid_argument when calibration_problem(cal) is not empty:
/// accelcal never writes a file it would refuse to read, and a caller that
/// tries is a bug (a broken precondition, not an Error).
nlohmann::ordered_json calibration_to_json(const CalibrationFile& cal);
/// Pretty text (2-space indent, trailing newline).
std::string calibration_to_text(const CalibrationFile& cal);
/// Writes `path` ("-" = stdout) atomically (write_file_atomically's Errors);
/// std::invalid_argument as calibration_to_json.
Expected<void> write_calibration(const std::string& path, const CalibrationFile& cal);

}  // namespace accelcal::io
