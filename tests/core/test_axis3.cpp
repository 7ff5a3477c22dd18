// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/SVD>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "accelcal/axis3.hpp"
#include "accelcal/axis3_calibration.hpp"
#include "accelcal/orientation.hpp"
#include "test_util.hpp"

namespace accelcal {
namespace {

using test::angle_diff;
using test::eps;
using test::kPi;

// A plausible sensor: sensitivities near 1, cross-axis coupling of a few
// percent, biases of a few tenths of a g.
Axis3Params<double> random_sensor(test::Rng& rng) {
  Axis3Params<double> p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      p.M(i, j) = i == j ? rng.uniform(0.5, 2.0) : rng.uniform(-0.05, 0.05);
    p.b(i) = rng.uniform(-0.3, 0.3);
  }
  return p;
}

Vector3<double> random_unit(test::Rng& rng) {
  const double theta = std::acos(rng.uniform(-1.0, 1.0));
  return gravity_from_spherical(theta, rng.uniform(-kPi, kPi));
}

// The 20 vertices of a regular dodecahedron: the study's 20 positions,
// spread evenly over the sphere.
std::vector<Vector3<double>> dodecahedron() {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vector3<double>> v;
  for (const double x : {-1.0, 1.0})
    for (const double y : {-1.0, 1.0})
      for (const double z : {-1.0, 1.0}) v.emplace_back(x, y, z);
  for (const double s : {-1.0, 1.0})
    for (const double t : {-1.0, 1.0}) {
      v.emplace_back(0.0, s / g, t * g);
      v.emplace_back(s / g, t * g, 0.0);
      v.emplace_back(s * g, 0.0, t / g);
    }
  for (auto& u : v) u.normalize();
  return v;
}

void expect_params_near(const Axis3Params<double>& a, const Axis3Params<double>& b, double tol) {
  EXPECT_LT((a.M - b.M).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.b - b.b).cwiseAbs().maxCoeff(), tol);
}

TEST(Axis3Calibration, SixPositionRecoversTruth) {
  test::Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const auto truth = random_sensor(rng);
    const Vector3<double> ex = Vector3<double>::UnitX(), ey = Vector3<double>::UnitY(),
                          ez = Vector3<double>::UnitZ();
    const Axis3SixPositions<double> r{
        axis3_reading(truth, ex), axis3_reading(truth, Vector3<double>(-ex)),
        axis3_reading(truth, ey), axis3_reading(truth, Vector3<double>(-ey)),
        axis3_reading(truth, ez), axis3_reading(truth, Vector3<double>(-ez))};
    const auto p = calibrate_axis3_six_position(r);
    ASSERT_TRUE(p.ok());
    expect_params_near(*p, truth, 1e-14);
  }
}

TEST(Axis3Calibration, SixPositionRefusesBadData) {
  Axis3SixPositions<double> same{};
  for (Vector3<double>* v :
       {&same.x_up, &same.x_down, &same.y_up, &same.y_down, &same.z_up, &same.z_down})
    *v = Vector3<double>(0.1, 0.2, 0.3);
  EXPECT_EQ(calibrate_axis3_six_position(same).status().code(), StatusCode::kRankDeficient);
  same.z_up(1) = std::nan("");
  EXPECT_EQ(calibrate_axis3_six_position(same).status().code(), StatusCode::kInvalidArgument);
}

TEST(Axis3Calibration, TwelveParameterLeastSquaresRecoversTruth) {
  test::Rng rng(4);
  const auto poses = dodecahedron();
  for (int trial = 0; trial < 100; ++trial) {
    const auto truth = random_sensor(rng);
    Axis3LeastSquares<double> ls;
    for (const auto& u : poses) ASSERT_TRUE(ls.add(u, axis3_reading(truth, u)).ok());
    const auto fit = ls.solve();
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    expect_params_near(fit->params, truth, 1e-13);
    EXPECT_EQ(fit->count, 20U);
    EXPECT_EQ(fit->degrees_of_freedom, 16U);
  }
  // Four poses in general position are the minimum.
  const auto truth = random_sensor(rng);
  Axis3LeastSquares<double> ls;
  // A regular tetrahedron's vertices.
  for (const Vector3<double>& v : {Vector3<double>(1, 1, 1), Vector3<double>(1, -1, -1),
                                   Vector3<double>(-1, 1, -1), Vector3<double>(-1, -1, 1)}) {
    const Vector3<double> u = v.normalized();
    ASSERT_TRUE(ls.add(u, axis3_reading(truth, u)).ok());
  }
  Axis3Covariance<double> cov;
  const auto fit = ls.solve(&cov);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  expect_params_near(fit->params, truth, 1e-12);
  EXPECT_TRUE(std::isnan(cov.bias_sigma()(0)));  // no redundancy: unknown
}

