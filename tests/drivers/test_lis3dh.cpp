// SPDX-License-Identifier: MIT
// The LIS3DH driver (include/accelcal/drivers/lis3dh.hpp) against its
// register-level simulated chip (SimLis3dh): bytes on the bus, g values
// against the simulation's truth, rates, data-ready, FIFO, self-test, and
// every fault.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "accelcal/drivers/lis3dh.hpp"
#include "accelcal/simulation/sim_lis3dh.hpp"
#include "driver_test_support.hpp"

namespace {

using accelcal::BusKind;
using accelcal::kDriverBusTimeout;
using accelcal::Lis3dh;
using accelcal::RawSample;
using accelcal::SelfTestReport;
using accelcal::Status;
using accelcal::StatusCode;
using accelcal::simulation::ChipFaults;
using accelcal::simulation::MotionModel;
using accelcal::simulation::SensorModel;
using accelcal::simulation::SimLis3dh;
using accelcal::test::BusCall;
using accelcal::test::data_ready_is;
using accelcal::test::expect_calls;
using accelcal::test::now_s;
using accelcal::test::quiet_sensor;
using accelcal::test::rd;
using accelcal::test::wr;
using std::chrono::microseconds;
namespace reg = accelcal::lis3dh_reg;

MotionModel still_motion(double rate_hz = 2000.0) {
  return accelcal::test::still_motion(rate_hz);
}

/// A LIS3DH on one bus with its driver, the recording bus between them.
struct Rig : accelcal::test::ChipRig<SimLis3dh, Lis3dh> {
  explicit Rig(BusKind kind, const SensorModel& sensor = quiet_sensor(),
               const MotionModel& motion = still_motion())
      : ChipRig(kind, kind == BusKind::kSpi ? 10000000U : 400000U, sensor, motion,
                Eigen::Vector3d::UnitZ(), 7) {}

  static accelcal::AccelConfig config(std::uint8_t range = 2, float rate = 100.0F,
                                      bool drdy = false, bool fifo = false) {
    return accelcal::test::accel_config(range, rate, drdy, fifo);
  }

  /// Polls the status register until a new sample is there.
  void wait_sample() {
    ASSERT_TRUE(accelcal::test::wait_data_ready(drv, clock, microseconds(250), 100000));
  }
};

class Lis3dhBus : public ::testing::TestWithParam<BusKind> {};

INSTANTIATE_TEST_SUITE_P(Buses, Lis3dhBus, ::testing::Values(BusKind::kI2c, BusKind::kSpi),
                         accelcal::test::BusName());

void expect_truth(const Rig& rig, const RawSample& s, double gpc) {
  accelcal::test::expect_matches_truth(s, rig.sim.latest_truth().reading, gpc);
}

// --- Identity ----------------------------------------------------------------

TEST_P(Lis3dhBus, ProbeReadsWhoAmI) {
  Rig rig(GetParam());
  EXPECT_EQ(rig.drv.identity_read(), 0);
  ASSERT_TRUE(rig.drv.probe().ok());
  EXPECT_EQ(rig.drv.identity_read(), 0x33);
  EXPECT_EQ(rig.drv.chip(), accelcal::ChipId::kLis3dh);
}

TEST_P(Lis3dhBus, ProbeRejectsWrongIdentity) {
  Rig rig(GetParam());
  ChipFaults f;
  f.wrong_identity = 0x32;  // a LIS331DLH-like answer
  rig.sim.set_faults(f);
  const Status s = rig.drv.probe();
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0x32);
}

// --- Bytes on the bus --------------------------------------------------------

