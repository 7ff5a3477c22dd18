// SPDX-License-Identifier: MIT
#include "physics_recording.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace testbed {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kFullScaleG = 16.0;  // glitches in a signed unit read +-16 g or a dead 0

// xoshiro256** seeded by splitmix64: small, fast, and the same numbers everywhere.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
    for (auto& w : s_) w = splitmix64(x);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double uniform(Range r) { return uniform(r.lo, r.hi); }
  std::size_t below(std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n)));
  }
  // Box-Muller, one value per call: simple, and a draw never depends on an earlier one.
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  Eigen::Vector3d normal3() {
    const double x = normal(), y = normal(), z = normal();
    return {x, y, z};
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t s_[4]{};
};

// Independent streams, so that e.g. switching the noise off leaves every swing as it was.
enum Stream : std::uint64_t { kSensor = 1, kPoses, kNoise, kGlitch, kLogger };

Eigen::Matrix3d rotation(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& u) {
  const Eigen::Vector3d helper =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return u.cross(helper).normalized();
}

// The shortest rotation from a to b, a fraction e of the way (a fixed axis for antipodes).
Eigen::Vector3d slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double e) {
  const Eigen::Vector3d c = a.cross(b);
  const double angle = std::atan2(c.norm(), a.dot(b));
  if (angle == 0.0) return a;
  const Eigen::Vector3d axis =
      c.norm() > 1e-12 ? Eigen::Vector3d(c.normalized()) : any_perpendicular(a);
  return Eigen::AngleAxisd(e * angle, axis) * a;
}

// What the sensor feels: the orientation (1/2-axis angle or 3-axis gravity reaction u) and,
// for hand moves, a linear acceleration (g) that adds to the specific force.
struct Config {
  double angle = 0;
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d lin = Eigen::Vector3d::Zero();
};

// The sensor model; affine, so with output-unit parameters it gives output-unit readings.
Eigen::VectorXd model(const SensorTruth& s, const Config& c) {
  Eigen::VectorXd r(s.axes);
  if (s.axes == 1) {
    r(0) = s.a * std::cos(c.angle) + s.b;
  } else if (s.axes == 2) {
    r(0) = -s.a_x * std::sin(c.angle + s.alpha) + s.b_x;
    r(1) = s.a_z * std::cos(c.angle + s.beta) + s.b_z;
  } else {
    r = s.M * (c.u + c.lin) + s.b3;
  }
  return r;
}

struct MovePlan {
  std::size_t from = 0, to = 0;  // the sample indices of the neighbouring poses' ends
  Eigen::Vector3d wobble = Eigen::Vector3d::Zero();  // hand: a detour, peak rotation (rad)
  Eigen::Vector3d lin = Eigen::Vector3d::Zero();     // hand: peak linear acceleration (g)
};

struct Plan {
  std::vector<std::size_t> first, last;  // sample indices of each pose
  std::vector<PoseTruth> poses;
  std::vector<MovePlan> moves;
  std::size_t samples = 0;
  double tremor = 0;  // rad per component
  Eigen::Vector3d tremor_hz, tremor_phase;
};

SensorTruth draw_sensor_g(const Family& f, Rng& g) {
  SensorTruth s;
  s.axes = f.axes;
  if (f.axes == 1) {
    s.a = g.uniform(0.98, 1.02);
    s.b = g.uniform(-0.08, 0.08);
  } else if (f.axes == 2) {
    s.a_x = g.uniform(0.98, 1.02);
    s.b_x = g.uniform(-0.05, 0.05);
    s.alpha = g.uniform(-kDeg, kDeg);
    s.a_z = g.uniform(0.98, 1.02);
    s.b_z = g.uniform(-0.05, 0.05);
    s.beta = g.uniform(-kDeg, kDeg);
  } else {
    Eigen::Matrix3d e = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) e(i, j) = g.uniform(-0.01, 0.01);
    for (int i = 0; i < 3; ++i) {
      e.row(i).normalize();
      e.row(i) *= g.uniform(0.97, 1.03);  // M = diag(a) E: row i has norm a_i
      s.b3(i) = g.uniform(-0.05, 0.05);
    }
    s.M = e;
  }
  s.noise_g = g.uniform(f.noise_g);
  s.lsb_g = f.lsb_g;
  s.counts_per_g = f.counts_per_g;
  s.offset = f.offset;
  if (f.lsb_from_g.hi > 0) {  // raw counts of a 1..4 mg LSB: one count is one LSB
    const auto lo = static_cast<std::size_t>(std::ceil(1.0 / f.lsb_from_g.hi));
    const auto hi = static_cast<std::size_t>(std::floor(1.0 / f.lsb_from_g.lo));
    s.counts_per_g = static_cast<double>(lo + g.below(hi - lo + 1));
    s.lsb_g = 1.0 / s.counts_per_g;
  }
  s.tremor_g = g.uniform(f.tremor_g);
  return s;
}

