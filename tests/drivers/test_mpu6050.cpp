// SPDX-License-Identifier: MIT
// The MPU-6050 driver against the register-level simulated MPU-6050: bytes on
// the bus, counts against the HandDevice's truth, rates, data-ready, FIFO,
// self-test, thermometer and every injected fault.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "accelcal/drivers/mpu6050.hpp"
#include "accelcal/simulation/sim_mpu6050.hpp"
#include "driver_test_support.hpp"

namespace {

using accelcal::BusKind;
using accelcal::ChipId;
using accelcal::kDriverBusTimeout;
using accelcal::Mpu6050;
using accelcal::RawSample;
using accelcal::SelfTestReport;
using accelcal::Status;
using accelcal::StatusCode;
using accelcal::simulation::ChipFaults;
using accelcal::simulation::MotionModel;
using accelcal::simulation::SensorModel;
using accelcal::simulation::SimMpu6050;
using accelcal::test::BusCall;
using accelcal::test::catch_up;
using accelcal::test::data_ready_is;
using accelcal::test::expect_calls;
using accelcal::test::expect_matches_truth;
using accelcal::test::now_s;
using accelcal::test::rd;
using accelcal::test::wr;
namespace reg = accelcal::mpu6050_reg;
using std::chrono::microseconds;
using std::chrono::milliseconds;

// --- Test rig ------------------------------------------------------------------

SensorModel quiet_sensor() {
  return accelcal::test::quiet_sensor(1e-5);
}

/// 4 kHz: above every chip rate, so each chip sample is a fresh device sample.
MotionModel still_motion(double temp_c = 25.0) {
  return accelcal::test::still_motion(4000.0, temp_c);
}

struct Rig : accelcal::test::ChipRig<SimMpu6050, Mpu6050> {
  explicit Rig(const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(), BusKind kind = BusKind::kI2c,
               const SensorModel& sensor = quiet_sensor(),
               const MotionModel& motion = still_motion())
      : ChipRig(kind, 400000U, sensor, motion, up, 7) {}
};

accelcal::AccelConfig cfg(std::uint8_t range, float rate, bool irq = false, bool fifo = false) {
  return accelcal::test::accel_config(range, rate, irq, fifo);
}

/// Polls data_ready() at 1 ms until it says yes.
void wait_ready(Rig& rig) {
  ASSERT_TRUE(accelcal::test::wait_data_ready(rig.drv, rig.clock, milliseconds(1), 2000));
}

Eigen::Vector3d tilted() {
  return Eigen::Vector3d(0.36, -0.48, 0.8);
}  // unit length

// --- Identity and constants ----------------------------------------------------

TEST(Mpu6050, ConstantsFromTheDataSheet) {
  EXPECT_EQ(reg::kDefaultI2cAddress, 0x68);
  EXPECT_EQ(reg::kAlternateI2cAddress, 0x69);
  EXPECT_EQ(reg::kIdentityValue, 0x68);
  EXPECT_EQ(reg::kWhoAmI, 0x75);
  EXPECT_EQ(reg::kFifoRw, 0x74);
  EXPECT_FLOAT_EQ(reg::rate_for_divider(0), 1000.0F);
  EXPECT_FLOAT_EQ(reg::rate_for_divider(255), 3.90625F);
  EXPECT_NEAR(reg::factory_trim_g(1), 0.34F, 1e-6);
  EXPECT_NEAR(reg::factory_trim_g(31), 0.92F, 1e-6);
  EXPECT_EQ(reg::factory_trim_g(0), 0.0F);
  Rig rig;
  EXPECT_EQ(rig.drv.chip(), ChipId::kMpu6050);
  EXPECT_EQ(rig.drv.fifo_capacity(), 170U);
  EXPECT_TRUE(rig.drv.has_thermometer());
  EXPECT_EQ(rig.drv.g_per_count(), 0.0);
  EXPECT_EQ(rig.drv.rate_hz(), 0.0F);
  EXPECT_EQ(rig.drv.range_g(), 0);
}

TEST(Mpu6050, ProbeReadsWhoAmI) {
  Rig rig;
  Mpu6050& drv = rig.drv;
  accelcal::test::RecordingBus& bus = rig.bus;
  EXPECT_EQ(drv.identity_read(), 0);
  ASSERT_TRUE(drv.probe().ok());
  EXPECT_EQ(drv.identity_read(), 0x68);
  expect_calls(bus.calls, {rd(0x75, 1)});
}

TEST(Mpu6050, ProbeRejectsWrongIdentity) {
  Rig rig;
  ChipFaults f;
  f.wrong_identity = 0x70;  // an MPU-6500
  rig.sim.set_faults(f);
  const Status s = rig.drv.probe();
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.identity_read(), 0x70);
}

