// SPDX-License-Identifier: MIT
// The benchmarks' reference fits: an upper-triangular correction C from six
// consecutive parameters (C00, C01, C02, C11, C12, C22), the convention that
// fixes the gravity-norm model's unobservable rotation.
#pragma once

#include <Eigen/Core>

namespace accelcal_bench {

template <typename Vector>
Eigen::Matrix3d upper_triangular(const Vector& x, Eigen::Index first) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = x[first];
  c(0, 1) = x[first + 1];
  c(0, 2) = x[first + 2];
  c(1, 1) = x[first + 3];
  c(1, 2) = x[first + 4];
  c(2, 2) = x[first + 5];
  return c;
}

}  // namespace accelcal_bench
