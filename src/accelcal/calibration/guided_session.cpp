#include "accelcal/calibration/guided_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace accelcal::calibration {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Samples kept while waiting for a pose: the carrying, the swing, the rest.
constexpr double kBufferSeconds = 20.0;

// The gravity-norm residual's gradient at the ideal sensor (C = I, b = 0)
// for a pose with gravity reaction u: ∂/∂b = −u, ∂/∂C_ij = u_i·u_j (i ≤ j).
Eigen::MatrixXd nominal_row(const Eigen::Vector3d& u) {
  Eigen::MatrixXd row(1, 9);
  row << -u.x(), -u.y(), -u.z(), u.x() * u.x(), u.x() * u.y(), u.x() * u.z(), u.y() * u.y(),
      u.y() * u.z(), u.z() * u.z();
  return row;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

}  // namespace

GuidedSession::GuidedSession(const GuidedSessionOptions& options) : options_(options) {
  pose_sigma_ = options.pose_sigma > 0.0 ? options.pose_sigma : options.target_bias / 2.0;
  seg_.min_still_duration = options.min_still_s;
  seg_.clip_low = options.clip_low;
  seg_.clip_high = options.clip_high;
  choose_next();
}

bool GuidedSession::target_reached() const {
  if (!result_) return false;
  for (int i = 0; i < 3; ++i) {
    if (!(result_->bias_sigma[i] <= options_.target_bias)) return false;
    if (!(result_->scale_sigma[i] <= options_.target_scale * result_->scale[i])) return false;
  }
  return true;
}

double GuidedSession::waiting_seconds() const {
  return state_ == State::kWaitStill && wait_start_ >= 0.0 ? last_t_ - wait_start_ : 0.0;
}

void GuidedSession::choose_next() {
  const auto& cube = cube_orientations();
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(9, 9);
  for (const PoseObservation& p : poses_) {
    const Eigen::MatrixXd r = nominal_row(p.mean.normalized());
    info += r.transpose() * r;
  }
  std::vector<Eigen::MatrixXd> blocks;
  std::vector<std::size_t> index;
  for (std::size_t c = 0; c < cube.size(); ++c) {
    bool near = false;
    for (const PoseObservation& p : poses_) {
      near = near || angle_deg(p.mean, cube[c].u) < options_.min_separation_deg;
    }
    for (const Eigen::Vector3d& u : saturated_) {
      near = near || angle_deg(u, cube[c].u) < options_.min_separation_deg;
    }
    if (near) continue;
    blocks.push_back(nominal_row(cube[c].u));
    index.push_back(c);
  }
  if (blocks.empty()) {  // every cube orientation taken: repeat the best
    for (std::size_t c = 0; c < cube.size(); ++c) {
      blocks.push_back(nominal_row(cube[c].u));
      index.push_back(c);
    }
  }
  const std::vector<std::size_t> best = d_optimal_sequence(info, blocks, 1, true);
  next_ = &cube[index[best.empty() ? 0 : best[0]]];
}

SessionEvent GuidedSession::push(double t, const Eigen::Vector3d& reading, double temp_c) {
  last_t_ = t;
  if (state_ == State::kWaitMove) {
    // Three samples in a row away from the rest (one is a glitch).
    move_count_ =
        (reading - rest_).norm() > options_.move_threshold * options_.gravity ? move_count_ + 1 : 0;
    if (move_count_ < 3) return {};
    state_ = State::kWaitStill;
    t_.clear();
    x_.clear();
    temp_.clear();
    wait_start_ = t;
    return {SessionEvent::Kind::kMoving, -1, ""};
  }
  if (wait_start_ < 0.0) wait_start_ = t;
  t_.push_back(t);
  x_.push_back(reading);
  temp_.push_back(temp_c);
  if (t - t_.front() > kBufferSeconds) {
    const auto drop = static_cast<std::ptrdiff_t>(t_.size() / 4);
    t_.erase(t_.begin(), t_.begin() + drop);
    x_.erase(x_.begin(), x_.begin() + drop);
    temp_.erase(temp_.begin(), temp_.begin() + drop);
  }
  if (t - wait_start_ > options_.still_timeout_s) {
    wait_start_ = t;  // one event per timeout
    return {SessionEvent::Kind::kNeverStill, -1,
            "the device did not keep still for " + std::to_string(options_.min_still_s) +
                " s within " + std::to_string(options_.still_timeout_s) + " s"};
  }
  // Look about ten times a second, and only when the last min_still_s
  // are still but for the noise: within max(15 mg, 6 white-noise σ) of
  // their mean. A residual swing of amplitude θ pulls a pose's mean towards
  // the centre by g·θ²/4 (the swing is a rotation), which shrinks the
  // scales: 15 mg (0.9°) leaves 0.05 mg. Hand motion and a large swing are
  // skipped without a fit.
  if (t_.size() < 10 || t - last_check_t_ < 0.1) return {};
  last_check_t_ = t;
  std::size_t k = t_.size();
  while (k > 0 && t - t_[k - 1] <= options_.min_still_s) --k;
  if (k == 0 || t_.size() - k < 5) return {};
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = k; i < t_.size(); ++i) mean += x_[i];
  mean /= static_cast<double>(t_.size() - k);
  std::vector<double> steps;
  for (std::size_t i = k + 1; i < t_.size(); ++i) {
    steps.push_back((x_[i] - x_[i - 1]).cwiseAbs().maxCoeff());
  }
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                   steps.end());
  const double white = 1.4826 / std::sqrt(2.0) * steps[steps.size() / 2];
  const double limit = std::max(0.015 * options_.gravity, 6.0 * white);
  std::size_t far = 0;
  for (std::size_t i = k; i < t_.size(); ++i) {
    if ((x_[i] - mean).cwiseAbs().maxCoeff() > limit) ++far;
  }
  if (far > 2) return {};  // a glitch or two may stand out
  return try_accept(t, limit);
}