SensorTruth to_output(SensorTruth s) {
  const double k = s.counts_per_g, c = s.offset;
  s.a *= k;
  s.b = s.b * k + c;
  s.a_x *= k;
  s.b_x = s.b_x * k + c;
  s.a_z *= k;
  s.b_z = s.b_z * k + c;
  s.M *= k;
  s.b3 = (s.b3 * k).array() + c;
  return s;
}

double max_scale_g(const SensorTruth& s) {
  if (s.axes == 1) return s.a;
  if (s.axes == 2) return std::max(s.a_x, s.a_z);
  return s.M.rowwise().norm().maxCoeff();
}

// 24 well-spread fixture orientations: the cube's faces, edges and six of its corners.
std::vector<Eigen::Vector3d> cube_orientations() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 3; ++i)
    for (double s : {1.0, -1.0}) v.push_back(s * Eigen::Vector3d::Unit(i));
  for (int i = 0; i < 3; ++i)
    for (double s1 : {1.0, -1.0})
      for (double s2 : {1.0, -1.0}) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e((i + 1) % 3) = s1;
        e((i + 2) % 3) = s2;
        v.push_back(e.normalized());
      }
  for (double x : {1.0, -1.0})
    for (double y : {1.0, -1.0})
      for (double z : {1.0, -1.0})
        if (!(x == y && y == z)) v.push_back(Eigen::Vector3d(x, y, z).normalized());
  return v;
}

// Hand-held: a Fibonacci sphere (well spread), randomly turned and jittered, in random order.
std::vector<Eigen::Vector3d> hand_orientations(int n, Rng& g) {
  Eigen::Vector4d q4(g.normal(), g.normal(), g.normal(), g.normal());
  q4.normalize();
  const Eigen::Matrix3d turn = Eigen::Quaterniond(q4(0), q4(1), q4(2), q4(3)).toRotationMatrix();
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z), phi = golden * i;
    const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), z);
    v.push_back((rotation(0.05 * g.normal3()) * turn * p).normalized());
  }
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[g.below(i)]);
  return v;
}

SwingTruth draw_swing(const Family& f, Rng& g, double t0) {
  SwingTruth s;
  s.t0 = t0;
  s.amplitude_g = g.uniform(f.amp_g);
  s.damping_per_s = g.uniform(f.sigma);
  s.omega_rad_s = g.uniform(f.omega);
  s.phase = g.uniform(0.0, 2.0 * kPi);
  // Every draw is made whatever the form, so a family's forms do not shift later poses' draws.
  const double pick = g.uniform();
  const double a2 = g.uniform(f.amp2_g), s2 = g.uniform(f.sigma2);
  const double w2 = g.uniform(f.omega2), p2 = g.uniform(0.0, 2.0 * kPi);
  const double creep_a = g.uniform(0.002, 0.005), creep_tau = g.uniform(1.0, 3.0);
  if (f.swing == SwingKind::kDampedSine) {
    s.form = "damped_sine";
  } else if (f.swing == SwingKind::kTwoMode) {
    s.form = "two_mode";
    s.amplitude2_g = a2, s.damping2_per_s = s2, s.omega2_rad_s = w2, s.phase2 = p2;
  } else if (pick < 2.0 / 3.0) {
    s.form = "overdamped";
    s.omega_rad_s = s.phase = 0;
    if (pick >= 1.0 / 3.0) s.amplitude2_g = a2, s.damping2_per_s = s2;  // two exponentials
  } else {
    s.form = "creep";
    s.amplitude_g = creep_a;
    s.damping_per_s = 1.0 / creep_tau;
    s.omega_rad_s = s.phase = 0;
  }
  return s;
}

