// SPDX-License-Identifier: MIT
// The contract's device specs and the simulated-fault list, parsed.
#include <gtest/gtest.h>

#include <string>

#include "device.hpp"

namespace accelcal::tool {
namespace {

DeviceSpec parse_ok(const std::string& text) {
  std::string why;
  const auto s = parse_device_spec(text, &why);
  EXPECT_TRUE(s.has_value()) << text << ": " << why;
  return s.value_or(DeviceSpec{});
}

std::string parse_error(const std::string& text) {
  std::string why;
  EXPECT_FALSE(parse_device_spec(text, &why).has_value()) << text;
  return why;
}

TEST(DeviceSpec, TheContractsForms) {
  DeviceSpec s = parse_ok("sim");
  EXPECT_EQ(s.kind, DeviceSpec::Kind::kSim);
  EXPECT_EQ(s.chip, ChipId::kAdxl345);
  EXPECT_EQ(parse_ok("sim:lis3dh").chip, ChipId::kLis3dh);
  EXPECT_EQ(parse_ok("sim:mpu6050").chip, ChipId::kMpu6050);

  s = parse_ok("adxl345:i2c:/dev/i2c-1");
  EXPECT_EQ(s.kind, DeviceSpec::Kind::kI2c);
  EXPECT_EQ(s.path, "/dev/i2c-1");
  EXPECT_EQ(s.address, 0x53);
  EXPECT_EQ(parse_ok("mpu6050:i2c:/dev/i2c-1").address, 0x68);
  EXPECT_EQ(parse_ok("lis3dh:i2c:/dev/i2c-1").address, 0x18);
  EXPECT_EQ(parse_ok("adxl345:i2c:/dev/i2c-0:0x1D").address, 0x1D);
  EXPECT_EQ(parse_ok("lis3dh:i2c:/dev/i2c-0:25").address, 25);
  EXPECT_EQ(describe(parse_ok("adxl345:i2c:/dev/i2c-1")), "adxl345 on i2c /dev/i2c-1 address 0x53");

  s = parse_ok("lis3dh:spi:/dev/spidev0.1");
  EXPECT_EQ(s.kind, DeviceSpec::Kind::kSpi);
  EXPECT_EQ(s.path, "/dev/spidev0.1");
  EXPECT_EQ(s.spi_hz, 1000000u);
  EXPECT_EQ(parse_ok("adxl345:spi:/dev/spidev0.0:5000000").spi_hz, 5000000u);
}

TEST(DeviceSpec, RefusalsSayWhy) {
  EXPECT_NE(parse_error("").find("expected sim"), std::string::npos);
  EXPECT_NE(parse_error("bmi160:i2c:/dev/i2c-1").find("adxl345, mpu6050 or lis3dh"),
            std::string::npos);
  EXPECT_NE(parse_error("sim:bmi160").find("not a chip"), std::string::npos);
  EXPECT_NE(parse_error("sim:adxl345:x").find("sim or sim:CHIP"), std::string::npos);
  EXPECT_NE(parse_error("adxl345").find("adxl345:i2c:"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:i2c:").find("adxl345:i2c:"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:usb:/dev/x").find("not a bus"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:i2c:/dev/i2c-1:0x78").find("7-bit I2C address"),
            std::string::npos);
  EXPECT_NE(parse_error("adxl345:i2c:/dev/i2c-1:0x").find("7-bit"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:i2c:/dev/i2c-1:53h").find("7-bit"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:spi:/dev/spidev0.0:6000000").find("1000 to 5000000"),
            std::string::npos);
  EXPECT_NE(parse_error("mpu6050:spi:/dev/spidev0.0").find("no SPI"), std::string::npos);
  EXPECT_NE(parse_error("adxl345:i2c:/dev/i2c-1:0x53:9").find("expected"), std::string::npos);
}

TEST(SimFaults, Parsed) {
  std::string why;
  const auto f =
      parse_sim_faults("nack:12,nack-burst:7,hang:2.5,reset:3,drdy-dead:1,identity:0xA0", &why);
  ASSERT_TRUE(f.has_value()) << why;
  EXPECT_EQ(f->nack_from_transaction, 12);
  EXPECT_EQ(f->nack_mid_burst_from, 7);
  EXPECT_EQ(f->hang_at_s, 2.5);
  EXPECT_EQ(f->reset_at_s, 3.0);
  EXPECT_EQ(f->drdy_dead_at_s, 1.0);
  EXPECT_EQ(f->wrong_identity, 0xA0);
  EXPECT_TRUE(parse_sim_faults("", &why).has_value());
  for (const char* bad :
       {"melt:1", "hang", "hang:-1", "identity:0x100", "nack:1.5", "reset:nan", "nack:12,",
        // Beyond long: would wrap to -1, "never".
        "nack:18446744073709551615", "nack-burst:9223372036854775808"}) {
    EXPECT_FALSE(parse_sim_faults(bad, &why).has_value()) << bad;
  }
}

}  // namespace
}  // namespace accelcal::tool
