// SPDX-License-Identifier: MIT
#include "device.hpp"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>
#include <vector>

#include "accelcal/drivers/chips.hpp"
#include "accelcal/linux/gpio_data_ready.hpp"
#include "accelcal/linux/host_clock.hpp"
#include "accelcal/linux/i2c_bus.hpp"
#include "accelcal/linux/linux_bus.hpp"
#include "accelcal/linux/spi_bus.hpp"
#include "accelcal/simulation/recording_bus.hpp"
#include "command.hpp"
#include "validators.hpp"

namespace accelcal::tool {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = s.find(sep, start);
    out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

std::optional<ChipId> chip_named(const std::string& name) {
  for (ChipId c : {ChipId::kAdxl345, ChipId::kMpu6050, ChipId::kLis3dh}) {
    if (name == to_string(c)) return c;
  }
  return std::nullopt;
}

// An unsigned integer, 0x.. hex or decimal, the whole string.
std::optional<std::uint64_t> parse_unsigned(const std::string& s) {
  int base = 10;
  std::size_t skip = 0;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    skip = 2;
  }
  std::uint64_t v = 0;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data() + skip, end, v, base);
  if (ec != std::errc() || ptr != end || skip == s.size()) return std::nullopt;
  return v;
}

std::optional<double> parse_seconds(const std::string& s) {
  double v = 0.0;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v) || v < 0.0) return std::nullopt;
  return v;
}

// A driver's message without its "CHIP: " prefix: the device's description
// already names the chip.
std::string without_chip_prefix(const std::string& message) {
  for (ChipId c : {ChipId::kAdxl345, ChipId::kMpu6050, ChipId::kLis3dh}) {
    const std::string prefix = std::string(to_string(c)) + ": ";
    if (message.compare(0, prefix.size(), prefix) == 0) return message.substr(prefix.size());
  }
  return message;
}

std::string hex(unsigned v) {
  static const char* digits = "0123456789ABCDEF";
  std::string s = "0x";
  s += digits[(v >> 4) & 0xF];
  s += digits[v & 0xF];
  return s;
}

// The simulated device: the virtual accelerometer in a hand, behind the
// simulated register map, on virtual time.
class SimulatedDevice final : public SimDevice {
 public:
  SimulatedDevice(const DeviceSpec& spec, const SimOptions& o, double rate_hz)
      : spec_(spec), options_(o), hand_(sensor(), motion(o, rate_hz), o.seed) {
    orientations_ = simulation::six_faces();
    for (const Eigen::Vector3d& u : simulation::sphere_spread(20)) orientations_.push_back(u);
    hand_.place_at(orientations_[0], 0);
    const BusKind kind = BusKind::kI2c;
    chip_ = simulation::make_sim_chip(spec.chip, kind, clock_, hand_);
    if (!chip_) throw ToolError(kExitBadInput, "no simulated " + std::string(to_string(spec.chip)));
    chip_->set_faults(o.faults);
    watched_.emplace(*chip_, simulation::RecordingBus::Keep::kLastStatus);
    driver_.emplace(spec.chip, *watched_, clock_);
    wall_start_ = std::chrono::steady_clock::now();
  }

  Accelerometer& driver() override { return driver_->get(); }
  Clock& clock() override { return clock_; }
  DataReadyLine* data_ready() override { return &chip_->data_ready_line(); }
  std::string describe() const override {
    return "sim:" + std::string(to_string(spec_.chip)) + " (simulated " + to_string(spec_.chip) +
           " on i2c, virtual time)";
  }
  std::string last_error() const override {
    const Status s = watched_->last();
    return s.ok() ? "" : std::string("simulated bus: ") + s.message();
  }
  simulation::HandDevice& hand() override { return hand_; }
  simulation::SimChip& sim_chip() override { return *chip_; }

  void tick() override {
    if (options_.walk) {
      if (hand_.moving()) {
        arrived_ = false;
      } else if (!arrived_) {
        arrived_ = true;
        arrival_s_ = hand_.time();
      } else if (hand_.time() - arrival_s_ >= options_.hold_s) {
        next_ = (next_ + 1) % orientations_.size();
        hand_.move_to(orientations_[next_], static_cast<int>(next_));
      }
    }
    if (options_.realtime) {
      const auto virtual_elapsed = clock_.now();
      const auto wall_elapsed = std::chrono::duration_cast<std::chrono::microseconds>(
          std::chrono::steady_clock::now() - wall_start_);
      if (virtual_elapsed > wall_elapsed)
        std::this_thread::sleep_for(virtual_elapsed - wall_elapsed);
    }
  }

