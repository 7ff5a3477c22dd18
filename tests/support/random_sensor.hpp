// SPDX-License-Identifier: MIT
// Test support: a random uncalibrated 3-axis part, r = M·u + b, for the
// calibrators' truth-based tests and benchmarks.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <random>

#include "accelcal/impl/math.hpp"

namespace accelcal::test {

/// A direction from the sphere, θ and φ each uniform (two draws of `u`,
/// uniform on [0, 1), from `rng`).
inline Eigen::Vector3d random_direction(std::mt19937_64& rng,
                                        std::uniform_real_distribution<double>& u) {
  const double th = accelcal::impl::pi<double>() * u(rng),
               ph = 2 * accelcal::impl::pi<double>() * u(rng);
  return {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
}

struct RandomSensor {
  Eigen::Matrix3d M;
  Eigen::Vector3d b;
};

/// Scales 0.97–1.03; each axis tilted towards the others by up to
/// `max_tilt` rad (non-orthogonal and rotated); bias up to ±50 mg.
inline RandomSensor random_sensor(std::mt19937_64& rng, double max_tilt) {
  std::uniform_real_distribution<double> scale(0.97, 1.03), tilt(-max_tilt, max_tilt),
      bias(-0.05, 0.05);
  RandomSensor s;
  Eigen::Matrix3d e = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) e(i, j) = tilt(rng);
    }
    e.row(i).normalize();
  }
  s.M = Eigen::Vector3d(scale(rng), scale(rng), scale(rng)).asDiagonal() * e;
  s.b = Eigen::Vector3d(bias(rng), bias(rng), bias(rng));
  return s;
}

}  // namespace accelcal::test
