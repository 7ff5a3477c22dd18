// SPDX-License-Identifier: MIT
#include "accelcal/simulation/virtual_accelerometer.hpp"
#include "accelcal/impl/math.hpp"

#include <algorithm>
#include <cmath>

namespace accelcal::simulation {
namespace {

constexpr double kDeg = accelcal::impl::pi<double>() / 180.0;

// Smooth start and stop of the hand: position 0→1 with zero velocity at both ends.
double smoothstep(double s) {
  return s * s * (3.0 - 2.0 * s);
}

Eigen::Vector3d slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle < 1e-9) return b;
  Eigen::Vector3d axis = a.cross(b);
  if (axis.norm() < 1e-9) {
    // Opposite vectors: any perpendicular axis will do.
    axis = a.unitOrthogonal();
  }
  return Eigen::AngleAxisd(s * angle, axis.normalized()) * a;
}

}  // namespace

HandDevice::HandDevice(const SensorModel& sensor, const MotionModel& motion, std::uint64_t seed)
    : sensor_(sensor), motion_(motion), rng_(seed) {}

Eigen::Vector3d HandDevice::random_perpendicular(const Eigen::Vector3d& u) {
  if (motion_.planar) return Eigen::Vector3d::UnitY();  // rotations within the x-z table
  const Eigen::Vector3d e1 = u.unitOrthogonal();
  const Eigen::Vector3d e2 = u.cross(e1).normalized();
  const double a = 2.0 * accelcal::impl::pi<double>() * uniform_(rng_);
  return std::cos(a) * e1 + std::sin(a) * e2;
}

Eigen::Vector3d HandDevice::perturb(const Eigen::Vector3d& nominal, double sigma_deg) {
  if (sigma_deg <= 0.0) return nominal;
  const double angle = sigma_deg * kDeg * gauss_(rng_);
  return (Eigen::AngleAxisd(angle, random_perpendicular(nominal)) * nominal).normalized();
}

void HandDevice::place_at(const Eigen::Vector3d& nominal, int pose_index) {
  nominal_ = nominal.normalized();
  actual_ = perturb(nominal_, motion_.placement_error_deg);
  pose_ = pose_index;
  moving_ = false;
  swing_amp_rad_ = 0.0;
}

void HandDevice::move_to(const Eigen::Vector3d& nominal, int pose_index) {
  from_ = actual_;
  target_nominal_ = nominal.normalized();
  target_actual_ = perturb(target_nominal_, motion_.placement_error_deg);
  target_pose_ = pose_index;
  hand_dir_ = Eigen::Vector3d(gauss_(rng_), gauss_(rng_), gauss_(rng_)).normalized();
  move_start_ = time();
  moving_ = true;
  pose_ = -1;
}

void HandDevice::start_swing() {
  const double spread = motion_.swing_spread;
  swing_start_ = time();
  swing_amp_rad_ = motion_.swing_amplitude_deg * kDeg * (0.5 + uniform_(rng_));
  swing_sigma_ = motion_.swing_damping * (1.0 + spread * (2.0 * uniform_(rng_) - 1.0));
  swing_omega_ = motion_.swing_omega * (1.0 + spread * (2.0 * uniform_(rng_) - 1.0));
  swing_phase_ = 2.0 * accelcal::impl::pi<double>() * uniform_(rng_) - accelcal::impl::pi<double>();
  swing_axis_ = random_perpendicular(actual_);
}

Eigen::Vector3d HandDevice::measure(const Eigen::Vector3d& specific_force_g, double temp_c) {
  Eigen::Vector3d r = sensor_.M * specific_force_g + sensor_.bias +
                      sensor_.bias_per_c * (temp_c - sensor_.temp_ref_c);
  for (int i = 0; i < 3; ++i) {
    const bool present = sensor_.axes == 3 || i == 0 || (sensor_.axes == 2 && i == 2);
    if (!present) {
      r[i] = 0.0;
      continue;
    }
    r[i] += sensor_.noise_sigma * gauss_(rng_);
    if (motion_.glitch_rate > 0.0 && uniform_(rng_) < motion_.glitch_rate) {
      // A corrupted bus read: any value the register could hold.
      r[i] = sensor_.full_scale * (2.0 * uniform_(rng_) - 1.0);
    }
    // Saturation at the largest code the converter has, then quantisation.
    const double limit = sensor_.clip_limit();
    r[i] = std::clamp(r[i], -limit, limit);
    if (sensor_.lsb > 0.0) r[i] = std::round(r[i] / sensor_.lsb) * sensor_.lsb;
  }
  return r;
}

