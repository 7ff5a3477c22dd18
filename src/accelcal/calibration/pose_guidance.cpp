// SPDX-License-Identifier: MIT
#include "accelcal/calibration/pose_guidance.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

namespace accelcal::calibration {

namespace {

// A ridge far below any real information but enough to make a null direction
// invertible: its variance becomes ~1e12 times the best-determined one's.
Eigen::MatrixXd regularised(const Eigen::MatrixXd& a) {
  Eigen::MatrixXd r = a;
  const double ridge = 1e-12 * std::max(a.diagonal().maxCoeff(), 1e-300);
  r.diagonal().array() += ridge;
  return r;
}

}  // namespace

const std::vector<OrientationCandidate>& cube_orientations() {
  static const std::vector<OrientationCandidate> list = [] {
    std::vector<OrientationCandidate> out;
    const char* axes[3] = {"x", "y", "z"};
    for (int sx = -1; sx <= 1; ++sx) {
      for (int sy = -1; sy <= 1; ++sy) {
        for (int sz = -1; sz <= 1; ++sz) {
          if (sx == 0 && sy == 0 && sz == 0) continue;
          const int s[3] = {sx, sy, sz};
          OrientationCandidate c;
          c.u = Eigen::Vector3d(sx, sy, sz).normalized();
          for (int k = 0; k < 3; ++k) {
            if (s[k] != 0) c.name += std::string(s[k] > 0 ? "+" : "-") + axes[k];
          }
          c.name += " up";
          out.push_back(std::move(c));
        }
      }
    }
    // Faces first, then edges, then corners: on a tie the easiest to set wins.
    std::stable_sort(out.begin(), out.end(),
                     [](const OrientationCandidate& a, const OrientationCandidate& b) {
                       return a.name.size() < b.name.size();
                     });
    return out;
  }();
  return list;
}

std::vector<std::size_t> d_optimal_sequence(const Eigen::MatrixXd& information,
                                            const std::vector<Eigen::MatrixXd>& candidates,
                                            std::size_t count, bool distinct) {
  std::vector<std::size_t> out;
  if (candidates.empty()) return out;
  if (distinct) count = std::min(count, candidates.size());
  std::vector<bool> taken(distinct ? candidates.size() : 0, false);
  Eigen::MatrixXd a = information;
  for (std::size_t round = 0; round < count; ++round) {
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(regularised(a));
    double best = -std::numeric_limits<double>::infinity();
    std::size_t best_i = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const Eigen::MatrixXd& j = candidates[i];
      Eigen::MatrixXd s = j * ldlt.solve(j.transpose());
      s.diagonal().array() += 1.0;
      // log det of a small SPD matrix, through its Cholesky factor.
      const Eigen::LLT<Eigen::MatrixXd> llt(s);
      double gain = 0.0;
      for (Eigen::Index k = 0; k < s.rows(); ++k) gain += 2.0 * std::log(llt.matrixL()(k, k));
      if (!taken.empty() && taken[i]) continue;
      // Strictly better: on a tie the earlier (easier) candidate stays.
      if (gain > best + 1e-12 * std::abs(gain)) {
        best = gain;
        best_i = i;
      }
    }
    out.push_back(best_i);
    if (distinct) taken[best_i] = true;
    a += candidates[best_i].transpose() * candidates[best_i];
  }
  return out;
}

Eigen::VectorXd predicted_sigma(const Eigen::MatrixXd& information, const Eigen::MatrixXd& g) {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(regularised(information));
  const Eigen::MatrixXd cov = g * ldlt.solve(g.transpose());
  return cov.diagonal().cwiseMax(0.0).cwiseSqrt();
}

int poses_to_target(const Eigen::MatrixXd& information,
                    const std::vector<Eigen::MatrixXd>& candidates, const Eigen::MatrixXd& g,
                    const Eigen::VectorXd& target_sigma, int max_poses,
                    std::vector<std::size_t>* sequence) {
  if (sequence != nullptr) sequence->clear();
  const auto met = [&](const Eigen::MatrixXd& a) {
    return (predicted_sigma(a, g).array() <= target_sigma.array()).all();
  };
  Eigen::MatrixXd a = information;
  if (met(a)) return 0;
  for (int added = 1; added <= max_poses; ++added) {
    const std::size_t next = d_optimal_sequence(a, candidates, 1, false).front();
    a += candidates[next].transpose() * candidates[next];
    if (sequence != nullptr) sequence->push_back(next);
    if (met(a)) return added;
  }
  return -1;
}

}  // namespace accelcal::calibration
