// SPDX-License-Identifier: MIT
// Small SVG plots for `accelcal report`: line plots with shaded spans, bar
// charts with error bars, and the orientations on a sphere or a circle.
// Self-contained markup (no scripts, fonts or external references).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace accelcal::tool::svg {

struct Series {
  std::string name;
  std::string color;  ///< any SVG colour, e.g. "#1f77b4"
  std::vector<double> x, y;
  bool markers = false;  ///< points instead of a line
};

/// A shaded x range (a detected pose).
struct Span {
  double x0 = 0.0, x1 = 0.0;
};

struct Axes {
  std::string title, x_label, y_label;
  int width = 920, height = 260;
  std::vector<Span> spans;
  std::vector<double> reference_lines;  ///< dashed horizontal lines at these y
};

/// Text made safe for SVG/HTML content and attribute values.
std::string escape(const std::string& s);

/// About `count` round tick values covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int count);

/// Reduces a long series to at most 2·buckets points that keep every
/// bucket's minimum and maximum, so spikes stay visible.
void decimate(const std::vector<double>& x, const std::vector<double>& y, std::size_t buckets,
              std::vector<double>& out_x, std::vector<double>& out_y);

std::string line_plot(const std::vector<Series>& series, const Axes& axes);

/// One bar per label with a ±error whisker (errors may be empty).
std::string bar_plot(const std::vector<std::string>& labels, const std::vector<double>& values,
                     const std::vector<double>& errors, const Axes& axes);

/// Unit vectors on two discs, the upper (z ≥ 0) and lower hemisphere seen
/// from above, by the equal-area (Lambert azimuthal) projection; each point
/// labelled.
std::string sphere_plot(const std::vector<Eigen::Vector3d>& directions,
                        const std::vector<std::string>& labels, const std::string& title);

/// Points in a plane with the unit circle (2-axis orientations).
std::string circle_plot(const std::vector<Eigen::Vector2d>& points,
                        const std::vector<std::string>& labels, const std::string& title,
                        const std::string& x_label, const std::string& y_label);

}  // namespace accelcal::tool::svg
