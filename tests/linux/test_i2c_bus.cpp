// SPDX-License-Identifier: MIT
// LinuxI2cBus against a fake kernel: the exact I2C_RDWR transactions, the
// open sequence, and every errno the adapters are documented to return
// (Documentation/i2c/fault-codes.rst; i2c-bcm2835 answers a NACK with
// EREMOTEIO, other adapters with ENXIO).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "accelcal/drivers/clock.hpp"
#include "accelcal/linux/i2c_bus.hpp"
#include "fake_sys_calls.hpp"
#include "opened.hpp"

namespace accelcal::linux_drivers {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using ::testing::ElementsAre;
using testing::FakeSysCalls;
using ::testing::HasSubstr;
using testing::Opened;

constexpr microseconds kTimeout = milliseconds(100);

class I2cBusTest : public ::testing::Test {
 protected:
  FakeSysCalls sys;
  VirtualClock clock;
  LinuxI2cBus bus{sys, clock};
};

TEST_F(I2cBusTest, OpenUsesReadWriteCloexecAndChecksFuncs) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  ASSERT_EQ(sys.opens.size(), 1u);
  EXPECT_EQ(sys.opens[0].path, "/dev/i2c-1");
  EXPECT_EQ(sys.opens[0].flags, O_RDWR | O_CLOEXEC);
  // I2C_FUNCS only: no I2C_SLAVE, the address goes into every message.
  EXPECT_THAT(sys.requests, ElementsAre(static_cast<unsigned long>(I2C_FUNCS)));
  EXPECT_TRUE(bus.is_open());
  EXPECT_EQ(bus.kind(), BusKind::kI2c);
  EXPECT_EQ(bus.address(), 0x53);
  EXPECT_EQ(bus.functionality(), sys.i2c_funcs);
  EXPECT_EQ(bus.describe(), "i2c /dev/i2c-1 address 0x53");
}

TEST_F(I2cBusTest, ReadIsWriteThenRepeatedStartReadInOneTransaction) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.device_bytes = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06};
  std::uint8_t out[6] = {};
  ASSERT_TRUE(bus.read_registers(0x32, out, sizeof out, kTimeout).ok()) << bus.last_error();
  EXPECT_THAT(out, ElementsAre(0x01, 0x02, 0x03, 0x04, 0x05, 0x06));

  ASSERT_EQ(sys.i2c_transactions.size(), 1u);
  const auto& t = sys.i2c_transactions[0];
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].addr, 0x53);
  EXPECT_EQ(t[0].flags, 0);
  EXPECT_EQ(t[0].len, 1);
  EXPECT_THAT(t[0].bytes, ElementsAre(0x32));
  EXPECT_EQ(t[1].addr, 0x53);
  EXPECT_EQ(t[1].flags, I2C_M_RD);
  EXPECT_EQ(t[1].len, 6);
  EXPECT_THAT(t[1].bytes, ElementsAre(0x01, 0x02, 0x03, 0x04, 0x05, 0x06));
}

TEST_F(I2cBusTest, FirstByteIsSentVerbatim) {
  // LIS3DH: SUB(7) = 1 asks for auto-increment; the bus must not touch it.
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x18)));
  std::uint8_t out[6] = {};
  ASSERT_TRUE(bus.read_registers(0x80 | 0x28, out, sizeof out, kTimeout).ok());
  EXPECT_EQ(sys.i2c_transactions[0][0].addr, 0x18);
  EXPECT_THAT(sys.i2c_transactions[0][0].bytes, ElementsAre(0xA8));
}

TEST_F(I2cBusTest, WriteIsOneMessageWithRegisterThenData) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x68)));
  const std::uint8_t data[2] = {0x00, 0x18};
  ASSERT_TRUE(bus.write_registers(0x6B, data, 2, kTimeout).ok()) << bus.last_error();
  ASSERT_TRUE(write_register(bus, 0x1C, 0x08, kTimeout).ok());
  ASSERT_TRUE(bus.write_registers(0x75, nullptr, 0, kTimeout).ok());  // pointer only

  ASSERT_EQ(sys.i2c_transactions.size(), 3u);
  ASSERT_EQ(sys.i2c_transactions[0].size(), 1u);
  const auto& m = sys.i2c_transactions[0][0];
  EXPECT_EQ(m.addr, 0x68);
  EXPECT_EQ(m.flags, 0);
  EXPECT_EQ(m.len, 3);
  EXPECT_THAT(m.bytes, ElementsAre(0x6B, 0x00, 0x18));
  EXPECT_THAT(sys.i2c_transactions[1][0].bytes, ElementsAre(0x1C, 0x08));
  EXPECT_EQ(sys.i2c_transactions[2][0].len, 1);
  EXPECT_THAT(sys.i2c_transactions[2][0].bytes, ElementsAre(0x75));
}

