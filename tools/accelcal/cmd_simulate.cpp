// SPDX-License-Identifier: MIT
// accelcal simulate: a recording from the virtual accelerometer, and beside
// it the true parameters as a calibration JSON, so any calibration can be
// checked against the truth. See docs/howto.md, "simulate".
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "accelcal/impl/math.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"
#include "command.hpp"
#include "truth.hpp"
#include "validators.hpp"

namespace accelcal::tool {
namespace {

namespace sim = accelcal::simulation;

struct SimulateOptions {
  std::string out;
  std::string truth;
  std::string preset = "mems-3axis";
  std::string mode = "free";
  std::uint64_t seed = 1;
  int poses = 0;  // 0: the mode's default set
  double hold_s = 4.0;
  double noise = -1.0;  // <0: the preset's
  double lsb = 0.0;
  double full_scale = 16.0;
  double placement_deg = -1.0;  // <0: 0.05° on a fixture, 3° by hand
  double bias_tc = 0.0;
  /// Rate, swing, carrying, glitches, temperature: the simulator's defaults.
  sim::MotionModel motion;
  bool no_pose_column = false;
};

std::vector<Eigen::Vector3d> nominal_orientations(const SimulateOptions& o, int axes,
                                                  std::mt19937_64& rng,
                                                  std::vector<double>& angles_deg) {
  std::vector<Eigen::Vector3d> out;
  const bool fixture = o.mode == "fixture";
  if (axes == 1 || axes == 2) {
    const int n = o.poses > 0 ? o.poses : (axes == 1 ? 12 : 8);
    std::uniform_real_distribution<double> any(-180.0, 180.0);
    for (int i = 0; i < n; ++i) {
      // A fixture steps evenly round the circle; a hand goes anywhere.
      const double angle = fixture ? 360.0 * i / n : any(rng);
      angles_deg.push_back(axes == 1 && angle < 0.0 ? angle + 360.0 : angle);
      out.push_back(axes == 1 ? sim::orientation_1axis(angle) : sim::orientation_2axis(angle));
    }
    return out;
  }
  if (fixture && o.poses <= 0) {
    // Six faces and eight corners: every axis up and down, and every pair mixed.
    out = sim::six_faces();
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) out.push_back(Eigen::Vector3d(sx, sy, sz).normalized());
    return out;
  }
  const int n = o.poses > 0 ? o.poses : 20;
  out = sim::sphere_spread(n);
  if (!fixture) {
    // Hands do not follow a lattice: turn the whole set at random.
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::Quaterniond q(Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).normalized());
    for (auto& u : out) u = q * u;
  }
  return out;
}

// The preset's sensor with the options' noise, step, range and drift.
sim::SensorModel simulated_sensor(const sim::Preset& preset, const SimulateOptions& o) {
  sim::SensorModel sensor = preset.sensor;
  if (o.noise >= 0.0) sensor.noise_sigma = o.noise;
  sensor.lsb = o.lsb;
  sensor.full_scale = o.full_scale;
  sensor.bias_per_c = Eigen::Vector3d::Constant(o.bias_tc);
  sensor.temp_ref_c = o.motion.temp_start_c;
  return sensor;
}

// The recording's columns: the axes, then temperature, pose and the
// fixture's known values as asked for.
io::RecordingLayout simulated_layout(const SimulateOptions& o, int axes, bool temperature) {
  std::vector<io::Column> optional;
  if (temperature) optional.push_back(io::Column::kTempC);
  if (!o.no_pose_column) optional.push_back(io::Column::kPose);
  if (o.mode == "fixture") {
    if (axes == 1) optional.push_back(io::Column::kAngleDeg);
    if (axes == 2) optional.push_back(io::Column::kPhiDeg);
    if (axes == 3) {
      optional.insert(optional.end(), {io::Column::kRefX, io::Column::kRefY, io::Column::kRefZ});
    }
  }
  io::RecordingLayout layout;
  layout.axes = axes;
  layout.present[static_cast<std::size_t>(io::Column::kT)] = true;
  layout.present[static_cast<std::size_t>(io::Column::kAx)] = true;
  layout.present[static_cast<std::size_t>(io::Column::kAy)] = axes == 3;
  layout.present[static_cast<std::size_t>(io::Column::kAz)] = axes >= 2;
  for (io::Column c : optional) layout.present[static_cast<std::size_t>(c)] = true;
  return layout;
}

