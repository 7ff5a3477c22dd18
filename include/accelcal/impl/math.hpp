// SPDX-License-Identifier: MIT
// accelcal internal: small scalar helpers shared by the core headers.
//
// Everything here is generic in the scalar: the calls go through ADL
// (`using std::isfinite; isfinite(x)`) so that ceres::Jet and other
// number types find their own overloads.
#pragma once

#include <cmath>
#include <limits>

namespace accelcal::impl {

/// pi in the scalar's precision (rounded once from a double literal).
template <typename Scalar>
constexpr Scalar pi() noexcept {
  return static_cast<Scalar>(3.14159265358979323846);
}

template <typename Scalar>
bool is_finite(const Scalar& x) noexcept {
  using std::isfinite;
  return isfinite(x);
}

/// atan2 returns values in [-pi, pi]; the contract wants (-pi, pi], so the
/// one value -pi (from a negative zero sine) is mapped onto +pi.
template <typename Scalar>
Scalar to_half_open_angle(const Scalar& angle) noexcept {
  return angle <= -pi<Scalar>() ? pi<Scalar>() : angle;
}

}  // namespace accelcal::impl