// --- Bytes on the bus ----------------------------------------------------------

TEST(Mpu6050, I2cFirstBytesAreThePlainRegisterAddress) {
  Rig rig;
  Mpu6050& drv = rig.drv;
  accelcal::test::RecordingBus& bus = rig.bus;
  const std::uint32_t sleeps = rig.clock.sleeps();
  ASSERT_TRUE(drv.configure(cfg(4, 100.0F, true, true)).ok());
  const std::vector<BusCall> expected = {
      rd(0x6B, 1),       // PWR_MGMT_1: asleep?
      wr(0x38, {0x00}),  // INT_ENABLE: pin quiet while reconfiguring
      wr(0x19, {0x09}),  // SMPLRT_DIV: 1 kHz / 10
      wr(0x1A, {0x03}),  // CONFIG: DLPF 44 Hz
      wr(0x1C, {0x08}),  // ACCEL_CONFIG: AFS_SEL 1 (±4 g)
      wr(0x37, {0x20}),  // INT_PIN_CFG: active high, push-pull, latched until INT_STATUS read
      wr(0x6B, {0x01}),  // PWR_MGMT_1: wake, PLL with X gyro
      wr(0x6A, {0x04}),  // USER_CTRL: FIFO_RESET
      wr(0x23, {0x08}),  // FIFO_EN: ACCEL_FIFO_EN
      wr(0x6A, {0x40}),  // USER_CTRL: FIFO_EN
      rd(0x3A, 7),       // discard the stale sample: INT_STATUS and the data
      wr(0x38, {0x01}),  // INT_ENABLE: DATA_RDY_EN
  };
  expect_calls(bus.calls, expected);
  EXPECT_EQ(rig.clock.sleeps(), sleeps + 1);  // the wake-up delay, once

  bus.calls.clear();
  rig.clock.sleep_for(milliseconds(25));
  RawSample s;
  ASSERT_TRUE(drv.read(&s).ok());
  ASSERT_TRUE(drv.data_ready().ok());
  RawSample fifo[8];
  accelcal::Result<std::size_t> n = drv.read_fifo(fifo, 8);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 2U);
  float t = 0.0F;
  ASSERT_TRUE(drv.read_temperature(&t).ok());
  ASSERT_TRUE(drv.verify_configuration().ok());
  const std::vector<BusCall> expected2 = {
      rd(0x3A, 7),   // one burst INT_STATUS, ACCEL_XOUT_H..ACCEL_ZOUT_L
      rd(0x3A, 1),   // INT_STATUS
      rd(0x3A, 1),   // read_fifo: INT_STATUS (releases the pin)
      rd(0x72, 2),   // FIFO_COUNTH/L
      rd(0x74, 12),  // FIFO_R_W burst: two samples
      rd(0x41, 2),   // TEMP_OUT_H/L
      rd(0x6B, 1),   // PWR_MGMT_1
      rd(0x19, 4),   // SMPLRT_DIV..ACCEL_CONFIG
  };
  expect_calls(bus.calls, expected2);

  // Already awake: a second configure() does not wait again.
  const std::uint32_t before = rig.clock.sleeps();
  ASSERT_TRUE(drv.configure(cfg(2, 100.0F)).ok());
  EXPECT_EQ(rig.clock.sleeps(), before);
}

