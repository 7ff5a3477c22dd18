// SPDX-License-Identifier: MIT
// One conformance suite for every driver on every bus it has: the promises
// of accelcal::Accelerometer (include/accelcal/drivers/accelerometer.hpp),
// checked identically for each (chip, bus) pair through the interface only,
// against the register-level simulated chip make_sim_chip() builds. What a
// chip does beyond the interface (exact bytes, its own quirks, its rate
// table) belongs to its own test file.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/adxl345.hpp"
#include "accelcal/drivers/chips.hpp"
#include "accelcal/drivers/lis3dh.hpp"
#include "accelcal/drivers/mpu6050.hpp"
#include "accelcal/simulation/sim_chip.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"
#include "driver_test_support.hpp"

namespace {

using accelcal::Accelerometer;
using accelcal::BusKind;
using accelcal::ChipId;
using accelcal::Clock;
using accelcal::kDriverBusTimeout;
using accelcal::RawSample;
using accelcal::RegisterBus;
using accelcal::Result;
using accelcal::SelfTestReport;
using accelcal::Status;
using accelcal::StatusCode;
using accelcal::VirtualClock;
using accelcal::simulation::ChipFaults;
using accelcal::simulation::HandDevice;
using accelcal::simulation::SimChip;
using accelcal::test::accel_config;
using accelcal::test::BusCall;
using accelcal::test::collect_truths;
using accelcal::test::data_ready_is;
using accelcal::test::expect_matches_truth;
using accelcal::test::now_s;
using accelcal::test::quiet_sensor;
using accelcal::test::RecordingBus;
using accelcal::test::still_motion;
using std::chrono::microseconds;
using std::chrono::milliseconds;

// --- The pairs ------------------------------------------------------------------

struct Target {
  ChipId chip;
  BusKind bus;
};

std::ostream& operator<<(std::ostream& os, const Target& t) {
  return os << accelcal::to_string(t.chip) << " (" << accelcal::to_string(t.bus) << ")";
}

/// Every (chip, bus) pair accelcal has (the MPU-6050 has no SPI).
const Target kTargets[] = {
    {ChipId::kAdxl345, BusKind::kI2c}, {ChipId::kAdxl345, BusKind::kSpi},
    {ChipId::kMpu6050, BusKind::kI2c}, {ChipId::kLis3dh, BusKind::kI2c},
    {ChipId::kLis3dh, BusKind::kSpi},
};

std::string target_name(const ::testing::TestParamInfo<Target>& info) {
  return std::string(accelcal::to_string(info.param.chip)) + "_" +
         accelcal::to_string(info.param.bus);
}

/// The data sheet's identity value (what probe() must find).
// --- The rig ---------------------------------------------------------------------

SimChip& require(const std::unique_ptr<SimChip>& sim) {
  if (!sim) {
    std::cerr << "make_sim_chip() has no chip for this target\n";
    std::abort();
  }
  return *sim;
}

constexpr double kNoise = 1e-4;

/// The simulated chip of a target (from make_sim_chip), a recording bus on
/// it and the target's driver on the bus; the device rests with `up` up.
struct Rig {
  explicit Rig(const Target& t, const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(),
               double noise = kNoise, double temp_c = 25.0, double gain = 1.0)
      : device(sensor(noise, gain), still_motion(4000.0, temp_c), 2024),
        sim(accelcal::simulation::make_sim_chip(t.chip, t.bus, clock, device)),
        bus(require(sim)),
        any(t.chip, bus, clock),
        drv(any.get()) {
    device.place_at(up, 0);
  }

  /// One sample period at the configured rate.
  microseconds period() const {
    return microseconds(static_cast<long long>(std::lround(1e6 / drv.rate_hz())));
  }
  /// Waits (polling data_ready() at an eighth of the period) for a sample.
  ::testing::AssertionResult wait_fresh() {
    return accelcal::test::wait_data_ready(drv, clock, period() / 8, 100);
  }
  void set_faults(const ChipFaults& f) { sim->set_faults(f); }
  /// A quiet sensor whose readings are `gain` times the truth.
  static accelcal::simulation::SensorModel sensor(double noise, double gain) {
    accelcal::simulation::SensorModel s = quiet_sensor(noise);
    s.M *= gain;
    return s;
  }

