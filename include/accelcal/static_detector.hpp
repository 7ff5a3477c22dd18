// SPDX-License-Identifier: MIT
// accelcal: StaticDetector, streaming detection of still poses, one sample at
// a time, in fixed memory (no heap, no exceptions): how it decides is in
// docs/transient.md, "The static-pose detector", and docs/calibration.md,
// "Poses" (quantised readings).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>

#include "accelcal/result.hpp"
#include "accelcal/status.hpp"

namespace accelcal {

template <typename Scalar>
struct StaticDetectorConfig {
  /// A pose begins when each axis' window variance < enter_ratio·floor.
  Scalar enter_ratio = Scalar(2);
  /// A pose ends when any axis' window variance > leave_ratio·floor.
  Scalar leave_ratio = Scalar(4);
  /// Poses shorter than this (seconds, t_end − t_begin) are not emitted.
  Scalar min_still_duration = Scalar(0.5);
  /// A sample farther than outlier_k·σ from the pose mean is an outlier.
  Scalar outlier_k = Scalar(6);
  /// This many consecutive outliers are motion, fewer are glitches (≤ 8).
  std::uint32_t max_outlier_run = 3;
  /// The floor tracks this quantile of the window variances.
  Scalar floor_quantile = Scalar(0.5);
  /// Log-domain step of the floor per disjoint window (speed against jitter).
  Scalar floor_step = Scalar(0.1);
  /// Weight of the upward step for windows above leave_ratio·floor (motion).
  Scalar motion_weight = Scalar(0.02);
  /// Lower bound of the floor (per-axis variance, reading units squared):
  /// only keeps the ratios finite on constant readings. The default suits
  /// readings of order 1 (g, or readings normalised to their spread, as
  /// segment_recording does); for raw counts set `resolution` instead.
  Scalar min_variance = Scalar(1e-12);
  /// The readings' step (one LSB, reading units; 1 for raw counts); 0: not
  /// quantised or unknown.
  Scalar resolution = Scalar(0);
  /// Optional prior floor (per-axis variance, e.g. from the datasheet's
  /// noise density); ≤ 0 means learn it from the first windows.
  Scalar initial_floor = Scalar(0);
  /// Where the readings pin (a chip's full scale). A window with a sample at
  /// or beyond either on an axis does not step that axis' floor: a clipped
  /// axis' spread is not its noise, and a floor dragged down by it would
  /// make every later still window look like motion. Default: no limits.
  Scalar clip_low = -std::numeric_limits<Scalar>::infinity();
  Scalar clip_high = std::numeric_limits<Scalar>::infinity();
};

/// One still interval.
template <typename Scalar, int kAxes>
struct StaticSegment {
  using Vector = Eigen::Matrix<Scalar, kAxes, 1>;
  Scalar t_begin = Scalar(0);  ///< time of its first sample
  Scalar t_end = Scalar(0);    ///< time of its last sample
  std::uint32_t samples = 0;   ///< samples behind the mean
  std::uint32_t rejected = 0;  ///< outliers dropped (glitches)
  Vector mean = Vector::Zero();
  Vector noise = Vector::Zero();  ///< per-axis standard deviation
  /// noise / √samples, at least resolution/√12 when the noise is under
  /// half a step (the rounding does not average away).
  Vector mean_sigma = Vector::Zero();
};

template <typename Scalar, int kAxes, int kWindow = 25>
class StaticDetector {
  static_assert(kAxes >= 1, "at least one axis");
  static_assert(kWindow >= 4, "window too short for a variance");

 public:
  using Vector = Eigen::Matrix<Scalar, kAxes, 1>;
  using Segment = StaticSegment<Scalar, kAxes>;
  using Config = StaticDetectorConfig<Scalar>;
  /// Samples in one window of the variance test.
  static constexpr int window = kWindow;

  StaticDetector() noexcept { apply_config(); }