TEST(Mpu6050, SpiBusIsRefused) {
  // The MPU-6050 is I2C only: the driver refuses an SPI bus without using it,
  // and the simulated chip on SPI answers nothing (every byte 0xFF).
  Rig rig(Eigen::Vector3d::UnitZ(), BusKind::kSpi);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnsupported);
  EXPECT_EQ(rig.drv.configure(cfg(2, 100.0F)).code(), StatusCode::kUnsupported);
  EXPECT_EQ(rig.sim.transactions(), 0);
  std::uint8_t id = 0;
  ASSERT_TRUE(rig.sim.read_registers(0x80 | 0x75, &id, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(id, 0xFF);
  ChipFaults f;
  f.nack_from_transaction = 0;  // SPI "NACK": the bus works, the bytes read 0xFF
  rig.sim.set_faults(f);
  ASSERT_TRUE(rig.sim.read_registers(0x75, &id, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(id, 0xFF);
}

// --- Counts against the truth ----------------------------------------------------

TEST(Mpu6050, EveryRangeMatchesTheTruth) {
  const std::uint8_t ranges[] = {2, 4, 8, 16};
  const double counts_per_g[] = {16384.0, 8192.0, 4096.0, 2048.0};
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(static_cast<int>(ranges[i]));
    Rig rig(tilted());
    ASSERT_TRUE(rig.drv.probe().ok());
    ASSERT_TRUE(rig.drv.configure(cfg(ranges[i], 100.0F)).ok());
    EXPECT_EQ(rig.drv.range_g(), ranges[i]);
    EXPECT_DOUBLE_EQ(rig.drv.g_per_count(), 1.0 / counts_per_g[i]);
    EXPECT_EQ(rig.sim.peek(reg::kAccelConfig), static_cast<std::uint8_t>(i << 3));
    for (int k = 0; k < 5; ++k) {
      wait_ready(rig);
      RawSample s;
      ASSERT_TRUE(rig.drv.read(&s).ok());
      expect_matches_truth(s, rig.sim.latest_truth().reading, rig.drv.g_per_count());
      EXPECT_NEAR(s.y, -0.48 * counts_per_g[i], 2.0);  // negative: sign-extended
    }
  }
}

TEST(Mpu6050, CountsAreBigEndianTwosComplement) {
  Rig rig(-Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  wait_ready(rig);
  std::uint8_t b[6];
  // The raw registers (catch-up happened in data_ready()).
  for (int i = 0; i < 6; ++i) b[i] = rig.sim.peek(static_cast<std::uint8_t>(0x3B + i));
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_EQ(s.z, static_cast<std::int16_t>((b[4] << 8) | b[5]));
  EXPECT_NEAR(s.z, -16384, 2);
  EXPECT_EQ(b[4], 0xC0);  // -16384 = 0xC000: the high byte comes first
}

TEST(Mpu6050, SaturatesAtFullScale) {
  SensorModel sensor = quiet_sensor();
  sensor.M = 3.0 * Eigen::Matrix3d::Identity();  // the device reads 3 g
  {
    Rig rig(Eigen::Vector3d::UnitZ(), BusKind::kI2c, sensor);
    ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
    wait_ready(rig);
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());
    EXPECT_EQ(s.z, 32767);
    ASSERT_TRUE(rig.drv.configure(cfg(4, 100.0F)).ok());
    wait_ready(rig);
    ASSERT_TRUE(rig.drv.read(&s).ok());
    expect_matches_truth(s, rig.sim.latest_truth().reading, rig.drv.g_per_count());
  }
  {
    Rig rig(-Eigen::Vector3d::UnitZ(), BusKind::kI2c, sensor);
    ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
    wait_ready(rig);
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());
    EXPECT_EQ(s.z, -32768);
  }
}

// --- Rates ---------------------------------------------------------------------

TEST(Mpu6050, NearestRateFromTheDivider) {
  struct Case {
    float asked;
    std::uint8_t div;
    std::uint8_t dlpf;
  };
  const Case cases[] = {
      {100.0F, 9, 3}, {1000.0F, 0, 1}, {1400.0F, 0, 1}, {50.0F, 19, 4},
      {12.5F, 79, 6}, {333.0F, 2, 2},  {7.0F, 142, 6},  {3.0F, 255, 6},
      {400.0F, 2, 2}, {200.0F, 4, 2},  {500.0F, 1, 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.asked);
    Rig rig;
    ASSERT_TRUE(rig.drv.configure(cfg(2, c.asked)).ok());
    EXPECT_EQ(rig.sim.peek(reg::kSmplrtDiv), c.div);
    EXPECT_EQ(rig.sim.peek(reg::kConfig), c.dlpf);
    EXPECT_EQ(rig.drv.sample_rate_divider(), c.div);
    EXPECT_FLOAT_EQ(rig.drv.rate_hz(), 1000.0F / (1.0F + c.div));
  }
}

TEST(Mpu6050, RejectsRatesAndRangesTheChipLacks) {
  Rig rig;
  const float bad_rates[] = {1600.0F,
                             2.0F,
                             0.0F,
                             -5.0F,
                             std::numeric_limits<float>::quiet_NaN(),
                             std::numeric_limits<float>::infinity()};
  for (float r : bad_rates) {
    EXPECT_EQ(rig.drv.configure(cfg(2, r)).code(), StatusCode::kInvalidArgument) << r;
  }
  const std::uint8_t bad_ranges[] = {0, 1, 3, 6, 32};
  for (std::uint8_t g : bad_ranges) {
    EXPECT_EQ(rig.drv.configure(cfg(g, 100.0F)).code(), StatusCode::kInvalidArgument) << int(g);
  }
  EXPECT_EQ(rig.sim.transactions(), 0);  // refused before touching the chip
}

TEST(Mpu6050, ChipRunsAtTheConfiguredRate) {
  for (float rate : {50.0F, 250.0F, 1000.0F}) {
    SCOPED_TRACE(rate);
    Rig rig;
    ASSERT_TRUE(rig.drv.configure(cfg(2, rate)).ok());
    catch_up(rig.sim);
    const std::uint64_t start = rig.sim.samples_produced();
    rig.clock.advance(std::chrono::seconds(2));
    catch_up(rig.sim);
    const double produced = static_cast<double>(rig.sim.samples_produced() - start);
    EXPECT_NEAR(produced, 2.0 * rig.drv.rate_hz(), 1.0);
  }
}

TEST(Mpu6050, AsleepUntilConfigured) {
  Rig rig;
  ASSERT_TRUE(rig.drv.probe().ok());
  rig.clock.advance(std::chrono::seconds(1));
  catch_up(rig.sim);
  EXPECT_EQ(rig.sim.samples_produced(), 0U);
  EXPECT_EQ(rig.sim.peek(reg::kPwrMgmt1), 0x40);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  // Only 100 Hz samples, also during the wake-up delay.
  EXPECT_NEAR(static_cast<double>(rig.sim.samples_produced()), 3.0, 1.0);
  rig.clock.advance(std::chrono::seconds(1));
  catch_up(rig.sim);
  EXPECT_NEAR(static_cast<double>(rig.sim.samples_produced()), 103.0, 2.0);
}

// --- Data ready ------------------------------------------------------------------

TEST(Mpu6050, DataReadyTogglesWithReads) {
  Rig rig(tilted());
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, false));  // the stale sample was discarded
  rig.clock.sleep_for(milliseconds(11));
  ASSERT_TRUE(data_ready_is(rig.drv, true));
  ASSERT_TRUE(
      data_ready_is(rig.drv, true));  // INT_STATUS was cleared by the read; the driver remembers
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  expect_matches_truth(s, rig.sim.latest_truth().reading, rig.drv.g_per_count());
  ASSERT_TRUE(data_ready_is(rig.drv, false));
  rig.clock.sleep_for(milliseconds(10));
  ASSERT_TRUE(data_ready_is(rig.drv, true));
}

