// SPDX-License-Identifier: MIT
// The ADXL345 driver (include/accelcal/drivers/adxl345.hpp) against its
// register-level simulated chip (SimAdxl345): exact bytes on both buses,
// g values against the simulation's truth, rates, data-ready, FIFO,
// self-test, faults, and the interrupt line.
#include "accelcal/simulation/sim_adxl345.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "accelcal/drivers/adxl345.hpp"
#include "driver_test_support.hpp"

namespace {

using accelcal::Adxl345;
using accelcal::BusKind;
using accelcal::kDriverBusTimeout;
using accelcal::RawSample;
using accelcal::SelfTestReport;
using accelcal::Status;
using accelcal::StatusCode;
using accelcal::simulation::ChipFaults;
using accelcal::simulation::MotionModel;
using accelcal::simulation::SensorModel;
using accelcal::simulation::SimAdxl345;
using accelcal::test::accel_config;
using accelcal::test::BusCall;
using accelcal::test::data_ready_is;
using accelcal::test::expect_calls;
using accelcal::test::expect_matches_truth;
using accelcal::test::now_s;
using accelcal::test::quiet_sensor;
using accelcal::test::rd;
using accelcal::test::still_motion;
using accelcal::test::wr;
using std::chrono::microseconds;
using std::chrono::milliseconds;
namespace r = accelcal::adxl345_reg;

constexpr double kLsb = 1.0 / 256.0;

struct Rig : accelcal::test::ChipRig<SimAdxl345, Adxl345> {
  explicit Rig(BusKind kind, const SensorModel& sensor = quiet_sensor(),
               const MotionModel& motion = still_motion(1000.0),
               const Eigen::Vector3d& up = Eigen::Vector3d(0.36, -0.48, 0.80))
      : ChipRig(kind, kind == BusKind::kSpi ? 5000000U : 400000U, sensor, motion, up, 12345) {}

  /// The chip's own first byte for a one-byte read (bypassing the driver).
  std::uint8_t read_first(std::uint8_t reg) const {
    return sim.kind() == BusKind::kSpi ? static_cast<std::uint8_t>(0x80U | reg) : reg;
  }

  /// Lets exactly one more sample happen and returns its truth.
  Eigen::Vector3d one_sample(microseconds period) {
    const auto before = sim.samples_produced();
    clock.advance(period);
    std::uint8_t id = 0;
    EXPECT_TRUE(sim.read_registers(read_first(r::kDevid), &id, 1, kDriverBusTimeout).ok());
    EXPECT_EQ(sim.samples_produced(), before + 1);
    return sim.latest_truth().reading;
  }
};

class Adxl345Bus : public ::testing::TestWithParam<BusKind> {};
INSTANTIATE_TEST_SUITE_P(Buses, Adxl345Bus, ::testing::Values(BusKind::kI2c, BusKind::kSpi),
                         accelcal::test::BusName());

// --- Constants ------------------------------------------------------------------

TEST(Adxl345Constants, DataSheetValues) {
  EXPECT_EQ(r::kDefaultI2cAddress, 0x53);
  EXPECT_EQ(r::kAlternateI2cAddress, 0x1D);
  EXPECT_EQ(r::kIdentityValue, 0xE5);
  EXPECT_EQ(r::kSpiMode, 3);
  EXPECT_EQ(r::kSpiMaxHz, 5000000U);
  EXPECT_EQ(r::kFifoDepth, 32U);
  EXPECT_EQ(r::kRateHz[0xA], 100.0F);
  EXPECT_EQ(r::kRateHz[0xF], 3200.0F);
  for (std::size_t i = 1; i < r::kRateCount; ++i)
    EXPECT_EQ(r::kRateHz[i], 2.0F * r::kRateHz[i - 1]);
}

// --- Probe -------------------------------------------------------------------------

TEST_P(Adxl345Bus, ProbeReadsDevid) {
  Rig rig(GetParam());
  EXPECT_EQ(rig.drv.identity_read(), 0);
  EXPECT_TRUE(rig.drv.probe().ok());
  EXPECT_EQ(rig.drv.identity_read(), 0xE5);
  EXPECT_EQ(rig.drv.chip(), accelcal::ChipId::kAdxl345);
  EXPECT_EQ(rig.sim.chip(), accelcal::ChipId::kAdxl345);
}

TEST_P(Adxl345Bus, ProbeRejectsWrongIdentity) {
  Rig rig(GetParam());
  ChipFaults f;
  f.wrong_identity = 0x33;
  rig.sim.set_faults(f);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0x33);
}