  VirtualClock clock;
  HandDevice device;
  std::unique_ptr<SimChip> sim;
  RecordingBus bus;
  accelcal::AnyAccelerometer any;
  Accelerometer& drv;
};

class Conformance : public ::testing::TestWithParam<Target> {};

INSTANTIATE_TEST_SUITE_P(Drivers, Conformance, ::testing::ValuesIn(kTargets), target_name);

#define ASSERT_OK(expr)                                           \
  do {                                                            \
    const Status status_ = (expr);                                \
    ASSERT_TRUE(status_.ok()) << #expr ": " << status_.message(); \
  } while (0)

// --- Identity --------------------------------------------------------------------

TEST_P(Conformance, ProbeFindsTheIdentity) {
  Rig rig(GetParam());
  EXPECT_EQ(rig.drv.chip(), GetParam().chip);
  EXPECT_EQ(rig.drv.identity_read(), 0) << "0 before any probe";
  ASSERT_OK(rig.drv.probe());
  EXPECT_EQ(rig.drv.identity_read(), identity_value(GetParam().chip));
}

TEST_P(Conformance, WrongIdentityIsUnavailable) {
  Rig rig(GetParam());
  ChipFaults f;
  f.wrong_identity = 0x5A;
  rig.set_faults(f);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0x5A);
  rig.set_faults(ChipFaults{});
  ASSERT_OK(rig.drv.probe());
  EXPECT_EQ(rig.drv.identity_read(), identity_value(GetParam().chip));
}

// --- Before configure() ----------------------------------------------------------

TEST_P(Conformance, CallsBeforeConfigureAreFailedPrecondition) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.probe());
  RawSample s;
  RawSample buf[4];
  SelfTestReport report;
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.g_per_count(), 0.0);
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
  EXPECT_EQ(rig.drv.output_limits().lowest, 0);
  EXPECT_EQ(rig.drv.output_limits().highest, 0);
  EXPECT_GT(rig.drv.fifo_capacity(), 0U) << "known without configure()";
}

// --- Ranges, orientations, truth -----------------------------------------------

TEST_P(Conformance, EveryRangeReadsTheTruthInEveryOrientation) {
  for (std::uint8_t range : {2, 4, 8, 16}) {
    for (const Eigen::Vector3d& up : accelcal::simulation::six_faces()) {
      SCOPED_TRACE(::testing::Message() << "±" << int{range} << " g, up = " << up.transpose());
      Rig rig(GetParam(), up);
      ASSERT_OK(rig.drv.configure(accel_config(range, 100.0F)));
      EXPECT_EQ(rig.drv.range_g(), range);
      const double gpc = rig.drv.g_per_count();
      ASSERT_GT(gpc, 0.0);
      // The range must be reachable in counts (a 16-bit RawSample).
      EXPECT_LE(static_cast<double>(range) / gpc, 32768.0 + 1e-9);
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(rig.wait_fresh());
        RawSample s;
        ASSERT_OK(rig.drv.read(&s));
        // One count (the chip rounds to half of one) plus the noise; the
        // truth is the device sample behind the chip's latest output.
        expect_matches_truth(s, rig.sim->latest_truth().reading, gpc, 3.0 * kNoise);
        // And it is the asked-for orientation: 1 g along `up`.
        const Eigen::Vector3d g(s.x * gpc, s.y * gpc, s.z * gpc);
        EXPECT_NEAR(g.dot(up), 1.0, gpc + 0.01);
      }
    }
  }
}