std::size_t samples_of(double seconds, double rate) {
  return static_cast<std::size_t>(std::llround(seconds * rate));
}

std::vector<Eigen::Vector3d> nominal_orientations(const Family& f, Rng& g) {
  if (f.hand) return hand_orientations(f.poses, g);
  std::vector<Eigen::Vector3d> v = cube_orientations();
  v.resize(static_cast<std::size_t>(f.poses), Eigen::Vector3d::UnitZ());
  return v;
}

void plan_pose(const Family& f, Rng& g, std::size_t i, const Eigen::Vector3d& u, Plan& p) {
  const double rate = f.rate_hz;
  const std::size_t first = i == 0 ? 0 : p.last.back() + samples_of(g.uniform(f.move_s), rate);
  const std::size_t length = std::max<std::size_t>(2, samples_of(g.uniform(f.pose_s), rate));
  std::size_t still = samples_of(g.uniform(f.still_s), rate);
  PoseTruth pose;
  pose.angle_rad = f.axes < 3 ? 2.0 * kPi * static_cast<double>(i) / f.poses : 0.0;
  pose.u = u;
  const Eigen::Vector3d e1 = any_perpendicular(u), e2 = u.cross(e1);
  const double psi = g.uniform(0.0, 2.0 * kPi);
  pose.swing_axis = std::cos(psi) * e1 + std::sin(psi) * e2;  // horizontal: perpendicular to u
  pose.swing = draw_swing(f, g, 0.0);
  if (pose.swing.form == "creep") still = 0;  // creep starts at placement
  pose.swing.t0 = static_cast<double>(first + still) / rate;
  MovePlan move;
  move.wobble = f.hand ? Eigen::Vector3d(0.2 * g.normal3()) : Eigen::Vector3d::Zero();
  move.lin = f.hand ? Eigen::Vector3d(0.05 * g.normal3()) : Eigen::Vector3d::Zero();
  if (i > 0) {
    move.from = p.last.back();
    move.to = first;
    p.moves.push_back(move);
  }
  p.first.push_back(first);
  p.last.push_back(first + length - 1);
  p.poses.push_back(pose);
}

Plan make_plan(const Family& f, Rng& g) {
  Plan p;
  const std::vector<Eigen::Vector3d> us = nominal_orientations(f, g);
  for (std::size_t i = 0; i < us.size(); ++i) plan_pose(f, g, i, us[i], p);
  p.samples = p.last.back() + 1;
  for (int j = 0; j < 3; ++j) {
    p.tremor_hz(j) = g.uniform(8.0, 12.0);
    p.tremor_phase(j) = g.uniform(0.0, 2.0 * kPi);
  }
  return p;
}

double swing_time_env(const SwingTruth& s, double tau) {
  return std::abs(s.amplitude_g) * std::exp(-s.damping_per_s * tau) +
         std::abs(s.amplitude2_g) * std::exp(-s.damping2_per_s * tau);
}

Config pose_config(const Family& f, const PoseTruth& pose, double t) {
  Config c;
  const double theta = swing_angle(pose.swing, t);
  c.angle = pose.angle_rad + theta;  // 1/2-axis: the swing turns the fixture's own axis
  c.u = f.axes == 3 ? Eigen::Vector3d(Eigen::AngleAxisd(theta, pose.swing_axis) * pose.u) : pose.u;
  return c;
}

