// SPDX-License-Identifier: MIT
// accelcal: the fixture-free ("gravity-norm") 3-axis calibration on a
// microcontroller, ‖C·(r_i − b)‖ = g with the host calibrator's frame
// convention: fixed memory (the caller's poses and about 200 scalars of
// stack), no heap, no exceptions, generic in the scalar. Method and limits:
// docs/firmware.md, "Calibration on the device".
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <limits>

#include "accelcal/axis3.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"

namespace accelcal {

/// One still pose: mean reading and its per-axis 1σ (readings' unit; zero:
/// unknown, then all poses weigh alike).
template <typename Scalar>
struct GravityNormPose {
  Vector3<Scalar> mean = Vector3<Scalar>::Zero();
  Vector3<Scalar> mean_sigma = Vector3<Scalar>::Zero();
};

template <typename Scalar>
struct GravityNormFitOptions {
  /// Gravity in the readings' unit (1 for g, 256 for ADXL345 full-res counts).
  Scalar gravity = Scalar(1);
  /// Levenberg–Marquardt iterations per weighting round.
  int max_iterations = 50;
  /// Fits with re-computed σ_i (1: σ_i at the sphere start only).
  int weight_rounds = 2;
  /// Stop when the relative cost decrease and the step fall below this;
  /// ≤ 0: a default for the scalar (1e-14 double, 1e-6 float).
  Scalar tolerance = Scalar(0);
  /// Floor of a pose's σ as a fraction of gravity (as the host's min_sigma).
  Scalar min_sigma = Scalar(1e-6);
};

template <typename Scalar>
struct GravityNormFit {
  /// u = C·(r − b) in g; C upper triangular with positive diagonal, in 1/unit.
  Axis3Correction<Scalar> correction;
  /// RMS over the poses of ‖C(r − b)‖ − 1, in g.
  Scalar residual_rms = Scalar(0);
  /// Σ ((‖C(r − b)‖ − 1)/σ_i)² (σ_i in g).
  Scalar chi2 = Scalar(0);
  int iterations = 0;  ///< LM iterations, all rounds
  std::size_t poses = 0;
};

namespace impl {

template <typename Scalar>
struct GravityNormState {
  using Vec9 = Eigen::Matrix<Scalar, 9, 1>;
  Vec9 theta;  // b0 b1 b2 C00 C01 C02 C11 C12 C22