SessionEvent GuidedSession::try_accept(double now, double limit) {
  const auto n = static_cast<Eigen::Index>(t_.size());
  Eigen::VectorXd t(n);
  Eigen::MatrixXd x(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    t[i] = t_[static_cast<std::size_t>(i)];
    x.row(i) = x_[static_cast<std::size_t>(i)].transpose();
  }
  const Result<std::vector<RecordedPose>> found = segment_recording(t, x, seg_);
  if (!found.ok() || found->empty()) return {};
  const RecordedPose& p = found->back();
  // Still now, long enough, and known well enough along gravity (what the
  // gravity-norm fit uses of a pose).
  if (p.last + 3 < t_.size()) return {};
  if (p.t_end - p.t_begin < options_.min_still_s) return {};
  // The mean of the settled tail only: the longest stretch back from now
  // whose samples all stay within `limit` of its mean (but for glitches).
  // The detector may start a pose while the swing still pulls the reading
  // inwards (a rotation: g·θ²/4 on average), and that bias would shrink
  // the scales; within the limit it stays below 0.06 mg.
  std::size_t from = t_.size() - 1;
  Eigen::Vector3d m = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Zero();
  std::size_t used = 0;
  for (double w : {0.3, 0.5, 1.0, 2.0, 4.0, 8.0}) {
    std::size_t k = t_.size();
    while (k > p.first && now - t_[k - 1] <= w) --k;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = k; i < t_.size(); ++i) mean += x_[i];
    mean /= static_cast<double>(t_.size() - k);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
    std::size_t kept = 0, far = 0;
    for (std::size_t i = k; i < t_.size(); ++i) {
      const Eigen::Vector3d d = x_[i] - mean;
      if (d.cwiseAbs().maxCoeff() > limit) {
        ++far;
        continue;
      }
      sum += d;
      sum2 += d.cwiseProduct(d);
      ++kept;
    }
    if (far > 2 + (t_.size() - k) / 200 || kept < 10) break;  // glitches: a few per thousand
    const double nn = static_cast<double>(kept);
    const Eigen::Vector3d mean_d = sum / nn;
    m = mean + mean_d;
    s = ((sum2 - nn * mean_d.cwiseProduct(mean_d)) / (nn - 1.0)).cwiseMax(0.0).cwiseSqrt() /
        std::sqrt(nn);
    from = k;
    used = kept;
    if (k == p.first) break;
  }
  if (used == 0) return {};
  // A pinned axis reads the full scale whatever the acceleration beyond it:
  // the pose cannot be measured, and waiting would not change that. Glitches
  // (a bad bus read may hold any code, the full scale too) do not count.
  {
    std::size_t pinned[3] = {0, 0, 0};
    for (std::size_t i = from; i < t_.size(); ++i) {
      if ((x_[i] - m).cwiseAbs().maxCoeff() > limit) continue;
      for (int a = 0; a < 3; ++a) {
        if (x_[i][a] <= options_.clip_low || x_[i][a] >= options_.clip_high) ++pinned[a];
      }
    }
    std::string which;
    for (int a = 0; a < 3; ++a) {
      if (pinned[a] == 0) continue;
      char buf[96];
      // The limit it sits at: the one nearer its mean (limits need not be symmetric).
      const double at = std::abs(m[a] - options_.clip_high) <= std::abs(m[a] - options_.clip_low)
                            ? options_.clip_high
                            : options_.clip_low;
      std::snprintf(buf, sizeof buf, "%s%c at its full scale (%+.6g) in %zu of %zu samples",
                    which.empty() ? "" : ", ", "xyz"[a], at, pinned[a], used);
      which += buf;
    }
    if (!which.empty()) {
      state_ = State::kWaitMove;
      rest_ = m;
      move_count_ = 0;
      wait_start_ = -1.0;
      saturated_.push_back(m.normalized());
      choose_next();
      return {SessionEvent::Kind::kSaturated, -1, which};
    }
  }
  const Eigen::Vector3d dir = m.normalized();
  if (dir.cwiseProduct(s).norm() > pose_sigma_) return {};

  state_ = State::kWaitMove;
  rest_ = m;
  move_count_ = 0;
  wait_start_ = -1.0;
  for (std::size_t j = 0; j < poses_.size(); ++j) {
    if (angle_deg(poses_[j].mean, m) < options_.min_separation_deg) {
      return {SessionEvent::Kind::kTooClose, static_cast<int>(j),
              "this orientation is " + std::to_string(angle_deg(poses_[j].mean, m)).substr(0, 4) +
                  " deg from pose " + std::to_string(j + 1) + " (" + names_[j] + ")"};
    }
  }
  PoseObservation obs;
  obs.mean = m;
  obs.mean_sigma = s;
  obs.samples = used;
  double temp_sum = 0.0;
  std::size_t temp_n = 0;
  for (std::size_t i = from; i < t_.size(); ++i) {
    if (std::isfinite(temp_[i])) {
      temp_sum += temp_[i];
      ++temp_n;
    }
  }
  obs.temp_c = temp_n > 0 ? temp_sum / static_cast<double>(temp_n)
                          : std::numeric_limits<double>::quiet_NaN();
  // The name of the cube orientation it is nearest to (a person may not put
  // it quite where asked).
  const auto& cube = cube_orientations();
  std::size_t nearest = 0;
  for (std::size_t c = 1; c < cube.size(); ++c) {
    if (angle_deg(cube[c].u, m) < angle_deg(cube[nearest].u, m)) nearest = c;
  }
  poses_.push_back(obs);
  names_.push_back(angle_deg(cube[nearest].u, m) < 20.0 ? cube[nearest].name : "between");
  if (first_t_ < 0.0) first_t_ = p.t_begin;
  last_accept_t_ = now;

  SessionEvent e{SessionEvent::Kind::kAccepted, static_cast<int>(poses_.size()) - 1, ""};
  if (poses_.size() >= kGravityNormParams) {
    const SessionEvent solved = solve();
    if (solved.kind != SessionEvent::Kind::kNone) e = solved;
  }
  if (e.kind == SessionEvent::Kind::kAccepted &&
      static_cast<int>(poses_.size()) >= options_.max_poses) {
    e = {SessionEvent::Kind::kPoseLimit, -1,
         std::to_string(poses_.size()) + " poses (the limit) before the target"};
  }
  choose_next();
  return e;
}