  /// Replaces the configuration and resets the detector.
  /// Returns kInvalidArgument (keeping the old configuration) when a value is
  /// non-finite or out of its domain: 1 < enter_ratio < leave_ratio,
  /// outlier_k > 0, 1 ≤ max_outlier_run ≤ 8, 0 < floor_quantile < 1,
  /// 0 < floor_step ≤ 1, 0 ≤ motion_weight ≤ 1, min_variance > 0,
  /// resolution ≥ 0, min_still_duration ≥ 0, clip_low < clip_high.
  Status configure(const Config& config) noexcept {
    using std::isfinite;
    const Config& c = config;
    const bool finite = isfinite(c.enter_ratio) && isfinite(c.leave_ratio) &&
                        isfinite(c.min_still_duration) && isfinite(c.outlier_k) &&
                        isfinite(c.floor_quantile) && isfinite(c.floor_step) &&
                        isfinite(c.motion_weight) && isfinite(c.min_variance) &&
                        isfinite(c.initial_floor) && isfinite(c.resolution);
    if (!finite || !(c.enter_ratio > Scalar(1)) || !(c.leave_ratio > c.enter_ratio) ||
        !(c.outlier_k > Scalar(0)) || c.max_outlier_run < 1 ||
        c.max_outlier_run > static_cast<std::uint32_t>(kMaxRun) ||
        !(c.floor_quantile > Scalar(0) && c.floor_quantile < Scalar(1)) ||
        !(c.floor_step > Scalar(0) && c.floor_step <= Scalar(1)) ||
        !(c.motion_weight >= Scalar(0) && c.motion_weight <= Scalar(1)) ||
        !(c.min_variance > Scalar(0)) || !(c.resolution >= Scalar(0)) ||
        !(c.min_still_duration >= Scalar(0)) || !(c.clip_low < c.clip_high)) {
      return Status(StatusCode::kInvalidArgument, "static detector configuration out of domain");
    }
    config_ = config;
    apply_config();
    return Status::Ok();
  }

  const Config& config() const noexcept { return config_; }

  /// Forgets all samples and the learned floor; keeps the configuration.
  void reset() noexcept {
    count_ = 0;
    head_ = 0;
    since_recentre_ = 0;
    fresh_ = false;
    ref_.setZero();
    sum1_.setZero();
    sum2_.setZero();
    floor_.setConstant(config_.initial_floor > Scalar(0) ? config_.initial_floor : Scalar(0));
    floor_ready_ = config_.initial_floor > Scalar(0);
    log_sum_.setZero();
    // A prior floor is trusted like a warmed-up one.
    warm_.setConstant(floor_ready_ ? kWarmup : 0);
    jumped_ = false;
    still_ = false;
    have_last_ = false;
    ready_ = false;
    outlier_run_ = 0;
  }

  /// Adds one sample taken at time `t`. The value is true when this sample
  /// completed a pose; segment() holds it until the next push().
  /// Returns kInvalidArgument for a non-finite time or reading, or a time
  /// earlier than the previous sample's (the sample is then ignored).
  Result<bool> push(Scalar t, const Vector& x) noexcept {
    using std::isfinite;
    ready_ = false;
    if (!isfinite(t) || !x.allFinite()) {
      return Status(StatusCode::kInvalidArgument, "static detector: non-finite sample");
    }
    if (have_last_ && t < last_t_) {
      return Status(StatusCode::kInvalidArgument, "static detector: time went backwards");
    }
    if (still_) {
      if (is_outlier(x)) {
        // Not in the window: one glitch must not end the pose. Kept aside:
        // if the run is motion, it is where the next pose may begin.
        const auto slot = static_cast<Eigen::Index>(outlier_run_);
        run_t_[slot] = t;
        run_x_.col(slot) = x;
        ++outlier_run_;
        if (outlier_run_ < config_.max_outlier_run) {
          have_last_ = true;
          last_t_ = t;
          return false;
        }
        // A run this long is motion.
        const std::uint32_t run = outlier_run_;
        end_pose(0);
        for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(run); ++j) {
          window_push(run_t_[j], run_x_.col(j));
        }
        update_floor();
        have_last_ = true;
        last_t_ = t;
        return ready_;
      }
      acc_.rejected += outlier_run_;
      outlier_run_ = 0;
    }
    window_push(t, x);
    have_last_ = true;
    last_t_ = t;
    if (count_ < kWindow) {
      if (still_) accumulate(t, x);
      return false;
    }
    jumped_ = false;
    update_floor();
    const Scalar r = max_ratio();
    if (still_) {
      if (leave_ratio_now() > config_.leave_ratio) {
        end_pose(1);  // this sample revealed the motion: not part of the pose
      } else if (jumped_) {
        // Entered under a floor that was far too high (seeded by motion):
        // what was gathered is not still. Start again from this window.
        still_ = false;
        if (r < config_.enter_ratio) start_pose();
      } else {
        accumulate(t, x);
        if (acc_tail_ < kWindow) ++acc_tail_;
      }
    } else if (r < config_.enter_ratio) {
      start_pose();
    }
    return ready_;
  }

  /// Ends an open pose at the end of a recording. True when it produced a
  /// segment (then in segment()). No status: it cannot fail.
  bool flush() noexcept {
    ready_ = false;
    if (still_) end_pose(0);
    return ready_;
  }

