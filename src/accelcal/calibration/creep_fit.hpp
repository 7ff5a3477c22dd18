// SPDX-License-Identifier: MIT
// accelcal::calibration: the overdamped settling of a pose (a creep).
//
//   x_k(τ) = offset_k + amplitude_k·e^(−rate·τ),   τ = t − t[0],
//
// over one or more axes k that share the rate (one slow tilt seen by several
// axes). A pose that creeps after it is placed (a fixture settling on its
// seat, a swing damped past its critical point) has no oscillation for
// fit_transient to find, and its plain mean keeps the creep that is left.
// The rate is found by variable projection (a log-spaced scan, then a golden
// section), the offsets and amplitudes by least squares; the σ come from the
// full Jacobian, the rate's uncertainty included. docs/calibration.md, "Poses".
#pragma once

#include <Eigen/Core>

#include "accelcal/result.hpp"

namespace accelcal::calibration {

struct CreepFit {
  double rate = 0.0;  ///< 1/s
  double rate_sigma = 0.0;
  Eigen::VectorXd offset, offset_sigma;  ///< per axis, the reading at τ → ∞
  Eigen::VectorXd amplitude;             ///< per axis, at τ = 0
  Eigen::VectorXd residual_rms;          ///< per axis
  /// The F statistic of the creep against a constant: the drop in residual
  /// sum of squares per added parameter over the residual variance, pooled
  /// over axes with each axis' residual variance as its unit.
  double f_statistic = 0.0;
};

/// Fits the creep to samples at times t (rows of x, one column per axis).
/// The rate is searched between 0.3/T and 60/T (T = t's span).
///
/// Statuses: kInvalidArgument for fewer than 3·(axes + 1) samples, sizes
/// that disagree, non-finite values, a zero time span or times out of order;
/// kRankDeficient when no rate explains more than a constant (a residual of
/// zero on some axis, or constant data).
Result<CreepFit> fit_creep(const Eigen::Ref<const Eigen::VectorXd>& t,
                           const Eigen::Ref<const Eigen::MatrixXd>& x);

/// The F statistic a creep needs to count as seen at the 99.9 % level for
/// k axes (k + 1 added parameters against a constant).
double creep_f_threshold(int axes);

}  // namespace accelcal::calibration
