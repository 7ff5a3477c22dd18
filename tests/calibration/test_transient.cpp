// SPDX-License-Identifier: MIT
// The core transient model: values, derivatives, canonical form.
#include <gtest/gtest.h>
#include <Eigen/Core>

#include <cmath>

#include "accelcal/transient.hpp"

namespace accelcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TransientModel, MatchesTheStudysFormula) {
  // The study's f1 = -0.22 e^(-0.2 t) sin(1.2 t): X = X_static - f1.
  TransientParams<double> p;
  p.amplitude = -0.22;
  p.damping = 0.2;
  p.omega = 1.2;
  p.phase = 0.0;
  p.offset = 0.93;
  for (double t : {0.0, 0.5, 1.3, 7.0, 19.9}) {
    const double f1 = -0.22 * std::exp(-0.2 * t) * std::sin(1.2 * t);
    EXPECT_NEAR(transient_swing(p.amplitude, p.damping, p.omega, p.phase, t), f1, 1e-15);
    EXPECT_NEAR(transient_reading(p, t), 0.93 - f1, 1e-15);
  }
}

TEST(TransientModel, GradientMatchesFiniteDifferences) {
  TransientParams<double> p;
  p.amplitude = 0.31;
  p.damping = 1.5;
  p.omega = 10.2;
  p.phase = -2.1;
  p.offset = 1.01;
  for (double t : {0.0, 0.013, 0.4, 1.7, 3.3}) {
    double x = 0.0;
    const Eigen::Matrix<double, 5, 1> g = transient_gradient(p, t, &x);
    EXPECT_DOUBLE_EQ(x, transient_reading(p, t));
    double* fields[5] = {&p.amplitude, &p.damping, &p.omega, &p.phase, &p.offset};
    for (int k = 0; k < kTransientParamCount; ++k) {
      const double h = 1e-6;
      const double keep = *fields[k];
      *fields[k] = keep + h;
      const double up = transient_reading(p, t);
      *fields[k] = keep - h;
      const double down = transient_reading(p, t);
      *fields[k] = keep;
      EXPECT_NEAR(g[k], (up - down) / (2 * h), 1e-7) << "parameter " << k << " at t=" << t;
    }
  }
}

TEST(TransientModel, FloatInstantiates) {
  TransientParams<float> p;
  p.amplitude = 0.2f;
  p.damping = 0.15f;
  p.omega = 1.2f;
  p.phase = 0.5f;
  p.offset = -0.13f;
  float x = 0.0f;
  const Eigen::Matrix<float, 5, 1> g = transient_gradient(p, 2.0f, &x);
  EXPECT_NEAR(x, transient_reading(p, 2.0f), 1e-6f);
  EXPECT_FLOAT_EQ(g[kTransientOffset], 1.0f);
  TransientParams<float> q = p;
  q.amplitude = -0.2f;
  EXPECT_TRUE(canonicalize_transient(q).ok());
  EXPECT_GT(q.amplitude, 0.0f);
}

TEST(TransientModel, WrapToPiIsHalfOpen) {
  EXPECT_DOUBLE_EQ(wrap_to_pi(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_to_pi(-kPi), kPi);
  EXPECT_NEAR(wrap_to_pi(0.0), 0.0, 1e-15);
  EXPECT_NEAR(wrap_to_pi(3 * kPi + 0.5), -kPi + 0.5, 1e-12);
  EXPECT_NEAR(wrap_to_pi(-7.0), -7.0 + 2 * kPi, 1e-12);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrap_to_pi(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
  }
}

TEST(TransientModel, CanonicalFormKeepsTheCurve) {
  for (double a : {0.22, -0.22}) {
    for (double w : {1.2, -1.2}) {
      for (double ph : {0.0, 2.5, -4.0, 9.0}) {
        TransientParams<double> p;
        p.amplitude = a;
        p.damping = 0.2;
        p.omega = w;
        p.phase = ph;
        p.offset = 0.5;
        TransientParams<double> q = p;
        ASSERT_TRUE(canonicalize_transient(q).ok());
        EXPECT_GT(q.amplitude, 0.0);
        EXPECT_GT(q.omega, 0.0);
        EXPECT_GT(q.phase, -kPi);
        EXPECT_LE(q.phase, kPi);
        for (double t = 0.0; t < 10.0; t += 0.7) {
          EXPECT_NEAR(transient_reading(q, t), transient_reading(p, t), 1e-12);
        }
      }
    }
  }
  // The study's f1 has A < 0: canonically A = 0.22, phase = π.
  TransientParams<double> f1;
  f1.amplitude = -0.22;
  f1.damping = 0.2;
  f1.omega = 1.2;
  ASSERT_TRUE(canonicalize_transient(f1).ok());
  EXPECT_DOUBLE_EQ(f1.amplitude, 0.22);
  EXPECT_NEAR(f1.phase, kPi, 1e-15);
}

TEST(TransientModel, CanonicalFormRefusesNonFinite) {
  TransientParams<double> p;
  p.amplitude = std::nan("");
  const Status s = canonicalize_transient(p);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(std::isnan(p.amplitude));
}

}  // namespace
}  // namespace accelcal