TEST(Lis3dhBytes, I2cFirstBytesAndValues) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.probe().ok());
  expect_calls(rig.bus.calls, {rd(0x0F, 1)});  // single byte: SUB(7) = 0

  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, true, true)).ok());
  expect_calls(rig.bus.calls, {
                                  wr(0x20, {0x07}),  // CTRL_REG1: power-down while configuring
                                  wr(0x21, {0x00}),  // CTRL_REG2: no high-pass filter
                                  wr(0x22, {0x10}),  // CTRL_REG3: I1_ZYXDA
                                  wr(0x23, {0x88}),  // CTRL_REG4: BDU, ±2 g, HR
                                  wr(0x24, {0x40}),  // CTRL_REG5: FIFO_EN
                                  wr(0x25, {0x00}),  // CTRL_REG6: INT1 active high
                                  wr(0x2E, {0x00}),  // FIFO_CTRL_REG: bypass (empties the FIFO)
                                  wr(0x2E, {0x80}),  // stream
                                  wr(0x20, {0x57}),  // CTRL_REG1: 100 Hz, XYZ, LPen = 0
                                  rd(0xA8, 6),  // stale data: OUT_X_L with SUB(7) auto-increment
                              });

  rig.bus.calls.clear();
  rig.wait_sample();
  RawSample s;
  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.read(&s).ok());
  ASSERT_EQ(rig.bus.calls.size(), 1U);  // one burst
  EXPECT_EQ(rig.bus.calls[0].first, 0xA8);
  EXPECT_EQ(rig.bus.calls[0].n, 6U);

  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.data_ready().ok());
  ASSERT_EQ(rig.bus.calls.size(), 1U);
  EXPECT_EQ(rig.bus.calls[0].first, 0x27);

  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.verify_configuration().ok());
  ASSERT_EQ(rig.bus.calls.size(), 2U);
  EXPECT_EQ(rig.bus.calls[0].first, 0x20);
  EXPECT_EQ(rig.bus.calls[1].first, 0x23);

  rig.bus.calls.clear();
  RawSample buf[32];
  ASSERT_TRUE(rig.drv.read_fifo(buf, 32).ok());
  ASSERT_GE(rig.bus.calls.size(), 1U);
  EXPECT_EQ(rig.bus.calls[0].first, 0x2F);  // FIFO_SRC_REG
  for (std::size_t i = 1; i < rig.bus.calls.size(); ++i) EXPECT_EQ(rig.bus.calls[i].first, 0xA8);
}

TEST(Lis3dhBytes, SpiFirstBytes) {
  Rig rig(BusKind::kSpi);
  ASSERT_TRUE(rig.drv.probe().ok());
  ASSERT_EQ(rig.bus.calls.size(), 1U);
  EXPECT_EQ(rig.bus.calls[0].first, 0x8F);  // RW = 1, MS = 0, 0x0F

  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.configure(rig.config(4, 400.0F)).ok());
  ASSERT_FALSE(rig.bus.calls.empty());
  for (std::size_t i = 0; i + 1 < rig.bus.calls.size(); ++i) {
    EXPECT_TRUE(rig.bus.calls[i].write);
    EXPECT_EQ(rig.bus.calls[i].first & 0xC0, 0) << "single-byte writes: RW = 0, MS = 0";
  }
  EXPECT_EQ(rig.bus.calls[3].first, 0x23);
  EXPECT_EQ(rig.bus.calls[3].data.at(0), 0x98);  // BDU, ±4 g, HR
  EXPECT_EQ(rig.bus.calls[rig.bus.calls.size() - 2].first, 0x20);
  EXPECT_EQ(rig.bus.calls[rig.bus.calls.size() - 2].data.at(0), 0x77);  // 400 Hz
  EXPECT_EQ(rig.bus.calls.back().first, 0xE8);                          // RW = 1, MS = 1, OUT_X_L
  EXPECT_EQ(rig.bus.calls.back().n, 6U);

  rig.wait_sample();
  rig.bus.calls.clear();
  ASSERT_TRUE(rig.drv.data_ready().ok());
  EXPECT_EQ(rig.bus.calls.at(0).first, 0xA7);
  rig.bus.calls.clear();
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  ASSERT_EQ(rig.bus.calls.size(), 1U);
  EXPECT_EQ(rig.bus.calls[0].first, 0xE8);
}

TEST(Lis3dhSim, SpiReadWithoutRwBitWritesZeros) {
  // The chip's side of the convention the driver must keep: an SPI frame
  // without RW = 1 is a write of the bytes the master clocks out (0x00).
  Rig rig(BusKind::kSpi);
  ASSERT_TRUE(rig.drv.configure(rig.config(8)).ok());
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg4), 0xA8);
  std::uint8_t v = 0xEE;
  ASSERT_TRUE(rig.sim.read_registers(0x23, &v, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg4), 0x00);
  // And an I2C multi-byte read without SUB(7) reads one register n times.
  Rig i2c(BusKind::kI2c);
  std::uint8_t b[3] = {0, 0, 0};
  ASSERT_TRUE(i2c.sim.read_registers(0x0F, b, 3, kDriverBusTimeout).ok());
  EXPECT_EQ(b[0], 0x33);
  EXPECT_EQ(b[1], 0x33);
  EXPECT_EQ(b[2], 0x33);
}

