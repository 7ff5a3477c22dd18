// SPDX-License-Identifier: MIT
#include "accelcal/calibration/util.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace accelcal::calibration {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

double median_abs(std::vector<double> v) {
  for (double& x : v) x = std::abs(x);
  return median(std::move(v));
}

std::string join(const std::vector<std::string>& v, const char* separator, const char* last) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += last != nullptr && i + 1 == v.size() ? last : separator;
    s += v[i];
  }
  return s;
}

}  // namespace accelcal::calibration
