#include "accelcal/calibration/solver.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace accelcal::calibration {

double chi2_quantile_99(double dof) {
  const double z = 2.326347874;  // the standard normal's 99 % quantile
  const double a = 2.0 / (9.0 * dof);
  const double t = 1.0 - a + z * std::sqrt(a);
  return dof * t * t * t;
}

double covariance_factor(CovarianceScaling scaling, double chi2, int dof) {
  if (dof <= 0) return 1.0;
  const double reduced = chi2 / dof;
  switch (scaling) {
    case CovarianceScaling::kAuto: return chi2 > chi2_quantile_99(dof) ? reduced : 1.0;
    case CovarianceScaling::kMeasuredNoise: return 1.0;
    case CovarianceScaling::kResidualScatter: return reduced;
  }
  return 1.0;
}

bool fits_temperature(TemperatureModel model, double min_span_c, const std::vector<double>& temps,
                      std::vector<double>* offsets, double* reference, bool* invalid) {
  const bool all = !temps.empty() && std::all_of(temps.begin(), temps.end(),
                                                 [](double t) { return std::isfinite(t); });
  *invalid = model == TemperatureModel::kOn && !all;
  bool fit = false;
  *reference = 0.0;
  if (all) {
    const auto [lo, hi] = std::minmax_element(temps.begin(), temps.end());
    fit = model == TemperatureModel::kOn ||
          (model == TemperatureModel::kAuto && *hi - *lo >= min_span_c);
  }
  if (fit) {
    for (double t : temps) *reference += t / static_cast<double>(temps.size());
  }
  offsets->assign(temps.size(), 0.0);
  if (fit) {
    for (std::size_t i = 0; i < temps.size(); ++i) (*offsets)[i] = temps[i] - *reference;
  }
  return fit;
}

double median_abs(std::vector<double> v) {
  if (v.empty()) return 0.0;
  for (double& x : v) x = std::abs(x);
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

double robust_scatter(const std::vector<double>& z, int parameters) {
  const double m = static_cast<double>(z.size());
  if (!(m > parameters)) return 1.0;
  return std::max(1.0, 1.4826 * median_abs(z) * std::sqrt(m / (m - parameters)));
}

void quiet_solver_log() noexcept {
  // Below the threshold a message is dropped before glog's "Logging before
  // InitGoogleLogging()" notice; FATAL still aborts, as it must.
  FLAGS_minloglevel = google::GLOG_FATAL;
}

}  // namespace accelcal::calibration
