// SPDX-License-Identifier: MIT
#include "accelcal/simulation/sim_chip.hpp"

#include <algorithm>
#include <cmath>

#include "accelcal/try.hpp"

namespace accelcal::simulation {

// The chip's interrupt pin on virtual time. Level-triggered chips keep the
// pin high until the data are read, so a reader that misses an edge sees no
// new one: the simulation keeps that trap, as the silicon does.
class SimChip::Line final : public DataReadyLine {
 public:
  explicit Line(SimChip& chip) : chip_(chip) {}

  Status wait_edge(std::chrono::microseconds timeout) noexcept override {
    chip_.catch_up();
    const std::chrono::microseconds end = clock_detail::saturating_add(chip_.clock_.now(), timeout);
    for (;;) {
      if (chip_.pending_edges_ > 0) {
        --chip_.pending_edges_;
        return Status::Ok();
      }
      const double next = chip_.next_sample_s_;
      const auto now = chip_.clock_.now();
      if (now >= end) break;
      if (next < 0.0) {
        chip_.clock_.advance(end - now);
        break;
      }
      const auto next_us = std::chrono::microseconds(static_cast<long long>(std::ceil(next * 1e6)));
      if (next_us > end) {
        chip_.clock_.advance(end - now);
        break;
      }
      // At least one microsecond, so a schedule on the current instant moves on.
      chip_.clock_.advance(std::max(next_us - now, std::chrono::microseconds(1)));
      chip_.catch_up();
    }
    chip_.catch_up();
    return Status(StatusCode::kDeadlineExceeded, "no data-ready edge in time (simulated chip)");
  }

 private:
  SimChip& chip_;
};

SimChip::SimChip(BusKind kind, VirtualClock& clock, HandDevice& device, std::uint32_t bus_hz)
    : kind_(kind),
      clock_(clock),
      device_(device),
      bus_hz_(bus_hz == 0 ? 1 : bus_hz),
      line_(std::make_unique<Line>(*this)) {}

SimChip::~SimChip() = default;

DataReadyLine& SimChip::data_ready_line() noexcept {
  return *line_;
}

std::string SimChip::describe() const {
  return std::string("sim ") + to_string(chip()) + " (" + to_string(kind_) + ")";
}

double SimChip::now_s() const noexcept {
  return static_cast<double>(clock_.now().count()) * 1e-6;
}

std::int32_t SimChip::to_counts(double g, double g_per_count, std::int32_t limit_counts) noexcept {
  const double c = std::nearbyint(g / g_per_count);
  if (!(c < static_cast<double>(limit_counts))) return limit_counts;  // NaN saturates high
  if (c < -static_cast<double>(limit_counts) - 1.0) return -limit_counts - 1;
  return static_cast<std::int32_t>(c);
}

bool SimChip::pin_high() const noexcept {
  if (faults_.drdy_dead_at_s >= 0.0 && now_s() >= faults_.drdy_dead_at_s) return false;
  return data_ready_pin();
}

void SimChip::restart_schedule() noexcept {
  const double period = sample_period_s();
  scheduled_period_s_ = period;
  next_sample_s_ = period > 0.0 ? now_s() + period : -1.0;
}

void SimChip::catch_up() noexcept {
  const double now = now_s();
  if (faults_.reset_at_s >= 0.0 && !reset_done_ && now >= faults_.reset_at_s) {
    reset_done_ = true;
    power_on_reset();
    next_sample_s_ = -1.0;
  }
  if (sample_period_s() != scheduled_period_s_) restart_schedule();
  while (next_sample_s_ >= 0.0 && next_sample_s_ <= now) {
    // The device's latest sample at the chip's sample time.
    while (device_.time() <= next_sample_s_) truth_ = device_.next();
    Eigen::Vector3d reading = truth_.reading;
    // Stiction: the x proof mass held at its stop reads beyond any range,
    // which the chip's clipping turns into its full scale.
    if (faults_.stuck_at_s >= 0.0 && next_sample_s_ >= faults_.stuck_at_s) reading.x() = 1e3;
    on_sample(reading, truth_.temp_c);
    ++produced_;
    update_pin();
    next_sample_s_ += scheduled_period_s_;
  }
  update_pin();
}

void SimChip::update_pin() noexcept {
  const bool high = pin_high();
  if (high && !pin_was_high_) ++pending_edges_;
  pin_was_high_ = high;
}

void SimChip::advance_bus_time(std::size_t bytes) noexcept {
  // I2C: 9 clocks a byte plus start/stop and the slave address; SPI: 8 clocks.
  const double clocks = kind_ == BusKind::kI2c ? 9.0 * static_cast<double>(bytes + 2) + 2.0
                                               : 8.0 * static_cast<double>(bytes + 1);
  const auto us = static_cast<long long>(std::ceil(clocks * 1e6 / static_cast<double>(bus_hz_)));
  clock_.advance(std::chrono::microseconds(std::max(us, 1LL)));
}

Status SimChip::begin(std::chrono::microseconds timeout, std::size_t bytes) noexcept {
  ++transactions_;
  catch_up();
  if (faults_.hang_at_s >= 0.0 && now_s() >= faults_.hang_at_s) {
    clock_.advance(timeout.count() > 0 ? timeout : std::chrono::microseconds(1000));
    return Status(StatusCode::kDeadlineExceeded, "bus hangs (simulated fault)");
  }
  advance_bus_time(bytes);
  return Status::Ok();
}

Status SimChip::do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                                  std::chrono::microseconds timeout) noexcept {
  const long index = transactions_;
  ACCELCAL_TRY(begin(timeout, n));
  const bool dead = faults_.nack_from_transaction >= 0 && index >= faults_.nack_from_transaction;
  const bool cut =
      n > 1 && faults_.nack_mid_burst_from >= 0 && index >= faults_.nack_mid_burst_from;
  if (dead && kind_ == BusKind::kI2c) {
    return Status(StatusCode::kUnavailable, "no ACK (simulated fault)");
  }
  const Access access = decode(first, true, n);
  std::uint8_t reg = access.reg;
  for (std::size_t i = 0; i < n; ++i) {
    if (dead || (cut && i > 0)) {
      if (kind_ == BusKind::kI2c)
        return Status(StatusCode::kUnavailable, "no ACK mid-burst (simulated fault)");
      out[i] = 0xFF;
      continue;
    }
    std::uint8_t value = read_reg(reg);
    if (reg == identity_register() && faults_.wrong_identity >= 0) {
      value = static_cast<std::uint8_t>(faults_.wrong_identity);
    }
    out[i] = value;
    if (access.increment) reg = next_reg(reg);
  }
  update_pin();
  return Status::Ok();
}

Status SimChip::do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                                   std::chrono::microseconds timeout) noexcept {
  const long index = transactions_;
  ACCELCAL_TRY(begin(timeout, n));
  if (faults_.nack_from_transaction >= 0 && index >= faults_.nack_from_transaction) {
    if (kind_ == BusKind::kI2c) return Status(StatusCode::kUnavailable, "no ACK (simulated fault)");
    return Status::Ok();  // SPI: the bytes go nowhere, and nobody can tell
  }
  const Access access = decode(first, false, n);
  std::uint8_t reg = access.reg;
  for (std::size_t i = 0; i < n; ++i) {
    write_reg(reg, data[i]);
    if (access.increment) reg = next_reg(reg);
  }
  if (sample_period_s() != scheduled_period_s_) restart_schedule();
  update_pin();
  return Status::Ok();
}

}  // namespace accelcal::simulation
