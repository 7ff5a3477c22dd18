// SPDX-License-Identifier: MIT
// impl::symmetric_eigen (Jacobi rotations), in float and double, for random
// symmetric matrices of the sizes the normal equations use (2 to 4) and the
// largest it is written for (10): V is orthonormal, V·diag(λ)·Vᵀ gives the
// matrix back, λ ascends and matches the eigenvalues the matrix was built
// from, all to a few ulps of the matrix's norm.
#include <gtest/gtest.h>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "accelcal/impl/symmetric_eigen.hpp"

namespace accelcal::impl {
namespace {

template <typename Scalar, int N>
void check(std::mt19937_64& rng, double spread) {
  using M = Eigen::Matrix<Scalar, N, N>;
  using V = Eigen::Matrix<Scalar, N, 1>;
  std::normal_distribution<double> g(0.0, 1.0);
  // A = Q·diag(λ)·Qᵀ with eigenvalues over `spread` decades (a conditioned
  // normal matrix); Q orthonormalises a random matrix (Gram-Schmidt, twice).
  // λ sorted is the reference: rounding A to Scalar moves each eigenvalue by
  // at most ‖E‖₂ ≤ ε/2·‖A‖_F (Weyl). No Eigen solver here: their dynamic-size
  // instantiations made this the slowest file of the build.
  Eigen::Matrix<double, N, N> q;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) q(i, j) = g(rng);
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < N; ++j) {
      for (int k = 0; k < j; ++k) q.col(j) -= q.col(k).dot(q.col(j)) * q.col(k);
      q.col(j).normalize();
    }
  }
  Eigen::Matrix<double, N, 1> lam;
  for (int i = 0; i < N; ++i) lam(i) = std::pow(10.0, spread * (g(rng) * 0.5));
  const Eigen::Matrix<double, N, N> ad = q * lam.asDiagonal() * q.transpose();
  const M a = ad.template cast<Scalar>();
  std::sort(lam.data(), lam.data() + N);

  V values;
  M vectors;
  ASSERT_TRUE((symmetric_eigen<Scalar, N>(a, values, vectors)));
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar norm = a.norm();
  const Scalar tol = Scalar(50) * Scalar(N) * eps;
  EXPECT_LE((vectors.transpose() * vectors - M::Identity()).norm(), tol);
  EXPECT_LE((vectors * values.asDiagonal() * vectors.transpose() - a).norm(), tol * norm);
  for (int i = 1; i < N; ++i) EXPECT_LE(values(i - 1), values(i));
  EXPECT_LE((lam.template cast<Scalar>() - values).cwiseAbs().maxCoeff(), tol * norm);
}

template <typename Scalar>
void all_sizes() {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    for (double spread : {0.5, 2.0, 4.0}) {
      check<Scalar, 2>(rng, spread);
      check<Scalar, 3>(rng, spread);
      check<Scalar, 4>(rng, spread);
      check<Scalar, 10>(rng, spread);
    }
  }
}

TEST(SymmetricEigen, RandomMatricesDouble) {
  all_sizes<double>();
}
TEST(SymmetricEigen, RandomMatricesFloat) {
  all_sizes<float>();
}

TEST(SymmetricEigen, DiagonalAndRankDeficient) {
  Eigen::Matrix3d a = Eigen::Vector3d(3.0, 1.0, 2.0).asDiagonal();
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  ASSERT_TRUE((symmetric_eigen<double, 3>(a, values, vectors)));
  EXPECT_EQ(values, Eigen::Vector3d(1.0, 2.0, 3.0));
  // A rank-1 matrix: two zero eigenvalues, the third its trace.
  const Eigen::Vector3d u(1.0, 2.0, 2.0);
  ASSERT_TRUE((symmetric_eigen<double, 3>(u * u.transpose(), values, vectors)));
  EXPECT_NEAR(values(0), 0.0, 1e-14);
  EXPECT_NEAR(values(1), 0.0, 1e-14);
  EXPECT_NEAR(values(2), 9.0, 1e-13);
  EXPECT_NEAR(std::abs(vectors.col(2).dot(u / 3.0)), 1.0, 1e-14);
}

}  // namespace
}  // namespace accelcal::impl