// A move between poses: a smooth (cosine-profile) turn from where the last pose ended to where
// the next one starts, so the readings are continuous; by hand with a detour and a push.
Config move_config(const Family& f, const Plan& p, std::size_t i, std::size_t k) {
  const MovePlan& m = p.moves[i];
  const Config a = pose_config(f, p.poses[i], static_cast<double>(m.from) / f.rate_hz);
  const Config b = pose_config(f, p.poses[i + 1], static_cast<double>(m.to) / f.rate_hz);
  const double s = static_cast<double>(k - m.from) / static_cast<double>(m.to - m.from);
  const double e = 0.5 * (1.0 - std::cos(kPi * s));
  Config c;
  c.angle = a.angle + e * (b.angle - a.angle);
  c.u = slerp(a.u, b.u, e);
  if (f.hand) {
    c.u = rotation(std::sin(kPi * s) * m.wobble) * c.u;
    c.lin = std::sin(2.0 * kPi * s) * m.lin;  // accelerate, then brake: at rest at both ends
  }
  return c;
}

Eigen::Vector3d tremor(const Plan& p, double t) {
  Eigen::Vector3d w;
  for (int j = 0; j < 3; ++j)
    w(j) = p.tremor * std::sin(2.0 * kPi * p.tremor_hz(j) * t + p.tremor_phase(j));
  return w;
}

struct Samples {  // the sensor's own samples, before the logger
  Eigen::VectorXd t;
  Eigen::MatrixXd r;
  std::vector<int> pose;
  std::vector<char> still, glitch;
};

// Output unit, noise, quantisation and the output range: what the sensor's ADC does.
Eigen::VectorXd digitise(const Family& f, const SensorTruth& g, Eigen::VectorXd r, Rng& noise) {
  const double k = g.counts_per_g, c = g.offset;
  double step = g.lsb_g * k;
  // A whole number of counts exactly, so raw counts come out as integers.
  if (std::abs(step - std::round(step)) < 1e-9 * step) step = std::round(step);
  for (Eigen::Index j = 0; j < r.size(); ++j) {
    double x = r(j) * k + c + g.noise_g * k * noise.normal();
    if (step > 0) x = c + std::round((x - c) / step) * step;
    if (f.unsigned_bits > 0) x = std::clamp(x, 0.0, std::ldexp(1.0, f.unsigned_bits) - 1.0);
    r(j) = x;
  }
  return r;
}

Samples sample_all(const Family& f, const Plan& p, const SensorTruth& g, std::uint64_t seed) {
  Rng noise(seed, kNoise);
  Samples s;
  s.t.resize(static_cast<Eigen::Index>(p.samples));
  s.r.resize(s.t.size(), f.axes);
  s.pose.assign(p.samples, -1);
  s.still.assign(p.samples, 0);
  const double threshold = 0.1 * std::max(g.noise_g, g.lsb_g / std::sqrt(12.0));
  const double scale = max_scale_g(g);
  std::size_t i = 0;  // the pose at or before sample k
  for (std::size_t k = 0; k < p.samples; ++k) {
    const double t = static_cast<double>(k) / f.rate_hz;
    while (i + 1 < p.poses.size() && k >= p.first[i + 1]) ++i;
    Config c;
    if (k <= p.last[i]) {
      c = pose_config(f, p.poses[i], t);
      s.pose[k] = static_cast<int>(i);
      const SwingTruth& sw = p.poses[i].swing;
      // The envelope, not |theta|: a swing passing through zero is not still.
      const double dev = t < sw.t0 ? 0.0 : scale * swing_time_env(sw, t - sw.t0);
      s.still[k] = (sw.form == "none" || dev == 0.0 || dev < threshold) ? 1 : 0;
    } else {
      c = move_config(f, p, i, k);
    }
    if (f.hand) c.u = rotation(tremor(p, t)) * c.u;
    s.t(static_cast<Eigen::Index>(k)) = t;
    s.r.row(static_cast<Eigen::Index>(k)) = digitise(f, g, model(g, c), noise).transpose();
  }
  return s;
}