// --- Exact bytes on the bus ------------------------------------------------------

std::vector<BusCall> session(bool spi) {
  // probe; configure(±4 g, 100 Hz, data-ready on INT1, FIFO stream);
  // data_ready(); read(); verify_configuration(); read_fifo() of one entry.
  const auto read = [spi](std::uint8_t reg, std::size_t n) {
    const unsigned bits = spi ? (0x80U | (n > 1 ? 0x40U : 0U)) : 0U;
    return rd(static_cast<std::uint8_t>(bits | reg), n);
  };
  const auto write = [](std::uint8_t reg, std::uint8_t v) { return wr(reg, {v}); };
  return {
      read(0x00, 1),      // DEVID
      write(0x2D, 0x00),  // POWER_CTL standby
      write(0x2E, 0x00),  // INT_ENABLE off
      write(0x38, 0x00),  // FIFO_CTL bypass
      write(0x2C, 0x0A),  // BW_RATE 100 Hz
      write(0x31, 0x09),  // DATA_FORMAT FULL_RES | ±4 g
      write(0x2F, 0x00),  // INT_MAP: INT1
      write(0x38, static_cast<std::uint8_t>(0x80 | r::kFifoWatermark)),  // stream
      write(0x2D, 0x08),                                                 // Measure
      read(0x32, 6),                                                     // discard stale data
      write(0x2E, 0x80),                                                 // INT_ENABLE DATA_READY
      read(0x30, 1),                                                     // data_ready: INT_SOURCE
      read(0x32, 6),                                                     // read
      read(0x31, 1),                                                     // verify: DATA_FORMAT
      read(0x39, 1),                                                     // FIFO_STATUS
      read(0x32, 6),                                                     // one FIFO level
  };
}

TEST_P(Adxl345Bus, ExactFirstBytes) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.probe().ok());
  ASSERT_TRUE(rig.drv.configure(accel_config(4, 100.0F, true, true)).ok());
  rig.clock.sleep_for(milliseconds(15));  // one sample in the FIFO
  ASSERT_TRUE(rig.drv.data_ready().ok());
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());  // pops it
  ASSERT_TRUE(rig.drv.verify_configuration().ok());
  rig.clock.sleep_for(milliseconds(10));  // another one
  RawSample buf[4];
  auto n = rig.drv.read_fifo(buf, 4);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 1U);
  expect_calls(rig.bus.calls, session(GetParam() == BusKind::kSpi));
}

TEST_P(Adxl345Bus, EveryCallUsesTheDriverTimeout) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.probe().ok());
  ASSERT_TRUE(rig.drv.configure(accel_config(8, 200.0F, true, true)).ok());
  rig.clock.sleep_for(milliseconds(50));
  RawSample buf[40];
  ASSERT_TRUE(rig.drv.read_fifo(buf, 40).ok());
  SelfTestReport report;
  ASSERT_TRUE(rig.drv.self_test(&report).ok());
  ASSERT_TRUE(rig.drv.verify_configuration().ok());
  ASSERT_GT(rig.bus.calls.size(), 40U);
  for (const BusCall& c : rig.bus.calls) {
    EXPECT_EQ(c.timeout, kDriverBusTimeout);
    if (GetParam() == BusKind::kSpi) {
      // R/W set exactly on reads, MB exactly on multi-byte transfers.
      EXPECT_EQ((c.first & 0x80) != 0, !c.write);
      EXPECT_EQ((c.first & 0x40) != 0, c.n > 1);
    } else {
      EXPECT_LE(c.first, r::kLastRegister);
    }
  }
}