// An acceleration beyond the range reads at the output limits, and a reading
// within the range is not taken for saturated: what capture, guide and
// calibrate rely on to reject pinned poses.
TEST_P(Conformance, OutputLimitsAreWhereReadingsPin) {
  for (std::uint8_t range : {2, 4, 8, 16}) {
    for (const Eigen::Vector3d& up : accelcal::simulation::six_faces()) {
      SCOPED_TRACE(::testing::Message() << "±" << int{range} << " g, up = " << up.transpose());
      // 1.5 times the range along `up`.
      Rig rig(GetParam(), up, kNoise, 25.0, 1.5 * range);
      ASSERT_OK(rig.drv.configure(accel_config(range, 100.0F)));
      const accelcal::OutputLimits lim = rig.drv.output_limits();
      const double gpc = rig.drv.g_per_count();
      // The data sheet's full scale, to a count, within the converter.
      EXPECT_NEAR(lim.highest * gpc, range, gpc + 1e-9);
      EXPECT_NEAR(lim.lowest * gpc, -range, gpc + 1e-9);
      ASSERT_TRUE(rig.wait_fresh());
      RawSample s;
      ASSERT_OK(rig.drv.read(&s));
      const std::int16_t c[3] = {s.x, s.y, s.z};
      for (int a = 0; a < 3; ++a) {
        if (up[a] > 0.5) {
          EXPECT_TRUE(lim.saturated(c[a])) << c[a] << " of " << lim.highest;
          EXPECT_GE(c[a], lim.highest);
        } else if (up[a] < -0.5) {
          EXPECT_TRUE(lim.saturated(c[a])) << c[a] << " of " << lim.lowest;
          EXPECT_LE(c[a], lim.lowest);
        } else {
          EXPECT_FALSE(lim.saturated(c[a])) << c[a];
        }
      }
    }
    // Just inside the range on every axis: nothing saturated.
    Rig rig(GetParam(), Eigen::Vector3d(1.0, -1.0, 1.0).normalized(), kNoise, 25.0,
            0.97 * range * std::sqrt(3.0));
    ASSERT_OK(rig.drv.configure(accel_config(range, 100.0F)));
    ASSERT_TRUE(rig.wait_fresh());
    RawSample s;
    ASSERT_OK(rig.drv.read(&s));
    const accelcal::OutputLimits lim = rig.drv.output_limits();
    EXPECT_FALSE(lim.saturated(s.x) || lim.saturated(s.y) || lim.saturated(s.z))
        << s.x << " " << s.y << " " << s.z << " of " << lim.lowest << ".." << lim.highest;
  }
}

TEST(OutputLimits, FromBitsAndFullScale) {
  using accelcal::output_limits_of;
  // ADXL345 full resolution (256 LSB/g): 10 bits at ±2 g, 13 at ±16 g.
  EXPECT_EQ(output_limits_of(10, 512).lowest, -512);
  EXPECT_EQ(output_limits_of(10, 512).highest, 511);
  EXPECT_EQ(output_limits_of(13, 4096).highest, 4095);
  // LIS3DH high resolution: the range, not the 12 bits, at 1 and 12 mg/digit.
  EXPECT_EQ(output_limits_of(12, 2000).highest, 2000);
  EXPECT_EQ(output_limits_of(12, 2000).lowest, -2000);
  EXPECT_EQ(output_limits_of(12, 1333).highest, 1333);
  // The table behind that: range / sensitivity, rounded down.
  for (std::size_t fs = 0; fs < accelcal::lis3dh_reg::kRangeCount; ++fs) {
    EXPECT_EQ(accelcal::lis3dh_reg::kHrFullScaleCounts[fs],
              static_cast<int>(std::floor(accelcal::lis3dh_reg::kRangesG[fs] /
                                              (accelcal::lis3dh_reg::kHrSensitivityMg[fs] * 1e-3) +
                                          1e-6)));
  }
  // MPU-6050: 16 bits, filled by every range; a larger full scale clips at the codes.
  EXPECT_EQ(output_limits_of(16, 32768).lowest, -32768);
  EXPECT_EQ(output_limits_of(16, 32768).highest, 32767);
  EXPECT_EQ(output_limits_of(10, 100000).highest, 511);
  // Nothing to say without a full scale or with absurd bits.
  EXPECT_FALSE(output_limits_of(16, 0).saturated(32767));
  EXPECT_FALSE(output_limits_of(17, 2).saturated(1));
  static_assert(output_limits_of(10, 512).highest == 511, "usable in constexpr");
}

// --- Rates -----------------------------------------------------------------------