// One simulated sample as a recording row; on a fixture with its known value
// (carried samples carry the value of the pose being approached).
io::Sample recording_row(const sim::Sample& s, bool fixture, int axes,
                         const std::vector<double>& angles) {
  io::Sample row;
  row.t = s.t;
  row.ax = s.reading.x();
  row.ay = s.reading.y();
  row.az = s.reading.z();
  row.temp_c = s.temp_c;
  row.pose = s.pose;
  if (!fixture) return row;
  constexpr double kDegPerRad = 180.0 / accelcal::impl::pi<double>();
  const std::size_t k = static_cast<std::size_t>(s.pose >= 0 ? s.pose : 0);
  const Eigen::Vector3d& ref = s.nominal;
  if (axes == 1) row.angle_deg = s.pose >= 0 ? angles[k] : std::acos(ref.x()) * kDegPerRad;
  if (axes == 2) row.phi_deg = std::atan2(-ref.x(), ref.z()) * kDegPerRad;
  row.ref_x = ref.x();
  row.ref_y = ref.y();
  row.ref_z = ref.z();
  return row;
}

// The truth file beside the recording: the sensor and how it was simulated.
io::CalibrationFile simulated_truth(const SimulateOptions& o, const sim::SensorModel& sensor,
                                    const sim::MotionModel& motion, std::size_t poses,
                                    std::size_t samples) {
  io::CalibrationFile truth = truth_from_sensor(sensor);
  truth.poses = static_cast<int>(poses);
  truth.samples_used = static_cast<long long>(samples);
  truth.extra["simulated"] = {{"preset", o.preset},
                              {"mode", o.mode},
                              {"seed", o.seed},
                              {"noise_sigma", sensor.noise_sigma},
                              {"rate_hz", motion.rate_hz},
                              {"placement_error_deg", motion.placement_error_deg},
                              {"glitch_rate", motion.glitch_rate}};
  if (o.bias_tc != 0.0) truth.extra["bias_per_c"] = {o.bias_tc, o.bias_tc, o.bias_tc};
  return truth;
}

int run_simulate(const SimulateOptions& o) {
  const sim::Preset* preset = sim::find_preset(o.preset);  // validated by --preset
  if (o.out == "-" && o.truth.empty())
    throw ToolError(kExitBadInput, "--out - (stdout) needs --truth PATH for the true parameters");
  const sim::SensorModel sensor = simulated_sensor(*preset, o);
  const int axes = sensor.axes;
  sim::MotionModel motion = o.motion;
  motion.placement_error_deg =
      o.placement_deg >= 0.0 ? o.placement_deg : (o.mode == "fixture" ? 0.05 : 3.0);
  motion.planar = axes == 2;

  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<double> angles;
  const auto nominal = nominal_orientations(o, axes, rng, angles);
  std::vector<sim::PoseStep> script;
  for (const auto& u : nominal) script.push_back({u, o.hold_s});
  sim::HandDevice device(sensor, motion, o.seed);
  const std::vector<sim::Sample> samples = sim::run_script(device, script);

  const std::string truth_path = !o.truth.empty() ? o.truth : truth_path_beside(o.out);
  std::vector<std::string> comments = {
      fmt::format("accelcal simulate --preset {} --mode {} --seed {}", o.preset, o.mode, o.seed),
      preset->description,
      "pose = -1 marks samples taken while the device was carried between poses",
      io::full_scale_comment({-sensor.clip_limit(), sensor.clip_limit()})};
  if (o.out != "-") comments.push_back("true parameters: " + truth_path);
  io::AtomicOutput out = checked_output(io::AtomicOutput::open(o.out));
  const bool temperature = motion.temp_per_s != 0.0 || o.bias_tc != 0.0;
  io::RecordingWriter writer(out, simulated_layout(o, axes, temperature), comments);
  for (const sim::Sample& s : samples)
    checked_output(writer.write(recording_row(s, o.mode == "fixture", axes, angles)));

  // The truth first: if it cannot be written, the recording is not left
  // half-promised either (its temporary is dropped when `out` is destroyed).
  checked_output(io::write_calibration(
      truth_path, simulated_truth(o, sensor, motion, nominal.size(), samples.size())));
  checked_output(out.commit());
  std::cerr << "simulate: " << samples.size() << " samples, " << nominal.size() << " poses, "
            << axes << "-axis '" << o.preset << "' (" << o.mode << ") -> "
            << (o.out == "-" ? std::string("<stdout>") : o.out) << "; truth -> " << truth_path
            << "\n";
  return kExitOk;
}

}  // namespace

