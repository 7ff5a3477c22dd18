// SPDX-License-Identifier: MIT
// accelcal apply: a calibration applied to a recording, row by row, in
// constant memory; and the calibration JSON <-> firmware blob conversion.
// See docs/howto.md, "apply".
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/axis1.hpp"
#include "accelcal/axis2.hpp"
#include "accelcal/axis3.hpp"
#include "accelcal/blob.hpp"
#include "accelcal/impl/math.hpp"
#include "accelcal/io/calibration_json.hpp"
#include "accelcal/io/csv_writer.hpp"
#include "accelcal/io/errors.hpp"
#include "accelcal/io/input.hpp"
#include "accelcal/io/output.hpp"
#include "accelcal/io/recording.hpp"
#include "accelcal/orientation.hpp"
#include "command.hpp"
#include "progress.hpp"
#include "recording_input.hpp"

namespace accelcal::tool {
namespace {

constexpr double kDeg = accelcal::impl::pi<double>() / 180.0;

struct ApplyOptions {
  std::string cal;
  std::string input;
  std::string out;
  std::string blob;
  InputOptions in;
};

Axis2Params<double> axis2_params(const io::Calibration2& c) {
  return {c.a_x, c.b_x, c.alpha_deg * kDeg, c.a_z, c.b_z, c.beta_deg * kDeg};
}

// JSON -> blob: the parameters a device applies, as IEEE-754 floats.
int write_blob(const io::CalibrationFile& cal, const std::string& path) {
  std::uint8_t buf[kBlobMaxSize];
  Result<std::size_t> n = Status(StatusCode::kInternal, "no axes");
  if (cal.axes == 1) n = encode_blob(Axis1Params<double>{cal.one.a, cal.one.b}, buf, sizeof buf);
  if (cal.axes == 2) n = encode_blob(axis2_params(cal.two), buf, sizeof buf);
  if (cal.axes == 3) {
    n = encode_blob(Axis3Correction<double>{cal.three.correction, cal.three.bias}, buf, sizeof buf);
  }
  if (!n.ok())
    throw ToolError(kExitBadInput, "cannot encode the calibration as a blob: " +
                                       std::string(n.status().message()));
  checked_output(
      io::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(buf), *n)));
  std::cerr << "apply: wrote a " << *n << "-byte " << cal.axes << "-axis blob to "
            << io::output_display_name(path) << "\n";
  return kExitOk;
}

// Why apply cannot use a calibration, or "": what the file reader checks,
// and that the model can be inverted.
std::string unusable(const io::CalibrationFile& cal) {
  if (std::string problem = io::calibration_problem(cal); !problem.empty()) return problem;
  if (cal.axes == 1) {
    const Status s = validate(Axis1Params<double>{cal.one.a, cal.one.b});
    if (!s.ok()) return s.message();
  }
  if (cal.axes == 2) {
    const auto inv = Axis2Inverse<double>::create(axis2_params(cal.two));
    if (!inv.ok()) return inv.status().message();
  }
  return "";
}