TEST_P(Conformance, RateMapsNearAndSamplesArriveAtIt) {
  for (float asked : {25.0F, 100.0F, 400.0F, 1000.0F}) {
    SCOPED_TRACE(asked);
    Rig rig(GetParam());
    ASSERT_OK(rig.drv.configure(accel_config(2, asked, /*data_ready_interrupt=*/true)));
    const float got = rig.drv.rate_hz();
    EXPECT_GE(got, asked / 1.5F);
    EXPECT_LE(got, asked * 1.5F);
    // Count edges (one per sample, each read) over two virtual seconds.
    accelcal::DataReadyLine& line = rig.sim->data_ready_line();
    const std::uint64_t produced0 = rig.sim->samples_produced();
    const microseconds end = rig.clock.now() + std::chrono::seconds(2);
    long edges = 0;
    while (rig.clock.now() < end) {
      ASSERT_OK(line.wait_edge(4 * rig.period()));
      RawSample s;
      ASSERT_OK(rig.drv.read(&s));
      ++edges;
    }
    const double expected = 2.0 * static_cast<double>(got);
    EXPECT_NEAR(static_cast<double>(edges), expected, 2.0);
    EXPECT_NEAR(static_cast<double>(rig.sim->samples_produced() - produced0), expected, 2.0);
  }
}

TEST_P(Conformance, AbsurdRatesAndRangesAreInvalidArgument) {
  Rig rig(GetParam());
  for (float rate :
       {0.0F, -100.0F, 1e-3F, 1e6F, std::numeric_limits<float>::quiet_NaN(),
        std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()}) {
    SCOPED_TRACE(rate);
    EXPECT_EQ(rig.drv.configure(accel_config(2, rate)).code(), StatusCode::kInvalidArgument);
  }
  for (std::uint8_t range : {0, 1, 3, 5, 12, 32, 255}) {
    SCOPED_TRACE(static_cast<int>(range));
    EXPECT_EQ(rig.drv.configure(accel_config(range, 100.0F)).code(), StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F) << "still unconfigured";
  EXPECT_EQ(rig.drv.g_per_count(), 0.0);
  ASSERT_OK(rig.drv.configure(accel_config()));
}

// --- Data ready --------------------------------------------------------------------

TEST_P(Conformance, DataReadyAfterASamplePeriodAndNotAfterRead) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F)));
  ASSERT_TRUE(data_ready_is(rig.drv, false)) << "configure() discards what the chip held";
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    rig.clock.sleep_for(rig.period() + rig.period() / 10);
    ASSERT_TRUE(data_ready_is(rig.drv, true));
    RawSample s;
    ASSERT_OK(rig.drv.read(&s));
    expect_matches_truth(s, rig.sim->latest_truth().reading, rig.drv.g_per_count());
    ASSERT_TRUE(data_ready_is(rig.drv, false));
  }
}

TEST_P(Conformance, DataReadyIsNotLostByOtherCalls) {
  // "True when a sample newer than the last read() is waiting": reading the
  // temperature or checking the configuration does not consume the sample.
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F)));
  rig.clock.sleep_for(rig.period() + rig.period() / 2);
  ASSERT_OK(rig.drv.verify_configuration());
  if (rig.drv.has_thermometer()) {
    float c = 0.0F;
    ASSERT_OK(rig.drv.read_temperature(&c));
  }
  ASSERT_TRUE(data_ready_is(rig.drv, true)) << "a sample is waiting, unread";
}

TEST_P(Conformance, InterruptEdgePerSampleFor200Samples) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 200.0F, /*data_ready_interrupt=*/true)));
  accelcal::DataReadyLine& line = rig.sim->data_ready_line();
  const microseconds period = rig.period();
  std::uint64_t produced = rig.sim->samples_produced();
  microseconds last = rig.clock.now();
  for (int i = 0; i < 200; ++i) {
    SCOPED_TRACE(i);
    ASSERT_OK(line.wait_edge(4 * period));
    const microseconds now = rig.clock.now();
    EXPECT_EQ(rig.sim->samples_produced(), produced + 1) << "one edge per sample";
    produced = rig.sim->samples_produced();
    if (i > 0) {
      EXPECT_NEAR(static_cast<double>((now - last).count()), static_cast<double>(period.count()),
                  0.05 * static_cast<double>(period.count()));
    }
    last = now;
    RawSample s;
    ASSERT_OK(rig.drv.read(&s));
    expect_matches_truth(s, rig.sim->latest_truth().reading, rig.drv.g_per_count());
  }
}

