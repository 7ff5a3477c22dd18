// SPDX-License-Identifier: MIT
// accelcal::calibration: the median and a list joiner, for the calibrators,
// the tool and the tests alike.
#pragma once

#include <string>
#include <vector>

namespace accelcal::calibration {

/// The median of v (taken by value: it is reordered): for an even count the
/// mean of the two middle values. 0 for an empty v.
double median(std::vector<double> v);

/// The median of |v|. 0 for an empty v.
double median_abs(std::vector<double> v);

/// The items of v between `separator`s; the last two between `last` when it
/// is given ("a, b and c").
std::string join(const std::vector<std::string>& v, const char* separator = ", ",
                 const char* last = nullptr);

}  // namespace accelcal::calibration