// --- g values against the truth ----------------------------------------------------

TEST_P(Adxl345Bus, EveryRangeMatchesTheTruth) {
  for (std::uint8_t range : {2, 4, 8, 16}) {
    SCOPED_TRACE(static_cast<int>(range));
    Rig rig(GetParam());
    ASSERT_TRUE(rig.drv.probe().ok());
    ASSERT_TRUE(rig.drv.configure(accel_config(range, 100.0F)).ok());
    EXPECT_EQ(rig.drv.range_g(), range);
    EXPECT_DOUBLE_EQ(rig.drv.g_per_count(), kLsb);  // full resolution on every range
    EXPECT_EQ(rig.sim.peek(r::kDataFormat), 0x08 | (range == 2   ? 0
                                                    : range == 4 ? 1
                                                    : range == 8 ? 2
                                                                 : 3));
    for (int i = 0; i < 5; ++i) {
      rig.clock.sleep_for(milliseconds(10));
      RawSample s;
      ASSERT_TRUE(rig.drv.read(&s).ok());
      expect_matches_truth(s, rig.sim.latest_truth().reading, rig.drv.g_per_count());
    }
  }
}

TEST_P(Adxl345Bus, NegativeAxesAreSignExtended) {
  Rig rig(GetParam(), quiet_sensor(), still_motion(1000.0), Eigen::Vector3d(-0.6, -0.64, -0.48));
  ASSERT_TRUE(rig.drv.configure(accel_config(16, 100.0F)).ok());
  rig.clock.sleep_for(milliseconds(12));
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_LT(s.x, 0);
  EXPECT_LT(s.y, 0);
  EXPECT_LT(s.z, 0);
  expect_matches_truth(s, rig.sim.latest_truth().reading, kLsb);
}

TEST(Adxl345, OutputSaturatesAtTheRangesFullScale) {
  SensorModel strong = quiet_sensor();
  strong.M = 3.0 * Eigen::Matrix3d::Identity();  // 3 g at rest
  Rig rig(BusKind::kI2c, strong, still_motion(1000.0), Eigen::Vector3d(0.6, -0.8, 0.0));
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F)).ok());
  rig.clock.sleep_for(milliseconds(12));
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  // ±2 g full resolution is 10 bits: -512..511.
  EXPECT_NEAR(s.x * kLsb, 1.8, kLsb);
  EXPECT_EQ(s.y, -512);
  ASSERT_TRUE(rig.drv.configure(accel_config(4, 100.0F)).ok());
  rig.clock.sleep_for(milliseconds(12));
  ASSERT_TRUE(rig.drv.read(&s).ok());
  expect_matches_truth(s, rig.sim.latest_truth().reading, kLsb);  // -2.4 g fits ±4 g
  // And the positive end: +2.4 g clips at 511 on ±2 g.
  rig.device.place_at(Eigen::Vector3d(0.8, 0.6, 0.0), 1);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F)).ok());
  rig.clock.sleep_for(milliseconds(12));
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_EQ(s.x, 511);
  EXPECT_NEAR(s.y * kLsb, 1.8, kLsb);
}

// --- Rates ---------------------------------------------------------------------------

struct RateCase {
  float asked;
  float got;
  std::uint8_t code;
};

