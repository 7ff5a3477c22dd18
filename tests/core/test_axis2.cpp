// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "accelcal/axis2.hpp"
#include "accelcal/axis2_calibration.hpp"
#include "test_util.hpp"

namespace accelcal {
namespace {

using test::angle_diff;
using test::deg;
using test::eps;
using test::kPi;
using test::rad;

// The study's fitted values (Case 2).
Axis2Params<double> study_params() {
  return {0.998446, -0.130315, rad(-3.051616), 1.005995, -0.066487, rad(7.633132)};
}

template <typename T>
Axis2FourPositions<T> four_positions(const Axis2Params<T>& p) {
  const auto r0 = axis2_reading(p, T(0));
  const auto r90 = axis2_reading(p, static_cast<T>(kPi / 2));
  const auto r180 = axis2_reading(p, static_cast<T>(kPi));
  const auto r270 = axis2_reading(p, static_cast<T>(3 * kPi / 2));
  return {r0.x, r0.z, r90.x, r90.z, r180.x, r180.z, r270.x, r270.z};
}

void expect_study_values(const Axis2Params<double>& p, double tol) {
  EXPECT_NEAR(p.a_x, 0.998446, tol);
  EXPECT_NEAR(p.b_x, -0.130315, tol);
  EXPECT_NEAR(deg(p.alpha), -3.051616, tol);
  EXPECT_NEAR(p.a_z, 1.005995, tol);
  EXPECT_NEAR(p.b_z, -0.066487, tol);
  EXPECT_NEAR(deg(p.beta), 7.633132, tol);
}

TEST(Axis2Study, ReadingsMatchTheStudysPositions) {
  // (0;1), (-1;0), (0;-1), (1;0): the ideal (X;Z) at 0, 90, 180, 270 degrees.
  const auto r = four_positions(study_params());
  EXPECT_NEAR(r.x_0, 0.0 - 0.13, 0.1);
  EXPECT_NEAR(r.z_0, 1.0, 0.1);
  EXPECT_NEAR(r.x_90, -1.0, 0.2);
  EXPECT_NEAR(r.z_90, 0.0, 0.25);
  EXPECT_NEAR(r.x_180, 0.0, 0.2);
  EXPECT_NEAR(r.z_180, -1.0, 0.1);
  EXPECT_NEAR(r.x_270, 1.0, 0.2);
  EXPECT_NEAR(r.z_270, 0.0, 0.2);
}

TEST(Axis2Study, ClosedFormGivesTheSixValuesBack) {
  const auto p = calibrate_axis2_four_position(four_positions(study_params()));
  ASSERT_TRUE(p.ok()) << p.status().message();
  expect_study_values(*p, 1e-6);
  // And in float, to float precision.
  const Axis2Params<double> s = study_params();
  const Axis2Params<float> sf{static_cast<float>(s.a_x),   static_cast<float>(s.b_x),
                              static_cast<float>(s.alpha), static_cast<float>(s.a_z),
                              static_cast<float>(s.b_z),   static_cast<float>(s.beta)};
  const auto pf = calibrate_axis2_four_position(four_positions(sf));
  ASSERT_TRUE(pf.ok());
  EXPECT_NEAR(static_cast<double>(pf->a_x), s.a_x, 1e-6);
  EXPECT_NEAR(deg(static_cast<double>(pf->alpha)), -3.051616, 2e-5);
  EXPECT_NEAR(deg(static_cast<double>(pf->beta)), 7.633132, 2e-5);
}

TEST(Axis2Study, LeastSquaresGivesTheSixValuesBack) {
  const auto r = four_positions(study_params());
  Axis2LeastSquares<double> ls;
  ASSERT_TRUE(ls.add(0.0, r.x_0, r.z_0).ok());
  ASSERT_TRUE(ls.add(kPi / 2, r.x_90, r.z_90).ok());
  ASSERT_TRUE(ls.add(kPi, r.x_180, r.z_180).ok());
  ASSERT_TRUE(ls.add(3 * kPi / 2, r.x_270, r.z_270).ok());
  const auto fit = ls.solve();
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  expect_study_values(fit->params, 1e-6);
  EXPECT_EQ(fit->degrees_of_freedom, 1U);
}

TEST(Axis2Calibration, AnglesInEveryQuadrant) {
  // arcsin would fold these onto (-90, 90): atan2 must not.
  for (const double alpha_deg : {-170.0, -100.0, -30.0, 20.0, 95.0, 150.0, 180.0}) {
    const Axis2Params<double> truth{1.02, 0.01, rad(alpha_deg), 0.97, -0.02, rad(-alpha_deg / 2)};
    const auto p = calibrate_axis2_four_position(four_positions(truth));
    ASSERT_TRUE(p.ok());
    EXPECT_NEAR(angle_diff(p->alpha, truth.alpha), 0.0, 1e-12) << alpha_deg;
    EXPECT_NEAR(angle_diff(p->beta, truth.beta), 0.0, 1e-12) << alpha_deg;
    EXPECT_NEAR(p->a_x, truth.a_x, 1e-12);
    EXPECT_NEAR(p->a_z, truth.a_z, 1e-12);
    EXPECT_GT(p->alpha, -kPi);
    EXPECT_LE(p->alpha, kPi);
  }
}

TEST(Axis2Calibration, RefusesBadData) {
  Axis2FourPositions<double> r = four_positions(study_params());
  r.z_90 = std::nan("");
  EXPECT_EQ(calibrate_axis2_four_position(r).status().code(), StatusCode::kInvalidArgument);
  const Axis2FourPositions<double> dead{0.1, 1, 0.1, 0, 0.1, -1, 0.1, 0};  // x never changes
  EXPECT_EQ(calibrate_axis2_four_position(dead).status().code(), StatusCode::kInvalidArgument);

  Axis2LeastSquares<double> ls;
  ASSERT_TRUE(ls.add(0.0, 0.0, 1.0).ok());
  ASSERT_TRUE(ls.add(1.0, -0.8, 0.5).ok());
  EXPECT_EQ(ls.solve().status().code(), StatusCode::kRankDeficient);
  ASSERT_TRUE(ls.add(2 * kPi, 0.001, 0.999).ok());  // the first angle again
  ASSERT_TRUE(ls.add(1.0, -0.81, 0.51).ok());
  EXPECT_EQ(ls.solve().status().code(), StatusCode::kRankDeficient);
  ASSERT_TRUE(ls.add(2.5, -0.6, -0.8).ok());
  EXPECT_TRUE(ls.solve().ok());
  EXPECT_EQ(ls.add(0.0, std::nan(""), 0.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ls.add(HUGE_VAL, 0.0, 0.0).code(), StatusCode::kInvalidArgument);
}

// e/σ over the six parameters and many trials (σ from the residuals, 21
// degrees of freedom per channel, angles linearised through atan2).
TEST(Axis2Calibration, LeastSquaresErrorsMatchPredictedSigma) {
  test::Rng rng(22);
  test::NormalizedErrors e;
  const double noise = 1e-3;
  for (int trial = 0; trial < 400; ++trial) {
    const Axis2Params<double> truth{rng.uniform(0.8, 1.2),         rng.uniform(-0.2, 0.2),
                                    rad(rng.uniform(-20.0, 20.0)), rng.uniform(0.8, 1.2),
                                    rng.uniform(-0.2, 0.2),        rad(rng.uniform(-20.0, 20.0))};
    Axis2LeastSquares<double> ls;
    for (int i = 0; i < 24; ++i) {
      const double phi = rng.uniform(-kPi, kPi);
      const auto r = axis2_reading(truth, phi);
      ASSERT_TRUE(ls.add(phi, r.x + rng.normal(noise), r.z + rng.normal(noise)).ok());
    }
    Axis2Covariance<double> cov;
    const auto fit = ls.solve(&cov);
    ASSERT_TRUE(fit.ok());
    const auto s = axis2_sigma(cov);
    const auto& f = fit->params;
    e.add(f.a_x - truth.a_x, s.a_x);
    e.add(f.b_x - truth.b_x, s.b_x);
    e.add(angle_diff(f.alpha, truth.alpha), s.alpha);
    e.add(f.a_z - truth.a_z, s.a_z);
    e.add(f.b_z - truth.b_z, s.b_z);
    e.add(angle_diff(f.beta, truth.beta), s.beta);
  }
  std::printf("normalized error RMS %.3f over %d\n", e.rms(), e.count());
  EXPECT_GT(e.rms(), 0.8);
  EXPECT_LT(e.rms(), 1.25);
}

template <typename T>
class Axis2Typed : public ::testing::Test {};
TYPED_TEST_SUITE(Axis2Typed, test::Scalars);

// inverse(forward(phi)) = phi on the whole circle, +-180 degrees included.
// The error of (sin phi, cos phi) is a few eps (1 + |b|/a) times the
// condition of the 2x2 system, max(a)/min(a)/|cos(alpha - beta)|.
TYPED_TEST(Axis2Typed, InverseOfForwardIsIdentity) {
  using T = TypeParam;
  test::Rng rng(2);
  const double specials[] = {0.0, kPi / 2, -kPi / 2, kPi, -kPi, kPi - 1e-6, -kPi + 1e-6, 1e-7};
  for (int i = 0; i < 5000; ++i) {
    const Axis2Params<T> p{static_cast<T>(rng.uniform(0.5, 2.0)),
                           static_cast<T>(rng.uniform(-0.5, 0.5)),
                           static_cast<T>(rad(rng.uniform(-30.0, 30.0))),
                           static_cast<T>(rng.uniform(0.5, 2.0)),
                           static_cast<T>(rng.uniform(-0.5, 0.5)),
                           static_cast<T>(rad(rng.uniform(-30.0, 30.0)))};
    const double phi_d = i < 8 * 50 ? specials[i % 8] : rng.uniform(-kPi, kPi);
    const T phi = static_cast<T>(phi_d);
    const auto x = axis2_reading(p, phi);
    const auto inv = Axis2Inverse<T>::create(p);
    ASSERT_TRUE(inv.ok());
    const auto r = inv->invert(x.x, x.z);
    ASSERT_TRUE(r.ok());
    const double ax = static_cast<double>(p.a_x);
    const double az = static_cast<double>(p.a_z);
    const double cond = std::max(ax, az) / std::min(ax, az) /
                        std::abs(std::cos(static_cast<double>(p.alpha - p.beta)));
    const double bias = std::max(std::abs(static_cast<double>(p.b_x)) / ax,
                                 std::abs(static_cast<double>(p.b_z)) / az);
    const double tol = 16.0 * eps<T>() * cond * (1.0 + bias) + 4.0 * eps<T>();
    ASSERT_NEAR(angle_diff(static_cast<double>(r->phi), static_cast<double>(phi)), 0.0, tol)
        << "phi=" << phi_d;
    ASSERT_GT(r->phi, -static_cast<T>(kPi));
    ASSERT_LE(r->phi, static_cast<T>(kPi));
    // The calibrated readings are the ideal ones.
    ASSERT_NEAR(static_cast<double>(r->gx), -std::sin(static_cast<double>(phi)), tol);
    ASSERT_NEAR(static_cast<double>(r->gz), std::cos(static_cast<double>(phi)), tol);
    // The one-shot form agrees.
    const auto r2 = invert_axis2(p, x.x, x.z);
    ASSERT_TRUE(r2.ok());
    ASSERT_EQ(r2->phi, r->phi);
  }
}

TYPED_TEST(Axis2Typed, MinusPiIsReportedAsPlusPi) {
  using T = TypeParam;
  const Axis2Params<T> ideal{T(1), T(0), T(0), T(1), T(0), T(0)};
  // phi = 180 degrees: X = -sin = -0 (negative zero), Z = -1.
  const auto r = invert_axis2(ideal, -T(0), T(-1));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->phi, static_cast<T>(kPi));
  const auto r2 = invert_axis2(ideal, T(0), T(-1));
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->phi, static_cast<T>(kPi));
  // A default-constructed inverse is the ideal sensor's: X = -1 is phi = 90 degrees.
  const Axis2Inverse<T> ideal_inverse;
  const auto r3 = ideal_inverse.invert(T(-1), T(0));
  ASSERT_TRUE(r3.ok());
  EXPECT_NEAR(static_cast<double>(r3->phi), kPi / 2, 4 * eps<T>());
}

TYPED_TEST(Axis2Typed, InvalidInputs) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  const Axis2Params<T> ideal{T(1), T(0), T(0), T(1), T(0), T(0)};
  EXPECT_EQ(invert_axis2(ideal, nan, T(0)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(invert_axis2(ideal, T(0), inf).status().code(), StatusCode::kInvalidArgument);
  Axis2Params<T> bad = ideal;
  bad.a_z = T(0);
  EXPECT_EQ(Axis2Inverse<T>::create(bad).status().code(), StatusCode::kInvalidArgument);
  bad = ideal;
  bad.beta = nan;
  EXPECT_EQ(Axis2Inverse<T>::create(bad).status().code(), StatusCode::kInvalidArgument);
  bad = ideal;
  bad.beta = static_cast<T>(kPi / 2);  // Z parallel to X: phi undetermined
  EXPECT_EQ(Axis2Inverse<T>::create(bad).status().code(), StatusCode::kInvalidArgument);
}

TYPED_TEST(Axis2Typed, LeastSquaresRecoversTruth) {
  using T = TypeParam;
  test::Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Axis2Params<T> truth{static_cast<T>(rng.uniform(0.5, 2.0)),
                               static_cast<T>(rng.uniform(-0.5, 0.5)),
                               static_cast<T>(rad(rng.uniform(-170.0, 170.0))),
                               static_cast<T>(rng.uniform(0.5, 2.0)),
                               static_cast<T>(rng.uniform(-0.5, 0.5)),
                               static_cast<T>(rad(rng.uniform(-170.0, 170.0)))};
    Axis2LeastSquares<T> ls;
    for (int i = 0; i < 16; ++i) {
      const T phi = static_cast<T>(rng.uniform(-kPi, kPi));
      const auto r = axis2_reading(truth, phi);
      ASSERT_TRUE(ls.add(phi, r.x, r.z).ok());
    }
    const auto fit = ls.solve();
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    const double tol = 3e3 * eps<T>();
    const auto& f = fit->params;
    EXPECT_NEAR(static_cast<double>(f.a_x), static_cast<double>(truth.a_x), tol);
    EXPECT_NEAR(static_cast<double>(f.b_x), static_cast<double>(truth.b_x), tol);
    EXPECT_NEAR(angle_diff(static_cast<double>(f.alpha), static_cast<double>(truth.alpha)), 0.0,
                tol);
    EXPECT_NEAR(static_cast<double>(f.a_z), static_cast<double>(truth.a_z), tol);
    EXPECT_NEAR(static_cast<double>(f.b_z), static_cast<double>(truth.b_z), tol);
    EXPECT_NEAR(angle_diff(static_cast<double>(f.beta), static_cast<double>(truth.beta)), 0.0, tol);
  }
}

}  // namespace
}  // namespace accelcal
