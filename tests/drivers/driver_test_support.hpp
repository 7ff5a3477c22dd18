// SPDX-License-Identifier: MIT
// Test support for the chip drivers (tests/drivers): what every driver test
// needs around a driver and its register-level simulated chip.
//
//   RecordingBus      (accelcal/simulation/recording_bus.hpp) records every
//                     transaction the driver makes, for exact-byte checks;
//   rd(), wr()        expected transactions, compared by expect_calls();
//   quiet_sensor(),   a device at rest with (almost) no defects, so readings
//   still_motion()    equal the truth to the chip's rounding;
//   ChipRig           one simulated chip, its driver and the recording bus
//                     between them on one virtual clock;
//   accel_config(), expect_matches_truth(), data_ready_is(), wait_data_ready(),
//   collect_truths(), catch_up(), now_s(), BusName: the helpers every
//                     per-chip test and the conformance suite repeat.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/simulation/recording_bus.hpp"
#include "accelcal/simulation/sim_chip.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"
#include "accelcal/status.hpp"

namespace accelcal {
// Readable parameter names in failure messages.
inline void PrintTo(BusKind kind, std::ostream* os) {
  *os << to_string(kind);
}
}  // namespace accelcal

namespace accelcal::test {

// --- Recording the bus ------------------------------------------------------------

using simulation::BusCall;
using simulation::RecordingBus;

/// An expected read of `n` bytes with first byte `first`.
inline BusCall rd(std::uint8_t first, std::size_t n) {
  BusCall c;
  c.first = first;
  c.n = n;
  return c;
}
/// An expected write of `data` with first byte `first`.
inline BusCall wr(std::uint8_t first, std::vector<std::uint8_t> data) {
  BusCall c;
  c.write = true;
  c.first = first;
  c.n = data.size();
  c.data = std::move(data);
  return c;
}

/// `got` is exactly `want` (see operator== above), and every transaction
/// used the drivers' bus timeout.
inline void expect_calls(const std::vector<BusCall>& got, const std::vector<BusCall>& want) {
  EXPECT_EQ(got, want);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].timeout, kDriverBusTimeout) << "transaction " << i << ": " << got[i];
  }
}

// --- A quiet device -----------------------------------------------------------------

/// Ideal axes (M = I, no bias), white noise `noise_sigma` g, no quantisation
/// and no saturation of its own (the chip quantises and clips).
inline simulation::SensorModel quiet_sensor(double noise_sigma = 1e-4) {
  simulation::SensorModel s;
  s.noise_sigma = noise_sigma;
  s.lsb = 0.0;
  s.full_scale = 100.0;
  return s;
}

/// Held still where it is placed: no placement error, no swing, no hand
/// acceleration, no glitches, at `temp_c`. `rate_hz` should exceed the
/// chip's rate, so each chip sample is a fresh device sample.
inline simulation::MotionModel still_motion(double rate_hz = 2000.0, double temp_c = 25.0) {
  simulation::MotionModel m;
  m.rate_hz = rate_hz;
  m.placement_error_deg = 0.0;
  m.swing_amplitude_deg = 0.0;
  m.hand_accel_g = 0.0;
  m.glitch_rate = 0.0;
  m.temp_start_c = temp_c;
  return m;
}

/// A simulated chip `Sim`, the recording bus on it and the driver `Driver`
/// on the bus, sharing one virtual clock; the device rests with `up` up.
template <class Sim, class Driver>
struct ChipRig {
  ChipRig(BusKind kind, std::uint32_t bus_hz, const simulation::SensorModel& sensor,
          const simulation::MotionModel& motion, const Eigen::Vector3d& up, std::uint64_t seed)
      : device(sensor, motion, seed), sim(kind, clock, device, bus_hz), bus(sim), drv(bus, clock) {
    device.place_at(up, 0);
  }

  VirtualClock clock;
  simulation::HandDevice device;
  Sim sim;
  RecordingBus bus;
  Driver drv;
};

