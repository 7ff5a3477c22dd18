// SPDX-License-Identifier: MIT
// Shared helpers of the core tests: random numbers, angle differences and
// tolerances derived from the scalar's epsilon.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace accelcal::test {

using Scalars = ::testing::Types<float, double>;

constexpr double kPi = 3.14159265358979323846;

template <typename T>
constexpr double eps() {
  return static_cast<double>(std::numeric_limits<T>::epsilon());
}

inline double deg(double rad) {
  return rad * 180.0 / kPi;
}
inline double rad(double deg) {
  return deg * kPi / 180.0;
}

/// a - b wrapped to [-pi, pi]: the distance between two angles on the circle.
inline double angle_diff(double a, double b) {
  return std::remainder(a - b, 2.0 * kPi);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  double normal(double sigma) { return std::normal_distribution<double>(0.0, sigma)(gen_); }

 private:
  std::mt19937_64 gen_;
};

/// Accumulates (error / predicted sigma)^2; the RMS should be close to 1
/// when the predicted sigmas are right.
class NormalizedErrors {
 public:
  void add(double error, double sigma) {
    sum_ += (error / sigma) * (error / sigma);
    ++n_;
  }
  double rms() const { return std::sqrt(sum_ / static_cast<double>(n_)); }
  int count() const { return n_; }

 private:
  double sum_ = 0.0;
  int n_ = 0;
};

}  // namespace accelcal::test
