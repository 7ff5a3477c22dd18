// SPDX-License-Identifier: MIT
// accelcal capture: samples from a chip (on I2C/SPI, or simulated) to a
// recording CSV, kept as a valid OUT.partial after a fault, Ctrl-C or a write
// error. See docs/howto.md, "capture", and docs/contract.md, "`capture`".
#include <CLI/CLI.hpp>

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "command.hpp"
#include "device.hpp"
#include "interrupt.hpp"
#include "partial_recording.hpp"
#include "progress.hpp"
#include "sampler.hpp"
#include "truth.hpp"
#include "validators.hpp"

namespace accelcal::tool {
namespace {

struct CaptureOptions {
  DeviceOptions dev;
  double rate = 0.0;
  double seconds = 0.0;
  std::string out;
  bool raw = false;
  std::string truth;
};

// A capture that stops: exit 4 (or 130 for Ctrl-C), the partial kept when
// samples have arrived.
class CaptureStop : public ToolError {
  using ToolError::ToolError;
};

int run_capture(const CaptureOptions& o) {
  DeviceSpec spec;
  std::unique_ptr<Device> device = open_device(o.dev, o.rate, true, &spec);
  SimDevice* const sim = device->simulated();
  if (!o.truth.empty() && sim == nullptr)
    throw ToolError(kExitBadInput, "--truth is for sim devices");
  Sampler sampler(*device, pick_read_mode(o.dev.read_mode, *device, o.rate), o.dev.range, o.rate,
                  o.raw);
  const double rate = sampler.rate_hz();
  const double period_s = 1.0 / rate;
  const auto total = static_cast<std::uint64_t>(std::llround(o.seconds * rate));
  if (std::abs(rate - o.rate) > 1e-3 * o.rate) {
    std::cerr << "note: the " << to_string(spec.chip) << " runs at " << rate << " Hz (asked "
              << o.rate << " Hz)\n";
  }

  // The truth first (sim only): if it cannot be written, nothing is captured.
  if (!o.truth.empty()) {
    io::CalibrationFile truth = truth_from_sensor(sim->hand().sensor());
    truth.extra["simulated"] = {{"device", o.dev.device}, {"seed", o.dev.seed}};
    checked_output(io::write_calibration(o.truth, truth));
  }

  const io::RecordingLayout layout = sampler.has_thermometer()
                                         ? io::RecordingLayout::make(3, {io::Column::kTempC})
                                         : io::RecordingLayout::make(3);
  PartialRecording rec(o.out, layout,
                       {"accelcal capture --device " + o.dev.device, device->describe(),
                        sampler.describe(), std::string("unit: ") + (o.raw ? "counts" : "g"),
                        io::full_scale_comment(sampler.full_scale())},
                       rate);

  InterruptGuard interrupts;
  Progress bar("capture");
  // Stops the capture: the samples so far stay in OUT.partial.
  auto stop = [&](ExitCode code, const std::string& message) {
    bar.finish();
    std::string m = message;
    const std::uint64_t kept = rec.keep();
    if (kept > 0) {
      m += fmt::format("\nkept {} samples ({:g} s) in {}, a valid recording up to that moment",
                       kept, static_cast<double>(kept) * period_s, rec.working_path());
    } else {
      m += "\nno sample arrived: nothing written";
    }
    throw CaptureStop(code, m);
  };

  std::uint64_t n = 0;
  while (n < total) {
    if (InterruptGuard::interrupted()) {
      stop(static_cast<ExitCode>(kExitInterrupted), "capture interrupted");
    }
    Reading r;
    try {
      r = sampler.next();
    } catch (const DeviceFault& e) {
      stop(kExitDevice, e.what());
    }
    if (Expected<void> w = rec.write(r); !w.ok()) {
      stop(kExitDevice, w.error().message());  // a full disk: what reached it stays
    }
    ++n;
    if ((n & 0xff) == 0) bar.update(n, total);
  }
  bar.finish();
  checked_output(rec.commit());
  std::cerr << "capture: " << n << " samples (" << n * period_s << " s at " << rate << " Hz) from "
            << device->describe() << " -> " << io::output_display_name(o.out) << "\n";
  return kExitOk;
}

}  // namespace

Subcommand register_capture(CLI::App& parent) {
  auto o = std::make_shared<CaptureOptions>();
  CLI::App* app = parent.add_subcommand(
      "capture",
      "Record an accelerometer on I2C or SPI (or the simulated one) to a recording CSV.\n"
      "The file is written as OUT.partial while samples arrive and renamed to OUT when the "
      "capture is complete; after a device fault or Ctrl-C, OUT.partial keeps what arrived.\n"
      "Devices: sim, sim:CHIP, CHIP:i2c:/dev/i2c-N[:ADDR], CHIP:spi:/dev/spidevB.C[:HZ], CHIP "
      "one of adxl345 (I2C 0x53), mpu6050 (I2C 0x68), lis3dh (I2C 0x18).");
  add_device_options(app, o->dev);
  app->add_option("--rate", o->rate, "samples per second (the chip takes its nearest rate)")
      ->required();
  app->add_option("--seconds", o->seconds, "how long to record")
      ->check(positive_at_most(7.0 * 24 * 3600, "positive (at most a week)"))
      ->required();
  app->add_option("--out", o->out, "recording CSV to write ('-' for stdout)")->required();
  app->add_flag("--raw", o->raw, "write the chip's counts instead of g");
  app->add_option("--truth", o->truth, "sim: write the simulated sensor's true parameters here");
  return {app, [o] { return run_capture(*o); }};
}

}  // namespace accelcal::tool