TEST(Lis3dhSim, PowerOnDefaultsAndReadOnlyRegisters) {
  Rig rig(BusKind::kI2c);
  EXPECT_EQ(rig.sim.peek(reg::kWhoAmI), 0x33);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg0), 0x10);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg1), 0x07);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg4), 0x00);
  EXPECT_EQ(rig.sim.peek(reg::kFifoSrcReg), 0x20);  // EMPTY
  // Not measuring at power-on.
  rig.clock.advance(microseconds(100000));
  std::uint8_t status = 0xFF;
  ASSERT_TRUE(rig.sim.read_registers(0x27, &status, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(status, 0x00);
  EXPECT_EQ(rig.sim.samples_produced(), 0U);
  // Writes to read-only registers are ignored.
  const std::uint8_t junk = 0x55;
  ASSERT_TRUE(rig.sim.write_registers(0x0F, &junk, 1, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(0x27, &junk, 1, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(0x28, &junk, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(reg::kWhoAmI), 0x33);
  EXPECT_EQ(rig.sim.peek(reg::kStatusReg), 0x00);
  EXPECT_EQ(rig.sim.peek(reg::kOutXL), 0x00);
}

// --- g values against the truth ----------------------------------------------

TEST_P(Lis3dhBus, GValuesMatchTruthInEveryRange) {
  const std::uint8_t ranges[] = {2, 4, 8, 16};
  const double gpc[] = {0.001, 0.002, 0.004, 0.012};  // DS Table 4, HR mode
  const Eigen::Vector3d poses[] = {
      Eigen::Vector3d(0.3, -0.5, 0.81).normalized(),
      Eigen::Vector3d(-0.7, 0.2, -0.6).normalized(),
      -Eigen::Vector3d::UnitZ(),
  };
  for (std::size_t r = 0; r < 4; ++r) {
    for (const Eigen::Vector3d& u : poses) {
      SCOPED_TRACE(static_cast<int>(ranges[r]));
      Rig rig(GetParam());
      rig.device.place_at(u, 0);
      ASSERT_TRUE(rig.drv.probe().ok());
      ASSERT_TRUE(rig.drv.configure(rig.config(ranges[r], 200.0F)).ok());
      EXPECT_EQ(rig.drv.range_g(), ranges[r]);
      EXPECT_DOUBLE_EQ(rig.drv.g_per_count(), gpc[r]);
      for (int k = 0; k < 3; ++k) {
        rig.wait_sample();
        RawSample s;
        ASSERT_TRUE(rig.drv.read(&s).ok());
        expect_truth(rig, s, rig.drv.g_per_count());
      }
    }
  }
}

TEST(Lis3dhValues, SaturatesAtFullScale) {
  SensorModel sensor = quiet_sensor();
  sensor.M = 3.0 * Eigen::Matrix3d::Identity();  // 3 g on z at rest
  Rig rig(BusKind::kI2c, sensor);
  ASSERT_TRUE(rig.drv.configure(rig.config(2)).ok());
  rig.wait_sample();
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_EQ(s.z, 2000);  // ±2 g at 1 mg/digit
  rig.device.place_at(-Eigen::Vector3d::UnitZ(), 0);
  rig.wait_sample();
  rig.wait_sample();
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_EQ(s.z, -2000);  // the range is symmetric, unlike the converter
  ASSERT_TRUE(rig.drv.configure(rig.config(4)).ok());
  rig.wait_sample();
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_NEAR(s.z * rig.drv.g_per_count(), -3.0, 0.003);
}

TEST(Lis3dhValues, LeftJustifiedLittleEndianOnTheWire) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(rig.config(2)).ok());
  rig.wait_sample();
  rig.bus.calls.clear();
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  const std::vector<std::uint8_t>& b = rig.bus.calls.at(0).data;
  ASSERT_EQ(b.size(), 6U);
  // 12 bits in the top of a little-endian word: the low nibble is zero.
  for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(b[2 * axis] & 0x0F, 0);
  const auto z_word = static_cast<std::int16_t>(b[4] | b[5] << 8);
  EXPECT_EQ(z_word, s.z * 16);
  EXPECT_NEAR(s.z, 1000, 1);
}

// --- Rates -------------------------------------------------------------------

TEST(Lis3dhRates, NearestRateAndCode) {
  struct Case {
    float asked;
    float got;
    std::uint8_t code;
  };
  const Case cases[] = {
      {1.0F, 1.0F, 0x1},       {0.7F, 1.0F, 0x1},       {3.0F, 1.0F, 0x1},
      {5.0F, 10.0F, 0x2},      {10.0F, 10.0F, 0x2},     {20.0F, 25.0F, 0x3},
      {25.0F, 25.0F, 0x3},     {50.0F, 50.0F, 0x4},     {90.0F, 100.0F, 0x5},
      {100.0F, 100.0F, 0x5},   {150.0F, 200.0F, 0x6},   {200.0F, 200.0F, 0x6},
      {400.0F, 400.0F, 0x7},   {700.0F, 400.0F, 0x7},   {800.0F, 1344.0F, 0x9},
      {1344.0F, 1344.0F, 0x9}, {2000.0F, 1344.0F, 0x9},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.asked);
    Rig rig(BusKind::kI2c, quiet_sensor(), still_motion(3000.0));
    ASSERT_TRUE(rig.drv.configure(rig.config(2, c.asked)).ok());
    EXPECT_FLOAT_EQ(rig.drv.rate_hz(), c.got);
    EXPECT_EQ(rig.sim.peek(reg::kCtrlReg1), static_cast<std::uint8_t>(c.code << 4 | 0x07));
  }
}

TEST(Lis3dhRates, RejectsRatesOutsideTheTable) {
  const float bad[] = {0.0F,
                       -10.0F,
                       0.5F,
                       2100.0F,
                       5376.0F,
                       std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity()};
  for (float hz : bad) {
    SCOPED_TRACE(hz);
    Rig rig(BusKind::kI2c);
    EXPECT_EQ(rig.drv.configure(rig.config(2, hz)).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(rig.bus.calls.size(), 0U) << "nothing written";
    EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
  }
  Rig rig(BusKind::kI2c);
  for (std::uint8_t range : {0, 1, 3, 6, 12, 32}) {
    EXPECT_EQ(rig.drv.configure(rig.config(range)).code(), StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(rig.bus.calls.size(), 0U);
}

TEST(Lis3dhRates, ChipProducesSamplesAtTheRate) {
  for (float hz : {10.0F, 100.0F, 400.0F, 1344.0F}) {
    SCOPED_TRACE(hz);
    Rig rig(BusKind::kSpi, quiet_sensor(), still_motion(3000.0));
    ASSERT_TRUE(rig.drv.configure(rig.config(2, hz)).ok());
    const std::uint64_t before = rig.sim.samples_produced();
    rig.clock.sleep_for(microseconds(1000000));
    ASSERT_TRUE(rig.drv.data_ready().ok());
    const double produced = static_cast<double>(rig.sim.samples_produced() - before);
    EXPECT_NEAR(produced, hz, 1.5);
  }
}

// --- Data ready --------------------------------------------------------------

TEST_P(Lis3dhBus, DataReadyTogglesWithSamplesAndReads) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F)).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, false)) << "configure() discards stale data";
  rig.clock.sleep_for(microseconds(500));  // off the 10 ms sample grid
  for (int i = 0; i < 3; ++i) {
    rig.clock.sleep_for(microseconds(10000));
    ASSERT_TRUE(data_ready_is(rig.drv, true));
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());
    expect_truth(rig, s, rig.drv.g_per_count());
    ASSERT_TRUE(data_ready_is(rig.drv, false));
  }
}