TEST(Adxl345, NearestRateFromTheTable) {
  const RateCase cases[] = {
      {100.0F, 100.0F, 0x0A},    {90.0F, 100.0F, 0x0A},      {130.0F, 100.0F, 0x0A},
      {150.0F, 200.0F, 0x0B},    {3200.0F, 3200.0F, 0x0F},   {4500.0F, 3200.0F, 0x0F},
      {0.1F, 0.09765625F, 0x00}, {0.07F, 0.09765625F, 0x00}, {12.0F, 12.5F, 0x07},
      {1.6F, 1.5625F, 0x04},     {800.0F, 800.0F, 0x0D},     {1000.0F, 800.0F, 0x0D},
  };
  for (const RateCase& c : cases) {
    SCOPED_TRACE(c.asked);
    Rig rig(BusKind::kI2c);
    ASSERT_TRUE(rig.drv.configure(accel_config(2, c.asked)).ok());
    EXPECT_EQ(rig.drv.rate_hz(), c.got);
    EXPECT_EQ(rig.sim.peek(r::kBwRate), c.code);
  }
}

TEST(Adxl345, RejectsRatesAndRangesTheChipLacks) {
  Rig rig(BusKind::kI2c);
  for (float rate : {0.0F, -5.0F, 0.05F, 5000.0F, std::numeric_limits<float>::quiet_NaN(),
                     std::numeric_limits<float>::infinity()}) {
    SCOPED_TRACE(rate);
    EXPECT_EQ(rig.drv.configure(accel_config(2, rate)).code(), StatusCode::kInvalidArgument);
  }
  for (std::uint8_t range : {0, 1, 3, 6, 32}) {
    EXPECT_EQ(rig.drv.configure(accel_config(range, 100.0F)).code(), StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(rig.bus.calls.empty());  // nothing written for a bad config
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
}

TEST(Adxl345, ChipRunsAtTheConfiguredRate) {
  Rig rig(BusKind::kSpi, quiet_sensor(), still_motion(2000.0));
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 800.0F)).ok());
  const auto before = rig.sim.samples_produced();
  rig.clock.sleep_for(std::chrono::seconds(1));
  ASSERT_TRUE(rig.drv.data_ready().ok());
  const auto produced = rig.sim.samples_produced() - before;
  EXPECT_GE(produced, 799U);
  EXPECT_LE(produced, 801U);
}

// --- Data ready -------------------------------------------------------------------------

TEST_P(Adxl345Bus, DataReadyTogglesWithSamplesAndReads) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F)).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, false));  // stale data discarded, no sample yet
  rig.clock.sleep_for(milliseconds(11));
  ASSERT_TRUE(data_ready_is(rig.drv, true));
  ASSERT_TRUE(data_ready_is(rig.drv, true));  // reading INT_SOURCE does not clear it
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, false));
  rig.clock.sleep_for(milliseconds(10));
  ASSERT_TRUE(data_ready_is(rig.drv, true));
}

TEST_P(Adxl345Bus, InterruptEdgesWhenRouted) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, true)).ok());
  accelcal::DataReadyLine& line = rig.sim.data_ready_line();
  for (int i = 0; i < 5; ++i) {
    const auto t0 = rig.clock.now();
    ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok());
    EXPECT_LE(rig.clock.now() - t0, milliseconds(11));
    ASSERT_TRUE(data_ready_is(rig.drv, true));
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());  // lowers the pin
    expect_matches_truth(s, rig.sim.latest_truth().reading, kLsb);
  }
  // Level-triggered: without a read the pin stays high and gives no edge.
  ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok());
  EXPECT_EQ(line.wait_edge(milliseconds(50)).code(), StatusCode::kDeadlineExceeded);
}

TEST_P(Adxl345Bus, ReconfigureGivesNoStaleEdge) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, true)).ok());
  accelcal::DataReadyLine& line = rig.sim.data_ready_line();
  ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok());
  rig.clock.sleep_for(milliseconds(30));  // unread samples: DATA_READY stays set
  ASSERT_TRUE(rig.drv.configure(accel_config(4, 200.0F, true)).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, false));
  EXPECT_EQ(line.wait_edge(microseconds(0)).code(), StatusCode::kDeadlineExceeded);
  const auto t0 = rig.clock.now();
  ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok());
  EXPECT_GE(rig.clock.now() - t0, milliseconds(4));  // the first fresh sample, 5 ms on
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  expect_matches_truth(s, rig.sim.latest_truth().reading, kLsb);
}