TEST(Mpu6050, InterruptEdgesWhenRouted) {
  Rig rig(tilted());
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, true)).ok());
  EXPECT_EQ(rig.sim.peek(reg::kIntEnable), reg::kDataRdyInt);
  accelcal::DataReadyLine& line = rig.sim.data_ready_line();
  microseconds last{-1};
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok()) << i;
    const microseconds now = rig.clock.now();
    if (last.count() >= 0) {
      EXPECT_NEAR(static_cast<double>((now - last).count()), 10000.0, 300.0);
    }
    last = now;
    RawSample s;
    ASSERT_TRUE(rig.drv.read(&s).ok());  // releases the latched pin
    expect_matches_truth(s, rig.sim.latest_truth().reading, rig.drv.g_per_count());
  }
  // Latched: without a read the pin stays high, so no new edge.
  ASSERT_TRUE(line.wait_edge(milliseconds(50)).ok());
  EXPECT_EQ(line.wait_edge(milliseconds(50)).code(), StatusCode::kDeadlineExceeded);
  RawSample s;
  ASSERT_TRUE(rig.drv.read(&s).ok());
  EXPECT_TRUE(line.wait_edge(milliseconds(50)).ok());
}

TEST(Mpu6050, PinPulsesEvenWhenNotRouted) {
  // DATA_RDY_INT needs DATA_RDY_EN, which also drives the INT pin: the
  // driver always sets it, so the pin pulses with data_ready_interrupt =
  // false too (documented in mpu6050.hpp; the conformance suite skips its
  // "no edge when not routed" check for this chip).
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false)).ok());
  EXPECT_EQ(rig.sim.peek(reg::kIntEnable), reg::kDataRdyInt);
  EXPECT_TRUE(rig.sim.data_ready_line().wait_edge(milliseconds(100)).ok());
  ASSERT_TRUE(data_ready_is(rig.drv, true));  // the status register works
}

