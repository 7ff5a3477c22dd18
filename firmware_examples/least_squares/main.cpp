// SPDX-License-Identifier: MIT
// The core's streaming least-squares fits (Axis1/2/3LeastSquares, behind
// impl::NormalEquations) linked into an image, for the symbol check: they
// must not reference the heap either. Fits six faces and two corners of a
// sensor with known M and b, and prints the recovered bias (the run checks
// nothing more: the host tests check the fits' numbers).
#include <cmath>

#include "accelcal/axis1_calibration.hpp"
#include "accelcal/axis2_calibration.hpp"
#include "accelcal/axis3_calibration.hpp"
#include "board/board.hpp"
#include "common/console.hpp"

int app_main() {
  board::init();
  using V = accelcal::Vector3<float>;
  const V faces[8] = {V(1, 0, 0),
                      V(-1, 0, 0),
                      V(0, 1, 0),
                      V(0, -1, 0),
                      V(0, 0, 1),
                      V(0, 0, -1),
                      V(0.577F, 0.577F, 0.577F),
                      V(-0.577F, 0.577F, -0.577F)};
  Eigen::Matrix3f m;
  m << 1.02F, 0.01F, 0.0F, 0.0F, 0.99F, 0.005F, 0.0F, 0.0F, 1.01F;
  const V b(0.03F, -0.02F, 0.01F);
  accelcal::Axis3LeastSquares<float> ls3;
  accelcal::Axis1LeastSquares<float> ls1;
  accelcal::Axis2LeastSquares<float> ls2;
  for (const V& u : faces) {
    if (!ls3.add(u, m * u + b).ok()) return 1;
  }
  for (int i = 0; i < 8; ++i) {
    const float angle = 0.7F * static_cast<float>(i);
    if (!ls1.add(angle, 1.02F * std::cos(angle) + 0.03F).ok()) return 1;
    if (!ls2.add(angle, -std::sin(angle) + 0.01F, std::cos(angle) - 0.02F).ok()) return 1;
  }
  const auto fit = ls3.solve();
  const auto fit1 = ls1.solve();
  const auto fit2 = ls2.solve();
  if (!fit.ok() || !fit1.ok() || !fit2.ok()) return 1;
  accelcal_fw::print("bias");
  for (int i = 0; i < 3; ++i) {
    accelcal_fw::print(" ");
    accelcal_fw::print_fixed(fit->params.b(i), 5);
  }
  accelcal_fw::print("\n");
  return 0;
}