 private:
  static simulation::SensorModel sensor() {
    simulation::SensorModel s = simulation::find_preset("mems-3axis")->sensor;
    s.lsb = 0.0;            // the chip quantises
    s.full_scale = 1000.0;  // and clips at its range
    return s;
  }
  static simulation::MotionModel motion(const SimOptions& o, double rate_hz) {
    simulation::MotionModel m;
    m.placement_error_deg = o.placement_error_deg;
    m.glitch_rate = o.glitch_rate;
    m.tremor_g = o.tremor_g;
    // The chip takes the device's latest sample at each of its own sample
    // times, so the device runs faster than any rate the chip picks nearby.
    m.rate_hz = std::max(100.0, 2.0 * rate_hz);
    return m;
  }

  DeviceSpec spec_;
  SimOptions options_;
  VirtualClock clock_;
  simulation::HandDevice hand_;
  std::unique_ptr<simulation::SimChip> chip_;
  std::optional<simulation::RecordingBus> watched_;
  std::optional<AnyAccelerometer> driver_;
  std::vector<Eigen::Vector3d> orientations_;
  std::size_t next_ = 0;
  bool arrived_ = true;
  double arrival_s_ = 0.0;
  std::chrono::steady_clock::time_point wall_start_;
};

// A chip on a Linux I2C or SPI bus, with an optional data-ready GPIO.
class LinuxDevice final : public Device {
 public:
  LinuxDevice(const DeviceSpec& spec, const std::string& drdy) : spec_(spec) {
    Expected<void> opened;
    if (spec.kind == DeviceSpec::Kind::kI2c) {
      auto bus = std::make_unique<linux_drivers::LinuxI2cBus>();
      opened = bus->open(spec.path, spec.address);
      bus_ = std::move(bus);
    } else {
      auto bus = std::make_unique<linux_drivers::LinuxSpiBus>();
      // Both SPI chips of accelcal use mode 3 (clock idles high).
      opened = bus->open(spec.path, adxl345_reg::kSpiMode, spec.spi_hz);
      bus_ = std::move(bus);
    }
    if (!opened.ok()) throw ToolError(kExitDevice, opened.error().message());
    if (!drdy.empty()) {
      const Expected<linux_drivers::GpioLineSpec> line = linux_drivers::parse_gpio_line_spec(drdy);
      if (!line.ok()) throw ToolError(kExitBadInput, "--drdy " + line.error().message());
      gpio_ = std::make_unique<linux_drivers::GpioDataReady>();
      if (const Expected<void> g = gpio_->open(*line); !g.ok()) {
        throw ToolError(kExitDevice, g.error().message());
      }
    }
    watched_.emplace(*bus_, simulation::RecordingBus::Keep::kLastStatus);
    driver_.emplace(spec.chip, *watched_, linux_drivers::host_clock());
  }

  Accelerometer& driver() override { return driver_->get(); }
  Clock& clock() override { return linux_drivers::host_clock(); }
  DataReadyLine* data_ready() override { return gpio_.get(); }
  std::string describe() const override {
    std::string d = tool::describe(spec_);
    if (gpio_) d += ", data-ready " + gpio_->describe();
    return d;
  }
  std::string last_error() const override {
    std::string e = watched_->last().ok() ? "" : bus_->last_error();
    if (gpio_ && !gpio_->last_error().empty()) {
      e += (e.empty() ? "" : "; ") + gpio_->last_error();
    }
    return e;
  }

 private:
  DeviceSpec spec_;
  std::unique_ptr<linux_drivers::LinuxBus> bus_;
  std::unique_ptr<linux_drivers::GpioDataReady> gpio_;
  std::optional<simulation::RecordingBus> watched_;
  std::optional<AnyAccelerometer> driver_;
};

}  // namespace