TEST(SimMpu6050, DataReadyIntOnlyWhileDataRdyEn) {
  // A driver that forgot DATA_RDY_EN would never see data: the simulated
  // chip sets DATA_RDY_INT only while the interrupt is enabled.
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false)).ok());
  const std::uint8_t off = 0x00;
  ASSERT_TRUE(rig.sim.write_registers(reg::kIntEnable, &off, 1, kDriverBusTimeout).ok());
  std::uint8_t status = 0xFF;
  ASSERT_TRUE(rig.sim.read_registers(reg::kIntStatus, &status, 1, kDriverBusTimeout).ok());
  rig.clock.advance(milliseconds(50));  // five samples
  catch_up(rig.sim);
  EXPECT_GE(rig.sim.samples_produced(), 5U);
  EXPECT_EQ(rig.sim.peek(reg::kIntStatus) & reg::kDataRdyInt, 0);
  ASSERT_TRUE(data_ready_is(rig.drv, false));
  EXPECT_EQ(rig.sim.data_ready_line().wait_edge(milliseconds(50)).code(),
            StatusCode::kDeadlineExceeded);
  // Enabled again, the next sample sets it.
  const std::uint8_t on = reg::kDataRdyInt;
  ASSERT_TRUE(rig.sim.write_registers(reg::kIntEnable, &on, 1, kDriverBusTimeout).ok());
  wait_ready(rig);
}

TEST(Mpu6050, NoEdgeWhenThePinIsDead) {
  Rig rig;
  ChipFaults f;
  f.drdy_dead_at_s = 0.0;
  rig.sim.set_faults(f);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, true)).ok());
  EXPECT_EQ(rig.sim.data_ready_line().wait_edge(milliseconds(100)).code(),
            StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(data_ready_is(rig.drv, true));
}

TEST(SimMpu6050, PulseModeGivesAnEdgePerSampleWithoutReads) {
  // The mode the driver does not use (LATCH_INT_EN = 0: 50 us pulses).
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, true)).ok());
  const std::uint8_t pulse = 0x00;
  ASSERT_TRUE(rig.sim.write_registers(reg::kIntPinCfg, &pulse, 1, kDriverBusTimeout).ok());
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(rig.sim.data_ready_line().wait_edge(milliseconds(20)).ok()) << i;
  }
}

// --- FIFO ------------------------------------------------------------------------

TEST(Mpu6050, FifoKeepsOrderAndLevel) {
  MotionModel motion = still_motion();
  motion.motion_seconds = 0.5;
  motion.hand_accel_g = 0.3;
  Rig rig(Eigen::Vector3d::UnitZ(), BusKind::kI2c, quiet_sensor(), motion);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  rig.device.move_to(Eigen::Vector3d::UnitX(), 1);  // every sample differs
  const std::vector<Eigen::Vector3d> truths =
      accelcal::test::collect_truths(rig.sim, rig.clock, milliseconds(1), 30);
  ASSERT_EQ(truths.size(), 30U);
  EXPECT_EQ(rig.sim.fifo_level(), 6 * truths.size());

  RawSample out[64];
  accelcal::Result<std::size_t> n = rig.drv.read_fifo(out, 10);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 10U);
  for (std::size_t i = 0; i < 10; ++i) {
    SCOPED_TRACE(i);
    expect_matches_truth(out[i], truths[i], rig.drv.g_per_count());
  }
  EXPECT_EQ(rig.sim.fifo_level(), 6 * (truths.size() - 10));
  n = rig.drv.read_fifo(out, 64);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, truths.size() - 10);
  for (std::size_t i = 0; i < *n; ++i) {
    SCOPED_TRACE(i);
    expect_matches_truth(out[i], truths[10 + i], rig.drv.g_per_count());
  }
  n = rig.drv.read_fifo(out, 64);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0U);
  // Neighbouring samples really differ (so the order check means something).
  EXPECT_GT((truths[5] - truths[20]).norm(), 0.01);
}

