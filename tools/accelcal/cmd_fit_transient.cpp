// SPDX-License-Identifier: MIT
// accelcal fit-transient: the damped-oscillation fit (the study's Model 2)
// of one segment of a recording, to the contract's fit-transient JSON.
// See docs/howto.md, "fit-transient".
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "accelcal/calibration/transient_fit.hpp"
#include "accelcal/expected.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "command.hpp"
#include "recording_input.hpp"

namespace accelcal::tool {
namespace {

struct FitOptions {
  std::string input;
  std::string out;
  double from = -std::numeric_limits<double>::infinity();
  double to = std::numeric_limits<double>::infinity();
  std::string axis = "auto";
  InputOptions in;
};

using NamedAxes = std::vector<std::pair<std::string, const std::vector<double>*>>;

// The axes of the recording, by name, as the fit's columns.
NamedAxes named_axes(const io::Recording& rec, const std::string& wanted) {
  NamedAxes axes = {{"ax", &rec.ax}};
  if (rec.axes() == 3) axes.push_back({"ay", &rec.ay});
  if (rec.axes() >= 2) axes.push_back({"az", &rec.az});
  if (wanted != "auto") {
    bool found = false;
    for (const auto& a : axes) found = found || a.first == wanted;
    if (!found)
      throw ToolError(kExitBadInput, "--axis " + wanted + ": the recording has no such axis");
  }
  return axes;
}

// The fit of the rows between --from and --to.
calibration::TransientFit fit_segment(const io::Recording& rec, const NamedAxes& axes,
                                      const FitOptions& o) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < rec.size(); ++i)
    if (rec.t[i] >= o.from && rec.t[i] <= o.to) rows.push_back(i);
  if (rows.size() < 10)
    throw ToolError(kExitBadInput,
                    fmt::format("{}: {} samples in the segment; the fit needs at least 10",
                                rec.source, rows.size()));
  Eigen::VectorXd t(static_cast<Eigen::Index>(rows.size()));
  Eigen::MatrixXd x(t.size(), static_cast<Eigen::Index>(axes.size()));
  for (Eigen::Index r = 0; r < t.size(); ++r) {
    const std::size_t i = rows[static_cast<std::size_t>(r)];
    t(r) = rec.t[i];
    for (std::size_t k = 0; k < axes.size(); ++k)
      x(r, static_cast<Eigen::Index>(k)) = (*axes[k].second)[i];
  }
  Expected<calibration::TransientFit> fit = calibration::fit_transient(t, x);
  if (!fit.ok()) {
    throw ToolError(kExitUndetermined,
                    rec.source + ": the transient fit failed (" + fit.error().message() +
                        "); try a segment that starts at the release and holds several swings");
  }
  return std::move(fit).value();
}

// The fit JSON: the reported axis at the top level, every axis in "axes".
nlohmann::ordered_json fit_json(const calibration::TransientFit& fit, const NamedAxes& axes,
                                std::size_t pick) {
  const calibration::TransientAxisFit& a = fit.axes[pick];
  nlohmann::ordered_json j = {
      {"amplitude", a.amplitude},
      {"amplitude_sigma", a.amplitude_sigma},
      {"damping", fit.damping},
      {"damping_sigma", fit.damping_sigma},
      {"omega", fit.omega},
      {"omega_sigma", fit.omega_sigma},
      {"phase", a.phase},
      {"phase_sigma", a.phase_sigma},
      {"offset", a.offset},
      {"offset_sigma", a.offset_sigma},
      {"residual_rms", a.residual_rms},
      {"axis", axes[pick].first},
      {"t0", fit.t0},
      {"samples", fit.samples},
      {"model",
       "x(tau) = offset - amplitude*exp(-damping*tau)*sin(omega*tau + phase), tau = t - t0"}};
  nlohmann::ordered_json per_axis = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const auto& f = fit.axes[k];
    per_axis.push_back({{"axis", axes[k].first},
                        {"amplitude", f.amplitude},
                        {"amplitude_sigma", f.amplitude_sigma},
                        {"phase", f.phase},
                        {"phase_sigma", f.phase_sigma},
                        {"offset", f.offset},
                        {"offset_sigma", f.offset_sigma},
                        {"residual_rms", f.residual_rms}});
  }
  j["axes"] = per_axis;
  return j;
}

int run_fit(const FitOptions& o) {
  if (o.from >= o.to) throw ToolError(kExitBadInput, "--from must be before --to");
  const io::Recording rec = read_input_recording(o.input, "fit-transient", o.in);
  const NamedAxes axes = named_axes(rec, o.axis);
  const calibration::TransientFit fit = fit_segment(rec, axes, o);
  // The reported axis: the one asked for, or the largest swing.
  std::size_t pick = 0;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (o.axis == axes[k].first) pick = k;
    if (o.axis == "auto" && fit.axes[k].amplitude > fit.axes[pick].amplitude) pick = k;
  }
  const calibration::TransientAxisFit& a = fit.axes[pick];
  if (!fit.oscillation()) {
    throw ToolError(kExitUndetermined,
                    rec.source + ": no damped oscillation in the segment; " + axes[pick].first +
                        " holds still at " +
                        fmt::format("{:.6g} +- {:.2g} (robust mean)", a.offset, a.offset_sigma));
  }
  checked_output(io::write_file_atomically(o.out, fit_json(fit, axes, pick).dump(2) + "\n"));
  std::cerr << "fit-transient: " << axes[pick].first << ": amplitude " << a.amplitude << " +- "
            << a.amplitude_sigma << ", damping " << fit.damping << " +- " << fit.damping_sigma
            << " 1/s, omega " << fit.omega << " +- " << fit.omega_sigma << " rad/s, offset "
            << a.offset << " +- " << a.offset_sigma << "\n";
  return kExitOk;
}

}  // namespace

Subcommand register_fit_transient(CLI::App& parent) {
  auto o = std::make_shared<FitOptions>();
  CLI::App* app = parent.add_subcommand(
      "fit-transient",
      "Fit the damped swing after a placement (the study's Model 2): x = offset - "
      "amplitude*exp(-damping*tau)*sin(omega*tau + phase), all axes sharing damping and omega.");
  app->add_option("--input", o->input, "recording CSV ('-' for stdin)")->required();
  app->add_option("--out", o->out, "fit JSON to write ('-' for stdout)")->required();
  add_input_options(app, o->in);
  app->add_option("--from", o->from, "start of the segment, seconds (default: the first sample)");
  app->add_option("--to", o->to, "end of the segment, seconds (default: the last sample)");
  app->add_option("--axis", o->axis,
                  "axis reported at the top level (ax, ay, az); auto: the largest swing; every "
                  "axis is in \"axes\"")
      ->capture_default_str();
  return {app, [o] { return run_fit(*o); }};
}

}  // namespace accelcal::tool