// Glitch bursts: 2-4 consecutive samples read full scale or 0, at random times.
void add_glitches(const Family& f, const SensorTruth& g, std::uint64_t seed, Samples& s) {
  s.glitch.assign(s.still.size(), 0);
  if (f.glitch_fraction <= 0) return;
  Rng rng(seed, kGlitch);
  const double k = g.counts_per_g, c = g.offset;
  const double hi =
      f.unsigned_bits > 0 ? std::ldexp(1.0, f.unsigned_bits) - 1.0 : c + kFullScaleG * k;
  const double lo = f.unsigned_bits > 0 ? 0.0 : c - kFullScaleG * k;
  const double values[3] = {lo, hi, 0.0};
  const std::size_t n = s.still.size();
  const auto bursts = static_cast<std::size_t>(
      std::max(1.0, std::round(f.glitch_fraction * static_cast<double>(n) / 3.0)));
  for (std::size_t b = 0; b < bursts; ++b) {
    const std::size_t start = rng.below(n), length = 2 + rng.below(3);
    for (std::size_t k2 = start; k2 < std::min(n, start + length); ++k2) {
      s.glitch[k2] = 1;
      s.still[k2] = 0;
      for (Eigen::Index j = 0; j < s.r.cols(); ++j)
        s.r(static_cast<Eigen::Index>(k2), j) = values[rng.below(3)];
    }
  }
}

std::vector<TimeGap> draw_gaps(const Family& f, Rng& g, double duration) {
  std::vector<TimeGap> gaps;
  for (int i = 0; i < f.gaps; ++i) {  // one per equal stretch of the recording: never overlap
    const double seg = duration / f.gaps, length = g.uniform(f.gap_s);
    const double start = seg * i + g.uniform(0.1, 0.9) * std::max(0.0, seg - length);
    gaps.push_back({start, start + length});
  }
  return gaps;
}

// The logger: drops the gaps, repeats samples when it polls faster than the sensor, and
// stamps each row with its own (jittered, then made non-decreasing) time.
void log_rows(const Family& f, const Samples& s, std::uint64_t seed, Recording& r) {
  Rng g(seed, kLogger);
  const double period = 1.0 / f.rate_hz;
  r.gaps = draw_gaps(f, g, static_cast<double>(s.t.size()) * period);
  std::vector<std::size_t> src;
  std::vector<double> times;
  for (Eigen::Index k = 0; k < s.t.size(); ++k) {
    const double tk = s.t(k);
    const std::size_t n =
        f.max_repeats > 1 ? 1 + g.below(static_cast<std::size_t>(f.max_repeats)) : 1;
    const double stamp = tk + f.jitter_periods * period * g.normal();
    const bool dropped = std::any_of(r.gaps.begin(), r.gaps.end(), [&](const TimeGap& gap) {
      return tk >= gap.start_s && tk < gap.end_s;
    });
    if (dropped) continue;
    for (std::size_t j = 0; j < n; ++j) {
      const double tj = stamp + static_cast<double>(j) * period / static_cast<double>(n);
      times.push_back(times.empty() ? tj : std::max(times.back(), tj));
      src.push_back(static_cast<std::size_t>(k));
      r.repeat.push_back(j > 0 ? 1 : 0);
    }
  }
  r.t = Eigen::Map<Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
  r.readings.resize(r.t.size(), s.r.cols());
  for (std::size_t row = 0; row < src.size(); ++row) {
    r.readings.row(static_cast<Eigen::Index>(row)) = s.r.row(static_cast<Eigen::Index>(src[row]));
    r.still.push_back(s.still[src[row]]);
    r.glitch.push_back(s.glitch[src[row]]);
  }
  std::vector<char> seen(r.poses.size(), 0);
  for (std::size_t row = 0; row < src.size(); ++row) {
    if (s.pose[src[row]] < 0) continue;
    const auto pose = static_cast<std::size_t>(s.pose[src[row]]);
    if (!seen[pose]) r.poses[pose].first = row;
    seen[pose] = 1;
    r.poses[pose].last = row;
  }
}

}  // namespace