TEST(Mpu6050, FifoOverflowKeepsWholeNewestSamples) {
  Rig rig(Eigen::Vector3d(0.6, 0.0, 0.8));
  ASSERT_TRUE(rig.drv.configure(cfg(2, 1000.0F, false, true)).ok());
  rig.clock.advance(milliseconds(400));  // 400 samples into a 170-sample FIFO
  catch_up(rig.sim);
  EXPECT_EQ(rig.sim.fifo_level(), 1024U);  // full, the oldest sample cut
  EXPECT_NE(rig.sim.peek(reg::kIntStatus) & reg::kFifoOflowInt, 0);
  std::vector<RawSample> out(256);
  accelcal::Result<std::size_t> n = rig.drv.read_fifo(out.data(), out.size());
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(*n, 170U);
  const double gpc = rig.drv.g_per_count();
  for (std::size_t i = 0; i < *n; ++i) {
    SCOPED_TRACE(i);  // a misaligned frame would show swapped or garbled axes
    EXPECT_NEAR(out[i].x * gpc, 0.6, 1e-3);
    EXPECT_NEAR(out[i].y * gpc, 0.0, 1e-3);
    EXPECT_NEAR(out[i].z * gpc, 0.8, 1e-3);
  }
}

TEST(Mpu6050, FifoPreconditions) {
  Rig rig;
  RawSample out[4];
  EXPECT_EQ(rig.drv.read_fifo(out, 4).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, false)).ok());
  EXPECT_EQ(rig.sim.peek(reg::kUserCtrl), 0);  // bypassed
  EXPECT_EQ(rig.sim.peek(reg::kFifoEn), 0);
  EXPECT_EQ(rig.drv.read_fifo(out, 4).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.drv.read_fifo(nullptr, 4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.read_fifo(out, 0).status().code(), StatusCode::kInvalidArgument);
}

TEST(Mpu6050, ConfigureEmptiesTheFifo) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  rig.clock.advance(milliseconds(200));
  catch_up(rig.sim);
  EXPECT_GT(rig.sim.fifo_level(), 0U);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  EXPECT_EQ(rig.sim.fifo_level(), 0U);
}

// --- Self-test -------------------------------------------------------------------

TEST(Mpu6050, SelfTestPassesAndRestoresTheConfiguration) {
  Rig rig(tilted());
  ASSERT_TRUE(rig.drv.configure(cfg(4, 100.0F, true, true)).ok());
  const std::uint32_t sleeps = rig.clock.sleeps();
  SelfTestReport rep;
  const Status s = rig.drv.self_test(&rep);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(rep.passed);
  EXPECT_GT(rig.clock.sleeps(), sleeps);       // waited with the clock
  const std::uint8_t codes[3] = {16, 12, 20};  // the simulated chip's factory trim
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(a);
    const float ft = reg::factory_trim_g(codes[a]);
    EXPECT_NEAR(rep.change_g[a], ft, 2e-3);
    EXPECT_NEAR(rep.min_g[a], 0.86F * ft, 1e-6);
    EXPECT_NEAR(rep.max_g[a], 1.14F * ft, 1e-6);
    EXPECT_GT(rep.change_g[a], rep.min_g[a]);
    EXPECT_LT(rep.change_g[a], rep.max_g[a]);
  }
  // Restored: ±4 g, 100 Hz, interrupt and FIFO, self-test bits off.
  EXPECT_EQ(rig.drv.range_g(), 4);
  EXPECT_FLOAT_EQ(rig.drv.rate_hz(), 100.0F);
  EXPECT_EQ(rig.sim.peek(reg::kAccelConfig), 0x08);
  EXPECT_EQ(rig.sim.peek(reg::kSmplrtDiv), 9);
  EXPECT_EQ(rig.sim.peek(reg::kIntEnable), 0x01);
  EXPECT_EQ(rig.sim.peek(reg::kUserCtrl), 0x40);
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  wait_ready(rig);
  RawSample out;
  ASSERT_TRUE(rig.drv.read(&out).ok());
  expect_matches_truth(out, rig.sim.latest_truth().reading, rig.drv.g_per_count());
}

TEST(Mpu6050, SelfTestFailsWithoutResponse) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  rig.sim.set_self_test_gain(0.0);
  SelfTestReport rep;
  EXPECT_EQ(rig.drv.self_test(&rep).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(rep.passed);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(rep.change_g[a], 0.0F, 2e-3);
    EXPECT_GT(rep.min_g[a], 0.25F);
  }
  EXPECT_EQ(rig.drv.range_g(), 2);
  EXPECT_EQ(rig.sim.peek(reg::kAccelConfig), 0x00);
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

TEST(Mpu6050, SelfTestFailsWhenTheResponseIsTooLarge) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  rig.sim.set_self_test_gain(1.2);  // 20 % above the factory trim
  SelfTestReport rep;
  EXPECT_EQ(rig.drv.self_test(&rep).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(rep.passed);
  EXPECT_GT(rep.change_g[2], rep.max_g[2]);
  rig.sim.set_self_test_gain(1.1);  // within ±14 %
  EXPECT_TRUE(rig.drv.self_test(&rep).ok());
  EXPECT_TRUE(rep.passed);
}