Sample HandDevice::next() {
  Sample s;
  s.t = time();
  s.temp_c = motion_.temp_start_c + motion_.temp_per_s * s.t;
  Eigen::Vector3d force;
  if (moving_) {
    const double duration = std::max(motion_.motion_seconds, 1.0 / motion_.rate_hz);
    const double phase = std::min((s.t - move_start_) / duration, 1.0);
    force = slerp(from_, target_actual_, smoothstep(phase));
    // The hand accelerates and brakes: a full sine of non-gravity force.
    force +=
        motion_.hand_accel_g * std::sin(2.0 * accelcal::impl::pi<double>() * phase) * hand_dir_;
    s.nominal = target_nominal_;
    s.actual = target_actual_;
    if (phase >= 1.0) {
      moving_ = false;
      nominal_ = target_nominal_;
      actual_ = target_actual_;
      pose_ = target_pose_;
      start_swing();
    }
  } else {
    const double tau = s.t - swing_start_;
    const double theta = swing_amp_rad_ * std::exp(-swing_sigma_ * tau) *
                         std::sin(swing_omega_ * tau + swing_phase_);
    force = Eigen::AngleAxisd(theta, swing_axis_) * actual_;
    s.nominal = nominal_;
    s.actual = actual_;
  }
  if (motion_.tremor_g > 0.0) {
    // Frequencies that never line up: no pose is ever still.
    const double w = 2.0 * accelcal::impl::pi<double>() * s.t;
    force += motion_.tremor_g * Eigen::Vector3d(std::sin(1.3 * w + 0.4), std::sin(2.9 * w + 1.9),
                                                std::sin(4.7 * w + 3.1));
  }
  s.pose = moving_ ? -1 : pose_;
  s.reading = measure(force, s.temp_c);
  ++n_;
  return s;
}

std::vector<Sample> run_script(HandDevice& device, const std::vector<PoseStep>& script) {
  std::vector<Sample> out;
  double total = 0.0;
  for (const PoseStep& step : script) total += step.hold_seconds + device.motion().motion_seconds;
  out.reserve(static_cast<std::size_t>(total * device.motion().rate_hz) + 16);
  for (std::size_t i = 0; i < script.size(); ++i) {
    const int index = static_cast<int>(i);
    if (i == 0) {
      device.place_at(script[i].nominal, index);
    } else {
      device.move_to(script[i].nominal, index);
      while (device.moving()) out.push_back(device.next());
    }
    const double end = device.time() + script[i].hold_seconds;
    while (device.time() < end - 1e-12) out.push_back(device.next());
  }
  return out;
}

Eigen::Vector3d orientation_1axis(double alpha_deg) {
  return {std::cos(alpha_deg * kDeg), std::sin(alpha_deg * kDeg), 0.0};
}

Eigen::Vector3d orientation_2axis(double phi_deg) {
  return {-std::sin(phi_deg * kDeg), 0.0, std::cos(phi_deg * kDeg)};
}

std::vector<Eigen::Vector3d> six_faces() {
  return {Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
          -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitY()};
}

std::vector<Eigen::Vector3d> sphere_spread(int n) {
  std::vector<Eigen::Vector3d> out;
  const double golden = accelcal::impl::pi<double>() * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.emplace_back(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
  }
  return out;
}

SensorModel study_2axis_sensor(double a_x, double b_x, double alpha_deg, double a_z, double b_z,
                               double beta_deg) {
  // X = a_x·(cos α·u_x − sin α·u_z) + b_x and Z = a_z·(sin β·u_x + cos β·u_z) + b_z
  // are the study's formulas with u = (−sin φ, 0, cos φ).
  SensorModel s;
  s.axes = 2;
  const double al = alpha_deg * kDeg, be = beta_deg * kDeg;
  s.M.setZero();
  s.M.row(0) << a_x * std::cos(al), 0.0, -a_x * std::sin(al);
  s.M.row(2) << a_z * std::sin(be), 0.0, a_z * std::cos(be);
  s.bias = Eigen::Vector3d(b_x, 0.0, b_z);
  return s;
}

std::vector<Preset> presets() {
  std::vector<Preset> out;
  {
    Preset p{"study-1axis", "the study's 1-axis sensor: X = 1.00607·cos α − 0.07524", {}};
    p.sensor.axes = 1;
    p.sensor.M.setZero();
    p.sensor.M(0, 0) = 1.00607;
    p.sensor.bias = Eigen::Vector3d(-0.07524, 0.0, 0.0);
    out.push_back(p);
  }
  {
    Preset p{"study-2axis",
             "the study's 2-axis sensor: a_x = 0.998446, b_x = -0.130315, alpha = -3.051616 deg, "
             "a_z = 1.005995, b_z = -0.066487, beta = 7.633132 deg",
             study_2axis_sensor(0.998446, -0.130315, -3.051616, 1.005995, -0.066487, 7.633132)};
    out.push_back(p);
  }
  {
    // A typical consumer MEMS part (figures of the order an ADXL345 datasheet
    // gives: zero-g offset tens of mg, sensitivity within a few percent).
    Preset p{"mems-3axis",
             "a generic 3-axis MEMS part: biases of 20-60 mg, scale errors of 1-3 %, axes "
             "0.3-1 deg from orthogonal, 2 mg noise",
             {}};
    p.sensor.axes = 3;
    const Eigen::Vector3d scale(1.021, 0.986, 1.013);
    Eigen::Matrix3d E;  // rows: the actual sensitive axes, slightly non-orthogonal
    E.row(0) = Eigen::Vector3d(1.0, 0.0, 0.0);
    E.row(1) = Eigen::Vector3d(std::sin(0.6 * kDeg), 1.0, 0.0).normalized();
    E.row(2) = Eigen::Vector3d(-std::sin(0.4 * kDeg), std::sin(0.9 * kDeg), 1.0).normalized();
    p.sensor.M = scale.asDiagonal() * E;
    p.sensor.bias = Eigen::Vector3d(0.035, -0.052, 0.021);
    p.sensor.noise_sigma = 0.002;
    out.push_back(p);
  }
  return out;
}

const Preset* find_preset(const std::string& name) {
  static const std::vector<Preset> all = presets();
  for (const Preset& p : all)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace accelcal::simulation