// Blob -> JSON: the blob holds parameters only, so the uncertainties are
// unknown (written as 0) and the method says where the file came from.
int read_blob(const std::string& blob_path, const std::string& out) {
  const std::string bytes = checked_input(io::read_whole_file(blob_path));
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const Result<BlobInfo> info = inspect_blob(data, bytes.size());
  const std::string name = io::input_display_name(blob_path);
  if (!info.ok())
    throw ToolError(kExitBadInput,
                    name + ": not a valid accelcal blob (" + info.status().message() + ")");
  if (info->size != bytes.size())
    throw ToolError(kExitBadInput,
                    fmt::format("{}: {} bytes after the blob", name, bytes.size() - info->size));
  io::CalibrationFile cal;
  cal.axes = info->axes;
  cal.method = "from-blob";
  cal.extra["blob"] = {{"source", name},
                       {"version", info->version},
                       {"note", "the blob holds float parameters only: uncertainties unknown"}};
  if (cal.axes == 1) {
    const auto p = decode_axis1_blob(data, bytes.size());
    if (!p.ok()) throw ToolError(kExitBadInput, name + ": " + p.status().message());
    cal.one.a = p->a;
    cal.one.b = p->b;
  } else if (cal.axes == 2) {
    const auto p = decode_axis2_blob(data, bytes.size());
    if (!p.ok()) throw ToolError(kExitBadInput, name + ": " + p.status().message());
    cal.two.a_x = p->a_x;
    cal.two.b_x = p->b_x;
    cal.two.alpha_deg = static_cast<double>(p->alpha) / kDeg;
    cal.two.a_z = p->a_z;
    cal.two.b_z = p->b_z;
    cal.two.beta_deg = static_cast<double>(p->beta) / kDeg;
  } else {
    const auto c = decode_axis3_blob(data, bytes.size());
    if (!c.ok()) throw ToolError(kExitBadInput, name + ": " + c.status().message());
    cal.three.correction = c->C.cast<double>();
    cal.three.bias = c->b.cast<double>();
    const Result<Axis3Params<double>> p =
        axis3_params_from_correction(Axis3Correction<double>{cal.three.correction, cal.three.bias});
    if (!p.ok()) throw ToolError(kExitBadInput, name + ": " + p.status().message());
    cal.three.scale = axis3_scale(*p);
  }
  // A blob's CRC only says it arrived as written: what it holds must still
  // be a calibration apply can use (not a = 0 nor a negative scale).
  if (const std::string problem = unusable(cal); !problem.empty()) {
    throw ToolError(kExitBadInput, name + ": the blob holds no usable calibration: " + problem);
  }
  checked_output(io::write_calibration(out, cal));
  return kExitOk;
}

// A row the calibration cannot turn into a finite calibrated reading (it
// overflows, or the drift-corrected value is not finite): the input or the
// calibration is out of range. Nothing is written (the output is committed
// only at the end).
[[noreturn]] void not_a_reading(const io::RecordingReader& reader, const std::string& why) {
  throw ToolError(kExitBadInput,
                  fmt::format("{}:{}: this reading does not calibrate to a finite value ({}): the "
                              "reading or the calibration is out of range",
                              reader.source(), reader.line(), why));
}

// What apply met among the rows, for the warnings after them.
struct ApplyCounts {
  std::size_t clamped = 0, undefined = 0, no_temp = 0, pinned = 0;
};

std::vector<std::string> apply_columns(int axes) {
  if (axes == 3) return {"t", "gx", "gy", "gz", "roll_deg", "pitch_deg", "theta_deg", "phi_deg"};
  if (axes == 2) return {"t", "gx", "gz", "phi_deg"};
  return {"t", "gx", "alpha_deg"};
}

// t as read; g to 0.1 µg and angles to 1e-5 degree (far below any
// accelerometer's noise), which formats several times faster.
std::vector<int> apply_decimals(const std::vector<std::string>& columns) {
  std::vector<int> decimals(columns.size(), 7);
  decimals[0] = -1;
  for (std::size_t i = 1; i < columns.size(); ++i)
    if (columns[i].size() > 4 && columns[i].compare(columns[i].size() - 4, 4, "_deg") == 0)
      decimals[i] = 5;
  return decimals;
}

// One row at a time: the calibrated reading and its angles.
class RowCorrector {
 public:
  RowCorrector(const io::CalibrationFile& cal, int axes)
      : axes_(axes),
        p1_{cal.one.a, cal.one.b},
        inv2_(Axis2Inverse<double>::create(axis2_params(cal.two))),
        c3_{cal.three.correction, cal.three.bias},
        drift_(io::bias_drift(cal)) {}

