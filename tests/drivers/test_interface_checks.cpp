// SPDX-License-Identifier: MIT
// The checks Accelerometer and RegisterBus make for every implementation: a
// driver and a bus written here implement only the private operations and
// count how often they are reached, so each refused call is seen to stop
// before its operation.
#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "accelcal/drivers/accelerometer.hpp"
#include "accelcal/drivers/register_bus.hpp"
#include "accelcal/status.hpp"

namespace {

using accelcal::AccelConfig;
using accelcal::Accelerometer;
using accelcal::BusKind;
using accelcal::ChipId;
using accelcal::OutputLimits;
using accelcal::RawSample;
using accelcal::RegisterBus;
using accelcal::Result;
using accelcal::SelfTestReport;
using accelcal::Status;
using accelcal::StatusCode;
using std::chrono::microseconds;

// How often each operation of a driver or bus was reached.
struct Calls {
  int probe = 0;
  int configure = 0;
  int data_ready = 0;
  int read = 0;
  int read_fifo = 0;
  int self_test = 0;
  int temperature = 0;
  int verify = 0;
  int total() const {
    return probe + configure + data_ready + read + read_fifo + self_test + temperature + verify;
  }
};

// A chip that is not one of accelcal's: it answers every operation at once,
// accepts ±2 g only, and may have a thermometer.
class CountingChip final : public Accelerometer {
 public:
  explicit CountingChip(bool thermometer) : Accelerometer(kMessages), thermometer_(thermometer) {}
  Calls calls;
  bool fail_configure = false;

 private:
  static constexpr accelcal::RefusalMessages kMessages{
      "counting: configure() first", "counting: FIFO not enabled by configure()",
      "counting: null output", "counting: null or empty FIFO buffer", "counting: no thermometer"};

  ChipId do_chip() const noexcept override { return ChipId::kLis3dh; }
  Status do_probe() noexcept override {
    ++calls.probe;
    return Status::Ok();
  }
  std::uint8_t do_identity_read() const noexcept override { return 0x42; }
  Status do_configure(const AccelConfig& config) noexcept override {
    ++calls.configure;
    if (config.range_g != 2) return Status(StatusCode::kInvalidArgument, "counting: ±2 g only");
    return fail_configure ? Status(StatusCode::kUnavailable, "lis3dh: bus gone") : Status::Ok();
  }
  Result<bool> do_data_ready() noexcept override {
    ++calls.data_ready;
    return true;
  }
  Status do_read(RawSample& out) noexcept override {
    ++calls.read;
    out.x = 1;
    return Status::Ok();
  }
  Result<std::size_t> do_read_fifo(RawSample* /*out*/, std::size_t capacity) noexcept override {
    ++calls.read_fifo;
    return capacity;
  }
  Status do_self_test(SelfTestReport& report) noexcept override {
    ++calls.self_test;
    report.passed = true;
    return Status::Ok();
  }
  bool do_has_thermometer() const noexcept override { return thermometer_; }
  Status do_read_temperature(float& celsius) noexcept override {
    ++calls.temperature;
    celsius = 21.0F;
    return Status::Ok();
  }
  Status do_verify_configuration() noexcept override {
    ++calls.verify;
    return Status::Ok();
  }
  double do_g_per_count() const noexcept override { return 0.001; }
  float do_rate_hz() const noexcept override { return 50.0F; }
  OutputLimits do_output_limits() const noexcept override { return {-2000, 2000}; }
  std::size_t do_fifo_capacity() const noexcept override { return 8; }