double swing_angle(const SwingTruth& s, double t) {
  const double tau = t - s.t0;
  if (tau < 0 || s.form == "none") return 0.0;
  const double e1 = s.amplitude_g * std::exp(-s.damping_per_s * tau);
  const double e2 = s.amplitude2_g * std::exp(-s.damping2_per_s * tau);
  if (s.form == "damped_sine") return e1 * std::sin(s.omega_rad_s * tau + s.phase);
  if (s.form == "two_mode")
    return e1 * std::sin(s.omega_rad_s * tau + s.phase) +
           e2 * std::sin(s.omega2_rad_s * tau + s.phase2);
  return e1 + e2;  // overdamped (one or two exponentials) and creep
}

double swing_envelope(const SwingTruth& s, double t) {
  if (s.form == "none") return 0.0;
  return swing_time_env(s, std::max(0.0, t - s.t0));
}

Eigen::VectorXd static_reading(const Recording& r, std::size_t pose) {
  Config c;
  c.angle = r.poses[pose].angle_rad;
  c.u = r.poses[pose].u;
  return model(r.sensor, c);
}

Recording generate(const Family& f, std::uint64_t seed) {
  Rng sensor_rng(seed, kSensor), pose_rng(seed, kPoses);
  SensorTruth g = draw_sensor_g(f, sensor_rng);
  if (!f.hand) g.tremor_g = 0;
  Plan plan = make_plan(f, pose_rng);
  plan.tremor = g.tremor_g;
  Samples s = sample_all(f, plan, g, seed);
  add_glitches(f, g, seed, s);
  Recording r;
  r.family = f.name;
  r.seed = seed;
  r.axes = f.axes;
  r.rate_hz = f.rate_hz;
  r.fixture = !f.hand;
  r.poses = plan.poses;
  r.sensor = to_output(g);
  log_rows(f, s, seed, r);
  return r;
}

namespace {

Family fixture_family(const std::string& name, const std::string& description, int axes) {
  Family f;
  f.name = name;
  f.description = description;
  f.axes = axes;
  return f;
}

Family hand_family(const std::string& name, const std::string& description) {
  Family f = fixture_family(name, description, 3);
  f.hand = true;
  f.poses = 30;
  f.pose_s = {3, 5};
  f.move_s = {0.5, 1.5};
  f.amp_g = {0.01, 0.05};
  f.omega = {4, 12};
  f.sigma = {2, 5};
  f.tremor_g = {0.001, 0.005};
  f.glitch_fraction = 0.003;
  return f;
}

}  // namespace

std::vector<Family> families() {
  std::vector<Family> v;
  Family f = fixture_family("axis1_head_swing",
                            "1-axis dividing head, 24 angles, 1.5 s each, "
                            "damped-sine swing (w = 9 rad/s, s = 3/s) from the first sample",
                            1);
  f.pose_s = {1.5, 1.5};
  f.move_s = {0.4, 0.4};
  f.omega = {9, 9};
  f.sigma = {3, 3};
  v.push_back(f);
  f.name = "axis1_head_slow";
  f.description = "1-axis dividing head, 24 angles, 4 s each, slow swing (w 2-4, s 0.5-1.5)";
  f.pose_s = {4, 4};
  f.omega = {2, 4};
  f.sigma = {0.5, 1.5};
  v.push_back(f);
  f = fixture_family("axis2_table_swing",
                     "2-axis rotary table, 24 angles, 2 s each, "
                     "damped-sine swing (w 5-20, s 2-6) from the first sample",
                     2);
  v.push_back(f);
  f.name = "axis2_table_two_mode";
  f.description = "2-axis rotary table, 24 angles, 1-2 s each, two-mode swing";
  f.swing = SwingKind::kTwoMode;
  f.pose_s = {1, 2};
  v.push_back(f);
  f = fixture_family("axis3_fixture_swing",
                     "3-axis fixture, 24 cube orientations, 2 s each, "
                     "damped sine (w 3-15, s 1.5-5) after a 0-0.5 s still stretch",
                     3);
  f.omega = {3, 15};
  f.sigma = {1.5, 5};
  f.still_s = {0, 0.5};
  v.push_back(f);
  f.name = "axis3_fixture_overdamped";
  f.description =
      "3-axis fixture, 24 cube orientations, 2-3 s each, overdamped (one or two "
      "exponentials) or creep (1-3 s, 2-5 mg)";
  f.swing = SwingKind::kOverdampedOrCreep;
  f.pose_s = {2, 3};
  f.amp2_g = {0.005, 0.02};
  f.sigma2 = {5, 12};
  v.push_back(f);
  f = hand_family("axis3_hand",
                  "hand-held 3-axis, 30 orientations, 3-5 s each, swing, "
                  "tremor 1-5 mg at 8-12 Hz, glitch bursts (0.3 %), smooth hand moves");
  v.push_back(f);
  f.name = "axis3_hand_quantized";
  f.description =
      "as axis3_hand, in raw 12-bit counts of a 1-4 mg LSB (offset 2048), noise "
      "0.5-1 mg, each sample logged 1-3 times, timestamp jitter, two time gaps";
  f.noise_g = {0.0005, 0.001};
  f.lsb_from_g = {0.001, 0.004};
  f.offset = 2048;
  f.unsigned_bits = 12;
  f.max_repeats = 3;
  f.jitter_periods = 0.1;
  f.gaps = 2;
  v.push_back(f);
  f = hand_family("axis3_hand_counts",
                  "as axis3_hand, in unsigned 16-bit counts (2048 per g, "
                  "offset 32768), 200 Hz");
  f.rate_hz = 200;
  f.counts_per_g = 2048;
  f.offset = 32768;
  f.lsb_g = 1.0 / 2048;
  f.unsigned_bits = 16;
  v.push_back(f);
  return v;
}

