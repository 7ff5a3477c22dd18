// impl::symmetric_eigen (Jacobi rotations): for random symmetric matrices of
// every size the normal equations use, in float and double, V is orthonormal,
// V·diag(λ)·Vᵀ gives the matrix back, λ ascends and matches Eigen's
// SelfAdjointEigenSolver, all to a few ulps of the matrix's norm.
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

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
  // normal matrix), Q from a random matrix's QR. The references (QR, Eigen's
  // solver) work on dynamic sizes: one instantiation each instead of one per
  // fixed size, which made this the slowest file of the build (150 s at -O2).
  Eigen::MatrixXd r(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) r(i, j) = g(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(r).householderQ();
  Eigen::VectorXd lam(N);
  for (int i = 0; i < N; ++i) lam(i) = std::pow(10.0, spread * (g(rng) * 0.5));
  const Eigen::MatrixXd ad = q * lam.asDiagonal() * q.transpose();
  const M a = ad.template cast<Scalar>();

  V values;
  M vectors;
  ASSERT_TRUE((symmetric_eigen<Scalar, N>(a, values, vectors)));
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar norm = a.norm();
  const Scalar tol = Scalar(50) * Scalar(N) * eps;
  EXPECT_LE((vectors.transpose() * vectors - M::Identity()).norm(), tol);
  EXPECT_LE((vectors * values.asDiagonal() * vectors.transpose() - a).norm(), tol * norm);
  for (int i = 1; i < N; ++i) EXPECT_LE(values(i - 1), values(i));
  using MX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::SelfAdjointEigenSolver<MX> ref{MX(a)};
  EXPECT_LE((ref.eigenvalues() - values).cwiseAbs().maxCoeff(), tol * norm);
}

template <typename Scalar>
void all_sizes() {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    for (double spread : {0.5, 2.0, 4.0}) {
      check<Scalar, 2>(rng, spread);
      check<Scalar, 3>(rng, spread);
      check<Scalar, 4>(rng, spread);
      check<Scalar, 6>(rng, spread);
      check<Scalar, 7>(rng, spread);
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