TEST(Mpu6050, SelfTestFailsWithoutFactoryTrim) {
  Rig rig;
  rig.sim.set_factory_trim(0, 12, 20);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  SelfTestReport rep;
  EXPECT_EQ(rig.drv.self_test(&rep).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(rep.passed);
}

TEST(SimMpu6050, FactoryTrimEncoding) {
  Rig rig;
  rig.sim.set_factory_trim(0x15, 0x0A, 0x1F);
  std::uint8_t regs[4];
  for (int i = 0; i < 4; ++i) regs[i] = rig.sim.peek(static_cast<std::uint8_t>(0x0D + i));
  std::uint8_t codes[3];
  reg::decode_accel_trim(regs, codes);
  EXPECT_EQ(codes[0], 0x15);
  EXPECT_EQ(codes[1], 0x0A);
  EXPECT_EQ(codes[2], 0x1F);
  EXPECT_EQ(regs[3], ((0x15 & 3) << 4) | ((0x0A & 3) << 2) | (0x1F & 3));
}

// --- Thermometer -----------------------------------------------------------------

TEST(Mpu6050, TemperatureMatchesTheTruth) {
  for (double t : {-10.0, 25.0, 31.7, 80.0}) {
    SCOPED_TRACE(t);
    Rig rig(Eigen::Vector3d::UnitZ(), BusKind::kI2c, quiet_sensor(), still_motion(t));
    float c = 0.0F;
    EXPECT_EQ(rig.drv.read_temperature(&c).code(), StatusCode::kFailedPrecondition);
    ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
    EXPECT_EQ(rig.drv.read_temperature(nullptr).code(), StatusCode::kInvalidArgument);
    rig.clock.sleep_for(milliseconds(20));
    ASSERT_TRUE(rig.drv.read_temperature(&c).ok());
    EXPECT_NEAR(c, rig.sim.latest_truth().temp_c, 0.5 / 340.0 + 1e-4);
  }
}

// --- Preconditions ---------------------------------------------------------------

TEST(Mpu6050, CallsBeforeConfigureFail) {
  Rig rig;
  RawSample s;
  SelfTestReport rep;
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.self_test(&rep).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(rig.sim.transactions(), 0);
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  EXPECT_EQ(rig.drv.read(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(rig.drv.self_test(nullptr).code(), StatusCode::kInvalidArgument);
}

// --- Faults ----------------------------------------------------------------------

TEST(Mpu6050, NackIsUnavailable) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  ChipFaults f;
  f.nack_from_transaction = rig.sim.transactions();
  rig.sim.set_faults(f);
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kUnavailable);
  float c = 0.0F;
  EXPECT_EQ(rig.drv.read_temperature(&c).code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kUnavailable);
  EXPECT_EQ(rig.drv.configure(cfg(2, 100.0F)).code(), StatusCode::kUnavailable);
}

TEST(Mpu6050, NackMidBurstFailsBurstReadsOnly) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  ChipFaults f;
  f.nack_mid_burst_from = rig.sim.transactions();
  rig.sim.set_faults(f);
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kUnavailable);
  rig.clock.sleep_for(milliseconds(50));
  RawSample out[8];
  EXPECT_EQ(rig.drv.read_fifo(out, 8).status().code(), StatusCode::kUnavailable);
  EXPECT_TRUE(rig.drv.probe().ok());  // one byte: unaffected
}

TEST(Mpu6050, HangIsDeadlineExceeded) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F)).ok());
  ChipFaults f;
  f.hang_at_s = now_s(rig.clock);
  rig.sim.set_faults(f);
  const microseconds t0 = rig.clock.now();
  RawSample s;
  EXPECT_EQ(rig.drv.read(&s).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.clock.now() - t0, kDriverBusTimeout);  // the driver's bus timeout
  EXPECT_EQ(rig.drv.probe().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.drv.data_ready().status().code(), StatusCode::kDeadlineExceeded);
  SelfTestReport rep;
  EXPECT_EQ(rig.drv.self_test(&rep).code(), StatusCode::kDeadlineExceeded);
}