TEST_F(I2cBusTest, SingleRegisterHelper) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.device_bytes = {0xE5};
  std::uint8_t id = 0;
  ASSERT_TRUE(read_register(bus, 0x00, &id, kTimeout).ok());
  EXPECT_EQ(id, 0xE5);
  EXPECT_EQ(sys.i2c_transactions[0][1].len, 1);
}

TEST_F(I2cBusTest, MissingDeviceNodeSaysEnableI2c) {
  sys.open_errors["/dev/i2c-1"] = -ENOENT;
  const Expected<void> s = bus.open("/dev/i2c-1", 0x53);
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  EXPECT_FALSE(bus.is_open());
  EXPECT_THAT(s.error().message(), HasSubstr("/dev/i2c-1: no such device"));
  EXPECT_THAT(s.error().message(), HasSubstr("ENOENT"));
  EXPECT_THAT(s.error().message(), HasSubstr("raspi-config"));
  EXPECT_TRUE(sys.requests.empty());
}

TEST_F(I2cBusTest, AFailedOpenReportsThroughItsErrorNotLastError) {
  // last_error() is the story of a failed register operation (the RegisterBus
  // Status is static text); open() hands its own back.
  sys.open_errors["/dev/i2c-1"] = -ENOENT;
  const Expected<void> opened = bus.open("/dev/i2c-1", 0x53);
  ASSERT_FALSE(opened.ok());
  EXPECT_THAT(opened.error().message(), HasSubstr("/dev/i2c-1: no such device"));
  EXPECT_EQ(bus.last_error(), "");
}

TEST_F(I2cBusTest, PermissionDeniedNamesTheGroup) {
  sys.open_errors["/dev/i2c-1"] = -EACCES;
  const Expected<void> s = bus.open("/dev/i2c-1", 0x53);
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  EXPECT_STREQ(s.status().message(), "permission denied");
  EXPECT_THAT(s.error().message(), HasSubstr("/dev/i2c-1: permission denied"));
  EXPECT_THAT(s.error().message(), HasSubstr("'i2c' group"));
  EXPECT_THAT(s.error().message(), HasSubstr("udev"));
}

TEST_F(I2cBusTest, AdapterWithoutPlainI2cIsRefusedAndClosed) {
  sys.i2c_funcs = I2C_FUNC_SMBUS_BYTE_DATA;  // SMBus only
  const Expected<void> s = bus.open("/dev/i2c-1", 0x53);
  EXPECT_EQ(s.status().code(), StatusCode::kUnsupported);
  EXPECT_FALSE(bus.is_open());
  EXPECT_THAT(sys.closes, ElementsAre(3));
  EXPECT_THAT(s.error().message(), HasSubstr("I2C_FUNC_I2C"));
}

TEST_F(I2cBusTest, NotAnI2cAdapter) {
  // ENOTTY: e.g. /dev/null; ENOSYS: the same file under qemu-user.
  for (int err : {ENOTTY, EINVAL, ENOSYS}) {
    sys.i2c_funcs_error = -err;
    sys.closes.clear();
    const std::size_t opened = sys.opens.size();
    const Expected<void> s = bus.open("/dev/null", 0x53);
    EXPECT_EQ(s.status().code(), StatusCode::kUnsupported) << err;
    EXPECT_THAT(s.error().message(), HasSubstr("not an I2C adapter"));
    EXPECT_EQ(sys.opens.size(), opened + 1);  // the file it opened is closed again
    EXPECT_EQ(sys.closes.size(), 1u);
  }
}