  /// A fitted bias drift is removed at the row's temp_c; a row without one
  /// is corrected with the bias at the reference temperature, and counted.
  void remove_drift(io::Sample& s, ApplyCounts& counts) const {
    if (!drift_) return;
    if (!std::isfinite(s.temp_c)) {
      ++counts.no_temp;
      return;
    }
    const Eigen::Vector3d r = drift_->remove(
        Eigen::Vector3d(s.ax, std::isfinite(s.ay) ? s.ay : 0.0, std::isfinite(s.az) ? s.az : 0.0),
        s.temp_c);
    s.ax = r.x();
    if (axes_ == 3) s.ay = r.y();
    if (axes_ >= 2) s.az = r.z();
  }

  void write(const io::RecordingReader& reader, io::CsvWriter& writer, const io::Sample& s,
             ApplyCounts& counts) const {
    if (axes_ == 1) {
      const Result<Axis1Angle<double>> a = invert_axis1(p1_, s.ax);
      if (!a.ok()) not_a_reading(reader, a.status().message());
      if (!std::isfinite(a->g)) not_a_reading(reader, "the corrected reading overflows");
      counts.clamped += a->clamped ? 1 : 0;
      checked_output(writer.row({s.t, a->g, a->alpha / kDeg}));
    } else if (axes_ == 2) {
      const Result<Axis2Angle<double>> a = inv2_->invert(s.ax, s.az);
      if (!a.ok()) not_a_reading(reader, a.status().message());
      if (!std::isfinite(a->gx) || !std::isfinite(a->gz)) {
        not_a_reading(reader, "the corrected reading overflows");
      }
      checked_output(writer.row({s.t, a->gx, a->gz, a->phi / kDeg}));
    } else {
      write_3axis(reader, writer, s, counts);
    }
  }

  const std::optional<io::BiasDrift>& drift() const { return drift_; }

 private:
  void write_3axis(const io::RecordingReader& reader, io::CsvWriter& writer, const io::Sample& s,
                   ApplyCounts& counts) const {
    const Result<Vector3<double>> g = correct_axis3(c3_, Vector3<double>(s.ax, s.ay, s.az));
    if (!g.ok() || !g->allFinite()) {
      not_a_reading(reader, g.ok() ? "the corrected reading overflows" : g.status().message());
    }
    const auto sph = spherical_from_gravity(*g);
    const auto rp = roll_pitch_from_gravity(*g);
    // A zero vector has no direction: angles 0, counted in a warning.
    if (!sph.ok() || !rp.ok()) ++counts.undefined;
    const double row[8] = {s.t,
                           (*g)(0),
                           (*g)(1),
                           (*g)(2),
                           rp.ok() ? rp->roll / kDeg : 0.0,
                           rp.ok() ? rp->pitch / kDeg : 0.0,
                           sph.ok() ? sph->theta / kDeg : 0.0,
                           sph.ok() ? sph->phi / kDeg : 0.0};
    checked_output(writer.row(row, 8));
  }

  int axes_;
  Axis1Params<double> p1_;
  Result<Axis2Inverse<double>> inv2_;
  Axis3Correction<double> c3_;
  std::optional<io::BiasDrift> drift_;
};

void print_apply_warnings(const ApplyCounts& c, const std::optional<io::FullScale>& full_scale,
                          const std::optional<io::BiasDrift>& drift) {
  if (c.no_temp > 0)
    std::cerr << "warning: " << c.no_temp << " rows have no temp_c: the calibration's bias drift "
              << "was not applied to them (bias at " << drift->reference_c << " C used)\n";
  if (c.pinned > 0) {
    std::cerr << "warning: " << c.pinned << " rows read at the recording's full scale ("
              << full_scale->low << " .. " << full_scale->high
              << "): what they calibrate to is a bound, not a measurement\n";
  }
  if (c.clamped > 0)
    std::cerr << "warning: " << c.clamped
              << " readings beyond +-1 g were clamped (alpha 0 or 180)\n";
  if (c.undefined > 0)
    std::cerr << "warning: " << c.undefined
              << " readings calibrate to a zero vector: their angles are undefined, written as 0\n";
}

