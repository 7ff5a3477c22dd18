// SPDX-License-Identifier: MIT
// testbed: recordings of static poses with their truth, generated from the physics alone.
//
// Independent of the project's simulator and headers by design, so that a bug shared by
// the simulator and the calibrators cannot hide itself. Everything here follows the
// project's model conventions:
//   1-axis  X = a cos(alpha) + b            (alpha: sensitive axis to the vertical)
//   2-axis  X = -a_x sin(phi + alpha) + b_x,  Z = a_z cos(phi + beta) + b_z
//   3-axis  r = M u + b,  M = diag(a) E      (u: unit gravity reaction, +z up reads (0,0,1))
// A swing is a rotation theta(t) of the device; readings are the model at the rotated
// orientation, exactly, so second-order effects (1 - cos theta) come from the geometry.
// A seed gives the same recording on every platform: the generator and the Gaussian
// draws are our own (no std::*_distribution).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace testbed {

struct SwingTruth {           // the swing as generated: which form and its parameters
  std::string form = "none";  // "none", "damped_sine", "overdamped", "two_mode", "creep"
  double t0 = 0;              // start (s, sensor clock k/rate): pose start or after a still stretch
  // theta(t) for tau = t - t0 >= 0 (0 before):
  //   damped_sine  A e^(-s tau) sin(w tau + p)
  //   two_mode     A e^(-s tau) sin(w tau + p) + A2 e^(-s2 tau) sin(w2 tau + p2)
  //   overdamped   A e^(-s tau) + A2 e^(-s2 tau)   (A2 = 0: a single exponential)
  //   creep        A e^(-s tau)                    (s = 1 / time constant; a few mg)
  double amplitude_g = 0, damping_per_s = 0, omega_rad_s = 0, phase = 0;
  double amplitude2_g = 0, damping2_per_s = 0, omega2_rad_s = 0, phase2 = 0;
};

/// theta(t) of a swing (radians, = the linear reading amplitude in g for small angles).
double swing_angle(const SwingTruth& s, double t);
/// A bound on |theta| from t on (the envelope), used for the still mask.
double swing_envelope(const SwingTruth& s, double t);

struct PoseTruth {
  std::size_t first = 0, last = 0;  // rows: end of the move .. start of the next move, inclusive
  double angle_rad = 0;             // 1-axis alpha or 2-axis phi (nominal, the fixture's value)
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();  // 3-axis: nominal gravity reaction, ideal frame
  Eigen::Vector3d swing_axis = Eigen::Vector3d::UnitX();  // 3-axis: rotation axis (sensor frame)
  SwingTruth swing;
};

struct SensorTruth {  // in the recording's output unit
  int axes = 3;
  double a = 1, b = 0;                                             // 1-axis
  double a_x = 1, b_x = 0, alpha = 0, a_z = 1, b_z = 0, beta = 0;  // 2-axis (angles in rad)
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();                 // 3-axis
  Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
  double noise_g = 0, lsb_g = 0;        // white noise sigma and quantisation step, in g (0: none)
  double counts_per_g = 1, offset = 0;  // reading_out = reading_g * counts_per_g + offset
  double tremor_g = 0;                  // hand tremor amplitude per rotation component (rad)
};

struct TimeGap {  // a dropped stretch, sensor clock
  double start_s = 0, end_s = 0;
};

struct Recording {
  std::string family;
  std::uint64_t seed = 0;
  int axes = 3;
  double rate_hz = 100;      // the sensor's rate (a faster logger may repeat samples)
  bool fixture = true;       // known orientations (angle_deg / phi_deg / ref_*) exist
  Eigen::VectorXd t;         // seconds, non-decreasing
  Eigen::MatrixXd readings;  // rows = samples, cols = axes (x; x,z; x,y,z), output units
  std::vector<char> still;   // 1: inside a pose, no glitch, swing/creep deviation < 0.1 noise
  std::vector<char> glitch;  // 1: a glitch sample
  std::vector<char> repeat;  // 1: the logger repeated the previous row's sensor sample
  std::vector<PoseTruth> poses;
  std::vector<TimeGap> gaps;
  SensorTruth sensor;
};

/// The noise-free, swing-free reading of a pose (the model at the nominal orientation).
Eigen::VectorXd static_reading(const Recording& r, std::size_t pose);

enum class SwingKind { kDampedSine, kTwoMode, kOverdampedOrCreep };

struct Range {
  double lo = 0, hi = 0;
};

struct Family {
  std::string name;
  std::string description;
  int axes = 3;
  double rate_hz = 100;
  bool hand = false;  // hand-held: random orientations, tremor, wobbly moves
  int poses = 24;
  Range pose_s{2, 2};    // pose duration
  Range move_s{0.3, 1};  // move duration
  Range still_s{0, 0};   // still stretch before the swing (3-axis fixture)
  SwingKind swing = SwingKind::kDampedSine;
  Range amp_g{0.02, 0.06}, omega{5, 20}, sigma{2, 6};
  Range amp2_g{0.01, 0.03}, omega2{12, 20}, sigma2{4, 8};  // second mode
  Range noise_g{0.002, 0.002};
  Range tremor_g{0, 0};  // hand tremor amplitude (8-12 Hz)
  double glitch_fraction = 0;
  double counts_per_g = 1, offset = 0;
  double lsb_g = 0;           // quantisation step in g (0: none)
  Range lsb_from_g{0, 0};     // when set: lsb drawn per seed and counts_per_g = 1 / lsb
  int unsigned_bits = 0;      // when set: output clamped to [0, 2^bits - 1]
  int max_repeats = 1;        // a logger faster than the sensor: each sample 1..max_repeats times
  double jitter_periods = 0;  // timestamp jitter sigma, in sample periods
  int gaps = 0;
  Range gap_s{0.05, 0.5};
};

std::vector<Family> families();  // the standard list, in a fixed order
std::optional<Family> family(const std::string& name);

/// Deterministic in (f, seed); the sensor's parameters are drawn per seed.
Recording generate(const Family& f, std::uint64_t seed);

/// The project's recording CSV. known_columns: add the fixture's value (angle_deg, phi_deg or
/// ref_x,ref_y,ref_z; fixtures only) and a pose label, and keep only the rows inside poses.
/// Returns false (with a message on stderr) when the file cannot be written.
bool write_csv(const Recording& r, const std::string& path, bool known_columns);

}  // namespace testbed
