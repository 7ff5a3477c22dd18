// SPDX-License-Identifier: MIT
// The steps both firmware examples and the host test share, so that the
// device and the host compute the same thing on the same input:
//  - detect_poses: raw ADXL345 counts (full resolution, 256 LSB/g) → still
//    poses (StaticDetector, fixed memory) in g;
//  - six_position_from_poses: the six face poses (±x, ±y, ±z up) picked
//    from the detected poses by their dominant axis → the core's
//    six-position closed form.
// Header-only, no heap, no exceptions.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "accelcal/axis3_calibration.hpp"
#include "accelcal/gravity_norm_fit.hpp"
#include "accelcal/static_detector.hpp"

namespace accelcal_fw {

/// ADXL345 full resolution: 256 LSB/g on every range.
inline constexpr float kCountsPerG = 256.0F;
/// Sample period of the recordings (100 Hz).
inline constexpr float kSamplePeriodS = 0.01F;

/// Feeds one sample at a time; collects up to Capacity poses.
template <typename Scalar, std::size_t Capacity>
class PoseCollector {
 public:
  PoseCollector() noexcept {
    accelcal::StaticDetectorConfig<Scalar> c;
    // The quantisation floor: (1 LSB)² / 12 in g².
    c.min_variance = Scalar(1) / (Scalar(kCountsPerG) * Scalar(kCountsPerG) * Scalar(12));
    (void)detector_.configure(c);
  }

  /// Sample k (counts); true when a pose was completed.
  bool push(std::size_t k, std::int16_t x, std::int16_t y, std::int16_t z) noexcept {
    const Scalar inv = Scalar(1) / Scalar(kCountsPerG);
    const accelcal::Vector3<Scalar> g(static_cast<Scalar>(x) * inv, static_cast<Scalar>(y) * inv,
                                      static_cast<Scalar>(z) * inv);
    const Scalar t = static_cast<Scalar>(k) * Scalar(kSamplePeriodS);
    const auto r = detector_.push(t, g);
    if (r.ok() && *r) return take();
    return false;
  }
  /// Ends the recording; true when that completed a pose.
  bool flush() noexcept { return detector_.flush() && take(); }

  const accelcal::GravityNormPose<Scalar>* poses() const noexcept { return poses_; }
  std::size_t count() const noexcept { return count_; }
  /// Poses beyond Capacity (not kept).
  std::size_t overflow() const noexcept { return overflow_; }

 private:
  bool take() noexcept {
    if (count_ == Capacity) {
      ++overflow_;
      return false;
    }
    poses_[count_].mean = detector_.segment().mean;
    poses_[count_].mean_sigma = detector_.segment().mean_sigma;
    ++count_;
    return true;
  }

  accelcal::StaticDetector<Scalar, 3> detector_;
  accelcal::GravityNormPose<Scalar> poses_[Capacity];
  std::size_t count_ = 0;
  std::size_t overflow_ = 0;
};

/// Picks, for each of ±x, ±y, ±z, the pose whose mean points most nearly
/// along it (largest component of that sign, relative to the pose's norm),
/// and applies the six-position closed form. kRankDeficient when a face has
/// no pose within 30° (cos > 0.866).
template <typename Scalar>
accelcal::Result<accelcal::Axis3Params<Scalar>> six_position_from_poses(
    const accelcal::GravityNormPose<Scalar>* poses, std::size_t count) noexcept {
  accelcal::Vector3<Scalar> face[6];
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const Scalar sign = (f % 2 == 0) ? Scalar(1) : Scalar(-1);
    Scalar best = Scalar(0.866);
    bool found = false;
    for (std::size_t i = 0; i < count; ++i) {
      const Scalar n = poses[i].mean.norm();
      if (!(n > Scalar(0))) continue;
      const Scalar c = sign * poses[i].mean(axis) / n;
      if (c > best) {
        best = c;
        face[f] = poses[i].mean;
        found = true;
      }
    }
    if (!found) {
      return accelcal::Status(accelcal::StatusCode::kRankDeficient,
                              "six-position: a face is missing");
    }
  }
  accelcal::Axis3SixPositions<Scalar> six;
  six.x_up = face[0];
  six.x_down = face[1];
  six.y_up = face[2];
  six.y_down = face[3];
  six.z_up = face[4];
  six.z_down = face[5];
  return accelcal::calibrate_axis3_six_position(six);
}

}  // namespace accelcal_fw