// --- Helpers --------------------------------------------------------------------------

inline AccelConfig accel_config(std::uint8_t range_g = 2, float rate_hz = 100.0F,
                                bool data_ready_interrupt = false, bool fifo = false) {
  AccelConfig c;
  c.range_g = range_g;
  c.rate_hz = rate_hz;
  c.data_ready_interrupt = data_ready_interrupt;
  c.fifo = fifo;
  return c;
}

/// Counts × g_per_count equal the truth within one count (the chip rounds
/// to half of one) plus `extra_g`.
inline void expect_matches_truth(const RawSample& s, const Eigen::Vector3d& truth,
                                 double g_per_count, double extra_g = 0.0) {
  const double tol = g_per_count + extra_g + 1e-12;
  EXPECT_NEAR(static_cast<double>(s.x) * g_per_count, truth.x(), tol) << "x";
  EXPECT_NEAR(static_cast<double>(s.y) * g_per_count, truth.y(), tol) << "y";
  EXPECT_NEAR(static_cast<double>(s.z) * g_per_count, truth.z(), tol) << "z";
}

/// data_ready() succeeds and says `want` (use under ASSERT_TRUE).
inline ::testing::AssertionResult data_ready_is(Accelerometer& drv, bool want) {
  const Result<bool> ready = drv.data_ready();
  if (!ready.ok()) {
    return ::testing::AssertionFailure() << "data_ready(): " << ready.status().message();
  }
  if (*ready != want) return ::testing::AssertionFailure() << "data_ready() says " << *ready;
  return ::testing::AssertionSuccess();
}

/// Polls data_ready() every `poll` until it says yes, at most `max_polls` times.
inline ::testing::AssertionResult wait_data_ready(Accelerometer& drv, Clock& clock,
                                                  std::chrono::microseconds poll, int max_polls) {
  for (int i = 0; i < max_polls; ++i) {
    const Result<bool> ready = drv.data_ready();
    if (!ready.ok()) {
      return ::testing::AssertionFailure() << "data_ready(): " << ready.status().message();
    }
    if (*ready) return ::testing::AssertionSuccess();
    clock.sleep_for(poll);
  }
  return ::testing::AssertionFailure() << "no data after " << max_polls << " polls";
}

/// Lets the simulated chip catch up with the clock without a register
/// access (wait_edge with a zero timeout only runs the sample schedule; an
/// edge it finds is consumed, so use it only where the pin is not watched).
inline void catch_up(simulation::SimChip& sim) {
  (void)sim.data_ready_line().wait_edge(std::chrono::microseconds(0));
}

/// Advances the clock in steps of `step` until the chip has produced
/// `count` more samples, and returns their truths in order.
inline std::vector<Eigen::Vector3d> collect_truths(simulation::SimChip& sim, VirtualClock& clock,
                                                   std::chrono::microseconds step, int count) {
  std::vector<Eigen::Vector3d> truths;
  std::uint64_t seen = sim.samples_produced();
  for (long guard = 0; static_cast<int>(truths.size()) < count; ++guard) {
    if (guard > 10000000L) {
      ADD_FAILURE() << "the chip stopped producing samples";
      break;
    }
    clock.advance(step);
    catch_up(sim);
    const std::uint64_t now = sim.samples_produced();
    EXPECT_LE(now - seen, 1U) << "step too long for the rate";
    if (now != seen) truths.push_back(sim.latest_truth().reading);
    seen = now;
  }
  return truths;
}

/// The clock's time in seconds (fault times are given so).
inline double now_s(Clock& clock) {
  return static_cast<double>(clock.now().count()) * 1e-6;
}

/// Test-name suffix for a bus parameter: "i2c", "spi".
struct BusName {
  std::string operator()(const ::testing::TestParamInfo<BusKind>& info) const {
    return to_string(info.param);
  }
};

}  // namespace accelcal::test