TEST_P(Adxl345Bus, NoEdgeWhenNotRouted) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, false)).ok());
  EXPECT_EQ(rig.sim.data_ready_line().wait_edge(milliseconds(50)).code(),
            StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(data_ready_is(rig.drv, true));  // the status register still works
}

TEST(Adxl345, DeadInterruptWireGivesNoEdge) {
  Rig rig(BusKind::kI2c);
  ChipFaults f;
  f.drdy_dead_at_s = 0.0;
  rig.sim.set_faults(f);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, true)).ok());
  EXPECT_EQ(rig.sim.data_ready_line().wait_edge(milliseconds(50)).code(),
            StatusCode::kDeadlineExceeded);
}

// --- FIFO ------------------------------------------------------------------------------------

TEST_P(Adxl345Bus, FifoKeepsOrderAndLevel) {
  // Noisy, so successive samples differ by many LSB and order shows.
  Rig rig(GetParam(), quiet_sensor(0.05));
  ASSERT_TRUE(rig.drv.configure(accel_config(4, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.drv.fifo_capacity(), 32U);
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 10; ++i) truth.push_back(rig.one_sample(milliseconds(10)));
  EXPECT_EQ(rig.sim.fifo_entries(), 10U);
  RawSample buf[32];
  auto n = rig.drv.read_fifo(buf, 4);  // capacity limits the drain
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 4U);
  EXPECT_EQ(rig.sim.fifo_entries(), 6U);
  auto m = rig.drv.read_fifo(buf + 4, 28);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(*m, 6U);
  for (std::size_t i = 0; i < 10; ++i) {
    SCOPED_TRACE(i);
    expect_matches_truth(buf[i], truth[i], kLsb);
  }
  auto empty = rig.drv.read_fifo(buf, 32);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, 0U);
}

TEST_P(Adxl345Bus, FifoStreamOverflowKeepsTheLatest32) {
  Rig rig(GetParam(), quiet_sensor(0.05));
  ASSERT_TRUE(rig.drv.configure(accel_config(8, 100.0F, false, true)).ok());
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 40; ++i) truth.push_back(rig.one_sample(milliseconds(10)));
  EXPECT_EQ(rig.sim.peek(r::kFifoStatus), 32);
  EXPECT_NE(rig.sim.peek(r::kIntSource) & r::kIntOverrun, 0);
  RawSample buf[40];
  auto n = rig.drv.read_fifo(buf, 40);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 32U);
  for (std::size_t i = 0; i < 32; ++i) {
    SCOPED_TRACE(i);
    expect_matches_truth(buf[i], truth[i + 8], kLsb);
  }
}

TEST(Adxl345, FifoPreconditionsAndArguments) {
  Rig rig(BusKind::kI2c);
  RawSample buf[4];
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, false, false)).ok());
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.drv.read_fifo(nullptr, 4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.read_fifo(buf, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(rig.drv.read_fifo(buf, 4).ok());
}

TEST(Adxl345, ReconfigureEmptiesTheFifo) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, false, true)).ok());
  rig.clock.sleep_for(milliseconds(100));
  std::uint8_t id = 0;
  ASSERT_TRUE(rig.sim.read_registers(0x00, &id, 1, kDriverBusTimeout).ok());
  EXPECT_GT(rig.sim.fifo_entries(), 5U);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.sim.fifo_entries(), 0U);
}

// --- Self-test --------------------------------------------------------------------------

