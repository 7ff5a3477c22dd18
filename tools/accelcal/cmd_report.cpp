// SPDX-License-Identifier: MIT
// accelcal report: a calibration and its recording as one self-contained HTML
// page with SVG plots — what a person checks before trusting a calibration.
// See docs/howto.md, "report".
#include <Eigen/Dense>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/axis2.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "accelcal/version.hpp"
#include "command.hpp"
#include "poses.hpp"
#include "recording_input.hpp"
#include "svg.hpp"
#include "text.hpp"

namespace accelcal::tool {
namespace {

constexpr double kDeg = accelcal::impl::pi<double>() / 180.0;
constexpr std::size_t kBuckets = 1200;  // per plotted trace: ~2400 points at most

struct ReportOptions {
  std::string cal;
  std::string input;
  std::string out;
  InputOptions in;
};

// The calibrated reading in g of one raw reading (unused slots 0), and
// whether it exists (a 2-axis inverse can refuse a degenerate calibration).
struct Calibrator {
  const io::CalibrationFile& cal;
  Axis2Params<double> two{};

  // A fitted bias drift (the calibration's "temperature").
  std::optional<io::BiasDrift> drift;

  explicit Calibrator(const io::CalibrationFile& c) : cal(c), drift(io::bias_drift(c)) {
    two = {c.two.a_x, c.two.b_x, c.two.alpha_deg * kDeg,
           c.two.a_z, c.two.b_z, c.two.beta_deg * kDeg};
  }
  // The reading with the bias drift at temperature `temp_c` removed (NaN: none known).
  Eigen::Vector3d operator()(const Eigen::Vector3d& r, double temp_c) const {
    return (*this)(drift ? drift->remove(r, temp_c) : r);
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& r) const {
    if (cal.axes == 1) return {(r.x() - cal.one.b) / cal.one.a, 0.0, 0.0};
    if (cal.axes == 3) return cal.three.correction * (r - cal.three.bias);
    // 2 axes: the linear part of the model inverted (what apply's angle uses):
    // X − b_x = −a_x sin(φ+α), Z − b_z = a_z cos(φ+β), so (gx, gz) = (−sin φ, cos φ).
    Eigen::Matrix2d m;
    m << -two.a_x * std::cos(two.alpha), -two.a_x * std::sin(two.alpha),
        -two.a_z * std::sin(two.beta), two.a_z * std::cos(two.beta);
    const Eigen::Vector2d sc = m.inverse() * Eigen::Vector2d(r.x() - two.b_x, r.z() - two.b_z);
    return {-sc.x(), 0.0, sc.y()};  // sc = (sin φ, cos φ)
  }
};

std::string parameter_table(const io::CalibrationFile& c) {
  struct Line {
    std::string name;
    double value, sigma;
    std::string unit;
  };
  std::vector<Line> rows;
  const std::string u = c.unit.value_or("");
  if (c.axes == 1) {
    rows = {{"a (sensitivity)", c.one.a, c.one.a_sigma, u + "/g"},
            {"b (bias)", c.one.b, c.one.b_sigma, u}};
  } else if (c.axes == 2) {
    const auto& t = c.two;
    rows = {{"a_x", t.a_x, t.a_x_sigma, u + "/g"},
            {"b_x", t.b_x, t.b_x_sigma, u},
            {"alpha", t.alpha_deg, t.alpha_deg_sigma, "deg"},
            {"a_z", t.a_z, t.a_z_sigma, u + "/g"},
            {"b_z", t.b_z, t.b_z_sigma, u},
            {"beta", t.beta_deg, t.beta_deg_sigma, "deg"}};
  } else {
    const char* ax[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      rows.push_back({std::string("bias ") + ax[i], c.three.bias[i], c.three.bias_sigma[i], u});
    for (int i = 0; i < 3; ++i)
      rows.push_back(
          {std::string("scale ") + ax[i], c.three.scale[i], c.three.scale_sigma[i], u + "/g"});
  }
  std::string s =
      "<table class=\"params\"><tr><th>parameter</th><th>value</th><th>1&sigma;</th>"
      "<th>unit</th></tr>\n";
  for (const Line& l : rows) {
    s += "<tr><td>" + svg::escape(l.name) + "</td><td>" + fixed(l.value, 6) + "</td><td>&plusmn; " +
         fixed(l.sigma, 6) + "</td><td>" + svg::escape(l.unit) + "</td></tr>\n";
  }
  s += "</table>\n";
  if (c.axes == 3) {
    s += "<p>correction (u = C&middot;(r &minus; bias)):</p><table class=\"matrix\">";
    for (int i = 0; i < 3; ++i) {
      s += "<tr>";
      for (int j = 0; j < 3; ++j) s += "<td>" + fixed(c.three.correction(i, j), 6) + "</td>";
      s += "</tr>";
    }
    s += "</table>\n";
  }
  return s;
}

const char* kStyle = R"(<style>
body { font-family: sans-serif; margin: 24px; color: #222; max-width: 980px; }
h1 { font-size: 22px; } h2 { font-size: 17px; margin-top: 28px; }
table.params, table.matrix, table.info { border-collapse: collapse; margin: 8px 0; }
table td, table th { border: 1px solid #ccc; padding: 3px 10px; text-align: right; }
table th { background: #f0f0f0; } table.info td:first-child { text-align: left; }
.warn { color: #a33; }
svg.plot { display: block; margin: 8px 0; background: #fff; }
svg .title { font-size: 14px; font-weight: bold; } svg .tick { font-size: 11px; fill: #444; }
svg .label, svg .legend { font-size: 12px; fill: #222; }
svg .grid { stroke: #e4e4e4; } svg .frame { fill: none; stroke: #888; }
svg .span { fill: #dbe9f8; } svg .ref { stroke: #555; stroke-dasharray: 4 3; }
svg .series { stroke-width: 1.2; } svg .bar { fill: #4c78a8; } svg .whisker { stroke: #222; }
svg .disc { fill: #f7f7f7; stroke: #888; } svg .ring { fill: none; stroke: #ccc; }
svg .pose { fill: #e45756; stroke: #222; }
</style>
)";

// Counts, after the page has loaded, the plots the browser laid out with a
// non-empty box: the end-to-end test reads it back from a headless browser.
const char* kRenderCheck = R"(<script>
window.addEventListener('load', function () {
  var n = 0;
  document.querySelectorAll('svg.plot').forEach(function (s) {
    var b = s.getBBox();
    if (b.width > 0 && b.height > 0 && s.querySelectorAll('circle, polyline, rect').length > 1) n++;
  });
  document.body.setAttribute('data-plots-rendered', String(n));
});
</script>
)";

// What the report shows: the recording, its calibration and the poses found.
struct ReportData {
  const ReportOptions& options;
  io::CalibrationFile cal;
  io::Recording rec;
  std::vector<std::string> warnings{};
  std::vector<PoseEstimate> poses{};
  double g = 1.0;  ///< gravity in the readings' unit
  std::vector<svg::Span> spans{};
};

// Per pose: its label, calibrated direction, residual and that residual's 1σ.
struct PoseResiduals {
  std::vector<std::string> labels;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> err_mg, sig_mg;
};

ReportData read_report_inputs(const ReportOptions& o) {
  ReportData d{o, checked_input(io::read_calibration(o.cal)),
               read_input_recording(o.input, "report", o.in)};
  require_same_axes(d.rec.axes(), d.rec.source, d.cal.axes, o.cal);
  if (d.cal.axes == 3 && std::abs(d.cal.three.correction.determinant()) == 0.0)
    throw ToolError(kExitBadInput, o.cal + ": the correction matrix is singular");
  d.g = d.cal.gravity.value_or(1.0) > 0.0 ? d.cal.gravity.value_or(1.0) : 1.0;
  d.poses = find_poses(d.rec, d.warnings);
  for (const PoseEstimate& p : d.poses) d.spans.push_back({p.t_begin, p.t_end});
  return d;
}

// 1. The recording, with the still poses shaded.
std::string recording_plot(const ReportData& d) {
  std::vector<svg::Series> series;
  const char* names[3] = {"ax", "ay", "az"};
  const char* colors[3] = {"#4c78a8", "#f58518", "#54a24b"};
  const std::vector<const std::vector<double>*> cols = {&d.rec.ax, &d.rec.ay, &d.rec.az};
  for (int k = 0; k < 3; ++k) {
    if (d.rec.axes() == 1 && k > 0) break;
    if (d.rec.axes() == 2 && k == 1) continue;
    svg::Series s{names[k], colors[k], {}, {}, false};
    svg::decimate(d.rec.t, *cols[static_cast<std::size_t>(k)], kBuckets, s.x, s.y);
    series.push_back(std::move(s));
  }
  svg::Axes a;
  a.title = fmt::format("The recording, with the {} still poses found shaded", d.poses.size());
  a.x_label = "t, s";
  a.y_label = "reading, " + d.cal.unit.value_or("unit");
  a.spans = d.spans;
  return svg::line_plot(series, a);
}

// 2. The norm of every sample before (in units of gravity) and after.
std::string norm_plot(const ReportData& d, const Calibrator& calibrate) {
  const std::size_t n = d.rec.size();
  std::vector<double> before(n), after(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d r(d.rec.ax[i], d.rec.axes() == 3 ? d.rec.ay[i] : 0.0,
                      d.rec.axes() >= 2 ? d.rec.az[i] : 0.0);
    before[i] = r.norm() / d.g;
    after[i] = calibrate(r, d.rec.has(io::Column::kTempC) ? d.rec.temp_c[i] : std::nan("")).norm();
  }
  svg::Series b{"raw / gravity", "#999999", {}, {}, false};
  svg::Series c{"calibrated", "#e45756", {}, {}, false};
  svg::decimate(d.rec.t, before, kBuckets, b.x, b.y);
  svg::decimate(d.rec.t, after, kBuckets, c.x, c.y);
  svg::Axes a;
  a.title = d.cal.axes == 1 ? "|reading| before and after calibration (1 axis: |cos alpha|)"
                            : "|reading| before and after calibration: still poses read 1 g";
  a.x_label = "t, s";
  a.y_label = "norm, g";
  a.spans = d.spans;
  a.reference_lines = {1.0};
  return svg::line_plot({b, c}, a);
}

// The residual the model offers (the norm for 2 and 3 axes; for one axis the
// known angle's cos α when the fixture gave it), and its σ: the reading's σ
// through the calibration, linearised.
PoseResiduals pose_residuals(const ReportData& d, const Calibrator& calibrate) {
  PoseResiduals r;
  for (const PoseEstimate& p : d.poses) {
    const Eigen::Vector3d u = calibrate(p.mean, p.temp_c);
    r.labels.push_back(fmt::format("{}", p.label));
    r.dirs.push_back(u);
    double e = u.norm() - 1.0;
    if (d.cal.axes == 1) e = p.has_known ? u.x() - std::cos(p.known.x() * kDeg) : std::nan("");
    r.err_mg.push_back(1e3 * e);
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d m = p.mean;
      const double step = 1e-6 * d.g;
      m[k] += step;
      const Eigen::Vector3d u2 = calibrate(m, p.temp_c);
      h[k] = ((d.cal.axes == 1 ? u2.x() - u.x() : u2.norm() - u.norm())) / step;
    }
    r.sig_mg.push_back(1e3 * h.cwiseProduct(p.mean_sigma).norm());
  }
  return r;
}

// 3. Per-pose residuals (mg), with each pose's 1σ.
std::string residual_plot(const ReportData& d, const PoseResiduals& r) {
  svg::Axes a;
  a.title = d.cal.axes == 1 ? "Per-pose residual: calibrated reading - cos(angle), with 1 sigma"
                            : "Per-pose residual: |calibrated mean| - 1 g, with 1 sigma";
  a.x_label = "pose";
  a.y_label = "mg";
  a.reference_lines = {0.0};
  return svg::bar_plot(r.labels, r.err_mg, r.sig_mg, a);
}

// 4. Where the poses were: the sphere, the circle, or a 1-axis sensor's cosine.
std::string poses_plot(const ReportData& d, const PoseResiduals& r) {
  if (d.cal.axes == 3) {
    return svg::sphere_plot(r.dirs, r.labels,
                            "The poses' calibrated directions of gravity (equal-area view)");
  }
  if (d.cal.axes == 2) {
    std::vector<Eigen::Vector2d> pts;
    for (const auto& u : r.dirs) pts.emplace_back(u.x(), u.z());
    return svg::circle_plot(pts, r.labels, "The poses on the circle of orientations", "gx", "gz");
  }
  svg::Series s{"poses", "#e45756", {}, {}, true};
  svg::Series model{"cos(angle)", "#999999", {}, {}, false};
  for (std::size_t i = 0; i < d.poses.size(); ++i) {
    s.x.push_back(d.poses[i].has_known ? d.poses[i].known.x()
                                       : std::acos(std::clamp(r.dirs[i].x(), -1.0, 1.0)) / kDeg);
    s.y.push_back(r.dirs[i].x());
  }
  for (int deg = 0; deg <= 360; deg += 5) {
    model.x.push_back(deg);
    model.y.push_back(std::cos(deg * kDeg));
  }
  svg::Axes a;
  a.title = "The poses against the model (angle from the fixture, else from the reading)";
  a.x_label = "angle, deg";
  a.y_label = "calibrated reading, g";
  return svg::line_plot({model, s}, a);
}

// The page: what was calibrated and from what, the parameters, the plots.
std::string report_page(const ReportData& d, const PoseResiduals& r, const std::string& plots) {
  double worst = 0.0;
  for (double e : r.err_mg)
    if (std::isfinite(e)) worst = std::max(worst, std::abs(e));
  const io::CalibrationFile& cal = d.cal;
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
      "accelcal report: " +
      svg::escape(d.rec.source) + "</title>\n" + kStyle + "</head>\n<body>\n";
  html += "<h1>Calibration report</h1>\n<table class=\"info\">";
  const auto info = [&](const std::string& k, const std::string& v) {
    html += "<tr><td>" + svg::escape(k) + "</td><td>" + svg::escape(v) + "</td></tr>";
  };
  info("recording",
       fmt::format("{} ({} samples, {} axes)", d.rec.source, d.rec.size(), d.rec.axes()));
  info("calibration", fmt::format("{} ({}, {} poses, {} samples)", d.options.cal, cal.method,
                                  cal.poses, cal.samples_used));
  if (cal.sensor_id) info("sensor", *cal.sensor_id);
  info("residual RMS of the fit", fixed(cal.residual_rms * 1e3, 3) + " mg");
  info("largest pose residual here",
       fmt::format("{:.3f} mg over {} poses found", worst, d.poses.size()));
  info("made by", std::string("accelcal ") + kVersion);
  html += "</table>\n";
  for (const std::string& w : d.warnings) html += "<p class=\"warn\">" + svg::escape(w) + "</p>\n";
  html += "<h2>Parameters</h2>\n" + parameter_table(cal);
  html += "<h2>Plots</h2>\n" + plots;
  return html + std::string(kRenderCheck) + "</body></html>\n";
}

int run_report(const ReportOptions& o) {
  const ReportData d = read_report_inputs(o);
  const Calibrator calibrate(d.cal);
  const PoseResiduals r = pose_residuals(d, calibrate);
  const std::string plots =
      recording_plot(d) + norm_plot(d, calibrate) + residual_plot(d, r) + poses_plot(d, r);
  checked_output(io::write_file_atomically(o.out, report_page(d, r, plots)));
  std::cerr << "report: " << d.poses.size() << " poses, " << d.rec.size() << " samples -> "
            << io::output_display_name(o.out) << "\n";
  return kExitOk;
}

}  // namespace

Subcommand register_report(CLI::App& parent) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* app = parent.add_subcommand(
      "report",
      "Write one self-contained HTML page (SVG plots, no external files) about a calibration "
      "and its recording: the recording with the still poses shaded, the norm of each reading "
      "before and after calibration, per-pose residuals, where the poses were, and the "
      "parameters with their uncertainties.");
  app->add_option("--cal", o->cal, "calibration JSON")->required();
  app->add_option("--input", o->input, "the recording CSV it came from ('-' for stdin)")
      ->required();
  app->add_option("--out", o->out, "HTML file to write ('-' for stdout)")->required();
  add_input_options(app, o->in);
  return {app, [o] { return run_report(*o); }};
}

}  // namespace accelcal::tool