TEST_F(I2cBusTest, ReservedAddressesAreRefusedBeforeOpening) {
  EXPECT_EQ(bus.open("/dev/i2c-1", 0x00).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.open("/dev/i2c-1", 0x78).status().code(), StatusCode::kInvalidArgument);
  const Expected<void> opened = bus.open("/dev/i2c-1", 0x153);
  EXPECT_EQ(opened.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(sys.opens.empty());
  EXPECT_THAT(opened.error().message(), HasSubstr("0x153"));
  EXPECT_TRUE(Opened(bus.open("/dev/i2c-1", 0x08)));
  EXPECT_TRUE(Opened(bus.open("/dev/i2c-1", 0x77)));
}

class I2cNackTest : public I2cBusTest, public ::testing::WithParamInterface<int> {};

TEST_P(I2cNackTest, NoAckIsUnavailableNamingAddressAndBus) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-GetParam()};
  std::uint8_t out[1];
  const Status s = bus.read_registers(0x00, out, 1, kTimeout);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_STREQ(s.message(), "i2c: no ACK");
  EXPECT_THAT(bus.last_error(), HasSubstr("no ACK from 0x53 on /dev/i2c-1"));
  EXPECT_THAT(bus.last_error(), HasSubstr("i2cdetect -y 1"));
  EXPECT_EQ(sys.i2c_transactions.size(), 1u);  // never retried
}

INSTANTIATE_TEST_SUITE_P(Errnos, I2cNackTest, ::testing::Values(ENXIO, EREMOTEIO, ENODEV));

TEST_F(I2cBusTest, TimeoutIsDeadlineExceeded) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-ETIMEDOUT};
  std::uint8_t out[1];
  const Status s = bus.read_registers(0x00, out, 1, kTimeout);
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_THAT(bus.last_error(), HasSubstr("ETIMEDOUT"));
  EXPECT_EQ(sys.i2c_transactions.size(), 1u);
}

TEST_F(I2cBusTest, EagainIsRetriedThenSucceeds) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-EAGAIN, -EAGAIN, 0};
  sys.device_bytes = {0xE5};
  std::uint8_t id = 0;
  ASSERT_TRUE(bus.read_registers(0x00, &id, 1, kTimeout).ok()) << bus.last_error();
  EXPECT_EQ(id, 0xE5);
  EXPECT_EQ(sys.i2c_transactions.size(), 3u);
  EXPECT_EQ(clock.sleeps(), 2u);  // a back-off before each retry, on virtual time
  EXPECT_EQ(clock.now(), 2 * LinuxBus::kRetryBackoff);
}

TEST_F(I2cBusTest, EintrIsRetriedAtOnce) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-EINTR, 0};
  std::uint8_t out[1];
  EXPECT_TRUE(bus.read_registers(0x00, out, 1, kTimeout).ok());
  EXPECT_EQ(sys.i2c_transactions.size(), 2u);
  EXPECT_EQ(clock.sleeps(), 0u);
}

TEST_F(I2cBusTest, EagainRetryIsBounded) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-EAGAIN, -EAGAIN, -EAGAIN, -EAGAIN, -EAGAIN};
  std::uint8_t out[1];
  const Status s = bus.read_registers(0x00, out, 1, kTimeout);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_EQ(sys.i2c_transactions.size(), static_cast<std::size_t>(LinuxBus::kMaxAttempts));
  EXPECT_THAT(bus.last_error(), HasSubstr("after 3 attempts"));
  EXPECT_THAT(bus.last_error(), HasSubstr("EAGAIN"));
}

TEST_F(I2cBusTest, NoRetryAfterTheDeadline) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  sys.transfer_results = {-EAGAIN, -EAGAIN, 0};
  std::uint8_t out[1];
  // Zero timeout: exactly one attempt.
  EXPECT_EQ(bus.read_registers(0x00, out, 1, microseconds(0)).code(), StatusCode::kUnavailable);
  EXPECT_EQ(sys.i2c_transactions.size(), 1u);
  // A timeout shorter than one back-off: the wait is clamped to it, then stop.
  sys.transfer_results = {-EAGAIN, -EAGAIN, -EAGAIN};
  EXPECT_EQ(bus.read_registers(0x00, out, 1, microseconds(300)).code(), StatusCode::kUnavailable);
  EXPECT_EQ(sys.i2c_transactions.size(), 3u);
  EXPECT_EQ(clock.now(), microseconds(300));
}