TEST_P(Adxl345Bus, SelfTestPassesAndRestoresTheConfiguration) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 400.0F, false, true)).ok());
  rig.bus.calls.clear();
  SelfTestReport report;
  ASSERT_TRUE(rig.drv.self_test(&report).ok());
  EXPECT_TRUE(report.passed);
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    EXPECT_NEAR(report.change_g[axis], SimAdxl345::kSelfTestTypicalG[axis], 1.5 * kLsb);
    EXPECT_FLOAT_EQ(report.min_g[axis], r::kSelfTestMinLsb[axis] / 256.0F);
    EXPECT_FLOAT_EQ(report.max_g[axis], r::kSelfTestMaxLsb[axis] / 256.0F);
  }
  EXPECT_FLOAT_EQ(report.min_g[0], 50.0F / 256.0F);
  EXPECT_FLOAT_EQ(report.max_g[2], 875.0F / 256.0F);
  // The data sheet's conditions: 100 Hz, ±16 g full resolution, SELF_TEST on, then off.
  std::vector<std::uint8_t> formats;
  bool rate_100 = false;
  for (const BusCall& c : rig.bus.calls) {
    if (!c.write) continue;
    if (c.first == r::kDataFormat) formats.push_back(c.data[0]);
    if (c.first == r::kBwRate && c.data[0] == 0x0A) rate_100 = true;
  }
  EXPECT_TRUE(rate_100);
  ASSERT_GE(formats.size(), 4U);
  EXPECT_EQ(formats[0], 0x0B);
  EXPECT_EQ(formats[1], 0x8B);
  EXPECT_EQ(formats[2], 0x0B);
  EXPECT_EQ(formats.back(), 0x08);  // restored ±2 g
  // The configuration is back: 400 Hz, ±2 g, FIFO stream.
  EXPECT_EQ(rig.sim.peek(r::kBwRate), 0x0C);
  EXPECT_EQ(rig.sim.peek(r::kDataFormat), 0x08);
  EXPECT_EQ(rig.sim.peek(r::kFifoCtl) & r::kFifoModeMask, r::kFifoModeStream);
  EXPECT_EQ(rig.sim.peek(r::kPowerCtl), r::kPowerCtlMeasure);
  EXPECT_EQ(rig.drv.rate_hz(), 400.0F);
  EXPECT_EQ(rig.drv.range_g(), 2);
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  const Eigen::Vector3d t = rig.one_sample(microseconds(2500));
  RawSample buf[4];
  auto n = rig.drv.read_fifo(buf, 4);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 1U);
  expect_matches_truth(buf[0], t, kLsb);  // no self-test deflection left
}

TEST(Adxl345, SelfTestFailsWithoutDeflection) {
  Rig rig(BusKind::kI2c);
  rig.sim.set_self_test_gain(0.0);
  ASSERT_TRUE(rig.drv.configure(accel_config(2, 100.0F)).ok());
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(report.passed);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(report.change_g[axis], 0.0, 1.5 * kLsb);
    EXPECT_LT(report.min_g[axis], report.max_g[axis]);
  }
  EXPECT_EQ(rig.sim.peek(r::kDataFormat), 0x08);  // restored even so
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

TEST(Adxl345, SelfTestAboveTheLimitsFails) {
  // The 3.3 V deflection (Table 14: ×1.77 on X, Y) of a high part exceeds
  // the 2.5 V maxima the driver checks.
  Rig rig(BusKind::kSpi);
  rig.sim.set_self_test_gain(2.0);
  ASSERT_TRUE(rig.drv.configure(accel_config(16, 100.0F)).ok());
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kOutOfRange);
  EXPECT_GT(report.change_g[2], report.max_g[2]);
}

TEST(Adxl345, SelfTestNeedsConfigureAndAReport) {
  Rig rig(BusKind::kI2c);
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(accel_config()).ok());
  EXPECT_EQ(rig.drv.self_test(nullptr).code(), StatusCode::kInvalidArgument);
}

// --- Temperature, preconditions --------------------------------------------------------------

