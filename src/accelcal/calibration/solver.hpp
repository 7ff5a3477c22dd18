// accelcal::calibration: what every least-squares calibrator shares — how its
// covariance is scaled, the bias temperature terms, and the robust statistics
// behind outlier rejection.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace accelcal::calibration {

/// How a calibrator scales the covariance of its parameters.
enum class CovarianceScaling {
  /// Trust the poses' σ unless the fit's χ² rejects them (χ² above its 99 %
  /// quantile for the degrees of freedom): then scale by χ²/dof. Honest when
  /// the σ are right and safe when they are too small (model error).
  kAuto,
  /// Always trust the poses' σ (covariance = (JᵀJ)⁻¹ of the weighted problem).
  kMeasuredNoise,
  /// Always scale by the reduced χ² (needs more residuals than parameters).
  kResidualScatter,
};

/// Whether the bias temperature coefficients are estimated.
enum class TemperatureModel {
  kAuto,  ///< when every pose has a temperature and they span min_temp_span_c
  kOff,
  kOn,  ///< always (kInvalidArgument when a pose has no temperature)
};

/// The bias drift b(T) = b + coefficient·(T − reference_c), readings' unit
/// per °C; `fitted` false (and the rest zero) when not estimated.
struct TemperatureTerms {
  bool fitted = false;
  double reference_c = 0.0;  ///< mean temperature of the poses given (dropped ones included)
  Eigen::VectorXd coefficient;
  Eigen::VectorXd coefficient_sigma;
};

/// Whether the drift is fitted, from the poses' temperatures (NaN: none):
/// kOn always, kAuto when every pose has one and they span `min_span_c`.
/// Fills `offsets` with T_i − T_ref (T_ref, their mean, in `reference`; all 0
/// when not fitted). kInvalidArgument: kOn and a pose without temperature.
bool fits_temperature(TemperatureModel model, double min_span_c, const std::vector<double>& temps,
                      std::vector<double>* offsets, double* reference, bool* invalid);

/// The factor applied to the σ-based covariance for a fit with `chi2` over
/// `dof` degrees of freedom (1 when dof ≤ 0).
double covariance_factor(CovarianceScaling scaling, double chi2, int dof);

/// Wilson–Hilferty approximation of the 99 % quantile of χ²(dof), dof > 0.
double chi2_quantile_99(double dof);

/// Median of |v| (v taken by value: it is reordered). 0 for an empty v.
double median_abs(std::vector<double> v);

/// Robust scatter of normalised residuals z from a fit of `parameters`
/// parameters: 1.4826 · median|z|, corrected for the parameters fitted, and
/// never below 1 (the residuals' own σ is taken as a floor). 1 when there are
/// no more residuals than parameters.
double robust_scatter(const std::vector<double>& z, int parameters);

}  // namespace accelcal::calibration