TEST_P(Conformance, NoEdgeWithoutDataReadyInterrupt) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F, /*data_ready_interrupt=*/false)));
  accelcal::DataReadyLine& line = rig.sim->data_ready_line();
  if (GetParam().chip == ChipId::kMpu6050) {
    // Documented exception (mpu6050.hpp): INT_STATUS.DATA_RDY_INT needs
    // INT_ENABLE.DATA_RDY_EN, which also drives the INT pin, so the pin
    // pulses with data_ready_interrupt = false too.
    EXPECT_EQ(line.wait_edge(10 * rig.period()).code(), StatusCode::kOk);
    return;
  }
  EXPECT_EQ(line.wait_edge(10 * rig.period()).code(), StatusCode::kDeadlineExceeded);
  // The status register works all the same, and reading gives no edge.
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(data_ready_is(rig.drv, true));
    RawSample s;
    ASSERT_OK(rig.drv.read(&s));
    rig.clock.sleep_for(rig.period());
  }
  EXPECT_EQ(line.wait_edge(microseconds(0)).code(), StatusCode::kDeadlineExceeded);
}

TEST_P(Conformance, ReconfigureGivesNoStaleEdge) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F, true)));
  accelcal::DataReadyLine& line = rig.sim->data_ready_line();
  ASSERT_OK(line.wait_edge(4 * rig.period()));
  rig.clock.sleep_for(3 * rig.period());  // unread samples
  ASSERT_OK(rig.drv.configure(accel_config(4, 200.0F, true)));
  ASSERT_TRUE(data_ready_is(rig.drv, false)) << "configure() discards what the chip held";
  EXPECT_EQ(line.wait_edge(microseconds(0)).code(), StatusCode::kDeadlineExceeded);
  ASSERT_OK(line.wait_edge(4 * rig.period()));
  RawSample s;
  ASSERT_OK(rig.drv.read(&s));
  expect_matches_truth(s, rig.sim->latest_truth().reading, rig.drv.g_per_count());
}

// --- FIFO --------------------------------------------------------------------------

/// Noisy enough that successive samples differ by many counts, so a sample
/// out of order cannot match its truth.
constexpr double kFifoNoise = 0.05;

/// `got` (oldest first) are the newest got.size() of `truths`, give or take
/// one sample at the old end.
void expect_newest_in_order(const std::vector<RawSample>& got,
                            const std::vector<Eigen::Vector3d>& truths, double gpc) {
  const std::size_t n = std::min(got.size(), truths.size());
  for (std::size_t i = 0; i < n; ++i) {
    SCOPED_TRACE(::testing::Message() << "sample " << got.size() - 1 - i << " of " << got.size());
    expect_matches_truth(got[got.size() - 1 - i], truths[truths.size() - 1 - i], gpc);
  }
}

TEST_P(Conformance, FifoReturnsTheSamplesInTimeOrder) {
  Rig rig(GetParam(), Eigen::Vector3d(0.36, -0.48, 0.8), kFifoNoise);
  RawSample buf[4];
  ASSERT_OK(rig.drv.configure(accel_config(4, 100.0F)));
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition)
      << "configured without fifo";
  ASSERT_OK(rig.drv.configure(accel_config(4, 100.0F, false, /*fifo=*/true)));
  EXPECT_EQ(rig.drv.read_fifo(nullptr, 4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.read_fifo(buf, 0).status().code(), StatusCode::kInvalidArgument);

  const std::size_t capacity = rig.drv.fifo_capacity();
  ASSERT_GT(capacity, 4U);
  const int n = static_cast<int>(std::min<std::size_t>(capacity - 2, 20));
  const std::vector<Eigen::Vector3d> truths =
      collect_truths(*rig.sim, rig.clock, rig.period() / 5, n);
  std::vector<RawSample> got(capacity + 8);
  // Capacity limits the drain: the oldest first, the rest on the next call.
  const Result<std::size_t> first = rig.drv.read_fifo(got.data(), 4);
  ASSERT_TRUE(first.ok()) << first.status().message();
  ASSERT_EQ(*first, 4U);
  const Result<std::size_t> rest = rig.drv.read_fifo(got.data() + 4, got.size() - 4);
  ASSERT_TRUE(rest.ok()) << rest.status().message();
  const std::size_t total = 4 + *rest;
  EXPECT_GE(total, static_cast<std::size_t>(n - 1));
  EXPECT_LE(total, static_cast<std::size_t>(n + 1));
  got.resize(total);
  expect_newest_in_order(got, truths, rig.drv.g_per_count());
  const Result<std::size_t> empty = rig.drv.read_fifo(got.data(), got.size());
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, 0U) << "drained";
}

