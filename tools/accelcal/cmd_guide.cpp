// SPDX-License-Identifier: MIT
// accelcal guide: a guided, fixture-free calibration by hand, each pose taken
// as soon as its static value is known well enough, until the target
// uncertainty; on `--device sim` a virtual hand follows the instructions.
// See docs/howto.md, "guide".
#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "accelcal/calibration/guided_session.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/output.hpp"
#include "command.hpp"
#include "device.hpp"
#include "gravity_norm_output.hpp"
#include "guide_text.hpp"
#include "interrupt.hpp"
#include "partial_recording.hpp"
#include "progress.hpp"
#include "sampler.hpp"
#include "text.hpp"
#include "validators.hpp"

namespace accelcal::tool {
namespace {

struct GuideOptions {
  DeviceOptions dev;
  std::string out;
  bool yes = false;
  double target_bias_mg = 1.0;
  double target_scale = 1e-3;
  int max_poses = 30;
  double rate = 100.0;
  std::string record;
  bool sim_restless = false;
};

// The parameters ± 1σ (and, on a simulated device, the truth).
void print_parameters(const calibration::GravityNormResult& r,
                      const simulation::SensorModel* truth) {
  std::cout << "\n  parameter        value        1 sigma"
            << (truth ? "        truth   error/sigma" : "") << "\n";
  const char* axes[3] = {"x", "y", "z"};
  for (int kind = 0; kind < 2; ++kind) {
    for (int i = 0; i < 3; ++i) {
      const double v = kind == 0 ? r.bias[i] : r.scale[i];
      const double s = kind == 0 ? r.bias_sigma[i] : r.scale_sigma[i];
      std::string name = std::string(kind == 0 ? "bias_" : "scale_") + axes[i];
      name.resize(12, ' ');
      std::cout << "  " << name << " " << (v < 0 ? "" : " ") << fixed(v, 6) << "  +-   "
                << fixed(s, 6);
      if (truth) {
        const double t = kind == 0 ? truth->bias[i] : truth->M.row(i).norm();
        std::cout << "    " << (t < 0 ? "" : " ") << fixed(t, 6) << "     "
                  << (s > 0 ? fixed((v - t) / s, 2) : "-");
      }
      std::cout << "\n";
    }
  }
}

// The current σ of every parameter, in words: "sigma: bias x 0.41 y 0.40
// z 0.44 mg, scale x 0.05 y 0.05 z 0.06 %".
std::string sigma_summary(const calibration::GravityNormResult& r) {
  std::string s = "sigma: bias";
  const char* axes[3] = {" x ", " y ", " z "};
  for (int i = 0; i < 3; ++i) s += axes[i] + fixed(r.bias_sigma[i] * 1e3, 2);
  s += " mg, scale";
  for (int i = 0; i < 3; ++i) s += axes[i] + fixed(r.scale_sigma[i] / r.scale[i] * 100.0, 3);
  return s + " %";
}

// The live reading on stderr (a terminal only), erased before anything else
// is printed, so no line ever shows the tail of the one before.
class LiveLine {
 public:
  /// Redraws the line at most five times per second of device time `t`.
  void show(double t, const std::string& text) {
    if (!line_.enabled() || t - last_ < 0.2) return;
    last_ = t;
    line_.draw("  " + text);
  }
  /// Erases the line (call before printing to stdout).
  void clear() { line_.clear(); }

 private:
  StatusLine line_;
  double last_ = -1.0;
};

// One guided session: the device, the session and what a person reads.
class GuideRun {
 public:
  explicit GuideRun(const GuideOptions& o);
  int run();

 private:
  void greet();
  void ask();
  void say(const std::string& line);
  int stop(int code, const std::string& why);
  std::optional<int> step();
  std::optional<int> handle(const calibration::SessionEvent& e);
  std::optional<int> saturated(const calibration::SessionEvent& e);
  int finish();
  void write_calibration(const calibration::GravityNormResult& fit);

