// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "accelcal/axis1.hpp"
#include "accelcal/axis1_calibration.hpp"
#include "test_util.hpp"

namespace accelcal {
namespace {

using test::eps;
using test::kPi;

TEST(Axis1Study, TwoPositionGivesTheStudysValues) {
  const auto p = calibrate_axis1_two_position(0.93083, -1.08131);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->a, 1.00607, 1e-12);
  EXPECT_NEAR(p->b, -0.07524, 1e-12);
  const auto pf = calibrate_axis1_two_position(0.93083F, -1.08131F);
  ASSERT_TRUE(pf.ok());
  EXPECT_NEAR(static_cast<double>(pf->a), 1.00607, 1e-6);
  EXPECT_NEAR(static_cast<double>(pf->b), -0.07524, 1e-6);
}

TEST(Axis1Study, LeastSquaresOnTheTwoPositionsAgrees) {
  Axis1LeastSquares<double> ls;
  ASSERT_TRUE(ls.add(0.0, 0.93083).ok());
  ASSERT_TRUE(ls.add(kPi, -1.08131).ok());
  const auto fit = ls.solve();
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_NEAR(fit->params.a, 1.00607, 1e-12);
  EXPECT_NEAR(fit->params.b, -0.07524, 1e-12);
  EXPECT_EQ(fit->degrees_of_freedom, 0U);
}

TEST(Axis1Calibration, TwoPositionRefusesBadReadings) {
  EXPECT_EQ(calibrate_axis1_two_position(-1.0, 1.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(calibrate_axis1_two_position(1.0, 1.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(calibrate_axis1_two_position(std::nan(""), 1.0).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(calibrate_axis1_two_position(1.0, -HUGE_VAL).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Axis1Calibration, LeastSquaresRankDeficiency) {
  Axis1LeastSquares<double> ls;
  EXPECT_EQ(ls.solve().status().code(), StatusCode::kRankDeficient);
  ASSERT_TRUE(ls.add(0.3, 0.9).ok());
  EXPECT_EQ(ls.solve().status().code(), StatusCode::kRankDeficient);
  ASSERT_TRUE(ls.add(0.3, 0.91).ok());
  ASSERT_TRUE(ls.add(-0.3, 0.92).ok());  // same cos: still one distinct regressor
  EXPECT_EQ(ls.solve().status().code(), StatusCode::kRankDeficient);
  ASSERT_TRUE(ls.add(1.3, 0.2).ok());
  EXPECT_TRUE(ls.solve().ok());
  EXPECT_EQ(ls.add(std::nan(""), 1.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ls.count(), 4U);
}

TEST(Axis1Calibration, ExactDataGiveZeroCovariance) {
  Axis1LeastSquares<double> ls;
  const Axis1Params<double> truth{0.98, 0.03};
  for (int i = 0; i < 10; ++i) {
    const double alpha = 0.3 * i;
    ASSERT_TRUE(ls.add(alpha, axis1_reading(truth, alpha)).ok());
  }
  Axis1Covariance<double> cov;
  const auto fit = ls.solve(&cov);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->params.a, truth.a, 1e-13);
  EXPECT_NEAR(fit->params.b, truth.b, 1e-13);
  EXPECT_LT(fit->residual_rms, 1e-7);  // rss by the normal equations: cancellation to ~sqrt(eps)
  EXPECT_LT(axis1_sigma(cov).a, 1e-7);
}

// Least squares on noisy poses: the errors must match the predicted 1σ,
// not merely be small. e/σ is t-distributed with N-2 degrees of freedom
// (the σ are estimated from the residuals): RMS ~ sqrt(22/20) = 1.05.
TEST(Axis1Calibration, LeastSquaresErrorsMatchPredictedSigma) {
  test::Rng rng(11);
  test::NormalizedErrors e;
  const double noise = 1e-3;
  for (int trial = 0; trial < 500; ++trial) {
    const Axis1Params<double> truth{rng.uniform(0.8, 1.2), rng.uniform(-0.2, 0.2)};
    Axis1LeastSquares<double> ls;
    for (int i = 0; i < 24; ++i) {
      const double alpha = rng.uniform(0.0, kPi);
      ASSERT_TRUE(ls.add(alpha, axis1_reading(truth, alpha) + rng.normal(noise)).ok());
    }
    Axis1Covariance<double> cov;
    const auto fit = ls.solve(&cov);
    ASSERT_TRUE(fit.ok());
    const auto sigma = axis1_sigma(cov);
    e.add(fit->params.a - truth.a, sigma.a);
    e.add(fit->params.b - truth.b, sigma.b);
    EXPECT_NEAR(fit->residual_rms, noise, 0.5 * noise);
  }
  std::printf("normalized error RMS %.3f over %d\n", e.rms(), e.count());
  EXPECT_GT(e.rms(), 0.8);
  EXPECT_LT(e.rms(), 1.25);
}

template <typename T>
class Axis1Typed : public ::testing::Test {};
TYPED_TEST_SUITE(Axis1Typed, test::Scalars);

// inverse(forward(alpha)) = alpha over [0, pi], poles included. The
// calibrated reading g carries an error dg of a few eps (1 + |b|/a); arccos
// turns that into dg / sin(alpha), at most sqrt(2 dg) at the poles.
TYPED_TEST(Axis1Typed, InverseOfForwardIsIdentity) {
  using T = TypeParam;
  test::Rng rng(1);
  const double specials[] = {0.0, kPi, kPi / 2, 1e-4, kPi - 1e-4, 1e-2, kPi - 1e-2};
  int n = 0;
  for (int i = 0; i < 5000; ++i) {
    const Axis1Params<T> p{static_cast<T>(rng.uniform(0.5, 2.0)),
                           static_cast<T>(rng.uniform(-0.5, 0.5))};
    const double alpha_d = i < 7 * 50 ? specials[i % 7] : rng.uniform(0.0, kPi);
    const T alpha = std::min(static_cast<T>(alpha_d), static_cast<T>(kPi));
    const T x = axis1_reading(p, alpha);
    const auto r = invert_axis1(p, x);
    ASSERT_TRUE(r.ok());
    const double a = static_cast<double>(p.a);
    const double b = static_cast<double>(p.b);
    const double al = static_cast<double>(alpha);
    const double dg = 8.0 * eps<T>() * (1.0 + std::abs(b) / a);
    const double tol =
        2.0 * std::min(dg / std::max(std::sin(al), 1e-300), std::sqrt(2.0 * dg)) + 4.0 * eps<T>();
    ASSERT_NEAR(static_cast<double>(r->alpha), al, tol) << "a=" << a << " b=" << b;
    EXPECT_GE(r->alpha, T(0));
    EXPECT_LE(r->alpha, static_cast<T>(kPi));
    ++n;
  }
  EXPECT_EQ(n, 5000);
}

TYPED_TEST(Axis1Typed, ClampBoundary) {
  using T = TypeParam;
  const Axis1Params<T> p{T(1.1), T(-0.05)};
  const T e = std::numeric_limits<T>::epsilon();
  // Exactly at +-1 g: not clamped (or clamped by one rounding), angle 0 / pi.
  for (const T g : {T(1), T(-1)}) {
    const auto r = invert_axis1(p, p.a * g + p.b);
    ASSERT_TRUE(r.ok());
    const double want = g > T(0) ? 0.0 : kPi;
    EXPECT_NEAR(static_cast<double>(r->alpha), want, std::sqrt(16.0 * eps<T>()));
  }
  // Just beyond: clamped, flagged, the angle is the pole.
  for (const T over : {T(1) + 4 * e, T(1.001), T(1.5), T(1e6)}) {
    const auto up = invert_axis1(p, p.a * over + p.b);
    ASSERT_TRUE(up.ok());
    EXPECT_TRUE(up->clamped);
    EXPECT_EQ(up->status().code(), StatusCode::kOutOfRange);
    EXPECT_EQ(up->alpha, T(0));
    EXPECT_GT(up->g, T(1));
    const auto down = invert_axis1(p, -p.a * over + p.b);
    ASSERT_TRUE(down.ok());
    EXPECT_TRUE(down->clamped);
    EXPECT_EQ(down->alpha, static_cast<T>(kPi));
  }
  const auto inside = invert_axis1(p, p.a * T(0.999) + p.b);
  ASSERT_TRUE(inside.ok());
  EXPECT_FALSE(inside->clamped);
  EXPECT_TRUE(inside->status().ok());
}

TYPED_TEST(Axis1Typed, InvalidInputs) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity();
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const Axis1Params<T> p{T(1), T(0)};
  EXPECT_EQ(invert_axis1(p, nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(p, inf).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(p, -inf).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(Axis1Params<T>{T(0), T(0)}, T(0.5)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(Axis1Params<T>{T(-1), T(0)}, T(0.5)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(Axis1Params<T>{nan, T(0)}, T(0.5)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis1(Axis1Params<T>{T(1), inf}, T(0.5)).status().code(),
            StatusCode::kInvalidArgument);
}

TYPED_TEST(Axis1Typed, LeastSquaresRecoversTruth) {
  using T = TypeParam;
  test::Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Axis1Params<T> truth{static_cast<T>(rng.uniform(0.5, 2.0)),
                               static_cast<T>(rng.uniform(-0.5, 0.5))};
    Axis1LeastSquares<T> ls;
    for (int i = 0; i < 12; ++i) {
      const T alpha = static_cast<T>(rng.uniform(0.0, kPi));
      ASSERT_TRUE(ls.add(alpha, axis1_reading(truth, alpha)).ok());
    }
    const auto fit = ls.solve();
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    const double tol = 2e3 * eps<T>();  // normal equations on a well-spread design
    EXPECT_NEAR(static_cast<double>(fit->params.a), static_cast<double>(truth.a), tol);
    EXPECT_NEAR(static_cast<double>(fit->params.b), static_cast<double>(truth.b), tol);
  }
}

}  // namespace
}  // namespace accelcal