  Matrix3<Scalar> c() const noexcept {
    Matrix3<Scalar> m;
    m << theta(3), theta(4), theta(5), Scalar(0), theta(6), theta(7), Scalar(0), Scalar(0),
        theta(8);
    return m;
  }
  Vector3<Scalar> b() const noexcept { return theta.template head<3>(); }
};

// Residual ‖C(r − b)‖ − 1 and, when `jac` is given, its gradient in theta.
template <typename Scalar>
Scalar gravity_norm_residual(const GravityNormState<Scalar>& s, const Vector3<Scalar>& r,
                             Eigen::Matrix<Scalar, 9, 1>* jac) noexcept {
  const Matrix3<Scalar> c = s.c();
  const Vector3<Scalar> d = r - s.b();
  const Vector3<Scalar> v = c * d;
  const Scalar vn = v.norm();
  if (jac != nullptr) {
    const Vector3<Scalar> n = vn > Scalar(0) ? Vector3<Scalar>(v / vn) : Vector3<Scalar>::Zero();
    jac->template head<3>() = -(c.transpose() * n);
    (*jac)(3) = n(0) * d(0);
    (*jac)(4) = n(0) * d(1);
    (*jac)(5) = n(0) * d(2);
    (*jac)(6) = n(1) * d(1);
    (*jac)(7) = n(1) * d(2);
    (*jac)(8) = n(2) * d(2);
  }
  return vn - Scalar(1);
}

// The pose's radial σ (in g) at s: ‖diag(σ)·Cᵀn‖, floored.
template <typename Scalar>
Scalar gravity_norm_sigma(const GravityNormState<Scalar>& s, const Vector3<Scalar>& r,
                          const Vector3<Scalar>& sigma, Scalar floor) noexcept {
  const Matrix3<Scalar> c = s.c();
  const Vector3<Scalar> v = c * (r - s.b());
  const Scalar vn = v.norm();
  Scalar out = sigma.norm();
  if (vn > Scalar(0)) out = (c.transpose() * (v / vn)).cwiseProduct(sigma).norm();
  return out > floor ? out : floor;
}

// Solves A x = y for a symmetric positive definite A (lower triangle used)
// by Cholesky, in place of A. False when A is not (numerically) positive
// definite. Fixed size, no heap.
template <typename Scalar, int N>
bool cholesky_solve(Eigen::Matrix<Scalar, N, N>& a, const Eigen::Matrix<Scalar, N, 1>& y,
                    Eigen::Matrix<Scalar, N, 1>& x) noexcept {
  using std::sqrt;
  for (int j = 0; j < N; ++j) {
    Scalar d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > Scalar(0))) return false;
    a(j, j) = sqrt(d);
    for (int i = j + 1; i < N; ++i) {
      Scalar v = a(i, j);
      for (int k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v / a(j, j);
    }
  }
  for (int i = 0; i < N; ++i) {  // L z = y
    Scalar v = y(i);
    for (int k = 0; k < i; ++k) v -= a(i, k) * x(k);
    x(i) = v / a(i, i);
  }
  for (int i = N - 1; i >= 0; --i) {  // Lᵀ x = z
    Scalar v = x(i);
    for (int k = i + 1; k < N; ++k) v -= a(k, i) * x(k);
    x(i) = v / a(i, i);
  }
  return true;
}

// Largest diagonal element of the inverse of the Jacobi-scaled A (A kept):
// the worst parameter's variance inflation, 1 for an orthogonal design and
// unbounded as a combination of the parameters becomes undetermined.
// Infinity when A is not positive definite.
template <typename Scalar, int N>
Scalar worst_inflation(const Eigen::Matrix<Scalar, N, N>& a) noexcept {
  using std::sqrt;
  Eigen::Matrix<Scalar, N, 1> d;
  for (int k = 0; k < N; ++k) {
    if (!(a(k, k) > Scalar(0))) return std::numeric_limits<Scalar>::infinity();
    d(k) = Scalar(1) / sqrt(a(k, k));
  }
  Scalar worst = Scalar(0);
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<Scalar, N, N> scaled = d.asDiagonal() * a * d.asDiagonal();
    Eigen::Matrix<Scalar, N, 1> e = Eigen::Matrix<Scalar, N, 1>::Zero();
    e(k) = Scalar(1);
    Eigen::Matrix<Scalar, N, 1> col;
    if (!cholesky_solve(scaled, e, col)) return std::numeric_limits<Scalar>::infinity();
    if (!(col(k) <= worst)) worst = col(k);
  }
  return worst;
}

}  // namespace impl

/// Largest variance inflation of a parameter (see impl::worst_inflation)
/// that fit_gravity_norm accepts: beyond it a parameter's σ is over 300
/// times what a well-spread pose set gives.
inline constexpr double kGravityNormMaxInflation = 1e5;