std::optional<DeviceSpec> parse_device_spec(const std::string& text, std::string* error) {
  auto fail = [error](std::string why) -> std::optional<DeviceSpec> {
    *error = std::move(why);
    return std::nullopt;
  };
  const std::string chips = "adxl345, mpu6050 or lis3dh";
  const std::vector<std::string> parts = split(text, ':');
  DeviceSpec spec;
  if (parts[0] == "sim") {
    if (parts.size() > 2) return fail("'" + text + "': a simulated device is sim or sim:CHIP");
    if (parts.size() == 2) {
      const auto chip = chip_named(parts[1]);
      if (!chip) return fail("'" + parts[1] + "' is not a chip accelcal knows (" + chips + ")");
      spec.chip = *chip;
    }
    return spec;
  }
  const auto chip = chip_named(parts[0]);
  if (!chip) {
    return fail("'" + text + "': expected sim, sim:CHIP, CHIP:i2c:/dev/i2c-N[:ADDR] or " +
                "CHIP:spi:/dev/spidevB.C[:HZ], CHIP one of " + chips);
  }
  spec.chip = *chip;
  if (parts.size() < 3 || parts.size() > 4 || parts[2].empty()) {
    return fail("'" + text + "': expected " + parts[0] + ":i2c:/dev/i2c-N[:ADDR] or " + parts[0] +
                ":spi:/dev/spidevB.C[:HZ]");
  }
  spec.path = parts[2];
  if (parts[1] == "i2c") {
    spec.kind = DeviceSpec::Kind::kI2c;
    spec.address = default_i2c_address(spec.chip);
    if (parts.size() == 4) {
      const auto a = parse_unsigned(parts[3]);
      if (!a || *a < 0x08 || *a > 0x77) {
        return fail("'" + parts[3] + "' is not a 7-bit I2C address (0x08 to 0x77, e.g. " +
                    hex(default_i2c_address(spec.chip)) + ")");
      }
      spec.address = static_cast<std::uint16_t>(*a);
    }
    return spec;
  }
  if (parts[1] == "spi") {
    if (!has_spi(spec.chip)) {
      return fail("the MPU-6050 has no SPI (its sibling MPU-6000 has): use mpu6050:i2c:...");
    }
    spec.kind = DeviceSpec::Kind::kSpi;
    if (parts.size() == 4) {
      const auto hz = parse_unsigned(parts[3]);
      const std::uint32_t max_hz =
          spec.chip == ChipId::kAdxl345 ? adxl345_reg::kSpiMaxHz : lis3dh_reg::kSpiMaxHz;
      if (!hz || *hz < 1000 || *hz > max_hz) {
        return fail(fmt::format("'{}' is not an SPI clock the {} takes (1000 to {} Hz)", parts[3],
                                to_string(spec.chip), max_hz));
      }
      spec.spi_hz = static_cast<std::uint32_t>(*hz);
    }
    return spec;
  }
  return fail("'" + parts[1] + "' is not a bus: i2c or spi");
}

std::string describe(const DeviceSpec& spec) {
  const std::string chip = to_string(spec.chip);
  switch (spec.kind) {
    case DeviceSpec::Kind::kSim: return "sim:" + chip;
    case DeviceSpec::Kind::kI2c:
      return chip + " on i2c " + spec.path + " address " + hex(spec.address);
    case DeviceSpec::Kind::kSpi:
      return fmt::format("{} on spi {} at {} Hz", chip, spec.path, spec.spi_hz);
  }
  return chip;
}

std::optional<simulation::ChipFaults> parse_sim_faults(const std::string& text,
                                                       std::string* error) {
  simulation::ChipFaults f;
  if (text.empty()) return f;
  for (const std::string& item : split(text, ',')) {
    const std::size_t colon = item.find(':');
    const std::string kind = item.substr(0, colon);
    const std::string value = colon == std::string::npos ? "" : item.substr(colon + 1);
    const auto n = parse_unsigned(value);
    const auto t = parse_seconds(value);
    // A transaction number beyond long (nack:9223372036854775808, 2^63) would
    // wrap to a negative one, which means "never": such a number is refused.
    const bool count = n && *n <= static_cast<std::uint64_t>(std::numeric_limits<long>::max());
    if (kind == "nack" && count) {
      f.nack_from_transaction = static_cast<long>(*n);
    } else if (kind == "nack-burst" && count) {
      f.nack_mid_burst_from = static_cast<long>(*n);
    } else if (kind == "hang" && t) {
      f.hang_at_s = *t;
    } else if (kind == "reset" && t) {
      f.reset_at_s = *t;
    } else if (kind == "drdy-dead" && t) {
      f.drdy_dead_at_s = *t;
    } else if (kind == "stuck" && t) {
      f.stuck_at_s = *t;
    } else if (kind == "identity" && n && *n <= 0xFF) {
      f.wrong_identity = static_cast<int>(*n);
    } else {
      *error = "'" + item +
               "': expected nack:N, nack-burst:N, hang:T, reset:T, drdy-dead:T, stuck:T or "
               "identity:V";
      return std::nullopt;
    }
  }
  return f;
}