TEST_P(Conformance, FifoOverflowKeepsAtMostItsCapacity) {
  Rig rig(GetParam(), Eigen::Vector3d(0.36, -0.48, 0.8), kFifoNoise);
  ASSERT_OK(rig.drv.configure(accel_config(4, 400.0F, false, /*fifo=*/true)));
  const std::size_t capacity = rig.drv.fifo_capacity();
  const std::vector<Eigen::Vector3d> truths =
      collect_truths(*rig.sim, rig.clock, rig.period() / 5, static_cast<int>(capacity) + 20);
  std::vector<RawSample> got(capacity + 40);
  const Result<std::size_t> n = rig.drv.read_fifo(got.data(), got.size());
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_LE(*n, capacity);
  EXPECT_GE(*n + 1, capacity) << "a full FIFO";
  got.resize(*n);
  expect_newest_in_order(got, truths, rig.drv.g_per_count());  // the oldest were dropped
}

// --- Self-test, thermometer --------------------------------------------------------

TEST_P(Conformance, SelfTestPassesAndRestoresTheConfiguration) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(4, 100.0F)));
  const float rate = rig.drv.rate_hz();
  const double gpc = rig.drv.g_per_count();
  SelfTestReport report;
  ASSERT_OK(rig.drv.self_test(&report));
  EXPECT_TRUE(report.passed);
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    EXPECT_LT(report.min_g[axis], report.max_g[axis]);
    EXPECT_GE(report.change_g[axis], report.min_g[axis]);
    EXPECT_LE(report.change_g[axis], report.max_g[axis]);
  }
  EXPECT_EQ(rig.drv.self_test(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.range_g(), 4);
  EXPECT_EQ(rig.drv.rate_hz(), rate);
  EXPECT_EQ(rig.drv.g_per_count(), gpc);
  ASSERT_OK(rig.drv.verify_configuration());
  // No self-test deflection left in the readings.
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(rig.wait_fresh());
    RawSample s;
    ASSERT_OK(rig.drv.read(&s));
    expect_matches_truth(s, rig.sim->latest_truth().reading, gpc);
  }
}

TEST_P(Conformance, ThermometerIsConsistent) {
  constexpr double kTempC = 31.5;
  Rig rig(GetParam(), Eigen::Vector3d::UnitZ(), kNoise, kTempC);
  ASSERT_OK(rig.drv.configure(accel_config()));
  rig.clock.sleep_for(2 * rig.period());
  float c = -1000.0F;
  const Status s = rig.drv.read_temperature(&c);
  if (!rig.drv.has_thermometer()) {
    EXPECT_EQ(s.code(), StatusCode::kUnsupported);
    return;
  }
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_NEAR(c, rig.sim->latest_truth().temp_c, 1.0);
  EXPECT_NEAR(c, kTempC, 1.0);
  EXPECT_EQ(rig.drv.read_temperature(nullptr).code(), StatusCode::kInvalidArgument);
}

TEST_P(Conformance, NullBuffersAreInvalidArgument) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config()));
  EXPECT_EQ(rig.drv.read(nullptr).code(), StatusCode::kInvalidArgument);
}

// --- Faults ------------------------------------------------------------------------

TEST_P(Conformance, DeadBusIsUnavailable) {
  Rig rig(GetParam());
  ChipFaults f;
  if (GetParam().bus == BusKind::kSpi) {
    // SPI has no ACK: a dead chip reads 0xFF, and only the identity tells.
    f.nack_from_transaction = 0;
    rig.set_faults(f);
    EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
    EXPECT_EQ(rig.drv.identity_read(), 0xFF);
    return;
  }
  ASSERT_OK(rig.drv.configure(accel_config()));
  f.nack_from_transaction = rig.sim->transactions();
  rig.set_faults(f);
  rig.clock.sleep_for(rig.period());
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.configure(accel_config()).code(), StatusCode::kUnavailable);
}