  using Kind = calibration::SessionEvent::Kind;
  const GuideOptions& o_;
  DeviceOptions dev_;
  std::unique_ptr<Device> device_;
  simulation::HandDevice* hand_ = nullptr;
  std::optional<Sampler> sampler_;
  std::optional<calibration::GuidedSession> session_;
  std::optional<PartialRecording> record_;
  LiveLine live_;
  int asked_ = 0;
  int rejected_ = 0;
  int saturated_ = 0;
  Kind end_ = Kind::kNone;
};

DeviceOptions guide_device(const GuideOptions& o) {
  DeviceOptions dev = o.dev;
  // The virtual hand: a few degrees off where asked, the settling swing of
  // the study's Model 2 after each placement, an occasional bad bus read.
  dev.placement_error_deg = 4.0;
  dev.glitch_rate = 0.0005;
  if (o.sim_restless) dev.tremor_g = 0.05;
  return dev;
}

GuideRun::GuideRun(const GuideOptions& o) : o_(o), dev_(guide_device(o)) {
  DeviceSpec spec;
  device_ = open_device(dev_, o.rate, false, &spec);
  SimDevice* const sim = device_->simulated();
  if (o.sim_restless && sim == nullptr)
    throw ToolError(kExitBadInput, "--sim-restless is for sim devices");
  sampler_.emplace(*device_, pick_read_mode(dev_.read_mode, *device_, o.rate), dev_.range, o.rate,
                   false);
  if (sim != nullptr) hand_ = &sim->hand();
  calibration::GuidedSessionOptions so;
  so.target_bias = o.target_bias_mg * 1e-3;
  so.target_scale = o.target_scale;
  so.max_poses = o.max_poses;
  so.clip_low = sampler_->full_scale().low;
  so.clip_high = sampler_->full_scale().high;
  session_.emplace(so);
  if (o.record.empty()) return;
  record_.emplace(o.record,
                  sampler_->has_thermometer() ? io::RecordingLayout::make(3, {io::Column::kTempC})
                                              : io::RecordingLayout::make(3),
                  std::vector<std::string>{"accelcal guide --device " + dev_.device,
                                           device_->describe(), sampler_->describe(), "unit: g",
                                           io::full_scale_comment(sampler_->full_scale())},
                  sampler_->rate_hz());
}

void GuideRun::say(const std::string& line) {
  live_.clear();
  std::cout << line << std::flush;
}

// What a stop keeps: never a calibration; the recording up to then.
int GuideRun::stop(int code, const std::string& why) {
  live_.clear();
  std::string m = why + "\nno calibration written";
  if (record_ && record_->keep() > 0) {
    m += "; the recording so far is in " + record_->working_path();
  }
  std::cerr << "error: " << m << "\n";
  return code;
}

void GuideRun::greet() {
  std::cout << "accelcal guide: " << device_->describe() << "\n"
            << "  target: bias sigma <= " << o_.target_bias_mg
            << " mg and scale sigma <= " << o_.target_scale * 100.0 << " % on every axis; at most "
            << o_.max_poses << " poses\n"
            << "  For each pose: put the board down as shown, let go, and keep still until it "
               "says \"measured\".\n";
  const bool person = ::isatty(STDIN_FILENO) != 0 && !o_.yes && !hand_;
  if (person) {
    std::cout << "Press Enter to start.\n" << std::flush;
    std::string line;
    std::getline(std::cin, line);
  }
}

void GuideRun::ask() {
  const calibration::OrientationCandidate& next = session_->next_orientation();
  say("\n" + placement_instruction(++asked_, next));
  if (hand_) hand_->move_to(next.u, asked_);
}

// One sample: read, record, push; an exit code when the session must stop.
std::optional<int> GuideRun::step() {
  if (InterruptGuard::interrupted()) {
    return stop(kExitInterrupted,
                fmt::format("guide interrupted after {} poses", session_->poses().size()));
  }
  Reading r;
  try {
    r = sampler_->next();
  } catch (const DeviceFault& e) {
    return stop(kExitDevice, e.what());
  }
  if (record_) {
    if (Expected<void> w = record_->write(r); !w.ok()) {
      return stop(kExitDevice, w.error().message());  // a full disk: what reached it stays
    }
  }
  const Eigen::Vector3d reading(r.x, r.y, r.z);
  const calibration::SessionEvent e = session_->push(r.t, reading, r.temp_c);
  live_.show(r.t, live_reading(reading, session_->next_orientation().u));
  return handle(e);
}

// Three pinned poses since the last kept one, each in an orientation not
// asked before, are no accident: the range is too small, or an axis is stuck.
std::optional<int> GuideRun::saturated(const calibration::SessionEvent& e) {
  ++rejected_;
  if (++saturated_ >= 3) {
    return stop(kExitUndetermined,
                fmt::format("{} poses read at the full scale of +-{} g (last: {}): a pinned "
                            "reading only bounds the acceleration. Use a larger --range, or the "
                            "sensor is damaged (a proof mass stuck at its stop)",
                            saturated_, dev_.range, e.message));
  }
  say("  not used: " + e.message +
      ": a pinned reading only bounds the acceleration. Turn it as shown:\n");
  ask();
  return std::nullopt;
}

std::optional<int> GuideRun::handle(const calibration::SessionEvent& e) {
  const std::string pose = fmt::format("{}", session_->poses().size());
  switch (e.kind) {
    case Kind::kNone:
    case Kind::kMoving: return std::nullopt;
    case Kind::kAccepted:
      saturated_ = 0;
      say("  measured (pose " + pose + ", " + session_->pose_names().back() + ")" +
          (session_->result() ? "; " + sigma_summary(*session_->result()) : "") + "\n");
      break;
    case Kind::kTooClose:
      ++rejected_;
      say("  not used: " + e.message + "; that adds little. Turn it as shown:\n");
      break;
    case Kind::kSaturated: return saturated(e);
    case Kind::kMoved:
      ++rejected_;
      say("  " + e.message + " (it moved while measured): dropped\n");
      break;
    case Kind::kNeverStill:
      return stop(kExitUndetermined,
                  e.message +
                      ": put the board on a firm surface and let go of it (a held board never "
                      "keeps still enough)");
    case Kind::kCannotCalibrate:
      return stop(kExitUndetermined,
                  pose + " poses cannot determine the calibration: " + e.message);
    case Kind::kTargetReached:
    case Kind::kPoseLimit:
      say("  measured (pose " + pose + ", " + session_->pose_names().back() + ")\n");
      end_ = e.kind;
      return std::nullopt;
  }
  ask();
  return std::nullopt;
}

void GuideRun::write_calibration(const calibration::GravityNormResult& fit) {
  io::CalibrationFile cal;
  set_gravity_norm(fit, cal, cal.extra);
  cal.unit = "g";
  cal.gravity = 1.0;
  cal.extra["source"] = device_->describe();
  cal.extra["session"] = {{"device_seconds", session_->session_seconds()},
                          {"poses", session_->poses().size()},
                          {"rejected", rejected_},
                          {"orientations", session_->pose_names()},
                          {"target_bias_mg", o_.target_bias_mg},
                          {"target_scale", o_.target_scale},
                          {"target_reached", session_->target_reached()}};
  checked_output(io::write_calibration(o_.out, cal));
  if (record_) checked_output(record_->commit());
}

int GuideRun::finish() {
  live_.clear();
  if (!session_->result())
    return stop(kExitUndetermined, "the poses do not determine a calibration");
  const calibration::GravityNormResult& fit = *session_->result();
  write_calibration(fit);
  std::cout << "\naccelcal guide: "
            << (session_->target_reached() ? "target reached" : "stopped at the pose limit")
            << " with " << session_->poses().size() << " poses in "
            << fixed(session_->session_seconds(), 1) << " s of device time"
            << (rejected_ > 0 ? fmt::format(" ({} rejected)", rejected_) : "") << "\n";
  print_parameters(fit, hand_ ? &hand_->sensor() : nullptr);
  std::cout << "\n  residual RMS " << fixed(fit.residual_rms * 1000.0, 3) << " mg; "
            << sigma_summary(fit) << "\n";
  if (!session_->target_reached()) {
    std::cout << "  warning: the target was not reached; more poses (--max-poses) or a stiller "
                 "setup would help\n";
  }
  std::cout << "  wrote " << io::output_display_name(o_.out)
            << (record_ ? " and " + io::output_display_name(o_.record) : "") << "\n";
  return kExitOk;
}

int GuideRun::run() {
  greet();
  InterruptGuard interrupts;
  ask();
  while (end_ == Kind::kNone) {
    if (const std::optional<int> code = step()) return *code;
  }
  return finish();
}

int run_guide(const GuideOptions& o) {
  GuideRun run(o);
  return run.run();
}

}  // namespace

Subcommand register_guide(CLI::App& parent) {
  auto o = std::make_shared<GuideOptions>();
  CLI::App* app = parent.add_subcommand(
      "guide",
      "Calibrate a 3-axis accelerometer by hand, without a fixture: accelcal says how to place "
      "the board for each pose, takes the pose as soon as the board is still, and stops when "
      "every bias and scale is known to the target.\n"
      "Try it on the simulated device: accelcal guide --device sim --out cal.json");
  add_device_options(app, o->dev);
  app->add_option("--out", o->out, "calibration JSON to write")->required();
  app->add_flag("--yes", o->yes, "do not wait for Enter before the first pose");
  app->add_option("--target-bias-mg", o->target_bias_mg, "stop when every bias sigma is this small")
      ->check(positive_number())
      ->capture_default_str();
  app->add_option("--target-scale", o->target_scale,
                  "and every scale sigma this small (relative: 0.001 = 0.1 %)")
      ->check(positive_number())
      ->capture_default_str();
  app->add_option("--max-poses", o->max_poses, "stop after this many poses in any case")
      ->check(integer_in(12, 200,
                         "12 to 200 (12: 3 more than the 9 parameters, so a pose that moved "
                         "stands out)"))
      ->capture_default_str();
  app->add_option("--rate", o->rate, "samples per second")->capture_default_str();
  app->add_option("--record", o->record, "also write the raw recording here");
  app->add_flag("--sim-restless", o->sim_restless,
                "sim: a hand that never lets go (the device never keeps still)");
  return {app, [o] { return run_guide(*o); }};
}

}  // namespace accelcal::tool
