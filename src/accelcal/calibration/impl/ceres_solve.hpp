// SPDX-License-Identifier: MIT
// Private to the calibration library (not installed): the Ceres settings every
// calibrator solves with.
#pragma once

#include <ceres/ceres.h>

namespace accelcal::calibration::impl {

/// Dense, single-threaded and silent: the problems are small (tens of
/// parameters), results must be reproducible, and a library does not print.
inline ceres::Solver::Options quiet_solver_options(
    int max_iterations, double tolerance, ceres::LinearSolverType solver = ceres::DENSE_QR) {
  ceres::Solver::Options so;
  so.linear_solver_type = solver;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = tolerance;
  so.gradient_tolerance = tolerance;
  so.parameter_tolerance = tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  return so;
}

/// Solves and says whether the result is a converged, usable minimum.
/// DENSE_SCHUR suits problems with many small per-pose nuisance blocks.
inline bool solve_quietly(ceres::Problem* problem, int max_iterations, double tolerance,
                          ceres::Solver::Summary* summary,
                          ceres::LinearSolverType solver = ceres::DENSE_QR) {
  ceres::Solve(quiet_solver_options(max_iterations, tolerance, solver), problem, summary);
  return summary->IsSolutionUsable() && summary->termination_type == ceres::CONVERGENCE;
}

}  // namespace accelcal::calibration::impl