  /// The pose completed by the last push() or flush() that returned true.
  const Segment& segment() const noexcept { return segment_; }
  /// Whether a pose is open.
  bool still() const noexcept { return still_; }
  /// Whether the floor has been learned (a full window seen or a prior set).
  bool floor_ready() const noexcept { return floor_ready_; }
  /// Per-axis noise floor (variance, reading units squared).
  const Vector& noise_floor() const noexcept { return floor_; }
  /// Per-axis variance of the current window (zero until it is full).
  Vector window_variance() const noexcept {
    if (count_ < 2) return Vector::Zero();
    const Scalar n = static_cast<Scalar>(count_);
    Vector v = (sum2_ - sum1_.cwiseProduct(sum1_) / n) / (n - Scalar(1));
    return v.cwiseMax(Scalar(0));
  }

 private:
  // Welford accumulators of the open pose.
  struct Accumulator {
    Vector mean = Vector::Zero();
    Vector m2 = Vector::Zero();
    std::uint32_t n = 0;
    std::uint32_t rejected = 0;
    Scalar t_begin = Scalar(0);
    Scalar t_last = Scalar(0);
  };

  void apply_config() noexcept {
    using std::exp;
    const Scalar q = config_.floor_quantile;
    const Scalar s = config_.floor_step;
    down_ = exp(-s * (Scalar(1) - q));
    up_ = exp(s * q);
    up_motion_ = exp(s * q * config_.motion_weight);
    const Scalar r = config_.resolution;
    floor_min_ =
        r * r / Scalar(12) > config_.min_variance ? r * r / Scalar(12) : config_.min_variance;
    compare_min_ = r * r / Scalar(4);
    reset();
  }

  void window_push(Scalar t, const Vector& x) noexcept {
    if (count_ == 0) ref_ = x;  // centre the sums on the data from the start
    if (count_ == kWindow) {
      const Vector d_old = buf_.col(head_) - ref_;
      sum1_ -= d_old;
      sum2_ -= d_old.cwiseProduct(d_old);
    } else {
      ++count_;
    }
    buf_.col(head_) = x;
    tbuf_[head_] = t;
    const Vector d = x - ref_;
    sum1_ += d;
    sum2_ += d.cwiseProduct(d);
    head_ = (head_ + 1) % kWindow;
    // Re-centre and recompute exactly once per window: bounds both the
    // cancellation in sum2 − sum1²/n and the drift of the running sums.
    if (++since_recentre_ >= kWindow && count_ == kWindow) {
      since_recentre_ = 0;
      fresh_ = true;
      ref_ = buf_.rowwise().sum() / static_cast<Scalar>(kWindow);
      sum1_.setZero();
      sum2_.setZero();
      for (int i = 0; i < kWindow; ++i) {
        const Vector di = buf_.col(i) - ref_;
        sum1_ += di;
        sum2_ += di.cwiseProduct(di);
      }
    }
  }

  // Steps the floor once per disjoint window: overlapping windows are
  // strongly correlated, and stepping on each would let the estimate wander
  // by runs of a window's length. The first kWarmup windows of each axis
  // set it to their geometric mean (one window's variance is too unsure a
  // seed: ±30 % for 25 samples); then multiplicative quantile steps follow.
  void update_floor() noexcept {
    using std::exp;
    using std::log;
    using std::sqrt;
    if (floor_ready_ && !fresh_) return;
    fresh_ = false;
    const Vector v = window_variance().cwiseMax(floor_min_);
    const Eigen::Matrix<bool, kAxes, 1> clipped = window_clipped();
    if (!floor_ready_) {
      floor_ = v;
      log_sum_ = v.array().log().matrix();
      for (int a = 0; a < kAxes; ++a) warm_[a] = clipped[a] ? 0 : 1;
      floor_ready_ = true;
      return;
    }
    for (int a = 0; a < kAxes; ++a) {
      if (clipped[a]) continue;
      if (warm_[a] == 0) {  // the first unclipped window of this axis
        floor_[a] = v[a];
        log_sum_[a] = log(v[a]);
        warm_[a] = 1;
        continue;
      }
      if (v[a] < Scalar(0.1) * floor_[a]) {
        // Far below: the floor was seeded by motion (a still window of 25
        // is this low with odds ~1e-8). Jump halfway in log, warm up again.
        floor_[a] = sqrt(floor_[a] * v[a]);
        log_sum_[a] = log(floor_[a]);
        warm_[a] = 1;
        jumped_ = true;
      } else if (v[a] > config_.leave_ratio * slack(a) * compared(a)) {
        floor_[a] *= up_motion_;  // motion: barely counts
      } else if (warm_[a] < kWarmup) {
        log_sum_[a] += log(v[a]);
        ++warm_[a];
        floor_[a] = exp(log_sum_[a] / static_cast<Scalar>(warm_[a]));
      } else if (v[a] < floor_[a]) {
        floor_[a] *= down_;
      } else {
        floor_[a] *= up_;
      }
      if (floor_[a] < floor_min_) floor_[a] = floor_min_;
    }
  }