SessionEvent GuidedSession::solve() {
  GravityNormOptions o;
  o.gravity = options_.gravity;
  o.target.bias_g = options_.target_bias;
  o.target.scale = options_.target_scale;
  GravityNormDiagnostics diag;
  Result<GravityNormResult> fit = calibrate_gravity_norm(poses_, o, &diag);
  const bool at_limit = static_cast<int>(poses_.size()) >= options_.max_poses;
  if (!fit.ok()) {
    // Not yet determined: the next poses will tell, unless none may follow.
    if (at_limit) {
      return {SessionEvent::Kind::kCannotCalibrate, -1,
              diag.message.empty() ? std::string(fit.status().message()) : diag.message};
    }
    return {};
  }
  SessionEvent e;
  // Which pose moved is only clear with redundancy (min_poses); before,
  // the fit's choice among poses that all fit is arbitrary.
  if (!fit->dropped.empty() && static_cast<int>(poses_.size()) >= options_.min_poses) {
    // A pose that disagrees with the rest moved while it was measured:
    // forget it (the fit already left it out), so the plan can ask again.
    e = {SessionEvent::Kind::kMoved, static_cast<int>(fit->dropped.front()),
         "pose " + std::to_string(fit->dropped.front() + 1) + " (" + names_[fit->dropped.front()] +
             ") disagrees with the others"};
    for (auto it = fit->dropped.rbegin(); it != fit->dropped.rend(); ++it) {
      poses_.erase(poses_.begin() + static_cast<std::ptrdiff_t>(*it));
      names_.erase(names_.begin() + static_cast<std::ptrdiff_t>(*it));
    }
    fit->dropped.clear();
  }
  result_ = std::move(*fit);
  if (static_cast<int>(poses_.size()) >= options_.min_poses && target_reached()) {
    return {SessionEvent::Kind::kTargetReached, -1, ""};
  }
  if (at_limit && e.kind == SessionEvent::Kind::kNone) {
    return {SessionEvent::Kind::kPoseLimit, -1,
            std::to_string(poses_.size()) + " poses (the limit) before the target"};
  }
  return e;
}

}  // namespace accelcal::calibration
