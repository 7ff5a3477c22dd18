// SPDX-License-Identifier: MIT
// The forward models must accept ceres::Jet (automatic differentiation for
// the host's nonlinear fits). Only Ceres' header-only jet.h is used; this
// test is built wherever Ceres is (tests/core/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cmath>

#include "accelcal/axis1.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/orientation.hpp"

#include <ceres/jet.h>

namespace accelcal {
namespace {

using J2 = ceres::Jet<double, 2>;
using J3 = ceres::Jet<double, 3>;

TEST(Jet, Axis1ForwardDerivatives) {
  const Axis1Params<J2> p{J2(1.02, 0), J2(-0.05, 1)};
  const J2 x = axis1_reading(p, J2(0.3));
  EXPECT_DOUBLE_EQ(x.a, 1.02 * std::cos(0.3) - 0.05);
  EXPECT_DOUBLE_EQ(x.v[0], std::cos(0.3));  // dX/da
  EXPECT_DOUBLE_EQ(x.v[1], 1.0);            // dX/db
}

TEST(Jet, Axis2ForwardDerivatives) {
  const Axis2Params<J2> p{J2(0.99), J2(-0.1), J2(0.05, 0), J2(1.01), J2(0.02), J2(-0.03, 1)};
  const double phi = 0.7;
  const auto r = axis2_reading(p, J2(phi));
  EXPECT_NEAR(r.x.v[0], -0.99 * std::cos(phi + 0.05), 1e-15);  // dX/dalpha
  EXPECT_NEAR(r.z.v[1], -1.01 * std::sin(phi - 0.03), 1e-15);  // dZ/dbeta
}

TEST(Jet, Axis3AndOrientationForward) {
  Axis3Params<J3> p;
  p.M.setIdentity();
  p.M(0, 0) = J3(1.1, 0);
  p.b = Vector3<J3>(J3(0.1, 1), J3(0.0), J3(0.0, 2));
  const Vector3<J3> u = gravity_from_spherical(J3(0.4), J3(1.2));
  const Vector3<J3> r = axis3_reading(p, u);
  EXPECT_NEAR(r(0).v[0], std::sin(0.4) * std::cos(1.2), 1e-15);  // dr_x/dM00 = u_x
  EXPECT_DOUBLE_EQ(r(0).v[1], 1.0);
  EXPECT_DOUBLE_EQ(r(2).v[2], 1.0);
  const Vector3<J3> g = gravity_from_roll_pitch(J3(0.2, 0), J3(0.1, 1));
  EXPECT_NEAR(g(0).v[1], -std::cos(0.1), 1e-15);
}

}  // namespace
}  // namespace accelcal