TEST_P(Conformance, HangingBusIsDeadlineExceededInBoundedTime) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F, true, true)));
  ChipFaults f;
  f.hang_at_s = now_s(rig.clock);
  rig.set_faults(f);
  // Each call gives up after a few bus timeouts, not forever.
  const microseconds bound = 10 * kDriverBusTimeout;
  const auto expect_deadline = [&rig, bound](const char* what, auto&& call) {
    SCOPED_TRACE(what);
    const microseconds t0 = rig.clock.now();
    EXPECT_EQ(call(), StatusCode::kDeadlineExceeded);
    EXPECT_GE(rig.clock.now() - t0, kDriverBusTimeout) << "the bus was given its timeout";
    EXPECT_LE(rig.clock.now() - t0, bound);
  };
  RawSample s;
  RawSample buf[8];
  SelfTestReport report;
  float c = 0.0F;
  expect_deadline("read", [&] { return rig.drv.read(&s).code(); });
  expect_deadline("data_ready", [&] { return rig.drv.data_ready().status().code(); });
  expect_deadline("read_fifo", [&] { return rig.drv.read_fifo(buf, 8).status().code(); });
  expect_deadline("verify_configuration", [&] { return rig.drv.verify_configuration().code(); });
  if (rig.drv.has_thermometer()) {
    expect_deadline("read_temperature", [&] { return rig.drv.read_temperature(&c).code(); });
  }
  // Last but two: a self-test that fails leaves the driver unconfigured (its
  // configure() to restore failed too).
  expect_deadline("self_test", [&] { return rig.drv.self_test(&report).code(); });
  expect_deadline("probe", [&] { return rig.drv.probe().code(); });
  expect_deadline("configure", [&] { return rig.drv.configure(accel_config()).code(); });
}

TEST_P(Conformance, ResetIsFoundByVerifyConfiguration) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(8, 200.0F)));
  ChipFaults f;
  f.reset_at_s = now_s(rig.clock) + 0.05;
  rig.set_faults(f);
  rig.clock.sleep_for(milliseconds(40));
  EXPECT_TRUE(rig.drv.verify_configuration().ok()) << "before the reset";
  rig.clock.sleep_for(milliseconds(20));
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition)
      << "after the reset";
  EXPECT_TRUE(rig.sim->was_reset());
  ASSERT_OK(rig.drv.configure(accel_config(8, 200.0F)));
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  ASSERT_TRUE(rig.wait_fresh());
  RawSample s;
  ASSERT_OK(rig.drv.read(&s));
  expect_matches_truth(s, rig.sim->latest_truth().reading, rig.drv.g_per_count());
}

TEST_P(Conformance, DeadDataReadyWireTimesOutButStatusWorks) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.configure(accel_config(2, 100.0F, true)));
  accelcal::DataReadyLine& line = rig.sim->data_ready_line();
  RawSample s;
  for (int i = 0; i < 3; ++i) {
    ASSERT_OK(line.wait_edge(4 * rig.period()));
    ASSERT_OK(rig.drv.read(&s));
  }
  ChipFaults f;
  f.drdy_dead_at_s = now_s(rig.clock);
  rig.set_faults(f);
  EXPECT_EQ(line.wait_edge(10 * rig.period()).code(), StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(data_ready_is(rig.drv, true));
  ASSERT_OK(rig.drv.read(&s));
  expect_matches_truth(s, rig.sim->latest_truth().reading, rig.drv.g_per_count());
}

// --- The bus -------------------------------------------------------------------------

TEST_P(Conformance, EveryTransactionUsesTheDriverBusTimeout) {
  Rig rig(GetParam());
  ASSERT_OK(rig.drv.probe());
  ASSERT_OK(rig.drv.configure(accel_config(4, 100.0F, true, true)));
  rig.clock.sleep_for(5 * rig.period());
  RawSample buf[8];
  ASSERT_TRUE(rig.drv.read_fifo(buf, 8).ok());
  ASSERT_TRUE(rig.drv.data_ready().ok());
  SelfTestReport report;
  ASSERT_OK(rig.drv.self_test(&report));
  ASSERT_OK(rig.drv.verify_configuration());
  float c = 0.0F;
  (void)rig.drv.read_temperature(&c);
  ASSERT_GT(rig.bus.calls.size(), 20U);
  for (const BusCall& call : rig.bus.calls) EXPECT_EQ(call.timeout, kDriverBusTimeout) << call;
}

}  // namespace
