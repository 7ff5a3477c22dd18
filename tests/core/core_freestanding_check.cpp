// SPDX-License-Identifier: MIT
// The core under firmware conditions: built with -fno-exceptions -fno-rtti
// and EIGEN_RUNTIME_NO_MALLOC (asserts on), every hot path runs with
// Eigen's heap disallowed; a heap allocation inside Eigen aborts this
// program. No iostream: results go out through printf.
#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "accelcal/axis1.hpp"
#include "accelcal/axis1_calibration.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis2_calibration.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/axis3_calibration.hpp"
#include "accelcal/blob.hpp"
#include "accelcal/crc32.hpp"
#include "accelcal/gravity_norm_fit.hpp"
#include "accelcal/orientation.hpp"

#if defined(__cpp_exceptions) || defined(__GXX_RTTI)
#error "this check must be built with -fno-exceptions -fno-rtti"
#endif
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this check must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what);
    ++failures;
  }
}

template <typename T>
void run(const char* name) {
  using namespace accelcal;
  const T pi = impl::pi<T>();

  // 1 axis: closed form, least squares, inversion.
  const auto p1 = calibrate_axis1_two_position(T(0.93083), T(-1.08131));
  check(p1.ok() && std::abs(p1->a - T(1.00607)) < T(1e-5), "1-axis closed form");
  Axis1LeastSquares<T> ls1;
  for (int i = 0; i < 8; ++i) {
    const T alpha = pi * static_cast<T>(i) / T(7);
    check(ls1.add(alpha, axis1_reading(*p1, alpha)).ok(), "1-axis add");
  }
  Axis1Covariance<T> cov1;
  const auto f1 = ls1.solve(&cov1);
  check(f1.ok() && std::abs(f1->params.b - p1->b) < T(1e-4), "1-axis least squares");
  const auto a1 = invert_axis1(*p1, axis1_reading(*p1, T(1)));
  check(a1.ok() && std::abs(a1->alpha - T(1)) < T(1e-4), "1-axis inversion");
  const auto c1 = invert_axis1(*p1, T(5));
  check(c1.ok() && c1->clamped, "1-axis clamp");

  // 2 axes.
  const Axis2Params<T> t2{T(0.998446), T(-0.130315), T(-0.05326),
                          T(1.005995), T(-0.066487), T(0.13322)};
  Axis2LeastSquares<T> ls2;
  for (int i = 0; i < 8; ++i) {
    const T phi = pi * static_cast<T>(i) / T(4);
    const auto r = axis2_reading(t2, phi);
    check(ls2.add(phi, r.x, r.z).ok(), "2-axis add");
  }
  Axis2Covariance<T> cov2;
  const auto f2 = ls2.solve(&cov2);
  check(f2.ok() && std::abs(f2->params.alpha - t2.alpha) < T(1e-4), "2-axis least squares");
  const auto inv2 = Axis2Inverse<T>::create(t2);
  check(inv2.ok(), "2-axis inverse");
  const auto r2 = axis2_reading(t2, T(2.5));
  const auto a2 = inv2->invert(r2.x, r2.z);
  check(a2.ok() && std::abs(a2->phi - T(2.5)) < T(1e-4), "2-axis inversion");

  // 3 axes.
  Axis3Params<T> t3;
  t3.M << T(1.02), T(0.01), T(-0.02), T(0.015), T(0.97), T(0.01), T(0.0), T(-0.01), T(1.01);
  t3.b << T(0.05), T(-0.03), T(0.1);
  Axis3LeastSquares<T> ls3;
  for (int i = 0; i < 12; ++i) {
    const Vector3<T> u =
        gravity_from_spherical(T(0.3) * static_cast<T>(i), T(1.1) * static_cast<T>(i));
    check(ls3.add(u, axis3_reading(t3, u)).ok(), "3-axis add");
  }
  Axis3Covariance<T> cov3;
  const auto f3 = ls3.solve(&cov3);
  check(f3.ok() && (f3->params.M - t3.M).cwiseAbs().maxCoeff() < T(1e-3), "3-axis least squares");
  const auto corr = make_axis3_correction(t3);
  check(corr.ok(), "3-axis correction");
  const Vector3<T> u(T(0.6), T(0), T(0.8));
  const auto g = correct_axis3(*corr, axis3_reading(t3, u));
  check(g.ok() && (*g - u).norm() < T(1e-5), "3-axis correct");
  const auto s = spherical_from_gravity(*g);
  const auto rp = roll_pitch_from_gravity(*g);
  const auto tilt = tilt_from_vertical(*g);
  check(s.ok() && rp.ok() && tilt.ok() && std::abs(*tilt - s->theta) < T(1e-6), "orientation");

  // Blob.
  std::uint8_t buf[kBlobMaxSize];
  const auto n = encode_blob(*corr, buf, sizeof buf);
  check(n.ok() && *n == blob_size(3), "blob encode");
  const auto back = decode_axis3_blob(buf, sizeof buf);
  check(back.ok() && back->C == corr->C.template cast<float>(), "blob decode");
  buf[10] = static_cast<std::uint8_t>(buf[10] ^ 4U);
  check(decode_axis3_blob(buf, sizeof buf).status().code() == StatusCode::kDataLoss, "blob CRC");
  std::printf("%s: done\n", name);
}

}  // namespace

int main() {
  Eigen::internal::set_is_malloc_allowed(false);
  if (Eigen::internal::is_malloc_allowed()) {
    std::printf("FAILED: Eigen's heap guard is not armed\n");
    return 1;
  }
  run<float>("float");
  run<double>("double");
  Eigen::internal::set_is_malloc_allowed(true);
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