std::optional<Family> family(const std::string& name) {
  for (const Family& f : families())
    if (f.name == name) return f;
  return std::nullopt;
}

namespace {

std::string csv_header(const Recording& r, bool known) {
  std::string h = r.axes == 1 ? "t,ax" : r.axes == 2 ? "t,ax,az" : "t,ax,ay,az";
  if (!known) return h;
  if (r.fixture) h += r.axes == 1 ? ",angle_deg" : r.axes == 2 ? ",phi_deg" : ",ref_x,ref_y,ref_z";
  return h + ",pose";
}

void write_row(std::FILE* out, const Recording& r, Eigen::Index row, const PoseTruth* pose,
               std::size_t label) {
  std::fprintf(out, "%.12g", r.t(row));
  for (Eigen::Index j = 0; j < r.readings.cols(); ++j)
    std::fprintf(out, ",%.9g", r.readings(row, j));
  if (pose != nullptr) {
    if (r.fixture && r.axes < 3) std::fprintf(out, ",%.9g", pose->angle_rad / kDeg);
    if (r.fixture && r.axes == 3)
      std::fprintf(out, ",%.9g,%.9g,%.9g", pose->u.x(), pose->u.y(), pose->u.z());
    std::fprintf(out, ",%zu", label);
  }
  std::fputc('\n', out);
}

}  // namespace

bool write_csv(const Recording& r, const std::string& path, bool known_columns) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "testbed: cannot write %s\n", path.c_str());
    return false;
  }
  std::fprintf(out, "# testbed family=%s seed=%llu rate_hz=%g\n", r.family.c_str(),
               static_cast<unsigned long long>(r.seed), r.rate_hz);
  std::fprintf(out, "%s\n", csv_header(r, known_columns).c_str());
  if (known_columns) {
    // The pose label marks static poses; rows between poses have no label, so they are left
    // out (every row must carry every field, and a number).
    for (std::size_t p = 0; p < r.poses.size(); ++p)
      for (std::size_t row = r.poses[p].first; row <= r.poses[p].last; ++row)
        write_row(out, r, static_cast<Eigen::Index>(row), &r.poses[p], p);
  } else {
    for (Eigen::Index row = 0; row < r.t.size(); ++row) write_row(out, r, row, nullptr, 0);
  }
  const bool ok = std::ferror(out) == 0;
  if (std::fclose(out) != 0 || !ok) {
    std::fprintf(stderr, "testbed: error writing %s\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace testbed