TEST_P(Lis3dhBus, WaitsForTheInterruptWhenRouted) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, /*drdy=*/true)).ok());
  accelcal::DataReadyLine& line = rig.sim.data_ready_line();
  microseconds last = rig.clock.now();
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(line.wait_edge(microseconds(50000)).ok()) << i;
    const microseconds now = rig.clock.now();
    EXPECT_NEAR(static_cast<double>((now - last).count()), 10000.0, 200.0);
    last = now;
    ASSERT_TRUE(data_ready_is(rig.drv, true));
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());
    expect_truth(rig, s, rig.drv.g_per_count());
  }
  // Level-triggered: without a read the pin stays high and no edge comes.
  ASSERT_TRUE(line.wait_edge(microseconds(50000)).ok());
  EXPECT_EQ(line.wait_edge(microseconds(50000)).code(), StatusCode::kDeadlineExceeded);
  // configure() reads the stale sample, so the pin can rise again.
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, true)).ok());
  EXPECT_TRUE(line.wait_edge(microseconds(50000)).ok());
}

TEST_P(Lis3dhBus, NoInterruptEdgeWhenNotRouted) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, /*drdy=*/false)).ok());
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg3), 0x00);
  EXPECT_EQ(rig.sim.data_ready_line().wait_edge(microseconds(100000)).code(),
            StatusCode::kDeadlineExceeded);
  EXPECT_GE(rig.sim.samples_produced(), 9U) << "the chip measured all the same";
  ASSERT_TRUE(data_ready_is(rig.drv, true));
}