TEST(Mpu6050, ResetIsCaughtByVerifyConfiguration) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(8, 200.0F, true, true)).ok());
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
  ChipFaults f;
  f.reset_at_s = now_s(rig.clock) + 0.5;
  rig.sim.set_faults(f);
  rig.clock.advance(std::chrono::seconds(1));
  const Status s = rig.drv.verify_configuration();
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "mpu6050: configuration lost (chip reset?)");
  EXPECT_TRUE(rig.sim.was_reset());
  EXPECT_EQ(rig.sim.peek(reg::kPwrMgmt1), 0x40);  // asleep again
  ASSERT_TRUE(rig.drv.configure(cfg(8, 200.0F, true, true)).ok());
  EXPECT_TRUE(rig.drv.verify_configuration().ok());
}

TEST(Mpu6050, VerifyConfigurationSeesChangedRegisters) {
  Rig rig;
  ASSERT_TRUE(rig.drv.configure(cfg(8, 200.0F)).ok());
  const std::uint8_t other = 0x18;  // ±16 g behind the driver's back
  ASSERT_TRUE(rig.sim.write_registers(reg::kAccelConfig, &other, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.drv.verify_configuration().code(), StatusCode::kFailedPrecondition);
}

// --- The simulated chip's register rules -------------------------------------------

TEST(SimMpu6050, PowerOnDefaultsAndReadOnlyRegisters) {
  Rig rig;
  EXPECT_EQ(rig.sim.peek(reg::kPwrMgmt1), 0x40);
  EXPECT_EQ(rig.sim.peek(reg::kWhoAmI), 0x68);
  EXPECT_EQ(rig.sim.peek(reg::kAccelConfig), 0x00);
  EXPECT_EQ(rig.sim.peek(reg::kSmplrtDiv), 0x00);
  EXPECT_EQ(rig.sim.peek(reg::kIntPinCfg), 0x00);
  const std::uint8_t junk[2] = {0x12, 0x34};
  ASSERT_TRUE(rig.sim.write_registers(reg::kWhoAmI, junk, 1, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(reg::kAccelXoutH, junk, 2, kDriverBusTimeout).ok());
  ASSERT_TRUE(rig.sim.write_registers(reg::kSelfTestX, junk, 2, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(reg::kWhoAmI), 0x68);
  EXPECT_EQ(rig.sim.peek(reg::kAccelXoutH), 0x00);
  EXPECT_NE(rig.sim.peek(reg::kSelfTestX), 0x12);
  // DEVICE_RESET brings back the defaults.
  ASSERT_TRUE(rig.drv.configure(cfg(16, 500.0F)).ok());
  const std::uint8_t reset = reg::kDeviceReset;
  ASSERT_TRUE(rig.sim.write_registers(reg::kPwrMgmt1, &reset, 1, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.peek(reg::kPwrMgmt1), 0x40);
  EXPECT_EQ(rig.sim.peek(reg::kAccelConfig), 0x00);
}

TEST(SimMpu6050, BurstsIncrementExceptAtFifoRw) {
  Rig rig(tilted());
  ASSERT_TRUE(rig.drv.configure(cfg(2, 100.0F, false, true)).ok());
  rig.clock.sleep_for(milliseconds(35));  // three samples
  std::uint8_t fifo[18];
  std::uint8_t count[2];
  ASSERT_TRUE(rig.sim.read_registers(reg::kFifoCountH, count, 2, kDriverBusTimeout).ok());
  EXPECT_EQ((count[0] << 8) | count[1], 18);
  ASSERT_TRUE(rig.sim.read_registers(reg::kFifoRw, fifo, 18, kDriverBusTimeout).ok());
  EXPECT_EQ(rig.sim.fifo_level(), 0U);
  // Each 6-byte frame is a whole accelerometer sample: z ≈ 0.8 g = 13107 counts.
  for (int k = 0; k < 3; ++k) {
    const auto z = static_cast<std::int16_t>((fifo[6 * k + 4] << 8) | fifo[6 * k + 5]);
    EXPECT_NEAR(z, 0.8 * 16384.0, 3.0);
  }
  // A burst over the data registers increments: X, Y, Z, TEMP.
  std::uint8_t data[8];
  ASSERT_TRUE(rig.sim.read_registers(reg::kAccelXoutH, data, 8, kDriverBusTimeout).ok());
  const auto y = static_cast<std::int16_t>((data[2] << 8) | data[3]);
  EXPECT_NEAR(y, -0.48 * 16384.0, 3.0);
  const auto temp = static_cast<std::int16_t>((data[6] << 8) | data[7]);
  EXPECT_NEAR(temp / 340.0 + 36.53, 25.0, 0.01);
}

}  // namespace