std::string device_failure(const Device& device, const std::string& what, const Status& status) {
  std::string m = what + " on " + device.describe() + ": " + without_chip_prefix(status.message()) +
                  " (" + to_string(status.code()) + ")";
  const std::string bus = device.last_error();
  if (!bus.empty()) m += "; " + bus;
  return m;
}

std::unique_ptr<Device> open_device(const DeviceSpec& spec, const std::string& drdy,
                                    const SimOptions& sim, double sim_rate_hz) {
  std::unique_ptr<Device> device;
  if (spec.kind == DeviceSpec::Kind::kSim) {
    if (!drdy.empty()) {
      throw ToolError(kExitBadInput,
                      "--drdy is for hardware: a simulated chip's data-ready line is built in");
    }
    device = std::make_unique<SimulatedDevice>(spec, sim, sim_rate_hz);
  } else {
    device = std::make_unique<LinuxDevice>(spec, drdy);
  }
  Accelerometer& chip = device->driver();
  if (const Status s = chip.probe(); !s.ok()) {
    if (s.code() == StatusCode::kUnavailable && device->last_error().empty()) {
      // The bus worked: the chip answered with another identity.
      const bool silent = chip.identity_read() == 0x00 || chip.identity_read() == 0xFF;
      throw ToolError(kExitDevice,
                      device->describe() + ": the identity register reads " +
                          hex(chip.identity_read()) + ", not the " + to_string(spec.chip) + "'s " +
                          hex(identity_value(spec.chip)) +
                          (silent ? ": nothing answers (an absent SPI chip reads 0x00 or 0xFF): "
                                    "check the wiring and power"
                                  : ": another chip, or the wrong address or chip select") +
                          " (docs/wiring.md, troubleshooting)");
    }
    throw ToolError(kExitDevice, device_failure(*device, "probe", s));
  }
  return device;
}

void add_device_options(CLI::App* app, DeviceOptions& o) {
  app->add_option("--device", o.device,
                  "the device: sim, sim:CHIP, CHIP:i2c:/dev/i2c-N[:ADDR] or "
                  "CHIP:spi:/dev/spidevB.C[:HZ]; CHIP adxl345, mpu6050 or lis3dh")
      ->required();
  app->add_option("--drdy", o.drdy,
                  "data-ready GPIO line CHIP:LINE (e.g. /dev/gpiochip0:17, pinctrl-rp1:17); "
                  "without it the chip's status register is polled");
  app->add_option("--range", o.range, "full scale, +-g: 2, 4, 8 or 16")
      ->check(one_of({"2", "4", "8", "16"}))
      ->capture_default_str();
  app->add_option("--read-mode", o.read_mode,
                  "auto (edges with --drdy, else polling up to 200 Hz, else the FIFO), edge, poll "
                  "or fifo")
      ->check(one_of({"auto", "edge", "poll", "fifo"}))
      ->capture_default_str();
  app->add_option("--seed", o.seed, "sim: random seed (the same seed, the same session)")
      ->capture_default_str();
  app->add_flag("--realtime", o.realtime, "sim: pace the virtual clock like hardware");
  app->add_option(
      "--sim-faults", o.sim_faults,
      "sim: inject faults, e.g. nack:500, nack-burst:N, hang:2.5, reset:3, "
      "drdy-dead:1, stuck:2 (x pinned at full scale), identity:0x00 (N bus transactions, "
      "times in s)");
}

std::unique_ptr<Device> open_device(const DeviceOptions& o, double rate_hz, bool walk,
                                    DeviceSpec* spec_out) {
  std::string why;
  const auto spec = parse_device_spec(o.device, &why);
  if (!spec) throw ToolError(kExitBadInput, "--device " + why);
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw ToolError(kExitBadInput, "--rate must be a positive number of Hz");
  if (spec->kind != DeviceSpec::Kind::kSim && (!o.sim_faults.empty() || o.realtime))
    throw ToolError(kExitBadInput, "--sim-faults and --realtime are for sim devices");
  SimOptions so;
  so.seed = o.seed;
  so.realtime = o.realtime;
  so.walk = walk;
  so.placement_error_deg = o.placement_error_deg;
  so.glitch_rate = o.glitch_rate;
  so.tremor_g = o.tremor_g;
  if (const auto f = parse_sim_faults(o.sim_faults, &why)) {
    so.faults = *f;
  } else {
    throw ToolError(kExitBadInput, "--sim-faults " + why);
  }
  if (spec_out != nullptr) *spec_out = *spec;
  return open_device(*spec, o.drdy, so, rate_hz);
}

}  // namespace accelcal::tool