// --- FIFO --------------------------------------------------------------------

/// Lets the chip produce `count` samples and returns their truths, in order
/// (the pin is not routed in these tests, so catching up consumes no edge).
std::vector<Eigen::Vector3d> produce(Rig& rig, int count) {
  return accelcal::test::collect_truths(rig.sim, rig.clock, microseconds(500), count);
}

TEST_P(Lis3dhBus, FifoKeepsOrderAndLevel) {
  // Noisy enough that consecutive samples differ by many LSB.
  Rig rig(GetParam(), quiet_sensor(0.05));
  ASSERT_TRUE(rig.drv.configure(rig.config(4, 100.0F, false, /*fifo=*/true)).ok());
  EXPECT_EQ(rig.drv.fifo_capacity(), 32U);
  RawSample buf[40];
  auto n = rig.drv.read_fifo(buf, 40);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0U);

  const std::vector<Eigen::Vector3d> truths = produce(rig, 10);
  EXPECT_EQ(rig.sim.fifo_level(), 10U);
  EXPECT_EQ(rig.sim.peek(reg::kFifoSrcReg) & 0x1F, 10);
  n = rig.drv.read_fifo(buf, 4);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 4U);
  n = rig.drv.read_fifo(buf + 4, 40);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 6U);
  const double gpc = rig.drv.g_per_count();
  for (std::size_t i = 0; i < 10; ++i) {
    SCOPED_TRACE(i);
    accelcal::test::expect_matches_truth(buf[i], truths[i], gpc);
  }
  n = rig.drv.read_fifo(buf, 40);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0U);
}

TEST_P(Lis3dhBus, FifoStreamModeDropsTheOldest) {
  Rig rig(GetParam(), quiet_sensor(0.05));
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 200.0F, false, true)).ok());
  const std::vector<Eigen::Vector3d> truths = produce(rig, 45);
  EXPECT_EQ(rig.sim.fifo_level(), 32U);
  EXPECT_NE(rig.sim.peek(reg::kFifoSrcReg) & reg::kFifoOvrn, 0);
  RawSample buf[64];
  auto n = rig.drv.read_fifo(buf, 64);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 32U);
  for (std::size_t i = 0; i < 32; ++i) {
    SCOPED_TRACE(i);
    accelcal::test::expect_matches_truth(buf[i], truths[45 - 32 + i], rig.drv.g_per_count());
  }
  EXPECT_EQ(rig.sim.fifo_level(), 0U);
}

TEST(Lis3dhFifo, ReadFifoArguments) {
  Rig rig(BusKind::kI2c);
  RawSample buf[4];
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  EXPECT_EQ(rig.drv.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition)
      << "configured without fifo";
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg5), 0x00);
  EXPECT_EQ(rig.sim.peek(reg::kFifoCtrlReg), 0x00);
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.drv.read_fifo(nullptr, 4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.read_fifo(buf, 0).status().code(), StatusCode::kInvalidArgument);
}

TEST(Lis3dhFifo, ReconfigureEmptiesTheFifo) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, false, true)).ok());
  (void)produce(rig, 5);
  EXPECT_EQ(rig.sim.fifo_level(), 5U);
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.sim.fifo_level(), 0U);
}