/// Calibrates from `count` poses (at least 9; 12 or more spread over the
/// sphere recommended). `poses` is read only; nothing is allocated.
///  - kInvalidArgument: null poses, gravity not > 0, options out of domain,
///    a non-finite mean or a negative/non-finite σ;
///  - kRankDeficient: fewer than 9 poses, or poses that leave parameters
///    undetermined (all on one circle, bunched together);
///  - kNotConverged: no finite solution or no convergence.
template <typename Scalar>
Result<GravityNormFit<Scalar>> fit_gravity_norm(
    const GravityNormPose<Scalar>* poses, std::size_t count,
    const GravityNormFitOptions<Scalar>& options = {}) noexcept {
  using std::sqrt;
  using State = impl::GravityNormState<Scalar>;
  using Vec9 = Eigen::Matrix<Scalar, 9, 1>;
  using Mat9 = Eigen::Matrix<Scalar, 9, 9>;
  const Scalar g = options.gravity;
  if (poses == nullptr && count > 0) {
    return Status(StatusCode::kInvalidArgument, "gravity-norm: null poses");
  }
  if (!(g > Scalar(0)) || !impl::is_finite(g) || options.max_iterations < 1 ||
      options.weight_rounds < 1 || !(options.min_sigma > Scalar(0)) ||
      !impl::is_finite(options.tolerance)) {
    return Status(StatusCode::kInvalidArgument, "gravity-norm: options out of domain");
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (!poses[i].mean.allFinite() || !poses[i].mean_sigma.allFinite() ||
        (poses[i].mean_sigma.array() < Scalar(0)).any()) {
      return Status(StatusCode::kInvalidArgument, "gravity-norm: non-finite pose or bad sigma");
    }
  }
  if (count < 9) {
    return Status(StatusCode::kRankDeficient, "gravity-norm: fewer than 9 poses");
  }
  const Scalar tol = options.tolerance > Scalar(0)
                         ? options.tolerance
                         : (sizeof(Scalar) >= sizeof(double) ? Scalar(1e-14) : Scalar(1e-6));
  const Scalar inv_g = Scalar(1) / g;

  // 1. Start: sphere |r|^2 = 2 b.r + k, linear in (b, k).
  State s;
  {
    Eigen::Matrix<Scalar, 4, 4> h = Eigen::Matrix<Scalar, 4, 4>::Zero();
    Eigen::Matrix<Scalar, 4, 1> rhs = Eigen::Matrix<Scalar, 4, 1>::Zero();
    for (std::size_t i = 0; i < count; ++i) {
      const Vector3<Scalar> r = poses[i].mean * inv_g;
      const Eigen::Matrix<Scalar, 4, 1> x(Scalar(2) * r(0), Scalar(2) * r(1), Scalar(2) * r(2),
                                          Scalar(1));
      h.noalias() += x * x.transpose();
      rhs += r.squaredNorm() * x;
    }
    Eigen::Matrix<Scalar, 4, 1> sol;
    if (!(impl::worst_inflation(h) < Scalar(kGravityNormMaxInflation)) ||
        !impl::cholesky_solve(h, rhs, sol)) {
      return Status(StatusCode::kRankDeficient, "gravity-norm: the poses lie on one plane");
    }
    const Vector3<Scalar> b = sol.template head<3>();
    const Scalar r2 = sol(3) + b.squaredNorm();
    if (!(r2 > Scalar(0))) {
      return Status(StatusCode::kNotConverged, "gravity-norm: no sphere through the poses");
    }
    const Scalar inv_radius = Scalar(1) / sqrt(r2);
    s.theta << b(0), b(1), b(2), inv_radius, Scalar(0), Scalar(0), inv_radius, Scalar(0),
        inv_radius;
  }

  // 2. Levenberg–Marquardt, weights 1/σ_i² (σ_i in g) evaluated at the
  // previous round's solution, recomputed on the fly (no per-pose storage).
  State weights_at = s;
  const bool have_sigma = [&] {
    for (std::size_t i = 0; i < count; ++i) {
      if (!poses[i].mean_sigma.isZero(Scalar(0))) return true;
    }
    return false;
  }();
  const auto weight = [&](std::size_t i) -> Scalar {
    if (!have_sigma) return Scalar(1);
    const Scalar sg =
        impl::gravity_norm_sigma(weights_at, Vector3<Scalar>(poses[i].mean * inv_g),
                                 Vector3<Scalar>(poses[i].mean_sigma * inv_g), options.min_sigma);
    return Scalar(1) / (sg * sg);
  };
  const auto cost = [&](const State& at) -> Scalar {
    Scalar sum = Scalar(0);
    for (std::size_t i = 0; i < count; ++i) {
      const Scalar e = impl::gravity_norm_residual(at, Vector3<Scalar>(poses[i].mean * inv_g),
                                                   static_cast<Vec9*>(nullptr));
      sum += weight(i) * e * e;
    }
    return sum;
  };

  GravityNormFit<Scalar> fit;
  Mat9 jtj;
  Vec9 jte;
  for (int round = 0; round < options.weight_rounds; ++round) {
    weights_at = s;
    Scalar lambda = Scalar(1e-3);
    Scalar current = cost(s);
    bool converged = false;
    for (int it = 0; it < options.max_iterations && !converged; ++it) {
      ++fit.iterations;
      jtj.setZero();
      jte.setZero();
      for (std::size_t i = 0; i < count; ++i) {
        Vec9 j;
        const Scalar e = impl::gravity_norm_residual(s, Vector3<Scalar>(poses[i].mean * inv_g), &j);
        const Scalar w = weight(i);
        jtj.noalias() += (w * j) * j.transpose();
        jte.noalias() += (w * e) * j;
      }
      // Try steps with growing damping until one lowers the cost.
      bool accepted = false;
      for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
        Mat9 a = jtj;
        for (int k = 0; k < 9; ++k)
          a(k, k) += lambda * (jtj(k, k) > Scalar(0) ? jtj(k, k) : Scalar(1));
        Vec9 step;
        if (!impl::cholesky_solve(a, Vec9(-jte), step)) {
          lambda *= Scalar(10);
          continue;
        }
        State trial = s;
        trial.theta += step;
        const Scalar next = cost(trial);
        if (impl::is_finite(next) && next <= current) {
          const Scalar decrease = current - next;
          const bool small_step = step.norm() <= tol * (s.theta.norm() + tol);
          const bool small_decrease = decrease <= tol * current;
          s = trial;
          current = next;
          lambda = lambda > Scalar(1e-12) ? lambda / Scalar(10) : lambda;
          accepted = true;
          if (small_step || small_decrease) converged = true;
        } else {
          lambda *= Scalar(10);
        }
      }
      if (!accepted) converged = true;  // no step lowers the cost: at the minimum
    }
    if (!converged) {
      return Status(StatusCode::kNotConverged, "gravity-norm: no convergence");
    }
  }

  // 3. Observability at the solution: no combination of the parameters may
  // be (nearly) undetermined by the poses.
  if (!(impl::worst_inflation(jtj) < Scalar(kGravityNormMaxInflation))) {
    return Status(StatusCode::kRankDeficient,
                  "gravity-norm: the poses leave parameters undetermined");
  }

  // 4. The convention: a row of C and minus it give the same norm; keep the
  // diagonal positive.
  Matrix3<Scalar> c = s.c();
  for (int row = 0; row < 3; ++row) {
    if (c(row, row) < Scalar(0)) c.row(row) = -c.row(row);
  }
  if (!c.allFinite() || !s.b().allFinite()) {
    return Status(StatusCode::kNotConverged, "gravity-norm: solution is not finite");
  }
  Scalar ss = Scalar(0);
  Scalar chi2 = Scalar(0);
  for (std::size_t i = 0; i < count; ++i) {
    const Scalar e = impl::gravity_norm_residual(s, Vector3<Scalar>(poses[i].mean * inv_g),
                                                 static_cast<Vec9*>(nullptr));
    ss += e * e;
    chi2 += weight(i) * e * e;
  }
  fit.correction.C = c * inv_g;
  fit.correction.b = s.b() * g;
  fit.residual_rms = sqrt(ss / static_cast<Scalar>(count));
  fit.chi2 = have_sigma ? chi2 : Scalar(0);
  fit.poses = count;
  return fit;
}

}  // namespace accelcal
