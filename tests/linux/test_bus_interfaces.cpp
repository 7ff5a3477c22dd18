// SPDX-License-Identifier: MIT
// The core's driver interfaces (header-only, no heap): Clock, VirtualClock,
// Deadline, and a RegisterBus implemented the way a firmware board would,
// used the way a chip driver will (first-byte bits chosen by the driver).
#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/drivers/data_ready.hpp"
#include "accelcal/drivers/register_bus.hpp"

namespace accelcal {
namespace {

using std::chrono::microseconds;

TEST(VirtualClock, MovesOnlyWhenTold) {
  VirtualClock clock;
  EXPECT_EQ(clock.now(), microseconds(0));
  clock.sleep_for(microseconds(250));
  clock.sleep_for(microseconds(-3));  // ignored, but counted as a sleep
  clock.advance(microseconds(50));
  EXPECT_EQ(clock.now(), microseconds(300));
  EXPECT_EQ(clock.sleeps(), 2u);
  clock.advance(microseconds::max());
  EXPECT_EQ(clock.now(), microseconds::max());  // saturates
}

TEST(Deadline, ExpiresOnVirtualTime) {
  VirtualClock clock(microseconds(1000));
  const Deadline d(clock, microseconds(500));
  EXPECT_FALSE(d.expired());
  EXPECT_EQ(d.remaining(), microseconds(500));
  clock.advance(microseconds(499));
  EXPECT_FALSE(d.expired());
  clock.advance(microseconds(1));
  EXPECT_TRUE(d.expired());
  EXPECT_EQ(d.remaining(), microseconds(0));
}

TEST(Deadline, ZeroNegativeAndHugeTimeouts) {
  VirtualClock clock(microseconds(10));
  EXPECT_TRUE(Deadline(clock, microseconds(0)).expired());
  EXPECT_TRUE(Deadline(clock, microseconds(-1)).expired());
  const Deadline forever(clock, microseconds::max());
  EXPECT_EQ(forever.end(), microseconds::max());
  EXPECT_FALSE(forever.expired());
}

// A board's bus, reduced to a register file: what a firmware port writes.
class RegisterFileBus final : public RegisterBus {
 public:
  explicit RegisterFileBus(BusKind kind) : kind_(kind) {}
  BusKind kind() const noexcept override { return kind_; }
  std::uint8_t regs[64] = {};
  std::uint8_t last_first = 0;

 private:
  Status do_read_registers(std::uint8_t first, std::uint8_t* out, std::size_t n,
                           microseconds /*timeout*/) noexcept override {
    last_first = first;
    const std::uint8_t reg = static_cast<std::uint8_t>(first & 0x3F);
    for (std::size_t i = 0; i < n; ++i) out[i] = regs[(reg + i) & 0x3F];
    return Status::Ok();
  }
  Status do_write_registers(std::uint8_t first, const std::uint8_t* data, std::size_t n,
                            microseconds /*timeout*/) noexcept override {
    last_first = first;
    const std::uint8_t reg = static_cast<std::uint8_t>(first & 0x3F);
    for (std::size_t i = 0; i < n; ++i) regs[(reg + i) & 0x3F] = data[i];
    return Status::Ok();
  }

  BusKind kind_;
};

// What an ADXL345 driver will do: the first byte depends on the transport.
std::uint8_t adxl345_read_command(BusKind kind, std::uint8_t reg, std::size_t n) {
  if (kind == BusKind::kI2c) return reg;
  return static_cast<std::uint8_t>(0x80u | (n > 1 ? 0x40u : 0u) | reg);
}

TEST(RegisterBus, DriverChoosesTheFirstByteBits) {
  RegisterFileBus spi(BusKind::kSpi);
  spi.regs[0x00] = 0xE5;  // ADXL345 DEVID
  std::uint8_t id = 0;
  ASSERT_TRUE(
      read_register(spi, adxl345_read_command(spi.kind(), 0x00, 1), &id, microseconds(1000)).ok());
  EXPECT_EQ(id, 0xE5);
  EXPECT_EQ(spi.last_first, 0x80);
  std::uint8_t xyz[6];
  ASSERT_TRUE(
      spi.read_registers(adxl345_read_command(spi.kind(), 0x32, 6), xyz, 6, microseconds(1000))
          .ok());
  EXPECT_EQ(spi.last_first, 0xF2);

  RegisterFileBus i2c(BusKind::kI2c);
  ASSERT_TRUE(
      i2c.read_registers(adxl345_read_command(i2c.kind(), 0x32, 6), xyz, 6, microseconds(1000))
          .ok());
  EXPECT_EQ(i2c.last_first, 0x32);
  ASSERT_TRUE(write_register(i2c, 0x2D, 0x08, microseconds(1000)).ok());
  EXPECT_EQ(i2c.regs[0x2D], 0x08);
  EXPECT_STREQ(to_string(BusKind::kI2c), "i2c");
  EXPECT_STREQ(to_string(BusKind::kSpi), "spi");
}

// A virtual-time data-ready line, as a simulated chip would provide.
class TickingLine final : public DataReadyLine {
 public:
  TickingLine(VirtualClock& clock, microseconds period) : clock_(clock), period_(period) {}
  Status wait_edge(microseconds timeout) noexcept override {
    const microseconds next = last_ + period_;
    const microseconds wait = next - clock_.now();
    if (wait > timeout) {
      clock_.advance(timeout);
      return Status(StatusCode::kDeadlineExceeded, "no edge");
    }
    clock_.advance(wait);
    last_ = next;
    return Status::Ok();
  }

 private:
  VirtualClock& clock_;
  microseconds period_;
  microseconds last_{0};
};

TEST(DataReadyLine, VirtualTimeEdges) {
  VirtualClock clock;
  TickingLine line(clock, microseconds(10000));  // 100 Hz
  EXPECT_TRUE(line.wait_edge(microseconds(20000)).ok());
  EXPECT_EQ(clock.now(), microseconds(10000));
  EXPECT_EQ(line.wait_edge(microseconds(5000)).code(), StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(line.wait_edge(microseconds(20000)).ok());
  EXPECT_EQ(clock.now(), microseconds(20000));
}

}  // namespace
}  // namespace accelcal