TEST(Adxl345, NoThermometer) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(accel_config()).ok());
  EXPECT_FALSE(rig.drv.has_thermometer());
  float c = 1.0F;
  EXPECT_EQ(rig.drv.read_temperature(&c).code(), StatusCode::kUnsupported);
}

TEST(Adxl345, CallsBeforeConfigure) {
  Rig rig(BusKind::kI2c);
  RawSample s;
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.g_per_count(), 0.0);
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
  EXPECT_EQ(rig.drv.range_g(), 0);
  EXPECT_EQ(rig.drv.fifo_capacity(), 32U);
  EXPECT_TRUE(rig.bus.calls.empty());
}

// --- Faults
// ----------------------------------------------------------------------------------------

TEST(Adxl345, I2cNackIsUnavailable) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(accel_config()).ok());
  ChipFaults f;
  f.nack_from_transaction = rig.sim.transactions();
  rig.sim.set_faults(f);
  RawSample s;
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.configure(accel_config()).code(), StatusCode::kUnavailable);
}

TEST(Adxl345, I2cNackMidBurstIsUnavailable) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(accel_config()).ok());
  ChipFaults f;
  f.nack_mid_burst_from = rig.sim.transactions();
  rig.sim.set_faults(f);
  rig.clock.sleep_for(milliseconds(10));
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  EXPECT_TRUE(rig.drv.data_ready().ok());  // single bytes still work
}

TEST(Adxl345, SpiNackMakesProbeFail) {
  Rig rig(BusKind::kSpi);
  ChipFaults f;
  f.nack_from_transaction = 0;
  rig.sim.set_faults(f);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0xFF);
}

TEST_P(Adxl345Bus, HangIsDeadlineExceeded) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config()).ok());
  ChipFaults f;
  f.hang_at_s = now_s(rig.clock);
  rig.sim.set_faults(f);
  const auto t0 = rig.clock.now();
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.clock.now() - t0, kDriverBusTimeout);  // the driver's timeout was used
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kDeadlineExceeded);
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kDeadlineExceeded);
}

TEST_P(Adxl345Bus, ResetIsDetectedByVerifyConfiguration) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(accel_config(8, 200.0F)).ok());
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  ChipFaults f;
  f.reset_at_s = now_s(rig.clock) + 0.05;
  rig.sim.set_faults(f);
  rig.clock.sleep_for(milliseconds(100));
  const Status s = rig.drv.verify_configuration();
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "adxl345: configuration lost (chip reset?)");
  EXPECT_TRUE(rig.sim.was_reset());
  ASSERT_TRUE(rig.drv.configure(accel_config(8, 200.0F)).ok());
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

// --- The simulated chip itself ----------------------------------------------------------------

