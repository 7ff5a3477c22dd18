// SPDX-License-Identifier: MIT
// accelcal guide: a guided, fixture-free calibration by hand. Tells the
// person where to put the board, waits until it is still, takes each pose as
// soon as its static value is known well enough, and stops at the target
// uncertainty. On `--device sim` a virtual hand follows the instructions.
#include <unistd.h>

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

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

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

int run_guide(const GuideOptions& o) {
  if (!(o.target_bias_mg > 0.0) || !(o.target_scale > 0.0))
    throw ToolError(kExitBadInput, "--target-bias-mg and --target-scale must be positive");
  if (o.max_poses < 12 || o.max_poses > 200)
    throw ToolError(kExitBadInput,
                    "--max-poses must be 12 to 200 (12: 3 more than the 9 "
                    "parameters, so a pose that moved stands out)");
  DeviceOptions dev = o.dev;
  // The virtual hand: a few degrees off where asked, the settling swing of
  // the study's Model 2 after each placement, an occasional bad bus read.
  dev.placement_error_deg = 4.0;
  dev.glitch_rate = 0.0005;
  if (o.sim_restless) dev.tremor_g = 0.05;
  DeviceSpec spec;
  std::unique_ptr<Device> device = open_device(dev, o.rate, false, &spec);
  SimDevice* const sim = device->simulated();
  if (o.sim_restless && sim == nullptr)
    throw ToolError(kExitBadInput, "--sim-restless is for sim devices");
  Sampler sampler(*device, pick_read_mode(dev.read_mode, *device, o.rate), dev.range, o.rate,
                  false);
  simulation::HandDevice* hand = sim != nullptr ? &sim->hand() : nullptr;

  calibration::GuidedSessionOptions so;
  so.target_bias = o.target_bias_mg * 1e-3;
  so.target_scale = o.target_scale;
  so.max_poses = o.max_poses;
  so.clip_low = sampler.full_scale().low;
  so.clip_high = sampler.full_scale().high;
  calibration::GuidedSession session(so);

  std::optional<PartialRecording> record;
  if (!o.record.empty()) {
    record.emplace(o.record,
                   sampler.has_thermometer() ? io::RecordingLayout::make(3, {io::Column::kTempC})
                                             : io::RecordingLayout::make(3),
                   std::vector<std::string>{"accelcal guide --device " + dev.device,
                                            device->describe(), sampler.describe(), "unit: g",
                                            io::full_scale_comment(sampler.full_scale())},
                   sampler.rate_hz());
  }
  // What a stop keeps: never a calibration; the recording up to then.
  auto stop = [&](int code, const std::string& why) -> int {
    std::string m = why + "\nno calibration written";
    if (record && record->keep() > 0) {
      m += "; the recording so far is in " + record->working_path();
    }
    std::cerr << "error: " << m << "\n";
    return code;
  };

  std::cout << "accelcal guide: " << device->describe() << "\n"
            << "  target: bias sigma <= " << o.target_bias_mg
            << " mg and scale sigma <= " << o.target_scale * 100.0 << " % on every axis; at most "
            << o.max_poses << " poses\n"
            << "  For each pose: put the board down as shown, let go, and keep still until it "
               "says \"measured\".\n";
  const bool person = ::isatty(STDIN_FILENO) != 0 && !o.yes && !hand;
  if (person) {
    std::cout << "Press Enter to start.\n" << std::flush;
    std::string line;
    std::getline(std::cin, line);
  }

  InterruptGuard interrupts;
  const bool live = Progress::stderr_is_terminal();
  int asked = 0;
  int rejected = 0;
  int saturated = 0;
  auto ask = [&]() {
    const calibration::OrientationCandidate& next = session.next_orientation();
    std::cout << "\n" << placement_instruction(++asked, next) << std::flush;
    if (hand) hand->move_to(next.u, asked);
  };
  ask();
  double last_live = -1.0;
  calibration::SessionEvent::Kind end = calibration::SessionEvent::Kind::kNone;
  while (end == calibration::SessionEvent::Kind::kNone) {
    if (InterruptGuard::interrupted()) {
      return stop(kExitInterrupted,
                  "guide interrupted after " + std::to_string(session.poses().size()) + " poses");
    }
    Reading r;
    try {
      r = sampler.next();
    } catch (const DeviceFault& e) {
      return stop(kExitDevice, e.what());
    }
    if (record) {
      try {
        record->write(r);
      } catch (const io::OutputError& e) {
        return stop(kExitDevice, e.what());  // a full disk: what reached it stays
      }
    }
    const Eigen::Vector3d reading(r.x, r.y, r.z);
    const calibration::SessionEvent e = session.push(r.t, reading, r.temp_c);
    if (live && r.t - last_live >= 0.2) {
      last_live = r.t;
      std::cerr << "\r  " << live_reading(reading, session.next_orientation().u) << "    \r"
                << std::flush;
    }
    using K = calibration::SessionEvent::Kind;
    switch (e.kind) {
      case K::kNone:
      case K::kMoving: break;
      case K::kAccepted:
        saturated = 0;
        std::cout << "  measured (pose " << session.poses().size() << ", "
                  << session.pose_names().back() << ")"
                  << (session.result() ? "; " + sigma_summary(*session.result()) : "") << "\n";
        ask();
        break;
      case K::kTooClose:
        ++rejected;
        std::cout << "  not used: " << e.message << "; that adds little. Turn it as shown:\n";
        ask();
        break;
      case K::kSaturated:
        ++rejected;
        // Three since the last kept pose, each in an orientation not asked
        // before (the session never asks for one that pinned again), are no
        // accident: the range is too small for this sensor, or an axis is stuck.
        if (++saturated >= 3) {
          return stop(kExitUndetermined,
                      std::to_string(saturated) + " poses read at the full scale of +-" +
                          std::to_string(dev.range) + " g (last: " + e.message +
                          "): a pinned reading only bounds the acceleration. Use a larger "
                          "--range, or the sensor is damaged (a proof mass stuck at its stop)");
        }
        std::cout << "  not used: " << e.message
                  << ": a pinned reading only bounds the acceleration. Turn it as shown:\n";
        ask();
        break;
      case K::kMoved:
        ++rejected;
        std::cout << "  " << e.message << " (it moved while measured): dropped\n";
        ask();
        break;
      case K::kNeverStill:
        return stop(kExitUndetermined,
                    e.message +
                        ": put the board on a firm surface and let go of it (a held board never "
                        "keeps still enough)");
      case K::kCannotCalibrate:
        return stop(kExitUndetermined, std::to_string(session.poses().size()) +
                                           " poses cannot determine the calibration: " + e.message);
      case K::kTargetReached:
      case K::kPoseLimit:
        std::cout << "  measured (pose " << session.poses().size() << ", "
                  << session.pose_names().back() << ")\n";
        end = e.kind;
        break;
    }
  }
  if (live) std::cerr << "\r" << std::string(60, ' ') << "\r" << std::flush;
  if (!session.result()) {
    return stop(kExitUndetermined, "the poses do not determine a calibration");
  }
  const calibration::GravityNormResult& fit = *session.result();
  io::CalibrationFile cal;
  set_gravity_norm(fit, cal, cal.extra);
  cal.unit = "g";
  cal.gravity = 1.0;
  cal.extra["source"] = device->describe();
  cal.extra["session"] = {{"device_seconds", session.session_seconds()},
                          {"poses", session.poses().size()},
                          {"rejected", rejected},
                          {"orientations", session.pose_names()},
                          {"target_bias_mg", o.target_bias_mg},
                          {"target_scale", o.target_scale},
                          {"target_reached", session.target_reached()}};
  io::write_calibration(o.out, cal);
  if (record) record->commit();

  std::cout << "\naccelcal guide: "
            << (session.target_reached() ? "target reached" : "stopped at the pose limit")
            << " with " << session.poses().size() << " poses in "
            << fixed(session.session_seconds(), 1) << " s of device time"
            << (rejected > 0 ? " (" + std::to_string(rejected) + " rejected)" : "") << "\n";
  print_parameters(fit, hand ? &hand->sensor() : nullptr);
  std::cout << "\n  residual RMS " << fixed(fit.residual_rms * 1000.0, 3) << " mg; "
            << sigma_summary(fit) << "\n";
  if (!session.target_reached()) {
    std::cout << "  warning: the target was not reached; more poses (--max-poses) or a stiller "
                 "setup would help\n";
  }
  std::cout << "  wrote " << io::output_display_name(o.out)
            << (record ? " and " + io::output_display_name(o.record) : "") << "\n";
  return kExitOk;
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
      ->capture_default_str();
  app->add_option("--target-scale", o->target_scale,
                  "and every scale sigma this small (relative: 0.001 = 0.1 %)")
      ->capture_default_str();
  app->add_option("--max-poses", o->max_poses, "stop after this many poses in any case")
      ->capture_default_str();
  app->add_option("--rate", o->rate, "samples per second")->capture_default_str();
  app->add_option("--record", o->record, "also write the raw recording here");
  app->add_flag("--sim-restless", o->sim_restless,
                "sim: a hand that never lets go (the device never keeps still)");
  return {app, [o] { return run_guide(*o); }};
}

}  // namespace accelcal::tool