  // The floor a variance is compared against: what rounding alone can give.
  Scalar compared(int a) const noexcept {
    return floor_[a] > compare_min_ ? floor_[a] : compare_min_;
  }

  // Per axis: a sample of the window at or beyond the clip limits.
  Eigen::Matrix<bool, kAxes, 1> window_clipped() const noexcept {
    Eigen::Matrix<bool, kAxes, 1> out;
    for (int a = 0; a < kAxes; ++a) {
      out[a] = false;
      for (int i = 0; i < count_ && !out[a]; ++i) {
        out[a] = buf_(a, i) <= config_.clip_low || buf_(a, i) >= config_.clip_high;
      }
    }
    return out;
  }

  // While an axis' floor rests on few windows it is unsure (one window of
  // 25 samples: ±30 %), so leaving needs a wider margin, shrinking to none
  // once warmed up.
  Scalar slack(int a) const noexcept {
    return warm_[a] >= kWarmup
               ? Scalar(1)
               : Scalar(1) + Scalar(3) / static_cast<Scalar>(warm_[a] > 0 ? warm_[a] : 1);
  }

  Scalar leave_ratio_now() const noexcept {
    const Vector v = window_variance();
    Scalar r = Scalar(0);
    for (int a = 0; a < kAxes; ++a) {
      const Scalar ra = v[a] / (compared(a) * slack(a));
      if (ra > r) r = ra;
    }
    return r;
  }

  Scalar max_ratio() const noexcept {
    const Vector v = window_variance();
    Scalar r = Scalar(0);
    for (int a = 0; a < kAxes; ++a) {
      const Scalar ra = v[a] / compared(a);
      if (ra > r) r = ra;
    }
    return r;
  }

  // Deviation of x from the pose mean in units of the floor's σ (max axis).
  Scalar deviation2(const Vector& x, const Vector& mean) const noexcept {
    Scalar m = Scalar(0);
    for (int a = 0; a < kAxes; ++a) {
      const Scalar d = x[a] - mean[a];
      const Scalar z2 = d * d / compared(a);
      if (z2 > m) m = z2;
    }
    return m;
  }

  void start_pose() noexcept {
    still_ = true;
    outlier_run_ = 0;
    acc_ = Accumulator();
    acc_tail_ = 0;
    // The window is still as a whole, but its oldest samples may be the end
    // of the motion (a swing dying out). Walk it from the newest sample back
    // and stop at the first one far from the mean of those after it.
    const Scalar k2 = kEdgeK * kEdgeK;
    for (int i = 0; i < kWindow; ++i) {
      const int idx = ((head_ - 1 - i) % kWindow + kWindow) % kWindow;
      if (i >= kWindow / 2 && deviation2(buf_.col(idx), acc_.mean) > k2) break;
      const Scalar t_last = acc_.t_last;
      accumulate(tbuf_[idx], buf_.col(idx));
      if (i > 0) acc_.t_last = t_last;
      acc_.t_begin = tbuf_[idx];
      ++acc_tail_;
    }
  }

  void accumulate(Scalar t, const Vector& x) noexcept {
    ++acc_.n;
    const Scalar n = static_cast<Scalar>(acc_.n);
    const Vector d = x - acc_.mean;
    acc_.mean += d / n;
    acc_.m2 += d.cwiseProduct(x - acc_.mean);
    acc_.t_last = t;
  }

  bool is_outlier(const Vector& x) const noexcept {
    using std::sqrt;
    if (acc_.n < 2) return false;
    const Scalar n1 = static_cast<Scalar>(acc_.n - 1);
    for (int a = 0; a < kAxes; ++a) {
      // The floor is the typical window variance: never trust less.
      const Scalar var = acc_.m2[a] / n1 > compared(a) ? acc_.m2[a] / n1 : compared(a);
      const Scalar dev = x[a] - acc_.mean[a];
      if (dev * dev > config_.outlier_k * config_.outlier_k * var) return true;
    }
    return false;
  }