// --- Self-test ---------------------------------------------------------------

TEST_P(Lis3dhBus, SelfTestPassesAndRestoresTheConfiguration) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config(8, 400.0F, true, true)).ok());
  const std::uint8_t ctrl[] = {rig.sim.peek(reg::kCtrlReg1), rig.sim.peek(reg::kCtrlReg3),
                               rig.sim.peek(reg::kCtrlReg4), rig.sim.peek(reg::kCtrlReg5),
                               rig.sim.peek(reg::kFifoCtrlReg)};
  const std::uint32_t sleeps = rig.clock.sleeps();
  rig.bus.calls.clear();
  SelfTestReport report;
  const Status s = rig.drv.self_test(&report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(report.passed);
  for (int i = 0; i < 3; ++i) {
    // Typical deflection, in 10-bit counts of 4 mg, plus noise and rounding.
    EXPECT_NEAR(report.change_g[i], SimLis3dh::kSelfTestTypicalG, 0.006) << i;
    EXPECT_FLOAT_EQ(report.min_g[i], 0.068F);
    EXPECT_FLOAT_EQ(report.max_g[i], 1.44F);
  }
  EXPECT_GT(rig.clock.sleeps(), sleeps) << "waits with clock.sleep_for";
  // The procedure ran at ±2 g, normal mode, 50 Hz with self-test 0.
  bool odr50 = false, st_on = false, st_off_2g = false;
  for (const BusCall& op : rig.bus.calls) {
    if (!op.write || op.data.empty()) continue;
    const std::uint8_t r = static_cast<std::uint8_t>(op.first & 0x3F);
    if (r == reg::kCtrlReg1 && op.data[0] == 0x47) odr50 = true;
    if (r == reg::kCtrlReg4 && op.data[0] == 0x82) st_on = true;
    if (r == reg::kCtrlReg4 && op.data[0] == 0x80) st_off_2g = true;
  }
  EXPECT_TRUE(odr50);
  EXPECT_TRUE(st_on);
  EXPECT_TRUE(st_off_2g);
  // Restored.
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg1), ctrl[0]);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg3), ctrl[1]);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg4), ctrl[2]);
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg5), ctrl[3]);
  EXPECT_EQ(rig.sim.peek(reg::kFifoCtrlReg), ctrl[4]);
  EXPECT_EQ(rig.drv.range_g(), 8);
  EXPECT_FLOAT_EQ(rig.drv.rate_hz(), 400.0F);
  EXPECT_DOUBLE_EQ(rig.drv.g_per_count(), 0.004);
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  (void)produce(rig, 3);
  RawSample buf[8];
  auto n = rig.drv.read_fifo(buf, 8);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 3U);
  accelcal::test::expect_matches_truth(buf[2], rig.sim.latest_truth().reading,
                                       rig.drv.g_per_count());
}

TEST_P(Lis3dhBus, SelfTestFailsWithoutDeflection) {
  Rig rig(GetParam());
  rig.sim.set_self_test_gain(0.0);
  ASSERT_TRUE(rig.drv.configure(rig.config(2, 100.0F)).ok());
  SelfTestReport report;
  report.passed = true;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(report.passed);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(report.change_g[i], 0.0F, 0.006F);
    EXPECT_FLOAT_EQ(report.min_g[i], 0.068F);
  }
  EXPECT_EQ(rig.sim.peek(reg::kCtrlReg4), 0x88) << "configuration restored";
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

TEST(Lis3dhSelfTest, TooStrongDeflectionFails) {
  Rig rig(BusKind::kI2c);
  rig.sim.set_self_test_gain(4.5);  // 1.575 g > 1.44 g (and still inside ±2 g at 0 g on x, y)
  rig.device.place_at(Eigen::Vector3d::UnitZ(), 0);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(report.passed);
  EXPECT_GT(report.change_g[0], report.max_g[0]);
}

// --- Thermometer and state ---------------------------------------------------

TEST(Lis3dhState, NoThermometer) {
  Rig rig(BusKind::kI2c);
  EXPECT_FALSE(rig.drv.has_thermometer());
  float c = 1.0F;
  EXPECT_EQ(rig.drv.read_temperature(&c).code(), StatusCode::kUnsupported);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  EXPECT_EQ(rig.drv.read_temperature(&c).code(), StatusCode::kUnsupported);
}