// The recording's rows, calibrated, into --out.
int apply_recording(const io::CalibrationFile& cal, const ApplyOptions& o) {
  io::RecordingReader reader = open_input_reader(o.input, o.in);
  for (const std::string& w : reader.warnings()) std::cerr << "warning: " << w << "\n";
  const std::size_t header_warnings = reader.warnings().size();
  const int axes = reader.layout().axes;
  require_same_axes(axes, reader.source(), cal.axes, o.cal);
  // Everything that can be refused is checked before the output exists.
  if (const std::string problem = unusable(cal); !problem.empty())
    throw ToolError(kExitBadInput, o.cal + ": " + problem);
  const RowCorrector corrector(cal, axes);
  const std::vector<std::string> columns = apply_columns(axes);
  io::AtomicOutput out = checked_output(io::AtomicOutput::open(o.out));
  io::CsvWriter writer(out, columns, {"accelcal apply --cal " + o.cal});
  writer.set_decimals(apply_decimals(columns));
  ApplyCounts counts;
  const std::optional<io::FullScale> full_scale = reader.full_scale();
  io::Sample s;
  Progress bar("apply");
  std::uint64_t rows = 0;
  while (checked_input(reader.next(s))) {
    if ((++rows & 0xffff) == 0) bar.update(reader.bytes_consumed(), reader.size_hint());
    if (full_scale && (full_scale->saturated(s.ax) || (axes == 3 && full_scale->saturated(s.ay)) ||
                       (axes >= 2 && full_scale->saturated(s.az)))) {
      ++counts.pinned;
    }
    corrector.remove_drift(s, counts);
    corrector.write(reader, writer, s, counts);
  }
  checked_output(out.commit());
  bar.finish();
  // Those the reader met among the rows (a full-scale comment after the header).
  for (std::size_t i = header_warnings; i < reader.warnings().size(); ++i)
    std::cerr << "warning: " << reader.warnings()[i] << "\n";
  print_apply_warnings(counts, full_scale, corrector.drift());
  return kExitOk;
}

int run_apply(const ApplyOptions& o) {
  if (!o.blob.empty() && o.cal.empty()) {
    if (o.out.empty()) throw ToolError(kExitBadInput, "--blob IN.bin needs --out CAL.json");
    if (!o.input.empty())
      throw ToolError(kExitBadInput, "--blob without --cal converts a blob; --input is not used");
    return read_blob(o.blob, o.out);
  }
  if (o.cal.empty()) throw ToolError(kExitBadInput, "--cal CAL.json is required");
  const io::CalibrationFile cal = checked_input(io::read_calibration(o.cal));
  if (!o.blob.empty()) {
    if (!o.input.empty() || !o.out.empty())
      throw ToolError(kExitBadInput, "--cal with --blob writes the blob only; drop --input/--out");
    return write_blob(cal, o.blob);
  }
  if (o.input.empty() || o.out.empty())
    throw ToolError(kExitBadInput, "--input REC.csv and --out OUT.csv are required");
  return apply_recording(cal, o);
}

}  // namespace

Subcommand register_apply(CLI::App& parent) {
  auto o = std::make_shared<ApplyOptions>();
  CLI::App* app = parent.add_subcommand(
      "apply",
      "Apply a calibration to a recording: calibrated readings in g and angles from gravity "
      "(3-axis: roll, pitch, theta, phi; 2-axis: phi; 1-axis: alpha), one row per input row.\n"
      "With --blob: convert a calibration JSON to the firmware blob (--cal CAL.json --blob "
      "OUT.bin) or back (--blob IN.bin --out CAL.json).");
  app->add_option("--cal", o->cal, "calibration JSON");
  app->add_option("--input", o->input, "recording CSV ('-' for stdin)");
  app->add_option("--out", o->out, "output CSV, or the JSON when converting a blob ('-': stdout)");
  app->add_option("--blob", o->blob, "firmware blob to write (with --cal) or read (without)");
  add_input_options(app, o->in);
  return {app, [o] { return run_apply(*o); }};
}

}  // namespace accelcal::tool