TEST_F(I2cBusTest, OtherErrnosMapToDocumentedCodes) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  std::uint8_t out[1];
  const struct {
    int err;
    StatusCode code;
  } cases[] = {
      {EOPNOTSUPP, StatusCode::kUnsupported}, {EINVAL, StatusCode::kInvalidArgument},
      {EIO, StatusCode::kUnavailable},        {EPROTO, StatusCode::kUnavailable},
      {EBUSY, StatusCode::kUnavailable},      {ESHUTDOWN, StatusCode::kUnavailable},
  };
  for (const auto& c : cases) {
    sys.transfer_results = {-c.err};
    EXPECT_EQ(bus.read_registers(0x00, out, 1, kTimeout).code(), c.code) << c.err;
    EXPECT_THAT(bus.last_error(), HasSubstr("/dev/i2c-1")) << c.err;
  }
}

TEST_F(I2cBusTest, BadArgumentsNeverReachTheKernel) {
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  std::uint8_t out[1];
  std::vector<std::uint8_t> big(LinuxI2cBus::kMaxMessageBytes + 1);
  EXPECT_EQ(bus.read_registers(0x00, nullptr, 1, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.read_registers(0x00, out, 0, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.read_registers(0x00, big.data(), big.size(), kTimeout).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.write_registers(0x00, nullptr, 1, kTimeout).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bus.write_registers(0x00, big.data(), big.size() - 1, kTimeout).code(),
            StatusCode::kInvalidArgument);
  // A length whose "+ 1 for the register byte" would wrap around.
  EXPECT_EQ(bus.write_registers(0x00, big.data(), SIZE_MAX, kTimeout).code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(sys.i2c_transactions.empty());
  // The largest legal read and write do go out.
  EXPECT_TRUE(bus.read_registers(0x00, big.data(), big.size() - 1, kTimeout).ok());
  EXPECT_TRUE(bus.write_registers(0x00, big.data(), big.size() - 2, kTimeout).ok());
}

TEST_F(I2cBusTest, UseBeforeOpenOrAfterClose) {
  std::uint8_t out[1];
  EXPECT_EQ(bus.read_registers(0x00, out, 1, kTimeout).code(), StatusCode::kUnavailable);
  ASSERT_TRUE(Opened(bus.open("/dev/i2c-1", 0x53)));
  bus.close();
  bus.close();  // idempotent
  EXPECT_THAT(sys.closes, ElementsAre(3));
  EXPECT_EQ(bus.write_registers(0x2D, out, 1, kTimeout).code(), StatusCode::kUnavailable);
  EXPECT_THAT(bus.last_error(), HasSubstr("not open"));
}

TEST(I2cBusReal, NoDeviceOnThisMachine) {
  // Through libc: this machine has no I2C adapters, so the real open fails.
  LinuxI2cBus bus;
  const Expected<void> s = bus.open("/dev/i2c-accelcal-test-none", 0x53);
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(s.error().message(), HasSubstr("ENOENT"));
}

TEST(I2cBusReal, NonAdapterFileIsNotAnAdapter) {
  LinuxI2cBus bus;
  const Expected<void> s = bus.open("/dev/null", 0x53);
  EXPECT_EQ(s.status().code(), StatusCode::kUnsupported) << s.error().message();
  EXPECT_FALSE(bus.is_open());
}

TEST(I2cBusReal, OwnedThroughTheLinuxBusBase) {
  FakeSysCalls sys;
  VirtualClock clock;
  std::unique_ptr<LinuxBus> bus = std::make_unique<LinuxI2cBus>(sys, clock);
  ASSERT_TRUE(static_cast<LinuxI2cBus&>(*bus).open("/dev/i2c-1", 0x53).ok());
  RegisterBus& as_bus = *bus;
  std::uint8_t out[1];
  EXPECT_TRUE(as_bus.read_registers(0x00, out, 1, kTimeout).ok());
  bus.reset();  // the virtual destructor closes the device
  EXPECT_THAT(sys.closes, ElementsAre(3));
}

}  // namespace
}  // namespace accelcal::linux_drivers
