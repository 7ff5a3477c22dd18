// SPDX-License-Identifier: MIT
// Pose guidance: the D-optimal choice against brute force, the determinant
// lemma it relies on, the predicted σ against a plain inverse, and the plan's
// count against what adding those poses really gives.
#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "accelcal/calibration/pose_guidance.hpp"

namespace accelcal::calibration {
namespace {

// The 3-axis known-orientation design of one axis: rows (uᵀ, 1) / σ.
Eigen::MatrixXd design_row(const Eigen::Vector3d& u, double sigma) {
  Eigen::MatrixXd j(1, 4);
  j << u[0], u[1], u[2], 1.0;
  return j / sigma;
}

std::vector<Eigen::MatrixXd> cube_blocks(double sigma) {
  std::vector<Eigen::MatrixXd> out;
  for (const OrientationCandidate& c : cube_orientations()) out.push_back(design_row(c.u, sigma));
  return out;
}

Eigen::MatrixXd info_of(const std::vector<Eigen::Vector3d>& u, double sigma) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(4, 4);
  for (const auto& v : u) {
    const Eigen::MatrixXd j = design_row(v, sigma);
    a += j.transpose() * j;
  }
  return a;
}

TEST(PoseGuidance, CubeOrientationsAreTheFacesEdgesAndCorners) {
  const auto& c = cube_orientations();
  ASSERT_EQ(c.size(), 26u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c[i].u.norm(), 1.0, 1e-15);
    names.insert(c[i].name);
    const std::size_t nonzero = (c[i].u.array().abs() > 0.1).count();
    // Sorted faces (6), then edges (12), then corners (8).
    EXPECT_EQ(nonzero, i < 6 ? 1u : (i < 18 ? 2u : 3u)) << c[i].name;
  }
  EXPECT_EQ(names.size(), 26u);
  EXPECT_EQ(c[0].name.size(), 5u);  // e.g. "-x up"
  EXPECT_TRUE(names.count("+x-y+z up"));
}

// The chosen candidate maximises det(A + JᵀJ), checked by computing every
// determinant directly.
TEST(PoseGuidance, DOptimalMatchesBruteForceDeterminants) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd(0.0, 1.0);
  const auto blocks = cube_blocks(0.002);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector3d> u;
    for (int k = 0; k < 5; ++k)
      u.push_back(Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized());
    const Eigen::MatrixXd a = info_of(u, 0.002);
    const std::size_t pick = d_optimal_sequence(a, blocks, 1, true).front();
    double best = 0.0;
    std::size_t best_i = 0;
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      const double det = (a + blocks[i].transpose() * blocks[i]).determinant();
      if (det > best * (1.0 + 1e-12)) {
        best = det;
        best_i = i;
      }
    }
    const double picked = (a + blocks[pick].transpose() * blocks[pick]).determinant();
    EXPECT_NEAR(picked / best, 1.0, 1e-9) << pick << " vs " << best_i;
  }
}

// Five faces: the missing sixth is the best next pose; a null direction (all
// poses with u_z = 0) is fixed first by a pose with a z component.
TEST(PoseGuidance, FillsTheGapFirst) {
  std::vector<Eigen::Vector3d> five;
  for (std::size_t i = 0; i < 6; ++i) {
    if (cube_orientations()[i].name != "+y up") five.push_back(cube_orientations()[i].u);
  }
  const auto blocks = cube_blocks(0.001);
  EXPECT_EQ(cube_orientations()[d_optimal_sequence(info_of(five, 0.001), blocks, 1, true)[0]].name,
            "+y up");
  const std::vector<Eigen::Vector3d> flat = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  const std::size_t first = d_optimal_sequence(info_of(flat, 0.001), blocks, 1, true)[0];
  EXPECT_GT(std::abs(cube_orientations()[first].u.z()), 0.5) << cube_orientations()[first].name;
  // Distinct lists never repeat; plans may.
  const auto list = d_optimal_sequence(info_of(five, 0.001), blocks, 26, true);
  EXPECT_EQ(std::set<std::size_t>(list.begin(), list.end()).size(), 26u);
  EXPECT_EQ(d_optimal_sequence(info_of(five, 0.001), blocks, 40, true).size(), 26u);
  EXPECT_EQ(d_optimal_sequence(info_of(five, 0.001), blocks, 40, false).size(), 40u);
}

TEST(PoseGuidance, PredictedSigmaIsTheInverse) {
  const std::vector<Eigen::Vector3d> six = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                            Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  const Eigen::MatrixXd a = info_of(six, 0.002);
  const Eigen::MatrixXd g = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::VectorXd s = predicted_sigma(a, g);
  const Eigen::MatrixXd inv = a.inverse();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s[i], std::sqrt(inv(i, i)), 1e-12);
  // Six faces: σ_b = σ/√6, σ_M = σ/√2 (two poses see each column).
  EXPECT_NEAR(s[3], 0.002 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(s[0], 0.002 / std::sqrt(2.0), 1e-12);
}

// The plan's count is what adding its poses actually achieves, and one
// fewer does not reach the target.
TEST(PoseGuidance, PosesToTargetIsTheSmallestCount) {
  const std::vector<Eigen::Vector3d> six = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                            Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  const double sigma = 0.002;
  const Eigen::MatrixXd a = info_of(six, sigma);
  const auto blocks = cube_blocks(sigma);
  const Eigen::MatrixXd g = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(4, 0.0005);
  std::vector<std::size_t> seq;
  const int n = poses_to_target(a, blocks, g, target, 100, &seq);
  ASSERT_GT(n, 0);
  ASSERT_EQ(seq.size(), static_cast<std::size_t>(n));
  Eigen::MatrixXd b = a;
  for (int k = 0; k < n; ++k) {
    EXPECT_FALSE((predicted_sigma(b, g).array() <= target.array()).all()) << k;
    b += blocks[seq[static_cast<std::size_t>(k)]].transpose() *
         blocks[seq[static_cast<std::size_t>(k)]];
  }
  EXPECT_TRUE((predicted_sigma(b, g).array() <= target.array()).all());
  // Already there: 0; out of reach: −1.
  EXPECT_EQ(poses_to_target(a, blocks, g, Eigen::VectorXd::Constant(4, 1.0), 100), 0);
  EXPECT_EQ(poses_to_target(a, blocks, g, Eigen::VectorXd::Constant(4, 1e-6), 10), -1);
  // Half the noise, about a quarter of the poses (σ ∝ 1/√N).
  const int n_half =
      poses_to_target(info_of(six, sigma / 2), cube_blocks(sigma / 2), g, target, 100);
  EXPECT_LT(n_half, n / 2);
}

}  // namespace
}  // namespace accelcal::calibration