  // Closes the open pose. Its newest samples may be the start of the
  // motion that ended it: they are dropped while they sit far from the mean
  // of the rest. `skip` newest window samples are not part of the pose.
  void end_pose(int skip) noexcept {
    using std::sqrt;
    still_ = false;
    outlier_run_ = 0;
    const Scalar k2 = kEdgeK * kEdgeK;
    for (int j = 0; j < acc_tail_ / 2 && acc_.n > 2; ++j) {
      const int idx = ((head_ - 1 - skip - j) % kWindow + kWindow) % kWindow;
      const Vector x = buf_.col(idx);
      // Welford in reverse: the mean without x.
      const Scalar n = static_cast<Scalar>(acc_.n);
      const Vector mean_wo = (acc_.mean * n - x) / (n - Scalar(1));
      if (deviation2(x, mean_wo) <= k2) break;
      acc_.m2 -= (x - mean_wo).cwiseProduct(x - acc_.mean);
      acc_.mean = mean_wo;
      --acc_.n;
      const int prev = ((idx - 1) % kWindow + kWindow) % kWindow;
      acc_.t_last = tbuf_[prev];
    }
    if (acc_.n < 2 || acc_.t_last - acc_.t_begin < config_.min_still_duration) return;
    segment_ = Segment();
    segment_.t_begin = acc_.t_begin;
    segment_.t_end = acc_.t_last;
    segment_.samples = acc_.n;
    segment_.rejected = acc_.rejected;
    segment_.mean = acc_.mean;
    const Scalar n = static_cast<Scalar>(acc_.n);
    const Scalar q = config_.resolution;
    for (int a = 0; a < kAxes; ++a) {
      segment_.noise[a] = sqrt(acc_.m2[a] / (n - Scalar(1)));
      segment_.mean_sigma[a] = segment_.noise[a] / sqrt(n);
      // Noise under half a step (Sheppard: s² < q²/12 + q²/4) does not
      // dither the rounding, which then does not average away.
      const Scalar rounding = q / sqrt(Scalar(12));
      if (Scalar(3) * segment_.noise[a] * segment_.noise[a] < q * q &&
          segment_.mean_sigma[a] < rounding) {
        segment_.mean_sigma[a] = rounding;
      }
    }
    ready_ = true;
  }

  // Edge trimming threshold, in floor σ (about the true σ: the floor is the
  // median window variance); a false trim costs a sample.
  static constexpr Scalar kEdgeK = Scalar(3);

  Config config_{};
  Scalar down_ = Scalar(1);
  Scalar up_ = Scalar(1);
  Scalar up_motion_ = Scalar(1);
  Scalar floor_min_ = Scalar(0);    // lower bound of the learnt floor
  Scalar compare_min_ = Scalar(0);  // lower bound of the floor in every test

  // Window: ring buffer of samples and their times.
  Eigen::Matrix<Scalar, kAxes, kWindow> buf_ = Eigen::Matrix<Scalar, kAxes, kWindow>::Zero();
  Eigen::Matrix<Scalar, kWindow, 1> tbuf_ = Eigen::Matrix<Scalar, kWindow, 1>::Zero();
  int count_ = 0;
  int head_ = 0;
  int since_recentre_ = 0;
  bool fresh_ = false;  // a disjoint window completed since the last floor step
  Vector ref_ = Vector::Zero();
  Vector sum1_ = Vector::Zero();
  Vector sum2_ = Vector::Zero();

  static constexpr int kWarmup = 8;
  Vector floor_ = Vector::Zero();
  Vector log_sum_ = Vector::Zero();
  Eigen::Matrix<int, kAxes, 1> warm_ = Eigen::Matrix<int, kAxes, 1>::Zero();
  bool floor_ready_ = false;
  bool jumped_ = false;

  bool still_ = false;
  bool have_last_ = false;
  bool ready_ = false;
  Scalar last_t_ = Scalar(0);
  std::uint32_t outlier_run_ = 0;
  // The samples of the current outlier run, oldest first.
  static constexpr int kMaxRun = 8;
  Eigen::Matrix<Scalar, kAxes, kMaxRun> run_x_ = Eigen::Matrix<Scalar, kAxes, kMaxRun>::Zero();
  Eigen::Matrix<Scalar, kMaxRun, 1> run_t_ = Eigen::Matrix<Scalar, kMaxRun, 1>::Zero();
  Accumulator acc_{};
  int acc_tail_ = 0;  // newest window samples that are in acc_
  Segment segment_{};
};

}  // namespace accelcal