TEST(SimAdxl345, PowerOnStateAndStandby) {
  Rig rig(BusKind::kI2c);
  EXPECT_EQ(rig.sim.peek(r::kDevid), 0xE5);
  EXPECT_EQ(rig.sim.peek(r::kBwRate), 0x0A);
  EXPECT_EQ(rig.sim.peek(r::kIntSource), 0x02);
  EXPECT_EQ(rig.sim.peek(r::kPowerCtl), 0x00);
  EXPECT_EQ(rig.sim.peek(r::kDataFormat), 0x00);
  rig.clock.advance(std::chrono::seconds(1));
  std::uint8_t v = 0;
  ASSERT_TRUE(rig.sim.read_registers(r::kDevid, &v, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.samples_produced(), 0U);  // standby: no measurement
  ASSERT_TRUE(
      rig.sim.write_registers(r::kPowerCtl, &r::kPowerCtlMeasure, 1, kDriverBusTimeout).ok());
  rig.clock.advance(std::chrono::seconds(1));
  ASSERT_TRUE(rig.sim.read_registers(r::kDevid, &v, 1, kDriverBusTimeout).ok());
  EXPECT_NEAR(static_cast<double>(rig.sim.samples_produced()), 100.0, 1.0);  // 100 Hz default
}

TEST(SimAdxl345, ReadOnlyRegistersIgnoreWrites) {
  Rig rig(BusKind::kI2c);
  const std::uint8_t zero = 0x00;
  const std::uint8_t ones = 0xFF;
  ASSERT_TRUE(rig.sim.write_registers(r::kDevid, &zero, 1, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(r::kIntSource, &ones, 1, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(r::kFifoStatus, &ones, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(r::kDevid), 0xE5);
  EXPECT_EQ(rig.sim.peek(r::kIntSource), 0x02);
  EXPECT_EQ(rig.sim.peek(r::kFifoStatus), 0x00);
  EXPECT_TRUE(rig.drv.probe().ok());
}

TEST(SimAdxl345, SpiFramingRules) {
  Rig rig(BusKind::kSpi);
  ASSERT_TRUE(rig.drv.configure(accel_config(4, 100.0F)).ok());
  rig.clock.sleep_for(milliseconds(10));
  // Without MB a burst stays on one register.
  std::uint8_t b[3] = {};
  ASSERT_TRUE(rig.sim.read_registers(0x80 | r::kDevid, b, 3, kDriverBusTimeout).ok());
  EXPECT_EQ(b[0], 0xE5);
  EXPECT_EQ(b[1], 0xE5);
  EXPECT_EQ(b[2], 0xE5);
  // With MB it increments: BW_RATE, POWER_CTL, INT_ENABLE.
  ASSERT_TRUE(rig.sim.read_registers(0xC0 | r::kBwRate, b, 3, kDriverBusTimeout).ok());
  EXPECT_EQ(b[0], 0x0A);
  EXPECT_EQ(b[1], 0x08);
  EXPECT_EQ(b[2], 0x00);
  // A "read" without the R/W bit is a write of the clocked-out zeros: a
  // driver that forgot the bit would wipe DATA_FORMAT.
  std::uint8_t v = 0x55;
  ASSERT_TRUE(rig.sim.read_registers(r::kDataFormat, &v, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(r::kDataFormat), 0x00);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
}

TEST(SimAdxl345, TenBitAndLeftJustifiedEncodings) {
  Rig rig(BusKind::kI2c, quiet_sensor(), still_motion(1000.0), Eigen::Vector3d(0.36, -0.48, 0.80));
  const std::uint8_t measure = r::kPowerCtlMeasure;
  ASSERT_TRUE(rig.sim.write_registers(r::kPowerCtl, &measure, 1, kDriverBusTimeout).ok());
  struct Case {
    std::uint8_t format;
    double g_per_count;
    int shift;
  };
  // 10-bit ±4 g (7.8 mg/LSB), 10-bit ±16 g (31.2 mg/LSB), full-res ±2 g
  // left-justified (10 bits in the top of 16).
  const Case cases[] = {{0x01, 4.0 / 512.0, 0}, {0x03, 16.0 / 512.0, 0}, {0x0C, kLsb, 6}};
  for (const Case& c : cases) {
    SCOPED_TRACE(static_cast<int>(c.format));
    ASSERT_TRUE(rig.sim.write_registers(r::kDataFormat, &c.format, 1, kDriverBusTimeout).ok());
    rig.clock.advance(milliseconds(10));
    std::uint8_t b[6] = {};
    ASSERT_TRUE(rig.sim.read_registers(r::kDatax0, b, 6, kDriverBusTimeout).ok());
    const Eigen::Vector3d truth = rig.sim.latest_truth().reading;
    for (int axis = 0; axis < 3; ++axis) {
      const auto word = static_cast<std::int16_t>(b[2 * axis] | (b[2 * axis + 1] << 8));
      const double counts = static_cast<double>(word) / static_cast<double>(1 << c.shift);
      EXPECT_NEAR(counts * c.g_per_count, truth[axis], c.g_per_count);
    }
  }
}

}  // namespace