Subcommand register_simulate(CLI::App& parent) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* app = parent.add_subcommand(
      "simulate",
      "Record a simulated accelerometer (bias, scale, misaligned axes, noise, placement swing, "
      "hand motion, glitches) and write its true parameters beside the recording.");
  app->add_option("--out", o->out, "recording CSV to write ('-' for stdout)")->required();
  app->add_option("--truth", o->truth,
                  "true parameters as a calibration JSON (default: beside --out, "
                  "REC.truth.json)");
  std::string preset_help = "sensor preset:";
  std::vector<std::string> preset_names;
  for (const auto& p : sim::presets()) {
    preset_help += "\n  " + p.name + ": " + p.description;
    preset_names.push_back(p.name);
  }
  app->add_option("--preset", o->preset, preset_help)
      ->check(one_of(preset_names))
      ->capture_default_str();
  app->add_option("--mode", o->mode,
                  "fixture: known angles/orientations written as angle_deg, phi_deg or ref_* "
                  "columns; free: orientations unknown, as by hand")
      ->check(one_of({"fixture", "free"}))
      ->capture_default_str();
  app->add_option("--seed", o->seed, "random seed: the same seed gives the same recording")
      ->capture_default_str();
  app->add_option("--poses", o->poses, "number of poses (default: 12, 8, 14 fixture / 20 free)");
  app->add_option("--hold", o->hold_s, "seconds each pose is held, settling included")
      ->capture_default_str();
  app->add_option("--rate", o->motion.rate_hz, "sample rate, Hz")->capture_default_str();
  app->add_option("--noise", o->noise, "white noise per axis, g (1 sigma; default: the preset's)");
  app->add_option("--lsb", o->lsb,
                  "quantisation step, g (0: none; an ADXL345 at full "
                  "resolution: 0.0039)")
      ->capture_default_str();
  app->add_option("--full-scale", o->full_scale, "readings saturate at +-this, g")
      ->capture_default_str();
  app->add_option("--glitch-rate", o->motion.glitch_rate,
                  "probability per sample of a garbage reading on one axis")
      ->capture_default_str();
  app->add_option("--placement-error", o->placement_deg,
                  "1 sigma placement error, degrees (default: 0.05 fixture, 3 free)");
  app->add_option("--swing", o->motion.swing_amplitude_deg,
                  "settling swing amplitude after placement, degrees")
      ->capture_default_str();
  app->add_option("--swing-damping", o->motion.swing_damping, "swing decay rate sigma, 1/s")
      ->capture_default_str();
  app->add_option("--swing-omega", o->motion.swing_omega, "swing angular frequency omega, rad/s")
      ->capture_default_str();
  app->add_option("--motion", o->motion.motion_seconds, "seconds to carry the device between poses")
      ->capture_default_str();
  app->add_option("--hand-accel", o->motion.hand_accel_g,
                  "peak hand acceleration while carrying, g")
      ->capture_default_str();
  app->add_option("--temp-start", o->motion.temp_start_c, "temperature at the start, deg C")
      ->capture_default_str();
  app->add_option("--temp-drift", o->motion.temp_per_s, "temperature drift, deg C per second")
      ->capture_default_str();
  app->add_option("--bias-tc", o->bias_tc, "bias change per deg C on every axis, g")
      ->capture_default_str();
  app->add_flag("--no-pose-column", o->no_pose_column,
                "leave out the pose column (the calibrator then finds the poses itself)");
  return {app, [o] { return run_simulate(*o); }};
}

}  // namespace accelcal::tool