TEST(Lis3dhSim, RelativeTemperatureThroughAdc3) {
  MotionModel motion = still_motion();
  motion.temp_start_c = 35.0;
  Rig rig(BusKind::kI2c, quiet_sensor(), motion);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  const std::uint8_t cfg = 0xC0;  // ADC_EN | TEMP_EN
  ASSERT_TRUE(rig.sim.write_registers(reg::kTempCfgReg, &cfg, 1, kDriverBusTimeout).ok());
  rig.wait_sample();
  std::uint8_t b[2] = {0, 0};
  ASSERT_TRUE(rig.sim.read_registers(0x80 | reg::kOutAdc3L, b, 2, kDriverBusTimeout).ok());
  const auto word = static_cast<std::int16_t>(b[0] | b[1] << 8);
  EXPECT_EQ(word / 64, 40);  // 10 °C above the simulation's zero, 4 digits/°C at 10 bits
}

TEST(Lis3dhState, CallsBeforeConfigure) {
  Rig rig(BusKind::kI2c);
  EXPECT_EQ(rig.drv.g_per_count(), 0.0);
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
  EXPECT_EQ(rig.drv.range_g(), 0);
  EXPECT_EQ(rig.drv.fifo_capacity(), 32U);
  RawSample s;
  SelfTestReport report;
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(rig.bus.calls.empty());
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  EXPECT_EQ(rig.drv.read(nullptr).code(), StatusCode::kInvalidArgument);
}

// --- Faults ------------------------------------------------------------------

TEST(Lis3dhFaults, I2cNackIsUnavailable) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  ChipFaults f;
  f.nack_from_transaction = rig.sim.transactions();
  rig.sim.set_faults(f);
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.configure(rig.config()).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition)
      << "a failed configure() leaves the driver unconfigured";
}

TEST(Lis3dhFaults, I2cNackMidBurst) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  ChipFaults f;
  f.nack_mid_burst_from = rig.sim.transactions();
  rig.sim.set_faults(f);
  EXPECT_TRUE(rig.drv.data_ready().ok()) << "single-byte reads still work";
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
}

TEST_P(Lis3dhBus, HangIsDeadlineExceeded) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config()).ok());
  ChipFaults f;
  f.hang_at_s = now_s(rig.clock);
  rig.sim.set_faults(f);
  const microseconds before = rig.clock.now();
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.clock.now() - before, kDriverBusTimeout) << "the driver's timeout was used";
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kDeadlineExceeded);
  SelfTestReport report;
  EXPECT_EQ(rig.drv.self_test(&report).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.drv.configure(rig.config()).code(), StatusCode::kDeadlineExceeded);
}

TEST_P(Lis3dhBus, ResetIsNoticedByVerifyConfiguration) {
  Rig rig(GetParam());
  ASSERT_TRUE(rig.drv.configure(rig.config(16, 50.0F)).ok());
  ASSERT_TRUE(rig.drv.verify_configuration().ok());
  ChipFaults f;
  f.reset_at_s = now_s(rig.clock) + 0.05;
  rig.sim.set_faults(f);
  rig.clock.sleep_for(microseconds(100000));
  const Status s = rig.drv.verify_configuration();
  EXPECT_TRUE(rig.sim.was_reset());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "lis3dh: configuration lost (chip reset?)");
  // After a reset the chip does not measure until configured again.
  rig.clock.sleep_for(microseconds(100000));
  ASSERT_TRUE(data_ready_is(rig.drv, false));
  ASSERT_TRUE(rig.drv.configure(rig.config(16, 50.0F)).ok());
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

TEST(Lis3dhFaults, VerifyNoticesAChangedRegister) {
  Rig rig(BusKind::kI2c);
  ASSERT_TRUE(rig.drv.configure(rig.config(2)).ok());
  const std::uint8_t other = 0x98;  // ±4 g instead of ±2 g
  ASSERT_TRUE(rig.sim.write_registers(reg::kCtrlReg4, &other, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
}

TEST(Lis3dhFaults, SpiDeadChipReadsAllOnes) {
  Rig rig(BusKind::kSpi);
  ChipFaults f;
  f.nack_from_transaction = 0;
  rig.sim.set_faults(f);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0xFF);
}

}  // namespace