TEST(Axis3Calibration, FloatLeastSquaresRecoversTruth) {
  test::Rng rng(8);
  const auto poses = dodecahedron();
  for (int trial = 0; trial < 100; ++trial) {
    const auto truth = random_sensor(rng);
    const Axis3Params<float> tf{truth.M.cast<float>(), truth.b.cast<float>()};
    Axis3LeastSquares<float> ls;
    for (const auto& u : poses) {
      const Vector3<float> uf = u.cast<float>();
      ASSERT_TRUE(ls.add(uf, axis3_reading(tf, uf)).ok());
    }
    const auto fit = ls.solve();
    ASSERT_TRUE(fit.ok());
    EXPECT_LT((fit->params.M - tf.M).cwiseAbs().maxCoeff(),
              200 * std::numeric_limits<float>::epsilon());
    EXPECT_LT((fit->params.b - tf.b).cwiseAbs().maxCoeff(),
              200 * std::numeric_limits<float>::epsilon());
  }
}

TEST(Axis3Calibration, RankDeficiency) {
  test::Rng rng(9);
  const auto truth = random_sensor(rng);
  const auto poses = dodecahedron();
  auto fit_of = [&](const std::vector<Vector3<double>>& us) {
    Axis3LeastSquares<double> ls;
    for (const auto& u : us) EXPECT_TRUE(ls.add(u, axis3_reading(truth, u)).ok());
    return ls.solve().status().code();
  };
  // Fewer than four poses.
  EXPECT_EQ(fit_of({}), StatusCode::kRankDeficient);
  EXPECT_EQ(fit_of({poses[0], poses[7], poses[13]}), StatusCode::kRankDeficient);
  // All in the horizontal plane (z never excited).
  std::vector<Vector3<double>> flat;
  for (int i = 0; i < 12; ++i) flat.emplace_back(std::cos(0.5 * i), std::sin(0.5 * i), 0.0);
  EXPECT_EQ(fit_of(flat), StatusCode::kRankDeficient);
  // On a tilted great circle (a plane through the origin).
  std::vector<Vector3<double>> circle;
  const Vector3<double> e1 = Vector3<double>(1, 1, 0).normalized();
  const Vector3<double> e2 = Vector3<double>(-1, 1, 2).normalized();
  for (int i = 0; i < 12; ++i) circle.emplace_back(std::cos(0.5 * i) * e1 + std::sin(0.5 * i) * e2);
  EXPECT_EQ(fit_of(circle), StatusCode::kRankDeficient);
  // On a cone (all at the same tilt: u_z is the constant regressor again).
  std::vector<Vector3<double>> cone;
  for (int i = 0; i < 12; ++i) cone.push_back(gravity_from_spherical(1.0, 0.5 * i));
  EXPECT_EQ(fit_of(cone), StatusCode::kRankDeficient);
  // Adding one pose off the cone makes it solvable.
  cone.push_back(Vector3<double>::UnitZ());
  EXPECT_EQ(fit_of(cone), StatusCode::kOk);

  Axis3LeastSquares<double> ls;
  EXPECT_EQ(ls.add(Vector3<double>(std::nan(""), 0, 1), Vector3<double>::Zero()).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ls.count(), 0U);
}

// e/σ over all 12 parameters (and the derived scales) across many trials:
// σ from the residuals with N - 4 = 20 degrees of freedom, RMS ~ 1.05.
TEST(Axis3Calibration, LeastSquaresErrorsMatchPredictedSigma) {
  test::Rng rng(33);
  test::NormalizedErrors e, e_scale;
  const double noise = 1e-3;
  for (int trial = 0; trial < 300; ++trial) {
    const auto truth = random_sensor(rng);
    Axis3LeastSquares<double> ls;
    for (int i = 0; i < 24; ++i) {
      const Vector3<double> u = random_unit(rng);
      const Vector3<double> n(rng.normal(noise), rng.normal(noise), rng.normal(noise));
      ASSERT_TRUE(ls.add(u, axis3_reading(truth, u) + n).ok());
    }
    Axis3Covariance<double> cov;
    const auto fit = ls.solve(&cov);
    ASSERT_TRUE(fit.ok());
    const auto sm = cov.matrix_sigma();
    const auto sb = cov.bias_sigma();
    const auto ss = cov.scale_sigma(fit->params);
    const auto scale = axis3_scale(fit->params);
    const auto scale_true = axis3_scale(truth);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) e.add(fit->params.M(i, j) - truth.M(i, j), sm(i, j));
      e.add(fit->params.b(i) - truth.b(i), sb(i));
      e_scale.add(scale(i) - scale_true(i), ss(i));
    }
  }
  std::printf("normalized error RMS %.3f over %d\n", e.rms(), e.count());
  EXPECT_GT(e.rms(), 0.8);
  EXPECT_LT(e.rms(), 1.25);
  EXPECT_GT(e_scale.rms(), 0.8);
  EXPECT_LT(e_scale.rms(), 1.25);
}

