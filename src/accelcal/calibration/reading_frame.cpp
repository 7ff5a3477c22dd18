// SPDX-License-Identifier: MIT
#include "accelcal/calibration/reading_frame.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace accelcal::calibration {
namespace {

// The slots a recording of `axes` axes fills: x; x and z; x, y and z.
std::vector<int> slots(int axes) {
  if (axes == 1) return {0};
  if (axes == 2) return {0, 2};
  return {0, 1, 2};
}

// Mean and RMS distance from it: the fallback frame (and the conditioning of
// the sphere fit). Scale 1 when every mean is the same point.
ReadingFrame spread_frame(const std::vector<Eigen::Vector3d>& means, const std::vector<int>& use) {
  ReadingFrame f;
  if (means.empty()) return f;
  for (const auto& m : means)
    for (int s : use) f.centre[s] += m[s];
  f.centre /= static_cast<double>(means.size());
  double ss = 0.0;
  for (const auto& m : means)
    for (int s : use) ss += (m[s] - f.centre[s]) * (m[s] - f.centre[s]);
  const double rms = std::sqrt(ss / static_cast<double>(means.size()));
  double size = 0.0;
  for (int s : use) size = std::max(size, std::abs(f.centre[s]));
  f.scale = rms > 0.0 ? rms : (size > 0.0 ? size : 1.0);
  return f;
}

}  // namespace

ReadingFrame reading_frame(const std::vector<Eigen::Vector3d>& means, int axes) {
  const std::vector<int> use = slots(axes);
  const ReadingFrame pre = spread_frame(means, use);
  const auto dims = static_cast<Eigen::Index>(use.size());
  const auto n = static_cast<Eigen::Index>(means.size());
  if (n < dims + 2) return pre;
  // |x|² = 2·c·x + d on the pre-normalised means (c centre, d = ρ² − |c|²).
  Eigen::MatrixXd a(n, dims + 1);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d x = pre.to_normalised(means[static_cast<std::size_t>(i)]);
    for (Eigen::Index k = 0; k < dims; ++k) a(i, k) = 2.0 * x[use[static_cast<std::size_t>(k)]];
    a(i, dims) = 1.0;
    double r2 = 0.0;
    for (int s : use) r2 += x[s] * x[s];
    y[i] = r2;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv[0] > 0.0) || !(sv[dims] > 1e-3 * sv[0])) return pre;
  const Eigen::VectorXd sol = svd.solve(y);
  double c2 = 0.0;
  for (Eigen::Index k = 0; k < dims; ++k) c2 += sol[k] * sol[k];
  const double rho2 = sol[dims] + c2;
  // A sphere far larger than the spread of the poses is a fit to noise.
  if (!(rho2 > 0.0) || !std::isfinite(rho2) || rho2 > 1e4) return pre;
  ReadingFrame f;
  f.centre = pre.centre;
  for (Eigen::Index k = 0; k < dims; ++k)
    f.centre[use[static_cast<std::size_t>(k)]] += pre.scale * sol[k];
  f.scale = pre.scale * std::sqrt(rho2);
  f.fitted = true;
  return f;
}

ReadingFrame reading_frame_axis1(const std::vector<double>& angles,
                                 const std::vector<double>& readings) {
  std::vector<Eigen::Vector3d> pts(readings.size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < readings.size(); ++i) pts[i].x() = readings[i];
  const ReadingFrame pre = spread_frame(pts, {0});
  const auto n = static_cast<Eigen::Index>(readings.size());
  if (n < 2 || angles.size() != readings.size()) return pre;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a(i, 0) = std::cos(angles[static_cast<std::size_t>(i)]);
    a(i, 1) = 1.0;
    y[i] = (readings[static_cast<std::size_t>(i)] - pre.centre.x()) / pre.scale;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv[0] > 0.0) || !(sv[1] > 1e-3 * sv[0])) return pre;
  const Eigen::Vector2d sol = svd.solve(y);
  if (!(std::abs(sol[0]) > 0.0) || !std::isfinite(sol[0])) return pre;
  ReadingFrame f;
  f.centre.x() = pre.centre.x() + pre.scale * sol[1];
  f.scale = pre.scale * std::abs(sol[0]);
  f.fitted = true;
  return f;
}

}  // namespace accelcal::calibration
