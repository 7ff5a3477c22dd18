// SPDX-License-Identifier: MIT
// accelcal report: a calibration and its recording as one self-contained HTML
// page with SVG plots — what a person checks before trusting a calibration.
#include <Eigen/Dense>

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

int run_report(const ReportOptions& o) {
  const io::CalibrationFile cal = io::read_calibration(o.cal);
  const io::Recording rec = read_input_recording(o.input, "report", o.in);
  require_same_axes(rec.axes(), rec.source, cal.axes, o.cal);
  if (cal.axes == 3 && std::abs(cal.three.correction.determinant()) == 0.0)
    throw ToolError(kExitBadInput, o.cal + ": the correction matrix is singular");
  const double g = cal.gravity.value_or(1.0) > 0.0 ? cal.gravity.value_or(1.0) : 1.0;

  std::vector<std::string> warnings;
  const std::vector<PoseEstimate> poses = find_poses(rec, warnings);
  const Calibrator calibrate(cal);

  // Per sample: raw channels, the norm before (in units of gravity) and after.
  const std::size_t n = rec.size();
  std::vector<double> before(n), after(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d r(rec.ax[i], rec.axes() == 3 ? rec.ay[i] : 0.0,
                      rec.axes() >= 2 ? rec.az[i] : 0.0);
    before[i] = r.norm() / g;
    after[i] = calibrate(r, rec.has(io::Column::kTempC) ? rec.temp_c[i] : std::nan("")).norm();
  }
  std::vector<svg::Span> spans;
  for (const PoseEstimate& p : poses) spans.push_back({p.t_begin, p.t_end});

  std::string body;
  // 1. The recording.
  {
    std::vector<svg::Series> series;
    const char* names[3] = {"ax", "ay", "az"};
    const char* colors[3] = {"#4c78a8", "#f58518", "#54a24b"};
    const std::vector<const std::vector<double>*> cols = {&rec.ax, &rec.ay, &rec.az};
    for (int k = 0; k < 3; ++k) {
      if (rec.axes() == 1 && k > 0) break;
      if (rec.axes() == 2 && k == 1) continue;
      svg::Series s{names[k], colors[k], {}, {}, false};
      svg::decimate(rec.t, *cols[static_cast<std::size_t>(k)], kBuckets, s.x, s.y);
      series.push_back(std::move(s));
    }
    svg::Axes a;
    a.title =
        "The recording, with the " + std::to_string(poses.size()) + " still poses found shaded";
    a.x_label = "t, s";
    a.y_label = "reading, " + cal.unit.value_or("unit");
    a.spans = spans;
    body += svg::line_plot(series, a);
  }
  // 2. The norm, before and after.
  {
    svg::Series b{"raw / gravity", "#999999", {}, {}, false};
    svg::Series c{"calibrated", "#e45756", {}, {}, false};
    svg::decimate(rec.t, before, kBuckets, b.x, b.y);
    svg::decimate(rec.t, after, kBuckets, c.x, c.y);
    svg::Axes a;
    a.title = cal.axes == 1 ? "|reading| before and after calibration (1 axis: |cos alpha|)"
                            : "|reading| before and after calibration: still poses read 1 g";
    a.x_label = "t, s";
    a.y_label = "norm, g";
    a.spans = spans;
    a.reference_lines = {1.0};
    body += svg::line_plot({b, c}, a);
  }
  // 3. Per-pose residuals (mg), with each pose's 1σ.
  std::vector<std::string> labels;
  std::vector<double> err_mg, sig_mg;
  std::vector<Eigen::Vector3d> dirs;
  for (const PoseEstimate& p : poses) {
    const Eigen::Vector3d u = calibrate(p.mean, p.temp_c);
    labels.push_back(std::to_string(p.label));
    dirs.push_back(u);
    // The residual the model offers: the norm for 2 and 3 axes; for one axis
    // the known angle's cos α when the fixture gave it.
    double e = u.norm() - 1.0;
    if (cal.axes == 1) e = p.has_known ? u.x() - std::cos(p.known.x() * kDeg) : std::nan("");
    err_mg.push_back(1e3 * e);
    // σ of the residual: the reading's σ through the calibration (linearised).
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = p.mean;
      const double step = 1e-6 * g;
      d[k] += step;
      const Eigen::Vector3d u2 = calibrate(d, p.temp_c);
      h[k] = ((cal.axes == 1 ? u2.x() - u.x() : u2.norm() - u.norm())) / step;
    }
    sig_mg.push_back(1e3 * h.cwiseProduct(p.mean_sigma).norm());
  }
  {
    svg::Axes a;
    a.title = cal.axes == 1 ? "Per-pose residual: calibrated reading - cos(angle), with 1 sigma"
                            : "Per-pose residual: |calibrated mean| - 1 g, with 1 sigma";
    a.x_label = "pose";
    a.y_label = "mg";
    a.reference_lines = {0.0};
    body += svg::bar_plot(labels, err_mg, sig_mg, a);
  }
  // 4. Where the poses were.
  if (cal.axes == 3) {
    body += svg::sphere_plot(dirs, labels,
                             "The poses' calibrated directions of gravity (equal-area view)");
  } else if (cal.axes == 2) {
    std::vector<Eigen::Vector2d> pts;
    for (const auto& d : dirs) pts.emplace_back(d.x(), d.z());
    body += svg::circle_plot(pts, labels, "The poses on the circle of orientations", "gx", "gz");
  } else {
    svg::Series s{"poses", "#e45756", {}, {}, true};
    svg::Series model{"cos(angle)", "#999999", {}, {}, false};
    for (std::size_t i = 0; i < poses.size(); ++i) {
      s.x.push_back(poses[i].has_known ? poses[i].known.x()
                                       : std::acos(std::clamp(dirs[i].x(), -1.0, 1.0)) / kDeg);
      s.y.push_back(dirs[i].x());
    }
    for (int deg = 0; deg <= 360; deg += 5) {
      model.x.push_back(deg);
      model.y.push_back(std::cos(deg * kDeg));
    }
    svg::Axes a;
    a.title = "The poses against the model (angle from the fixture, else from the reading)";
    a.x_label = "angle, deg";
    a.y_label = "calibrated reading, g";
    body += svg::line_plot({model, s}, a);
  }

  double worst = 0.0;
  for (double e : err_mg)
    if (std::isfinite(e)) worst = std::max(worst, std::abs(e));

  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
      "accelcal report: " +
      svg::escape(rec.source) + "</title>\n" + kStyle + "</head>\n<body>\n";
  html += "<h1>Calibration report</h1>\n<table class=\"info\">";
  const auto info = [&](const std::string& k, const std::string& v) {
    html += "<tr><td>" + svg::escape(k) + "</td><td>" + svg::escape(v) + "</td></tr>";
  };
  info("recording", rec.source + " (" + std::to_string(n) + " samples, " +
                        std::to_string(rec.axes()) + " axes)");
  info("calibration", o.cal + " (" + cal.method + ", " + std::to_string(cal.poses) + " poses, " +
                          std::to_string(cal.samples_used) + " samples)");
  if (cal.sensor_id) info("sensor", *cal.sensor_id);
  info("residual RMS of the fit", fixed(cal.residual_rms * 1e3, 3) + " mg");
  info("largest pose residual here",
       fixed(worst, 3) + " mg over " + std::to_string(poses.size()) + " poses found");
  info("made by", std::string("accelcal ") + kVersion);
  html += "</table>\n";
  for (const std::string& w : warnings) html += "<p class=\"warn\">" + svg::escape(w) + "</p>\n";
  html += "<h2>Parameters</h2>\n" + parameter_table(cal);
  html += "<h2>Plots</h2>\n" + body;
  html += std::string(kRenderCheck) + "</body></html>\n";

  io::write_file_atomically(o.out, html);
  std::cerr << "report: " << poses.size() << " poses, " << n << " samples -> "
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