TEST(Axis3Model, CorrectionAndParamsRoundTrip) {
  test::Rng rng(12);
  const auto truth = random_sensor(rng);
  const auto c = make_axis3_correction(truth);
  ASSERT_TRUE(c.ok());
  EXPECT_LT((c->C * truth.M - Matrix3<double>::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  const auto back = axis3_params_from_correction(*c);
  ASSERT_TRUE(back.ok());
  expect_params_near(*back, truth, 1e-14);

  Axis3Params<double> singular = truth;
  singular.M.row(2) = singular.M.row(0) * 2.0;
  EXPECT_EQ(make_axis3_correction(singular).status().code(), StatusCode::kInvalidArgument);
  Axis3Params<double> nonfinite = truth;
  nonfinite.b(1) = HUGE_VAL;
  EXPECT_EQ(make_axis3_correction(nonfinite).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(correct_axis3(*c, Vector3<double>(0, std::nan(""), 0)).status().code(),
            StatusCode::kInvalidArgument);
}

template <typename T>
class Axis3Typed : public ::testing::Test {};
TYPED_TEST_SUITE(Axis3Typed, test::Scalars);

// correct(forward(u)) = u: the error is a few eps times the condition of M
// (and of the bias relative to the signal).
TYPED_TEST(Axis3Typed, CorrectionInvertsTheModel) {
  using T = TypeParam;
  test::Rng rng(13);
  for (int i = 0; i < 3000; ++i) {
    const auto pd = random_sensor(rng);
    const Axis3Params<T> p{pd.M.cast<T>(), pd.b.cast<T>()};
    const auto c = make_axis3_correction(p);
    ASSERT_TRUE(c.ok());
    const Vector3<T> u = random_unit(rng).cast<T>();
    const auto g = correct_axis3(*c, axis3_reading(p, u));
    ASSERT_TRUE(g.ok());
    const Eigen::JacobiSVD<Matrix3<double>> svd(pd.M);
    const double cond = svd.singularValues()(0) / svd.singularValues()(2);
    const double tol = 16.0 * eps<T>() * cond * (1.0 + pd.b.norm() / svd.singularValues()(2));
    ASSERT_LT((*g - u).template cast<double>().norm(), tol);
  }
}

// Spherical angles: theta over [0, pi] with both poles, phi over the
// circle with +-180 degrees. theta is accurate to a few eps everywhere
// (atan2 form); phi to eps / sin(theta), undefined at the poles, so there
// the reconstructed direction is checked instead.
TYPED_TEST(Axis3Typed, SphericalInverseOfForward) {
  using T = TypeParam;
  test::Rng rng(14);
  const double thetas[] = {0.0, kPi, kPi / 2, 1e-6, kPi - 1e-6};
  const double phis[] = {0.0, kPi, -kPi, kPi / 2, -kPi / 2, kPi - 1e-7};
  for (int i = 0; i < 5000; ++i) {
    const double th_d = i < 250 ? thetas[i % 5] : std::acos(rng.uniform(-1.0, 1.0));
    const double ph_d = i < 300 ? phis[i % 6] : rng.uniform(-kPi, kPi);
    const T th = std::min(static_cast<T>(th_d), static_cast<T>(kPi));
    const T ph = static_cast<T>(ph_d);
    const Vector3<T> g = gravity_from_spherical(th, ph);
    const auto s = spherical_from_gravity(g);
    ASSERT_TRUE(s.ok());
    const double st = std::sin(static_cast<double>(th));
    ASSERT_NEAR(static_cast<double>(s->theta), static_cast<double>(th), 8 * eps<T>());
    ASSERT_GE(s->theta, T(0));
    ASSERT_LE(s->theta, static_cast<T>(kPi));
    ASSERT_GT(s->phi, -static_cast<T>(kPi));
    ASSERT_LE(s->phi, static_cast<T>(kPi));
    if (st > 1e-3) {
      ASSERT_NEAR(angle_diff(static_cast<double>(s->phi), static_cast<double>(ph)), 0.0,
                  8 * eps<T>() / st);
    }
    const Vector3<T> back = gravity_from_spherical(s->theta, s->phi);
    ASSERT_LT((back - g).template cast<double>().norm(), 8 * eps<T>());
    ASSERT_NEAR(static_cast<double>(s->norm), 1.0, 4 * eps<T>());
    const auto tilt = tilt_from_vertical(g);
    ASSERT_TRUE(tilt.ok());
    ASSERT_EQ(*tilt, s->theta);
  }
}

// Roll over the circle, pitch over [-90, 90] degrees with both ends; roll
// is undefined at pitch +-90 degrees (gimbal): reported 0 there.
TYPED_TEST(Axis3Typed, RollPitchInverseOfForward) {
  using T = TypeParam;
  test::Rng rng(15);
  const double pitches[] = {0.0, kPi / 2, -kPi / 2, kPi / 2 - 1e-6, 1e-7};
  const double rolls[] = {0.0, kPi, -kPi, kPi / 2, -kPi + 1e-7, kPi - 1e-7};
  for (int i = 0; i < 5000; ++i) {
    const double p_d = i < 250 ? pitches[i % 5] : std::asin(rng.uniform(-1.0, 1.0));
    const double r_d = i < 300 ? rolls[i % 6] : rng.uniform(-kPi, kPi);
    const T pitch = static_cast<T>(p_d);
    const T roll = static_cast<T>(r_d);
    const Vector3<T> g = gravity_from_roll_pitch(roll, pitch);
    const auto rp = roll_pitch_from_gravity(g);
    ASSERT_TRUE(rp.ok());
    ASSERT_NEAR(static_cast<double>(rp->pitch), static_cast<double>(pitch), 8 * eps<T>());
    ASSERT_GT(rp->roll, -static_cast<T>(kPi));
    ASSERT_LE(rp->roll, static_cast<T>(kPi));
    const double cp = std::cos(static_cast<double>(pitch));
    if (cp > 1e-3) {
      ASSERT_NEAR(angle_diff(static_cast<double>(rp->roll), static_cast<double>(roll)), 0.0,
                  8 * eps<T>() / cp);
    }
    const Vector3<T> back = gravity_from_roll_pitch(rp->roll, rp->pitch);
    ASSERT_LT((back - g).template cast<double>().norm(), 8 * eps<T>());
  }
}

TYPED_TEST(Axis3Typed, OrientationRefusesNoDirection) {
  using T = TypeParam;
  const Vector3<T> zero = Vector3<T>::Zero();
  const Vector3<T> nan(T(0), std::numeric_limits<T>::quiet_NaN(), T(1));
  EXPECT_EQ(spherical_from_gravity(zero).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(roll_pitch_from_gravity(zero).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(tilt_from_vertical(zero).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(spherical_from_gravity(nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(roll_pitch_from_gravity(nan).status().code(), StatusCode::kInvalidArgument);
  // Straight up: theta 0, phi 0 by convention; roll and pitch 0.
  const auto up = spherical_from_gravity(Vector3<T>(T(0), T(0), T(2)));
  ASSERT_TRUE(up.ok());
  EXPECT_EQ(up->theta, T(0));
  EXPECT_EQ(up->phi, T(0));
  EXPECT_EQ(up->norm, T(2));
}

TEST(Orientation, ContractAngles) {
  // The contract's `apply` definitions, checked on a hand-made reading.
  const Vector3<double> g(-0.5, 0.5, std::sqrt(0.5));
  const auto rp = roll_pitch_from_gravity(g);
  ASSERT_TRUE(rp.ok());
  EXPECT_NEAR(rp->roll, std::atan2(0.5, std::sqrt(0.5)), 1e-15);
  EXPECT_NEAR(rp->pitch, std::atan2(0.5, std::sqrt(0.25 + 0.5)), 1e-15);
  const auto s = spherical_from_gravity(g);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->theta, std::acos(std::sqrt(0.5)), 1e-15);
  EXPECT_NEAR(s->phi, std::atan2(0.5, -0.5), 1e-15);
}

}  // namespace
}  // namespace accelcal