  bool thermometer_;
};

AccelConfig config(bool fifo = false, std::uint8_t range_g = 2) {
  AccelConfig c;
  c.range_g = range_g;
  c.fifo = fifo;
  return c;
}

TEST(AccelerometerChecks, CallsBeforeConfigureNeverReachTheDriver) {
  CountingChip chip(true);
  RawSample s;
  RawSample buf[4];
  SelfTestReport report;
  EXPECT_EQ(chip.data_ready().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.self_test(&report).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.verify_configuration().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.calls.total(), 0);
  // What configure() sets reads as 0 until then.
  EXPECT_EQ(chip.g_per_count(), 0.0);
  EXPECT_EQ(chip.rate_hz(), 0.0F);
  EXPECT_EQ(chip.range_g(), 0);
  EXPECT_EQ(chip.output_limits().highest, 0);
  // The refusals carry the driver's own messages.
  EXPECT_STREQ(chip.read(&s).message(), "counting: configure() first");
}

TEST(AccelerometerChecks, ConfiguredCallsReachTheDriverOnce) {
  CountingChip chip(true);
  ASSERT_TRUE(chip.configure(config(true)).ok());
  EXPECT_EQ(chip.calls.configure, 1);
  RawSample s;
  RawSample buf[4];
  SelfTestReport report;
  float c = 0.0F;
  EXPECT_TRUE(chip.data_ready().ok());
  EXPECT_TRUE(chip.read(&s).ok());
  EXPECT_EQ(s.x, 1);
  EXPECT_EQ(*chip.read_fifo(buf, 4), 4U);
  EXPECT_TRUE(chip.self_test(&report).ok());
  EXPECT_TRUE(chip.read_temperature(&c).ok());
  EXPECT_EQ(c, 21.0F);
  EXPECT_TRUE(chip.verify_configuration().ok());
  EXPECT_EQ(chip.calls.total(), 7);
  EXPECT_EQ(chip.range_g(), 2);
  EXPECT_EQ(chip.rate_hz(), 50.0F);
  EXPECT_EQ(chip.fifo_capacity(), 8U);
  EXPECT_EQ(chip.identity_read(), 0x42);
}

TEST(AccelerometerChecks, ReadFifoNeedsTheFifo) {
  CountingChip chip(false);
  ASSERT_TRUE(chip.configure(config(false)).ok());
  RawSample buf[4];
  EXPECT_EQ(chip.read_fifo(buf, 4).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.calls.read_fifo, 0);
}

TEST(AccelerometerChecks, NullOutputsAndNoRoomAreInvalidArgument) {
  CountingChip chip(true);
  // Arguments are checked first, before the state.
  EXPECT_EQ(chip.read(nullptr).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(chip.configure(config(true)).ok());
  RawSample buf[4];
  EXPECT_EQ(chip.read(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.read_fifo(nullptr, 4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.read_fifo(buf, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.self_test(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.read_temperature(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.calls.read + chip.calls.read_fifo + chip.calls.self_test + chip.calls.temperature,
            0);
}

TEST(AccelerometerChecks, NoThermometerIsUnsupported) {
  CountingChip chip(false);
  ASSERT_TRUE(chip.configure(config()).ok());
  float c = 0.0F;
  EXPECT_EQ(chip.read_temperature(&c).code(), StatusCode::kUnsupported);
  EXPECT_EQ(chip.read_temperature(nullptr).code(), StatusCode::kUnsupported);
  EXPECT_EQ(chip.calls.temperature, 0);
}

TEST(AccelerometerChecks, ARefusedConfigurationKeepsTheOldOne) {
  CountingChip chip(false);
  ASSERT_TRUE(chip.configure(config(true)).ok());
  EXPECT_EQ(chip.configure(config(false, 4)).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(chip.calls.configure, 2);
  EXPECT_EQ(chip.range_g(), 2);
  RawSample buf[4];
  EXPECT_TRUE(chip.read_fifo(buf, 4).ok()) << "still configured with the FIFO";
}

TEST(AccelerometerChecks, AFailedConfigurationLeavesItUnconfigured) {
  CountingChip chip(false);
  ASSERT_TRUE(chip.configure(config()).ok());
  chip.fail_configure = true;
  EXPECT_EQ(chip.configure(config()).code(), StatusCode::kUnavailable);
  RawSample s;
  EXPECT_EQ(chip.read(&s).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(chip.range_g(), 0);
}

// A bus that copies a fixed byte into every read and counts transactions.
class CountingBus final : public RegisterBus {
 public:
  BusKind kind() const noexcept override { return BusKind::kI2c; }
  int reads = 0;
  int writes = 0;

 private:
  Status do_read_registers(std::uint8_t /*first*/, std::uint8_t* out, std::size_t n,
                           microseconds /*timeout*/) noexcept override {
    ++reads;
    std::memset(out, 0xA5, n);
    return Status::Ok();
  }
  Status do_write_registers(std::uint8_t /*first*/, const std::uint8_t* /*data*/, std::size_t /*n*/,
                            microseconds /*timeout*/) noexcept override {
    ++writes;
    return Status::Ok();
  }
};

TEST(RegisterBusChecks, BadArgumentsNeverReachTheBus) {
  CountingBus bus;
  std::uint8_t b[2] = {};
  const microseconds t{1000};
  EXPECT_EQ(bus.read_registers(0x00, nullptr, 1, t).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.read_registers(0x00, b, 0, t).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.write_registers(0x00, nullptr, 1, t).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.reads + bus.writes, 0);
}

TEST(RegisterBusChecks, ValidTransactionsReachTheBus) {
  CountingBus bus;
  std::uint8_t b[2] = {};
  const microseconds t{1000};
  ASSERT_TRUE(bus.read_registers(0x00, b, 2, t).ok());
  EXPECT_EQ(b[1], 0xA5);
  // n == 0 sends the first byte alone, with or without a buffer.
  EXPECT_TRUE(bus.write_registers(0x00, nullptr, 0, t).ok());
  EXPECT_TRUE(accelcal::write_register(bus, 0x2D, 0x08, t).ok());
  EXPECT_EQ(bus.reads, 1);
  EXPECT_EQ(bus.writes, 2);
}

}  // namespace
